"""The plant: the true arm of eq. 2 that a controller drives, behind one protocol.

:class:`Plant` follows dm_control's ``Physics``: ``reset(q0, dq0)``, ``step(t, tau, dt)``
(one integration step of ``dt`` with the torque held) and the ``state`` ``[q; q̇]``. A plant
of another engine (MuJoCo, a user's, a real arm's) implements it and enters the simulation
loop through :class:`PlantRows`, which steps one or more of them as a batch.

Ours is :class:`~afbdsc_nlink.sim.batch_plant.BatchPlant`, ``R`` arms on Pinocchio's
batched dynamics; :class:`UncertainPlant` is one of them as a :class:`Plant`, built from the
shorthands of ``track`` (:func:`plant_of`):

* **scaled nominal** (the paper's): ``ΔM = δM·M0`` and ``Δh = δh·h0``; with ``δM = δh = δ``
  it is the same arm with every inertia scaled by ``1 + δ``;
* **any true model**, e.g. ``robot.perturbed(inertia_scale=1.3, payload=Payload(2.0))``.

The disturbance is at the acceleration level as in the paper (``d(t)``, so ``f = M0(q) d``
with the *nominal* ``M0``, evaluated at every RK4 stage), or a torque ``f(t)`` [N·m]; the
joints may have viscous and Coulomb friction (:class:`~afbdsc_nlink.sim.uncertainty.Friction`).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Sequence
from typing import Any, Literal, Protocol, runtime_checkable

import numpy as np

from .._validate import choice, vector
from ..errors import InvalidInputError
from ..model import NominalModel, Robot, ScaledModel
from ..registry import engine_entry
from .batch_plant import BatchPlant
from .disturbance import CheckedDisturbance, Disturbance, SineDisturbance
from .plant_spec import PlantSpec, plant_specs
from .uncertainty import DisturbanceSpec, Friction, ModelError, PlantDraw, model_error_parts

__all__ = [
    "Plant", "PlantRows", "UncertainPlant", "check_plant", "engine_plants", "pinocchio_plant",
    "pinocchio_plants", "plant_of",
]  # fmt: skip


@runtime_checkable
class Plant(Protocol):
    """A simulated arm with ``n`` joints that a controller's torque drives."""

    @property
    def n(self) -> int:
        """Number of joints."""
        ...

    @property
    def state(self) -> np.ndarray:
        """``[q; q̇]`` ``(2n,)`` [rad, rad/s]; a new array after every step (callers may keep it)."""
        ...

    def reset(self, q0: np.ndarray, dq0: np.ndarray) -> None:
        """Put the arm at ``q0``, ``q̇0`` ``(n,)``."""
        ...

    def step(self, t: float, tau: np.ndarray, dt: float) -> None:
        """Advance from ``t`` to ``t + dt`` [s] with the torque ``tau`` ``(n,)`` [N·m] held."""
        ...


#: The methods of :class:`Plant` (its attributes ``n`` and ``state`` may be plain attributes).
PLANT_METHODS = ("reset", "step")


def check_plant(plant: object) -> None:
    """Refuse an object that does not behave as a :class:`Plant`, naming what it lacks.

    Checked by behaviour, not by type: ``n`` may be a property or a plain (instance or class)
    attribute, ``reset`` and ``step`` must be callable. ``state`` is checked once the run has
    called ``reset`` (a plain attribute may first be set there): :class:`PlantRows` refuses a
    plant without one, or with one that is not ``(2n,)`` floats.

    Raises
    ------
    InvalidInputError
        Naming the type and every missing member (or member that is not callable).
    """
    if isinstance(plant, BatchPlant):
        return
    missing = [m for m in ("n", *PLANT_METHODS) if not hasattr(plant, m)]
    wrong = [m for m in PLANT_METHODS if hasattr(plant, m) and not callable(getattr(plant, m))]
    if not hasattr(plant, "state") and not hasattr(type(plant), "state") and missing:
        missing.append("state")  # said with the rest (without them, it is checked at reset)
    if missing or wrong:
        raise InvalidInputError(_protocol_error(plant, missing, wrong))


def _protocol_error(plant: object, missing: Sequence[str], wrong: Sequence[str] = ()) -> str:
    said = [f"has no {', '.join(missing)}"] if missing else []
    said += [f"its {m} is not a method" for m in wrong]
    return (
        "plant must implement the Plant protocol (attributes n, state; methods reset(q0, dq0), "
        f"step(t, tau, dt)); {type(plant).__name__} {' and '.join(said)}"
    )


def plant_of(
    nominal: NominalModel,
    model_error: ModelError = None,
    disturbance: DisturbanceSpec | Disturbance = None,
    disturbance_level: Literal["acceleration", "torque"] = "acceleration",
    friction: Friction | tuple[float, float] | None = None,
    draw: PlantDraw | None = None,
) -> BatchPlant:
    """The one plant (``R = 1``) that ``track``'s shorthands and/or a :class:`PlantDraw` describe.

    Read by :func:`~afbdsc_nlink.sim.plant_spec.plant_specs` (which refuses a shorthand beside
    its draw's field) and built by :func:`pinocchio_plant`.
    """
    (spec,) = plant_specs(
        nominal, None if draw is None else [draw], model_error=model_error,
        disturbance=disturbance, disturbance_level=disturbance_level, friction=friction,
    )  # fmt: skip
    return pinocchio_plant(nominal, spec)


