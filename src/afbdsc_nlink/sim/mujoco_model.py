"""The URDF that MuJoCo compiles for a robot: what :class:`MujocoPlant` builds its model from.

:func:`mujoco_urdf` rewrites the robot's own URDF for MuJoCo's compiler: ``<visual>`` (and
``<collision>``) stripped, each locked joint made ``fixed`` at its locked position, a
``<limit>`` 0..0 read as no position limit, and compiler settings that keep the inertias
exactly as written and fuse static links into their moving parents. Only XML and Pinocchio's
rotations are used here: MuJoCo itself is imported by
:mod:`~afbdsc_nlink.sim.mujoco_plant`, when the plant is used.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..errors import InvalidInputError, RobotLoadError
from ..model import Robot

__all__ = ["TINY_INERTIA", "mujoco_urdf"]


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
TINY_INERTIA = 1e-10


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
        compiler.update(boundmass=repr(TINY_INERTIA), boundinertia=repr(TINY_INERTIA))
    ET.SubElement(ET.SubElement(root, "mujoco"), "compiler", compiler)
    return ET.tostring(root, encoding="unicode")
