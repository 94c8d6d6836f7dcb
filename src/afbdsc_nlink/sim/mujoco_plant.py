"""MuJoCo as the plant: the same URDF, a second physics engine behind the Plant protocol.

:class:`MujocoPlant` compiles MuJoCo's model from the robot's own URDF (``<visual>`` and
``<collision>`` stripped, static links fused into their parents, the robot's locked joints made
``fixed`` at their locked positions) and switches off what the rigid-body arm of eq. 2 does
not have: constraints (joint limits, contacts), joint damping, dry friction and armature. The
torque enters as generalized forces (``qfrc_applied``) and MuJoCo's own RK4 integrates, so on
the nominal arm it is :class:`~afbdsc_nlink.sim.plant.UncertainPlant` computed by another
engine: ``M(q)`` and ``h(q, q̇)`` agree with Pinocchio's to ~1e-14 and a 2 s UR5 run to the
rounding of the two codes (1e-16 rad).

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

import math
import xml.etree.ElementTree as ET
from collections.abc import Callable
from pathlib import Path
from typing import Any, Literal

import numpy as np
import pinocchio as pin

from .._validate import choice, vector
from ..errors import InvalidInputError, MissingExtraError, RobotLoadError
from ..model import Robot
from .disturbance import CheckedDisturbance, SineDisturbance
from .uncertainty import ModelError, disturbance_function, model_error_parts

try:
    import mujoco
except ImportError as _exc:  # pragma: no cover - exercised by hiding the module in a test
    raise MissingExtraError(
        "The MuJoCo plant (engine='mujoco') needs MuJoCo, which is not installed (import "
        f'failed: {_exc}); install the mujoco extra: pip install "afbdsc-nlink[mujoco]"'
    ) from _exc

if int(str(mujoco.__version__).split(".")[0]) < 4:  # pragma: no cover - the extra pins >= 4
    raise MissingExtraError(
        f"The MuJoCo plant needs mujoco >= 4.0, found {mujoco.__version__}; upgrade it: "
        'pip install "afbdsc-nlink[mujoco]"'
    )

__all__ = ["MujocoPlant", "mujoco_urdf"]


#: Relative tolerance of the check, at construction, that MuJoCo's compiled arm is the true
#: arm (``M(q)`` and ``h(q, q̇)`` against Pinocchio's): the two codes agree to ~1e-14 of the
#: largest entry on UR5 and Panda; 1e-9 leaves five orders for rounding and refuses a wrong
#: inertia, axis or origin (any of which moves ``M`` by far more).
_CHECK_RTOL = 1e-9

#: The compiler settings added to the URDF: no visuals, static links fused into their moving
#: parent (Pinocchio's bodies: one per joint), inertias exactly as written, never from geoms.
_COMPILER = {
    "discardvisual": "true",
    "fusestatic": "true",
    "balanceinertia": "false",
    "inertiafromgeom": "false",
}

#: Mass [kg] and principal moment [kg·m²] below which MuJoCo refuses a moving body (its
#: ``mjMINVAL`` is 1e-15): a point mass (the paper's two-link arm) or a massless link. Such a
#: model is compiled with ``boundmass``/``boundinertia`` at this value, and the plant then
#: writes those bodies' exact inertias (Pinocchio's) into the compiled model.
_TINY_INERTIA = 1e-10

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


# --- the URDF that MuJoCo compiles -------------------------------------------------------
def _rpy_matrix(rpy: np.ndarray) -> np.ndarray:
    """URDF's ``R = Rz(yaw) Ry(pitch) Rx(roll)``, ``(3, 3)``."""
    return np.asarray(pin.rpy.rpyToMatrix(*map(float, rpy)), dtype=float)


def _floats(element: ET.Element | None, key: str, default: str) -> np.ndarray:
    text = default if element is None else element.get(key, default)
    try:
        values = np.array([float(v) for v in text.split()], dtype=float)
    except ValueError:
        values = np.full(4, np.nan)
    return values