def pinocchio_plant(nominal: NominalModel, spec: PlantSpec) -> BatchPlant:
    """Our plant (``R = 1``) of one :class:`~afbdsc_nlink.sim.plant_spec.PlantSpec`.

    ``model_error`` δ on a :class:`~afbdsc_nlink.model.Robot` is the draw's inertia scale
    ``1 + δ`` (the pool's batched ABA, as a row of a study); ``(δM, δh)`` with ``δM ≠ δh``, a
    true model, or any error of a model that is not a Robot is that arm's own model.
    """
    fields = dict(vars(spec.draw))
    b, fc = spec.friction or ((), ())
    error = model_error_parts(spec.model_error)
    truth: NominalModel | None = None
    if isinstance(error, NominalModel):
        truth = error
    elif error is not None:
        scaled = ScaledModel(nominal, *error)  # validates δM, δh > −1
        if isinstance(nominal, Robot) and scaled.delta_m == scaled.delta_h:
            fields["inertia_scale"] = 1.0 + scaled.delta_m
        elif not scaled.delta_m == 0.0 == scaled.delta_h:
            truth = scaled
    if truth is None and not isinstance(nominal, Robot) and fields["inertia_scale"] == 1.0:
        truth = nominal
    return BatchPlant(
        nominal,
        [PlantDraw(**fields)],
        truths=[truth],
        disturbance=spec.shape,
        disturbance_level=spec.disturbance_level,
        friction=None if spec.friction is None else (np.array(b), np.array(fc)),
    )


def pinocchio_plants(
    nominal: NominalModel,
    draws: Sequence[PlantDraw] | None,
    *,
    model_error: ModelError = None,
    disturbance: DisturbanceSpec | Disturbance = None,
    disturbance_level: Literal["acceleration", "torque"] = "acceleration",
    friction: Friction | tuple[float, float] | None = None,
) -> BatchPlant:
    """The ``pinocchio`` engine's plants: our :class:`BatchPlant` of one arm per draw.

    ``draws=None`` or one draw may come with ``track``'s shorthands; many draws (a study's
    batch) take a disturbance function at most, scaled by each draw's amplitude
    (:func:`~afbdsc_nlink.sim.plant_spec.plant_specs` reads and checks them).
    """
    specs = plant_specs(
        nominal, draws, model_error=model_error, disturbance=disturbance,
        disturbance_level=disturbance_level, friction=friction,
    )  # fmt: skip
    if len(specs) == 1:
        return pinocchio_plant(nominal, specs[0])
    return BatchPlant(  # many draws (none: refused by BatchPlant), one shape and level
        nominal, [s.draw for s in specs], disturbance=specs[0].shape if specs else None,
        disturbance_level=disturbance_level,
    )  # fmt: skip


def engine_plants(engine: str) -> Callable[..., Any]:
    """The plants factory of ``engine`` (its registry entry's ``target``, imported now)."""
    entry = engine_entry(engine)
    module = importlib.import_module(entry.module)  # MissingExtraError without its extra
    return getattr(module, entry.attribute)  # type: ignore[no-any-return]


