"""MuJoCo as the plant: the same URDF, a second physics engine behind the Plant protocol.

:class:`MujocoPlant` compiles MuJoCo's model from the robot's own URDF (``<visual>`` and
``<collision>`` stripped, static links fused into their parents, the robot's locked joints made
``fixed`` at their locked positions: :func:`~afbdsc_nlink.sim.mujoco_model.mujoco_urdf`) and
switches off what the rigid-body arm of eq. 2 does not have: constraints (joint limits,
contacts), joint damping, dry friction and armature. The torque enters as generalized forces
(``qfrc_applied``) and MuJoCo's own RK4 integrates, so on the nominal arm it is
:class:`~afbdsc_nlink.sim.plant.UncertainPlant` computed by another engine: ``M(q)`` and
``h(q, q̇)`` agree with Pinocchio's to ~1e-14 and a 2 s UR5 run to the rounding of the two
codes (1e-16 rad).

The model errors mean what they mean for :class:`~afbdsc_nlink.sim.plant.UncertainPlant`, as
far as a physical arm can express them: ``δ`` (``ΔM = δ M0``, ``Δh = δ h0``) is the arm with
every mass and inertia scaled by ``1 + δ``, a true :class:`~afbdsc_nlink.model.Robot` (e.g.
``robot.perturbed(1.3, Payload(2.0))``) is that robot's own link inertias; ``δM ≠ δh``
scales ``M0`` and ``h0`` differently, which no arm does, and is refused.

The one real difference from our plant: MuJoCo's RK4 holds ``qfrc_applied`` over the step, so
a disturbance is evaluated once per step, at its start (``d(t)``, and ``f = M0(q(t)) d(t)``
at the acceleration level), where :class:`~afbdsc_nlink.sim.plant.UncertainPlant` evaluates
``d`` and ``M0(q)`` at every RK4 stage: a zero-order hold, ``O(dt)`` in the force. Measured
on UR5 under computed torque, 2 s at 1 kHz, ``d = 0.5 sin 2t``: the two engines' trajectories
differ by 4.8e-6 rad at the acceleration level (2.8e-4 rad at the torque level, which
computed torque does not reject), and by 1e-16 rad against our plant with ``d`` held the same
way. Without a disturbance they agree to 1e-16 rad. Under AFBDSC the robust term
``sgn(s)`` (eq. 25) amplifies rounding: once a last-bit difference flips a sign, the
trajectories part at the level of the chattering (1e-4 rad on UR5 with inertias ×1.3 after
3 s, as a 1e-13 rad change of ``q0`` does on one engine), while the metrics still agree to
1e-12 relative.

Importing this module imports ``mujoco`` (the ``mujoco`` extra); without it the import raises
:class:`~afbdsc_nlink.errors.MissingExtraError`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Literal

import numpy as np

from .._validate import choice, vector
from ..errors import InvalidInputError, RobotLoadError
from ..model import Robot
from .disturbance import CheckedDisturbance, SineDisturbance
from .mujoco_build import compile_model, degenerate, map_joints, mujoco, principal
from .mujoco_model import mujoco_urdf
from .uncertainty import ModelError, disturbance_function, model_error_parts

__all__ = ["MujocoPlant", "mujoco_urdf"]


#: Relative tolerance of the check, at construction, that MuJoCo's compiled arm is the true
#: arm (``M(q)`` and ``h(q, q̇)`` against Pinocchio's): the two codes agree to ~1e-14 of the
#: largest entry on UR5 and Panda; 1e-9 leaves five orders for rounding and refuses a wrong
#: inertia, axis or origin (any of which moves ``M`` by far more).
_CHECK_RTOL = 1e-9


#: Fields of the compiled model that the plant changes, saved for pickling (recompiled from
#: the URDF text, then these are copied back: the same bits).
_MODEL_FIELDS = (
    "body_mass",
    "body_ipos",
    "body_iquat",
    "body_inertia",
    "dof_damping",
    "dof_frictionloss",
    "dof_armature",
)


class MujocoPlant:
    """The true arm simulated by MuJoCo, compiled from the robot's URDF (a :class:`Plant`).

    Parameters
    ----------
    robot : Robot
        The nominal robot (the controller's model ``M0``, ``h0``), loaded from a URDF.
    model_error : float, (δM, δh) or Robot, optional
        As for :class:`~afbdsc_nlink.sim.plant.UncertainPlant`: ``δ`` (> −1) is the arm with
        every link mass and inertia scaled by ``1 + δ`` (``M = (1 + δ) M0``,
        ``h = (1 + δ) h0``); a pair needs ``δM = δh`` (a physical arm cannot scale ``M0``
        and ``h0`` differently; use :class:`UncertainPlant` for that); a
        :class:`~afbdsc_nlink.model.Robot` with the same joints is the true arm, its link
        inertias (e.g. ``robot.perturbed(1.3, Payload(2.0))``: scaled, with the payload
        combined into the flange body) written into MuJoCo's bodies.
    disturbance : callable t -> (n,) or float, optional
        ``d(t)``; a number is the amplitude of the paper's ``sin 2t`` on every joint. Held
        over each step at its value at the step's start ``t`` (MuJoCo's RK4 holds
        ``qfrc_applied``), where :class:`UncertainPlant` evaluates it at every RK4 stage.
    disturbance_level : {"acceleration", "torque"}
        ``acceleration``: ``f = M0(q) d(t)`` with the *nominal* ``M0`` (Pinocchio's, at the
        step's start); ``torque``: ``f = d(t)`` [N·m].
    damping : bool
        Keep the URDF's ``<dynamics damping>`` (MuJoCo's ``dof_damping``) [N·m·s/rad].
        Default off: eq. 2 has no damping.
    friction : bool
        Keep the URDF's ``<dynamics friction>`` as MuJoCo's ``dof_frictionloss`` [N·m], a
        soft constraint: the constraint solver is then on (joint limits and contacts stay
        off). Default off.
    armature : float or (n,)
        Rotor inertia added to each joint's diagonal of ``M`` [kg·m²] (``dof_armature``),
        >= 0. Default 0.
    torque_limits : bool
        Clip the torque to the URDF's effort limits ``±robot.effort_limit`` before it is
        applied (a saturation the loop does not log; ``torque_limit="urdf"`` of a run clips
        in the loop and logs it). Default off.
    keep_geometry : bool
        Keep the ``<collision>`` geometry in the model (to render or query it); contacts
        stay off. Default: no geometry.

    Attributes
    ----------
    model, data : mujoco.MjModel, mujoco.MjData
        MuJoCo's model and state (read them; :meth:`step` sets ``qfrc_applied`` and the
        timestep).
    urdf_text : str
        What MuJoCo compiled (kept: a pickled plant is recompiled from it).
    qpos_index, dof_index : (n,) int arrays
        MuJoCo's ``qpos`` and ``qvel``/``qfrc`` index of each of our joints, by name.

    Notes
    -----
    MuJoCo's RK4 (``opt.integrator = mjINT_RK4``, ``opt.timestep = dt`` set per step) is
    classic RK4 on ``[q; q̇]`` with the applied force held, the same scheme as
    :class:`~afbdsc_nlink.sim.integrators.RK4`; the engines differ by rounding, except that
    the disturbance is held over a step here. Automatic reset on a bad state is disabled:
    a diverging arm shows in ``state`` and the loop reports it.
    """

    def __init__(
        self,
        robot: Robot,
        model_error: ModelError = None,
        disturbance: Callable[[float], np.ndarray] | float | None = None,
        disturbance_level: Literal["acceleration", "torque"] = "acceleration",
        *,
        damping: bool = False,
        friction: bool = False,
        armature: float | np.ndarray = 0.0,
        torque_limits: bool = False,
        keep_geometry: bool = False,
    ) -> None:
        if not isinstance(robot, Robot):
            raise InvalidInputError(
                f"The MuJoCo plant needs a Robot loaded from a URDF (load_robot), got "
                f"{type(robot).__name__}"
            )
        choice("disturbance_level", disturbance_level, ("acceleration", "torque"))
        flags = {"damping": damping, "friction": friction, "torque_limits": torque_limits,
                 "keep_geometry": keep_geometry}  # fmt: skip
        for label, flag in flags.items():
            if not isinstance(flag, bool | np.bool_):
                raise InvalidInputError(f"{label} must be True or False, got {flag!r}")
        self.nominal = robot
        self._n = n = robot.n
        arm = vector("armature", armature, n)
        if np.any(arm < 0.0):
            raise InvalidInputError(f"armature must be >= 0 kg·m² per joint, got {arm}")
        truth, scale = self._truth(robot, model_error)
        self.model_error = model_error
        #: The arm simulated: the true robot, or the nominal one (scaled by ``scale``).
        self.truth = truth
        self.scale = scale
        self.disturbance = disturbance_function(disturbance, n)
        self.disturbance_level = disturbance_level
        self._dist: Any = (
            self.disturbance
            if self.disturbance is None or isinstance(self.disturbance, SineDisturbance)
            else CheckedDisturbance(self.disturbance, n)
        )
        if self._dist is not None:
            CheckedDisturbance(self._dist, n)(0.0)  # the shape, type and arity, now
        self.damping = bool(damping)
        self.friction = bool(friction)
        self.armature = arm
        self.torque_limits = bool(torque_limits)
        self.keep_geometry = bool(keep_geometry)
        if torque_limits:
            effort = np.asarray(truth.effort_limit, dtype=float)
            if not np.all((effort > 0.0) & np.isfinite(effort)):
                raise InvalidInputError(
                    f"torque_limits=True needs finite effort limits > 0 in the URDF, got {effort}"
                )
            self._effort: np.ndarray | None = effort
        else:
            self._effort = None
        inertias = list(truth.model.inertias)[1:]
        self._exact = [truth is not robot or degenerate(inertia) for inertia in inertias]
        self.urdf_text = mujoco_urdf(
            truth, keep_geometry=self.keep_geometry, bound_inertia=any(self._exact)
        )
        model = compile_model(self.urdf_text, truth.name)
        self.qpos_index, self.dof_index, self._bodies = map_joints(
            model, truth.joint_names, truth.name
        )
        self._set_inertias(model)
        if not self.damping:
            model.dof_damping[:] = 0.0
        if not self.friction:
            model.dof_frictionloss[:] = 0.0
        model.dof_armature[:] = 0.0
        model.dof_armature[self.dof_index] = arm
        self._fields = {f: np.array(getattr(model, f)) for f in _MODEL_FIELDS}
        gravity = np.array(truth.gravity, dtype=float)
        if truth._base is not None:  # a cut-out chain: ours is in the root link's frame
            gravity = np.asarray(truth._base.rotation, dtype=float) @ gravity
        self._gravity = gravity  # MuJoCo's world is the URDF's
        self._build()
        self._check_against_pinocchio()

    # --- construction ---------------------------------------------------------------------
    @staticmethod
    def _truth(robot: Robot, model_error: ModelError) -> tuple[Robot, float]:
        """(the robot MuJoCo compiles, the factor of its inertias) for a model error."""
        error = model_error_parts(model_error)
        if error is None:
            return robot, 1.0
        if isinstance(error, tuple):
            dm, dh = error
            if dm != dh:
                raise InvalidInputError(
                    f"model_error = (δM, δh) = ({dm:g}, {dh:g}) scales M0 and h0 differently, "
                    "which no physical arm does: the MuJoCo plant cannot simulate it. Give "
                    "δM = δh (every inertia scaled by 1 + δ) or use engine='pinocchio' "
                    "(UncertainPlant)"
                )
            return robot, 1.0 + dm
        if not isinstance(error, Robot):
            raise InvalidInputError(
                "The MuJoCo plant takes a true model that is a Robot loaded from a URDF (e.g. "
                f"robot.perturbed(1.3)), got {type(error).__name__}; use "
                "engine='pinocchio' for other models"
            )
        if error.joint_names != robot.joint_names:
            raise InvalidInputError(
                f"The true model has joints {error.joint_names}, the robot has "
                f"{robot.joint_names}; expected the same joints in the same order"
            )
        return error, 1.0

    def _set_inertias(self, model: Any) -> None:
        """The true arm's link inertias into MuJoCo's bodies.

        A true robot: every moving body gets Pinocchio's inertia of its joint (the link, the
        static links fused into it and any payload, combined by Pinocchio; MuJoCo's body frame
        is the joint frame, the child link's frame of the URDF). The nominal robot keeps
        MuJoCo's compiled inertias, except point masses and massless links (compiled with a
        bound: their exact inertias are written), all scaled by ``1 + δ``.
        """
        pinocchio_inertias = self.truth.model.inertias
        for i, body in enumerate(self._bodies):
            if self._exact[i]:
                mass, ipos, iquat, moments = principal(pinocchio_inertias[i + 1])
                model.body_mass[body] = mass
                model.body_ipos[body] = ipos
                model.body_iquat[body] = iquat
                model.body_inertia[body] = moments
        if self.scale != 1.0:
            model.body_mass[:] *= self.scale
            model.body_inertia[:] *= self.scale

    def _build(self) -> None:
        """Compile ``urdf_text``, write the saved fields and options, and make a fresh state."""
        model = compile_model(self.urdf_text, self.truth.name)
        for f, value in self._fields.items():
            getattr(model, f)[:] = value
        mujoco.mj_setConst(model, mujoco.MjData(model))
        opt = model.opt
        bit = mujoco.mjtDisableBit
        if self.friction:  # frictionloss is a constraint: keep the solver, drop the rest
            opt.disableflags |= int(bit.mjDSBL_CONTACT | bit.mjDSBL_LIMIT | bit.mjDSBL_EQUALITY)
        else:
            opt.disableflags |= int(bit.mjDSBL_CONSTRAINT)
        opt.disableflags |= int(bit.mjDSBL_AUTORESET)  # a divergence shows, not a reset arm
        opt.integrator = int(mujoco.mjtIntegrator.mjINT_RK4)
        opt.gravity[:] = self._gravity
        self.model = model
        self.data = mujoco.MjData(model)
        self._scratch = mujoco.MjData(model)  # for required_torque
        self._dt = float(opt.timestep)
        self._identity = bool(
            np.array_equal(self.qpos_index, np.arange(self._n))
            and np.array_equal(self.dof_index, np.arange(self._n))
        )
        self._x = np.zeros(2 * self._n)

    def _check_against_pinocchio(self) -> None:
        """Refuse a compiled arm whose ``M(q)`` or ``h(q, q̇)`` is not Pinocchio's true arm."""
        n = self._n
        q = 0.3 + 0.1 * np.arange(n)
        dq = 0.5 - 0.2 * np.arange(n) / max(n - 1, 1)
        mass = self.mass_matrix(q) - np.diag(self.armature)
        bias = self.bias(q, dq)
        truth, c = self.truth, self.scale
        ref_mass = c * truth.mass_matrix(q)
        ref_bias = c * truth.nonlinear_effects(q, dq)
        err_m = float(np.max(np.abs(mass - ref_mass)))
        err_h = float(np.max(np.abs(bias - ref_bias)))
        scale_m, arm = float(np.max(np.abs(ref_mass))), float(np.max(self.armature))
        if arm * _CHECK_RTOL > scale_m:  # the arm's own inertia lost in rounding beside it
            raise InvalidInputError(
                f"armature {arm:g} kg·m² is over {1 / _CHECK_RTOL:g} times the arm's largest "
                f"inertia ({scale_m:.3g} kg·m²); give the rotor inertia of a real actuator"
            )
        if err_m > _CHECK_RTOL * (scale_m + arm) or err_h > _CHECK_RTOL * max(
            float(np.max(np.abs(ref_bias))), 1.0
        ):
            raise RobotLoadError(
                f"MuJoCo compiled robot {truth.name!r} into another arm than Pinocchio's: at "
                f"q = {q.round(3)} M(q) differs by {err_m:.3g} kg·m² and h(q, q̇) by "
                f"{err_h:.3g} N·m (expected agreement to {_CHECK_RTOL:g} relative); the URDF "
                "uses something the two parsers read differently"
            )

    # --- MuJoCo's dynamics in our joint order -----------------------------------------------
    def _at(self, q: np.ndarray, dq: np.ndarray) -> Any:
        data = mujoco.MjData(self.model)
        data.qpos[self.qpos_index] = vector("q", q, self._n, broadcast=False)
        data.qvel[self.dof_index] = vector("dq", dq, self._n, broadcast=False)
        mujoco.mj_forward(self.model, data)
        return data

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """MuJoCo's ``M(q)`` (``mj_fullM``, armature included) in our joint order, ``(n, n)``."""
        data = self._at(q, np.zeros(self._n))
        full = np.zeros((self.model.nv, self.model.nv))
        mujoco.mj_fullM(self.model, data, full)
        idx = self.dof_index
        return full[np.ix_(idx, idx)]

    def bias(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """MuJoCo's ``h(q, q̇)`` (``qfrc_bias``: Coriolis, centrifugal, gravity), ``(n,)`` [N·m]."""
        return np.array(self._at(q, dq).qfrc_bias[self.dof_index])

    def gravity_torque(self, q: np.ndarray) -> np.ndarray:
        """MuJoCo's ``G(q)`` (``qfrc_bias`` at ``q̇ = 0``), ``(n,)`` [N·m]."""
        return self.bias(q, np.zeros(self._n))

    def required_torque(
        self, t: float, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray
    ) -> np.ndarray:
        """``τ*`` ``(n,)`` [N·m] with which MuJoCo's arm has ``q̈ = ddq`` at ``(q, q̇)`` at ``t``.

        ``mj_inverse``'s ``qfrc_inverse`` (the force that gives ``qacc``, armature, damping
        and frictionloss as compiled) less the disturbance :meth:`step` adds at ``t``. With
        ``torque_limits`` a ``τ*`` beyond them is what the arm needs, not what it gets.
        """
        data = self._scratch  # not the plant's state
        data.qpos[self.qpos_index] = q
        data.qvel[self.dof_index] = dq
        data.qacc[self.dof_index] = ddq
        data.time = t
        mujoco.mj_inverse(self.model, data)
        tau = np.array(data.qfrc_inverse[self.dof_index])
        if self._dist is not None:
            d = self._dist(t)
            tau -= d if self.disturbance_level == "torque" else self.nominal.mass_matrix(q) @ d
        return tau

    # --- the Plant protocol -----------------------------------------------------------------
    @property
    def n(self) -> int:
        """Number of joints."""
        return self._n

    @property
    def state(self) -> np.ndarray:
        """``[q; q̇]`` ``(2n,)`` [rad, rad/s] in our joint order; a new array after each step."""
        return self._x

    def reset(self, q0: np.ndarray, dq0: np.ndarray) -> None:
        """Put the arm at ``q0``, ``q̇0`` ``(n,)`` at ``t = 0``."""
        n = self._n
        q = vector("q0", q0, n, broadcast=False)
        dq = vector("dq0", dq0, n, broadcast=False)
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[self.qpos_index] = q
        self.data.qvel[self.dof_index] = dq
        self._x = np.concatenate((q, dq))

    def step(self, t: float, tau: np.ndarray, dt: float) -> None:
        """One MuJoCo RK4 step of ``dt`` [s] from ``t`` with ``tau`` ``(n,)`` [N·m] held."""
        model, data = self.model, self.data
        if dt != self._dt:
            model.opt.timestep = dt
            self._dt = dt
        force = tau if self._effort is None else np.clip(tau, -self._effort, self._effort)
        dist = self._dist
        if dist is not None:
            d = dist(t)
            if self.disturbance_level == "torque":
                force = force + d
            else:
                force = force + self.nominal.mass_matrix(self._x[: self._n]) @ d
        data.time = t
        if self._identity:
            data.qfrc_applied[:] = force
            mujoco.mj_step(model, data)
            self._x = np.concatenate((data.qpos, data.qvel))
        else:
            data.qfrc_applied[self.dof_index] = force
            mujoco.mj_step(model, data)
            self._x = np.concatenate((data.qpos[self.qpos_index], data.qvel[self.dof_index]))

    # --- pickling: recompiled from the URDF text --------------------------------------------
    def __getstate__(self) -> dict[str, Any]:
        state = dict(self.__dict__)
        model, data = state.pop("model"), state.pop("data")
        del state["_scratch"]
        spec = int(mujoco.mjtState.mjSTATE_INTEGRATION)
        saved = np.empty(mujoco.mj_stateSize(model, spec))
        mujoco.mj_getState(model, data, saved, spec)
        state["_mj_state"] = saved
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        saved = state.pop("_mj_state")
        x, dt = state["_x"], state["_dt"]
        self.__dict__.update(state)
        self._build()
        mujoco.mj_setState(self.model, self.data, saved, int(mujoco.mjtState.mjSTATE_INTEGRATION))
        self.model.opt.timestep = dt
        self._dt = dt
        self._x = x

    def __repr__(self) -> str:
        extras = [f"{k}=True" for k in ("damping", "friction", "torque_limits") if getattr(self, k)]
        if np.any(self.armature):
            extras.append(f"armature={self.armature}")
        tail = "".join(f", {e}" for e in extras)
        return (
            f"MujocoPlant({self.nominal.name!r}, model_error={self.model_error!r}, "
            f"disturbance={self.disturbance!r}{tail})"
        )