def _bake_locked(joint: ET.Element, position: float, urdf: object) -> None:
    """Make ``joint`` fixed at ``position`` [rad or m]: its motion goes into its origin."""
    jname = joint.get("name", "?")
    jtype = joint.get("type", "?")
    origin = joint.find("origin")
    xyz = _floats(origin, "xyz", "0 0 0")
    rpy = _floats(origin, "rpy", "0 0 0")
    if position != 0.0:
        axis = _floats(joint.find("axis"), "xyz", "1 0 0")
        norm = float(np.linalg.norm(axis)) if axis.shape == (3,) else math.nan
        if xyz.shape != (3,) or rpy.shape != (3,) or not (norm > 0.0 and math.isfinite(norm)):
            raise RobotLoadError(
                f"URDF {urdf}: locked joint {jname!r} has an origin or axis that is not 3 "
                "finite numbers (with a non-zero axis); cannot fix it at its locked position "
                f"{position}"
            )
        axis = axis / norm
        rot = _rpy_matrix(rpy)
        if jtype == "prismatic":
            xyz = xyz + rot @ (position * axis)
        elif jtype in ("revolute", "continuous"):
            rot = rot @ np.asarray(pin.AngleAxis(position, axis).matrix(), dtype=float)
            rpy = np.asarray(pin.rpy.matrixToRpy(rot), dtype=float)
        else:
            raise RobotLoadError(
                f"URDF {urdf}: locked joint {jname!r} is {jtype!r} at position {position}; a "
                "joint locked away from 0 must be revolute or prismatic"
            )
        if origin is None:
            origin = ET.SubElement(joint, "origin")
        origin.set("xyz", " ".join(repr(float(v)) for v in xyz))
        origin.set("rpy", " ".join(repr(float(v)) for v in rpy))
    joint.set("type", "fixed")
    for tag in ("axis", "limit", "mimic", "dynamics", "safety_controller", "calibration"):
        for element in joint.findall(tag):
            joint.remove(element)


def _bake_locked_base(robot: Robot, joint: ET.Element, urdf: object) -> None:
    """Make a locked floating or planar joint fixed, at its neutral pose only."""
    full, q_lock = robot._full_model, robot._locked_q
    jname = joint.get("name", "?")
    if full is not None and q_lock is not None:
        j = full.joints[full.getJointId(jname)]
        part = np.asarray(q_lock, dtype=float)[j.idx_q : j.idx_q + j.nq]
        neutral = np.asarray(pin.neutral(full), dtype=float)[j.idx_q : j.idx_q + j.nq]
        if not np.allclose(part, neutral, rtol=0.0, atol=1e-12):
            raise RobotLoadError(
                f"URDF {urdf}: locked joint {jname!r} ({joint.get('type')}) is away from its "
                "neutral pose in locked_configuration; the MuJoCo plant fixes such a joint at "
                "its neutral pose only (use engine='pinocchio')"
            )
    _bake_locked(joint, 0.0, urdf)


def _drop_zero_limits(joint: ET.Element) -> None:
    """Remove ``lower``/``upper`` of a ``<limit>`` that is 0..0, read as no position limit.

    MuJoCo ignores such a limit as we do (:attr:`Robot.lower`), but prints a warning on
    every compile; a ``<limit>`` without them is unlimited for both, silently.
    """
    for limit in joint.findall("limit"):
        try:
            lower = float(limit.get("lower", "0"))
            upper = float(limit.get("upper", "0"))
        except ValueError:  # pragma: no cover - refused by the URDF parser at load
            continue
        if lower == 0.0 == upper:
            limit.attrib.pop("lower", None)
            limit.attrib.pop("upper", None)


def _resolve_meshes(root: ET.Element, package_dirs: list[str], base: Path) -> None:
    """Turn ``package://`` and relative mesh file names into absolute paths MuJoCo can open."""
    for mesh in root.iter("mesh"):
        name = mesh.get("filename", "")
        if name.startswith("package://"):
            rel = name[len("package://") :]
            candidates = [Path(d) / rel for d in package_dirs]
            candidates += [Path(d) / rel.split("/", 1)[-1] for d in package_dirs]
            found = next((p for p in candidates if p.is_file()), None)
            if found is None:
                raise RobotLoadError(
                    f"Mesh {name!r} is in none of the package folders {package_dirs}"
                )
            mesh.set("filename", str(found.resolve()))
        elif name and not Path(name).is_absolute():
            mesh.set("filename", str((base / name).resolve()))