class UncertainPlant:
    """The true arm of eq. 2, integrated by classic RK4 (a :class:`Plant`).

    Parameters
    ----------
    nominal : NominalModel
        The controller's model ``M0``, ``h0``.
    delta_m, delta_h : float
        Relative model errors ``ΔM = δM M0``, ``Δh = δh h0`` (> −1). Ignored if ``true_model``
        is given.
    true_model : NominalModel, optional
        The true arm (e.g. a perturbed copy of the URDF), replacing the scaled nominal.
    disturbance : callable t -> (n,), optional
        External disturbance.
    disturbance_level : {"acceleration", "torque"}
        ``acceleration``: ``f = M0(q) d(t)`` (the paper's ``d = M0⁻¹ f``); ``torque``: ``f = d(t)``.
    friction : Friction or (viscous, coulomb), optional
        Joint friction ``−b q̇ − f_c sgn(q̇)`` added to the torque at every RK4 stage.
    """

    def __init__(
        self,
        nominal: NominalModel,
        delta_m: float = 0.0,
        delta_h: float = 0.0,
        true_model: NominalModel | None = None,
        disturbance: Disturbance | None = None,
        disturbance_level: Literal["acceleration", "torque"] = "acceleration",
        friction: Friction | tuple[float, float] | None = None,
    ) -> None:
        choice("disturbance_level", disturbance_level, ("acceleration", "torque"))
        if disturbance is not None and not callable(disturbance):
            raise InvalidInputError(
                f"disturbance must be a callable t -> (n,), got {type(disturbance).__name__}"
            )
        self.nominal = nominal
        self.delta_m = float(delta_m)
        self.delta_h = float(delta_h)
        self.true_model = true_model
        self.disturbance = disturbance
        self.disturbance_level = disturbance_level
        self.friction = friction
        if disturbance is not None and not isinstance(disturbance, SineDisturbance):
            CheckedDisturbance(disturbance, int(nominal.n))(0.0)  # shape, type, arity: now
        if true_model is None:
            ScaledModel(nominal, delta_m, delta_h)  # names δM, δh if one is not > −1
        error: ModelError = true_model if true_model is not None else (delta_m, delta_h)
        #: The plant of one arm this wraps (what the simulation loop steps).
        self.rows = plant_of(nominal, error, disturbance, disturbance_level, friction)

    @property
    def truth(self) -> NominalModel:
        """The model integrated: ``true_model``, the scaled nominal, or the nominal itself."""
        if self.true_model is not None:
            return self.true_model
        if self.delta_m == 0.0 == self.delta_h:
            return self.nominal
        return ScaledModel(self.nominal, self.delta_m, self.delta_h)

    def acceleration(self, t: float, q: np.ndarray, dq: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """``q̈`` ``(n,)`` of the true arm at ``(q, q̇)`` under ``τ`` and the disturbance at ``t``."""
        args = (np.asarray(v, dtype=float)[None] for v in (q, dq, tau))
        return self.rows.acceleration(t, *args).reshape(self.n)

    # --- the Plant protocol -----------------------------------------------------------
    @property
    def n(self) -> int:
        """Number of joints."""
        return self.rows.n

    @property
    def state(self) -> np.ndarray:
        """``[q; q̇]`` ``(2n,)``."""
        return self.rows.x.reshape(-1)

    def reset(self, q0: np.ndarray, dq0: np.ndarray) -> None:
        """Put the arm at ``q0``, ``q̇0``."""
        n = self.n
        self.rows.reset(vector("q0", q0, n, broadcast=False)[None],
                        vector("dq0", dq0, n, broadcast=False)[None])  # fmt: skip

    def step(self, t: float, tau: np.ndarray, dt: float) -> None:
        """One RK4 step of ``dt`` from ``t`` with ``tau`` held."""
        self.rows.step(t, np.asarray(tau, dtype=float)[None], dt)

    def __repr__(self) -> str:
        truth = (
            f"true_model={self.true_model!r}"
            if self.true_model is not None
            else f"delta_m={self.delta_m}, delta_h={self.delta_h}"
        )
        extra = "" if self.friction is None else f", friction={self.friction!r}"
        return f"UncertainPlant({truth}, disturbance={self.disturbance!r}{extra})"


class PlantRows:
    """Single-state plants (the :class:`Plant` protocol) stepped as one batch by the loop.

    A foreign engine's plant (MuJoCo, a user's, a real arm's) enters the loop this way; a
    study on such an engine steps one plant per run.
    """

    def __init__(self, plants: Sequence[Plant]) -> None:
        self.plants = list(plants)
        if not self.plants:
            raise InvalidInputError("PlantRows needs at least one plant")
        self.n = int(self.plants[0].n)

    @property
    def x(self) -> np.ndarray:
        """``[q; q̇]`` ``(2, R, n)`` of every plant still going."""
        n = self.n
        if len(self.plants) == 1:
            return self.plants[0].state.reshape(2, 1, n)
        states = np.stack([p.state for p in self.plants])  # (R, 2n)
        return np.ascontiguousarray(states.reshape(-1, 2, n).transpose(1, 0, 2))

    def reset(self, q0: np.ndarray, dq0: np.ndarray) -> None:
        """Reset plant ``i`` at ``q0[i]``, ``dq0[i]``; check the state it then reports."""
        n = self.n
        for i, plant in enumerate(self.plants):
            plant.reset(q0[i], dq0[i])
            if not hasattr(plant, "state"):
                raise InvalidInputError(_protocol_error(plant, ["state"]) + " after reset")
            x0 = plant.state
            if not (isinstance(x0, np.ndarray) and x0.shape == (2 * n,) and x0.dtype == np.float64):
                raise InvalidInputError(
                    f"{type(plant).__name__}.state must be [q; dq], a float array of shape "
                    f"({2 * n},), got {type(x0).__name__} {getattr(x0, 'shape', '')}"
                )

    def step(self, t: float, tau: np.ndarray, h: float) -> None:
        """Step plant ``i`` with ``tau[i]``."""
        for i, plant in enumerate(self.plants):
            plant.step(t, tau[i], h)

    def keep(self, rows: np.ndarray) -> None:
        """Keep the plants at ``rows``."""
        self.plants = [self.plants[i] for i in rows]

    def __repr__(self) -> str:
        inner = repr(self.plants[0]) if len(self.plants) == 1 else f"{len(self.plants)} plants"
        return f"PlantRows({inner})"


def rows_of(plant: Any) -> Any:
    """What the loop steps for a single plant: ours unwrapped, any other through PlantRows."""
    if type(plant) is UncertainPlant:  # a subclass may override step: it is stepped itself
        return plant.rows
    if isinstance(plant, BatchPlant):
        if plant.size != 1:
            raise InvalidInputError(f"simulate runs one plant; this BatchPlant has {plant.size}")
        return plant
    return PlantRows([plant])
