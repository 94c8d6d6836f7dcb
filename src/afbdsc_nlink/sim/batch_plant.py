"""``R`` true arms of one robot (eq. 2), integrated together by RK4: the plant of every run.

One run is ``R = 1``. Each arm is a :class:`~afbdsc_nlink.sim.uncertainty.PlantDraw` (how it
differs from the nominal model) and may have a true model of its own; the state is one
``(2, R, n)`` array (:class:`~afbdsc_nlink.sim.integrators.RK4`). How each uncertainty
enters the true arm, exactly:

* **inertia scale** ``c`` (every link's mass and rotational inertia × c): ``M = c M0`` and
  ``h = c h0``, so ``q̈ = ABA0(q, q̇, τ/c)``, one batched ABA of the nominal model (Pinocchio's
  ``ModelPool``) for every such arm;
* **payload** ``m`` [kg] at the flange: the true arm is ``c (M0 + (m/c) P)``, the nominal
  model carrying ``m/c`` at the flange, scaled by ``c``; such an arm has a model of its own.
  The arms with a payload are stacked side by side in one Pinocchio model (each a subtree of
  the universe, :func:`~afbdsc_nlink.sim.payload_arms.stacked_model`), so one ABA call steps
  them all, with each arm's bits;
* **a true model** of the arm's own (``model_error=robot.perturbed(...)``, ``(δM, δh)`` with
  ``δM ≠ δh``, or any nominal model that is not a Pinocchio robot): its ``forward_dynamics``;
* **disturbance** ``a d(t)`` (``d`` the paper's ``sin 2t`` on every joint unless given) at
  the acceleration level, ``f = M0(q) a d``: ``+ a d / c`` for a scaled arm, ``M0 a d`` by
  RNEA with a payload, ``M0(q) @ a d`` for a true model of its own; or a torque ``a d(t)``;
* **friction** ``−b q̇ − f_c sgn(q̇)``, added to ``τ`` at every RK4 stage.

An arm's numbers do not depend on the others stepped with it: one run and a row of a batch
give the same bits. :meth:`required_torque` inverts this forward model
(:mod:`~afbdsc_nlink.sim.batch_inverse`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, Literal

import numpy as np
import pinocchio as pin

from ..errors import InvalidInputError
from ..model import NominalModel, Payload, Robot, ScaledModel
from ..model.batch import ABA_CONVENTION, BatchDynamics
from .batch_inverse import InverseDynamics
from .disturbance import CheckedDisturbance, RememberLast, SineDisturbance
from .integrators import RK4
from .payload_arms import PayloadArms
from .uncertainty import PlantDraw

__all__ = ["DISTURBANCE_FREQUENCY", "BatchPlant"]

#: Angular frequency of the paper's disturbance ``a sin 2t`` [rad/s].
DISTURBANCE_FREQUENCY = 2.0

RowAcceleration = Callable[[np.ndarray, np.ndarray, np.ndarray, Any], np.ndarray]


class BatchPlant(InverseDynamics):
    """``R`` true arms of one nominal model, stepped together (``R = 1``: one run).

    Parameters
    ----------
    nominal : NominalModel
        The controllers' model ``M0``, ``h0``; a :class:`~afbdsc_nlink.model.Robot` is stepped
        by Pinocchio's batched ABA.
    draws : sequence of PlantDraw
        One per arm: inertia scale, payload, disturbance amplitude, friction.
    truths : sequence of NominalModel or None, optional
        Per arm, a true model replacing the scaled nominal (its ``inertia_scale`` and
        ``payload`` must then be 1 and 0).
    disturbance : callable t -> (n,), optional
        The disturbance's shape ``d(t)``, scaled by each draw's ``disturbance``; default the
        paper's ``sin 2t`` on every joint.
    disturbance_level : {"acceleration", "torque"}
        ``acceleration``: ``f = M0(q) a d(t)`` (the paper's); ``torque``: ``f = a d(t)``.
    friction : (b, f_c), optional
        Per-joint friction ``(n,)`` arrays of every arm, replacing the draws' scalars.
    """

    def __init__(
        self,
        nominal: NominalModel,
        draws: Sequence[PlantDraw],
        *,
        truths: Sequence[NominalModel | None] | None = None,
        disturbance: Callable[[float], np.ndarray] | None = None,
        disturbance_level: Literal["acceleration", "torque"] = "acceleration",
        friction: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> None:
        if not draws:
            raise InvalidInputError("a plant needs at least one PlantDraw")
        self._args = (nominal, tuple(draws), truths, disturbance, disturbance_level, friction)
        n = self.n = int(nominal.n)
        self.nominal = nominal
        self.draws = tuple(draws)
        truths = tuple(truths) if truths is not None else (None,) * len(draws)
        if len(truths) != len(draws):
            raise InvalidInputError(f"{len(truths)} true models for {len(draws)} plants")
        self.truths = truths
        self.disturbance_level = disturbance_level
        self._torque_level = disturbance_level == "torque"
        robot = nominal if isinstance(nominal, Robot) else None
        self._dynamics = BatchDynamics(robot) if robot is not None else None
        amp = np.array([d.disturbance for d in draws], dtype=float)[:, None]
        uniform = bool(np.all(amp == amp[0, 0]))
        if disturbance is None:
            # One amplitude for every arm (one run, always): the sine of that amplitude,
            # a·sin(2t) as SineDisturbance computes it, with no product per stage.
            a = float(amp[0, 0]) if uniform else 1.0
            unit: Any = RememberLast(SineDisturbance(a, DISTURBANCE_FREQUENCY, n=n))
            self._disturbed = bool(np.any(amp))
            if uniform:
                amp = np.ones_like(amp)
        else:
            unit = (
                RememberLast(disturbance)
                if isinstance(disturbance, SineDisturbance)
                else CheckedDisturbance(disturbance, n)
            )
            self._disturbed = True
        self._unit = unit
        #: The disturbance's shape s(t) of amplitude 1: each arm's is its draw's amplitude × s.
        self._shape = (
            SineDisturbance(1.0, DISTURBANCE_FREQUENCY, n=n) if disturbance is None else unit
        )
        self._unit_amplitude = bool(np.all(amp == 1.0))  # d = 1 × d(t): skip the product
        self._amp = amp
        inv_c = np.array([1.0 / d.inertia_scale for d in draws])[:, None]
        self._inv_c = inv_c
        if friction is not None:
            b, fc = (
                np.broadcast_to(np.asarray(v, float), (len(draws), n)).copy() for v in friction
            )
        else:
            b = np.array([d.viscous_friction for d in draws], dtype=float)[:, None]
            fc = np.array([d.coulomb_friction for d in draws], dtype=float)[:, None]
        self._b, self._fc = b, fc
        self._friction = bool(np.any(b) or np.any(fc))
        # Each arm's own dynamics: None (the pool), a payload model, or a row function.
        own: list[Any] = []
        shared: pin.Data | None = None
        for draw, truth in zip(draws, truths, strict=True):
            if truth is not None:
                if draw.inertia_scale != 1.0 or draw.payload != 0.0:
                    raise InvalidInputError(
                        "a plant with a true model of its own takes no inertia_scale or payload"
                    )
                own.append(self._row_function(truth))
            elif robot is None:  # a nominal model without a pool: its scaled copy, row by row
                c = draw.inertia_scale
                if draw.payload != 0.0:
                    raise InvalidInputError(
                        f"a payload needs a Robot (load_robot); {type(nominal).__name__} has no "
                        "flange to carry it"
                    )
                own.append(self._row_function(
                    nominal if c == 1.0 else ScaledModel(nominal, c - 1.0, c - 1.0)
                ))  # fmt: skip
            elif draw.payload > 0.0:
                # The nominal arm carrying m/c at the flange; the models differ only in one
                # body's inertia, so they share one Data (fewer cache misses than one each).
                model = robot.perturbed(1.0, Payload(draw.payload / draw.inertia_scale)).model
                shared = model.createData() if shared is None else shared
                own.append((model, shared))
            else:
                own.append(None)
        self._own = own
        self._payload_pool: Any = None  # the nominal arm with 1 kg at the flange (for τ*)
        self._continuous = robot is not None and robot.nq != robot.n
        self._integrator = RK4()
        self._kept: np.ndarray | None = None  # rows kept of the draws (None: all)
        self._index()
        self.x = np.zeros((2, len(draws), n))

    # --- each arm's dynamics ---------------------------------------------------------
    def _row_function(self, truth: NominalModel) -> RowAcceleration:
        """``q̈`` of one arm with a model of its own, ``(n,)`` arrays, disturbance ``d``."""
        nominal = self.nominal
        if self._torque_level:
            return lambda q, dq, tau, d: truth.forward_dynamics(
                q, dq, tau if d is None else tau + d
            )
        if truth is nominal:
            c = 1.0  # M⁻¹ M0 = 1: f = M0 d is q̈ += d exactly
        elif isinstance(truth, ScaledModel) and truth.base is nominal:
            c = truth.c  # M = (1 + δM) M0: M⁻¹ f = d / (1 + δM) exactly
        else:  # any true model: f = M0(q) d through its ABA
            return lambda q, dq, tau, d: truth.forward_dynamics(
                q, dq, tau if d is None else tau + nominal.mass_matrix(q) @ d
            )
        return lambda q, dq, tau, d: (
            truth.forward_dynamics(q, dq, tau)
            if d is None
            else truth.forward_dynamics(q, dq, tau) + c * d
        )

    def _index(self) -> None:
        own = self._own
        self._pooled = np.array([o is None for o in own], dtype=bool)
        self._all_pooled = bool(self._pooled.all())
        self._any_pooled = bool(self._pooled.any())
        self._loaded = np.array([isinstance(o, tuple) for o in own], dtype=bool)
        self._all_loaded = bool(self._loaded.all())
        self._payload_arms = PayloadArms(
            [o[0] for o in own if isinstance(o, tuple)], [o[1] for o in own if isinstance(o, tuple)]
        )  # the arms with a payload, in stacked blocks
        self._rows = [
            (i, o) for i, o in enumerate(own) if o is not None and not isinstance(o, tuple)
        ]
        self._unscaled = bool(np.all(self._inv_c == 1.0))
        dyn = self._dynamics
        one = len(own) == 1 and self._all_pooled and dyn is not None and dyn.robot.nq == dyn.n
        #: q̈ of every arm as the integrator calls it: one arm of the pool takes pin.aba
        #: directly (the bits of the batched call, less overhead per RK4 stage).
        self._accel = self._one_acceleration if one else self.acceleration
        if one:
            self._model, self._data = dyn._model, dyn._data  # type: ignore[union-attr]
            self._aba, self._convention = pin.aba, ABA_CONVENTION
            # The coefficients as Python floats or (n,) arrays: the operations on (n,) views
            # take numpy's fast paths (no broadcasting iterator), with the same values.
            self._c1 = float(self._inv_c[0, 0])
            self._c1v = np.full(self.n, self._c1)  # 1/c as an array: numpy's cheaper operand
            self._b1 = _one_row(self._b)
            self._fc1 = _one_row(self._fc)
            self._a1 = _one_row(self._amp)
            self._held: np.ndarray | None = None  # the τ of the step under way, and its τ/c
            self._tau0: np.ndarray = np.empty(0)
            self._force: np.ndarray | None = None
            # d(t) is a pure function of time when RememberLast wraps it (our sine): the
            # same array for the same t, so d/c is computed once per array.
            self._pure = isinstance(self._unit, RememberLast)
            self._d_seen: np.ndarray | None = None
            self._d_over_c: np.ndarray = np.empty(0)

    @property
    def dynamics(self) -> BatchDynamics | None:
        """The nominal robot's batched dynamics (None for a model that is not a Robot)."""
        return self._dynamics

    @property
    def size(self) -> int:
        """``R``, the arms still stepped."""
        return int(self.x.shape[1])

    def disturbance_sine(self, row: int = 0) -> dict[str, Any] | None:
        """Arm ``row``'s disturbance ``d_i(t) = a_i sin(ω t + φ_i)`` as JSON-able numbers.

        ``{"level", "amplitude": (n,), "frequency", "phase": (n,)}`` (amplitude 0: none), or
        None when it is a user's function that is not a :class:`SineDisturbance`.
        """
        shape = self._args[3]
        if shape is None:
            shape = SineDisturbance(1.0, DISTURBANCE_FREQUENCY, n=self.n)
        elif not isinstance(shape, SineDisturbance):
            return None
        a = float(self.draws[row].disturbance)
        return {
            "level": self.disturbance_level,
            "amplitude": (a * shape.amplitude).tolist(),
            "frequency": shape.frequency,
            "phase": shape.phase.tolist(),
        }

    def restore(self) -> None:
        """Bring back every arm :meth:`keep` dropped (to simulate a plant again after a drop)."""
        if self._kept is not None:
            nominal, draws, truths, disturbance, level, friction = self._args
            self.__init__(  # type: ignore[misc]
                nominal, draws, truths=truths, disturbance=disturbance,
                disturbance_level=level, friction=friction,
            )  # fmt: skip

    def reset(self, q0: np.ndarray, dq0: np.ndarray) -> None:
        """Put every arm at ``q0``, ``q̇0`` ``(R, n)`` (the dropped ones too: :meth:`restore`)."""
        self.restore()
        self.x = np.stack((np.asarray(q0, dtype=float), np.asarray(dq0, dtype=float)))
        if isinstance(self._unit, RememberLast):
            self._unit = RememberLast(self._unit.fn)

    def keep(self, rows: np.ndarray) -> None:
        """Keep the arms at ``rows`` only (indices into the current ones)."""
        rows = np.asarray(rows, dtype=np.int64)
        self._kept = rows if self._kept is None else self._kept[rows]
        self._inv_c = self._inv_c[rows]
        self._amp = self._amp[rows]
        self._b = self._b[rows]
        self._fc = self._fc[rows]
        self._own = [self._own[i] for i in rows]
        self._index()
        self.x = np.ascontiguousarray(self.x[:, rows])

    def acceleration(self, t: float, q: np.ndarray, dq: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """``q̈`` ``(R, n)`` of every arm at ``(q, q̇)`` ``(R, n)`` under ``τ``, at time ``t``."""
        if self._friction:
            tau = tau - self._b * dq - self._fc * np.sign(dq)
        d = None
        if self._disturbed:
            d = self._unit(t)  # (n,), the same for every arm
            if not self._unit_amplitude:
                d = self._amp * d  # (R, n)
        if self._all_pooled:
            return self._pooled_acceleration(q, dq, tau, d, self._inv_c)
        if self._all_loaded:  # every arm carries a payload: no rows to pick
            return self._payload_acceleration(q, dq, tau, d, self._inv_c)
        out = np.empty(q.shape)
        if self._any_pooled:
            rows = self._pooled
            out[rows] = self._pooled_acceleration(
                np.ascontiguousarray(q[rows]), np.ascontiguousarray(dq[rows]), tau[rows],
                None if d is None else (d if d.ndim == 1 else d[rows]), self._inv_c[rows],
            )  # fmt: skip
        if self._payload_arms:
            rows = self._loaded
            out[rows] = self._payload_acceleration(
                np.ascontiguousarray(q[rows]), np.ascontiguousarray(dq[rows]), tau[rows],
                None if d is None else (d if d.ndim == 1 else d[rows]), self._inv_c[rows],
            )  # fmt: skip
        for i, own in self._rows:
            out[i] = own(q[i], dq[i], tau[i], None if d is None else (d if d.ndim == 1 else d[i]))
        return out

    def _one_acceleration(
        self, t: float, q: np.ndarray, dq: np.ndarray, tau: np.ndarray
    ) -> np.ndarray:
        """:meth:`acceleration` of one arm of the pool, ``(n,)``: the same operations.

        What does not change from one RK4 stage to the next is computed once: the force
        ``τ/c`` of a step (without friction or a torque-level ``d``, it does not depend on
        the stage's state), and ``d/c`` of one ``d(t)`` (a pure function of time gives the
        same array at ``t + h/2`` twice and at ``t + h`` and the next step's ``t``).
        """
        v = dq[0]
        if tau is not self._held:  # the first stage of a step (step() forgets the last)
            self._held = tau
            self._force = None
            tau0 = self._tau0 = tau[0]
            if not (self._friction or self._torque_level):
                self._force = tau0 if self._unscaled else self._c1v * tau0
        f = self._force
        if f is not None:
            a = self._aba(self._model, self._data, q[0], v, f, self._convention)
            if not self._disturbed:
                return a
            d = self._unit(t)
            if d is not self._d_seen or not self._pure:
                self._d_seen = d
                self._d_over_c = self._one_over_c(d)
            return a + self._d_over_c
        tau = self._tau0
        if self._friction:
            tau = tau - self._b1 * v - self._fc1 * np.sign(v)
        d = self._unit(t) if self._disturbed else None
        if d is not None and self._torque_level:
            tau = tau + (d if self._unit_amplitude else self._a1 * d)
        f = tau if self._unscaled else self._c1v * tau
        a = self._aba(self._model, self._data, q[0], v, f, self._convention)
        if d is not None and not self._torque_level:
            return a + self._one_over_c(d)
        return a

    def _one_over_c(self, unit: np.ndarray) -> np.ndarray:
        """The one arm's disturbance at the acceleration level, ``d / c`` [rad/s²], (n,).

        ``unit``: the disturbance of unit amplitude at ``t``, scaled by the arm's amplitude.
        """
        return self._c1v * (unit if self._unit_amplitude else self._a1 * unit)

    def _pooled_acceleration(
        self,
        q: np.ndarray,
        dq: np.ndarray,
        tau: np.ndarray,
        d: np.ndarray | None,
        inv_c: np.ndarray,
    ) -> np.ndarray:
        """Scaled nominal arms: ``ABA0(q, q̇, (τ [+ d]) / c) [+ d / c]``, one batched call."""
        dyn = self._dynamics
        assert dyn is not None
        if d is not None and self._torque_level:
            tau = tau + d
        a = dyn.forward_dynamics(q, dq, tau if self._unscaled else inv_c * tau)
        if d is not None and not self._torque_level:
            a = a + inv_c * d
        return a

    def _payload_acceleration(
        self,
        q: np.ndarray,
        dq: np.ndarray,
        tau: np.ndarray,
        d: np.ndarray | None,
        inv_c: np.ndarray,
    ) -> np.ndarray:
        """Arms with a payload: each its own ABA of ``(τ + M0 d) / c`` (see the module)."""
        dyn = self._dynamics
        assert dyn is not None
        if d is not None and not self._torque_level:  # f = M0(q) d, the nominal M0, by RNEA
            if d.shape != q.shape:  # one d (n,) for every arm: a C-ordered (R, n) copy
                if q.shape[0] == 1:
                    d = d[None]  # one row: a C-ordered view
                else:
                    rows = np.empty(q.shape)
                    rows[...] = d
                    d = rows
            f = dyn.mass_times(q, d)  # a new array: τ + f, then (τ + f) / c, go into it
            force = np.multiply(inv_c, np.add(tau, f, f), f)
        else:
            force = inv_c * (tau if d is None else tau + d)
        if self._continuous:
            q = dyn.robot.configuration(q)
        return self._payload_arms.forward_dynamics(q, dq, force)

    def __getstate__(self) -> dict[str, Any]:
        return {"args": self._args, "x": self.x, "rows": self._kept}

    def __setstate__(self, state: dict[str, Any]) -> None:
        nominal, draws, truths, disturbance, level, friction = state["args"]
        self.__init__(  # type: ignore[misc]
            nominal, draws, truths=truths, disturbance=disturbance,
            disturbance_level=level, friction=friction,
        )  # fmt: skip
        if state["rows"] is not None:
            self.keep(state["rows"])
        self.x = state["x"]

    def step(self, t: float, tau: np.ndarray, h: float) -> None:
        """One RK4 step of ``h`` [s] from ``t``, ``tau`` ``(R, n)`` [N·m] held."""
        self._held = None  # one arm: this step's τ/c is made at its first stage
        self.x = self._integrator.step(self._accel, t, self.x, h, tau)

    def __repr__(self) -> str:
        return f"BatchPlant({self.nominal!r}, {len(self.draws)} plants)"


def _one_row(values: np.ndarray) -> float | np.ndarray:
    """Row 0 of ``(R, 1)`` or ``(R, n)`` coefficients: a float, or a ``(n,)`` array."""
    return float(values[0, 0]) if values.shape[1] == 1 else values[0].copy()