def mujoco_urdf(robot: Robot, *, keep_geometry: bool = False, bound_inertia: bool = False) -> str:
    """The URDF text MuJoCo compiles for ``robot``.

    The robot's URDF with every ``<visual>`` (and, unless ``keep_geometry``, ``<collision>``)
    removed, each locked joint made ``fixed`` at its locked position (its rotation or
    translation baked into the origin: Pinocchio's reduced model), a ``<limit>`` 0..0 without
    its ``lower``/``upper`` (no position limit, as :attr:`Robot.lower` reads it, without
    MuJoCo's warning at every compile), and the compiler settings
    ``discardvisual``, ``fusestatic``, ``balanceinertia="false"`` and
    ``inertiafromgeom="false"`` (the inertias exactly as the URDF writes them).

    Parameters
    ----------
    robot : Robot
        Loaded from a URDF file (``robot.urdf_path``).
    keep_geometry : bool
        Keep the ``<collision>`` geometry, its ``package://`` mesh paths resolved through
        ``robot.package_dirs`` (contacts stay disabled in :class:`MujocoPlant`).
    bound_inertia : bool
        Also set ``boundmass`` and ``boundinertia`` (1e-10), so that point masses and
        massless moving links compile (MuJoCo refuses them); :class:`MujocoPlant` then writes
        their exact inertias.

    Returns
    -------
    str

    Raises
    ------
    RobotLoadError
        The robot has no URDF, the URDF is not readable XML, a moving joint is floating,
        planar or a mimic joint, or a locked joint cannot be fixed. A continuous joint is
        MuJoCo's hinge without range (its ``qpos`` is the unwrapped angle, as our ``q``).
    """
    if not isinstance(robot, Robot):
        raise InvalidInputError(
            f"The MuJoCo plant needs a Robot loaded from a URDF (load_robot), got "
            f"{type(robot).__name__}"
        )
    urdf = robot.urdf_path
    if urdf is None:
        raise RobotLoadError(
            f"Robot {robot.name!r} has no URDF file; the MuJoCo plant compiles MuJoCo's model "
            "from it (load the robot with load_robot)"
        )
    try:
        root = ET.parse(urdf).getroot()
    except (ET.ParseError, OSError) as exc:
        raise RobotLoadError(f"URDF {urdf} cannot be read as XML for MuJoCo: {exc}") from exc
    for link in root.findall("link"):
        for tag in ("visual", "collision") if not keep_geometry else ("visual",):
            for element in link.findall(tag):
                link.remove(element)
    locked = robot.locked_positions
    for joint in root.findall("joint"):
        jname = joint.get("name", "?")
        jtype = joint.get("type", "?")
        if jname in locked:
            _bake_locked(joint, locked[jname], urdf)
        elif jname in robot.locked_joints and jtype in ("floating", "planar"):
            _bake_locked_base(robot, joint, urdf)
        elif jtype == "fixed":
            for element in joint.findall("mimic"):  # a mimic tag on a fixed joint moves nothing
                joint.remove(element)
        elif jtype in ("floating", "planar"):
            raise RobotLoadError(
                f"URDF {urdf}: joint {jname!r} is {jtype}; the MuJoCo plant, like the "
                "Pinocchio one, takes revolute, continuous and prismatic joints only (lock "
                "it, or cut the arm out with chain=)"
            )
        elif joint.find("mimic") is not None:
            raise RobotLoadError(
                f"URDF {urdf}: joint {jname!r} mimics another joint; mimic joints are not "
                "supported (lock it)"
            )
        else:
            _drop_zero_limits(joint)
    for element in root.findall("mujoco"):
        root.remove(element)
    if keep_geometry:
        _resolve_meshes(root, list(robot.package_dirs), Path(urdf).parent)
    compiler = dict(_COMPILER)
    if bound_inertia:
        compiler.update(boundmass=repr(_TINY_INERTIA), boundinertia=repr(_TINY_INERTIA))
    ET.SubElement(ET.SubElement(root, "mujoco"), "compiler", compiler)
    return ET.tostring(root, encoding="unicode")


def _compile(text: str, name: str) -> Any:
    try:
        return mujoco.MjModel.from_xml_string(text)
    except ValueError as exc:
        raise RobotLoadError(f"MuJoCo cannot compile the URDF of robot {name!r}: {exc}") from exc


def _degenerate(inertia: Any) -> bool:
    """Whether MuJoCo would refuse this body: a mass or a principal moment ~0."""
    moments = np.linalg.eigvalsh(np.asarray(inertia.inertia, dtype=float))
    return bool(float(inertia.mass) < _TINY_INERTIA or moments[0] < _TINY_INERTIA)


def _principal(inertia: Any) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
    """A Pinocchio inertia as MuJoCo's ``(mass, ipos (3,), iquat (4,), principal moments (3,))``."""
    tensor = np.asarray(inertia.inertia, dtype=float)
    moments, axes = np.linalg.eigh(0.5 * (tensor + tensor.T))
    if np.linalg.det(axes) < 0.0:
        axes[:, 2] = -axes[:, 2]
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(axes).reshape(9))
    return float(inertia.mass), np.asarray(inertia.lever, dtype=float), quat, moments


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
        self._exact = [truth is not robot or _degenerate(inertia) for inertia in inertias]
        self.urdf_text = mujoco_urdf(
            truth, keep_geometry=self.keep_geometry, bound_inertia=any(self._exact)
        )
        model = _compile(self.urdf_text, truth.name)
        self._map_joints(model)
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

    def _map_joints(self, model: Any) -> None:
        """Our joint i -> MuJoCo's joint, qpos and dof, by name; refuse what is not ours."""
        names = self.truth.joint_names
        where = f"MuJoCo's model of robot {self.truth.name!r}"
        mj_names = [model.joint(j).name for j in range(model.njnt)]
        if sorted(mj_names) != sorted(names):
            raise RobotLoadError(
                f"{where} has joints {mj_names}, Pinocchio's has {names}; expected the same "
                "moving joints"
            )
        qpos, dof, bodies = [], [], []
        moving = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))
        for name in names:
            j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
            jtype = int(model.jnt_type[j])
            if jtype not in moving:
                kind = mujoco.mjtJoint(jtype).name
                raise RobotLoadError(
                    f"{where}: joint {name!r} is {kind}; only hinge (revolute) and slide "
                    "(prismatic) joints are supported, not free, ball or continuous ones"
                )
            body = int(model.jnt_bodyid[j])
            if int(model.body_jntnum[body]) != 1:
                raise RobotLoadError(
                    f"{where}: body {model.body(body).name!r} has {int(model.body_jntnum[body])} "
                    "joints; expected one joint per moving body"
                )
            qpos.append(int(model.jnt_qposadr[j]))
            dof.append(int(model.jnt_dofadr[j]))
            bodies.append(body)
        if model.nq != self._n or model.nv != self._n:
            raise RobotLoadError(
                f"{where} has nq = {model.nq}, nv = {model.nv}; expected {self._n} (one per joint)"
            )
        self.qpos_index = np.array(qpos, dtype=int)
        self.dof_index = np.array(dof, dtype=int)
        self._bodies = np.array(bodies, dtype=int)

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
                mass, ipos, iquat, moments = _principal(pinocchio_inertias[i + 1])
                model.body_mass[body] = mass
                model.body_ipos[body] = ipos
                model.body_iquat[body] = iquat
                model.body_inertia[body] = moments
        if self.scale != 1.0:
            model.body_mass[:] *= self.scale
            model.body_inertia[:] *= self.scale

    def _build(self) -> None:
        """Compile ``urdf_text``, write the saved fields and options, and make a fresh state."""
        model = _compile(self.urdf_text, self.truth.name)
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
        if err_m > _CHECK_RTOL * float(np.max(np.abs(ref_mass))) or err_h > _CHECK_RTOL * max(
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
