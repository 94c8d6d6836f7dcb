"""Loading a robot: a URDF path, an example-robot-data name or the built-in Table 1 arm.

``load_robot`` turns a source into a :class:`~afbdsc_nlink.model.robot.Robot`. Every model
here has ``nq == nv == n``: revolute and prismatic joints only. Continuous joints
(``nq = 2``, ``nv = 1`` in Pinocchio), floating bases and mimic joints are refused with an
error that names the file and the joint.
"""

from __future__ import annotations

import difflib
import os
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from importlib import resources
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..errors import InvalidInputError, RobotLoadError
from .robot import Robot, gravity_vector, quiet_stderr

__all__ = ["BUILTIN_ROBOTS", "builtin_urdf_path", "load_robot"]

#: Robots shipped inside the package (name -> file in ``afbdsc_nlink/robots``).
BUILTIN_ROBOTS: dict[str, str] = {"two_link": "two_link.urdf"}

#: Gravity [m/s²] of the built-in robots (the paper's Table 1 uses g = 9.8).
_BUILTIN_GRAVITY = {"two_link": 9.8}

#: Joints locked by default when an example-robot-data arm is loaded by name.
_DEFAULT_LOCKED = {"panda": ("panda_finger_joint1", "panda_finger_joint2")}


def builtin_urdf_path(name: str) -> Path:
    """Path of a URDF shipped with the package (``"two_link"``)."""
    if name not in BUILTIN_ROBOTS:
        raise RobotLoadError(
            f"No built-in robot {name!r}; the built-in robots are {sorted(BUILTIN_ROBOTS)}"
        )
    return Path(str(resources.files("afbdsc_nlink") / "robots" / BUILTIN_ROBOTS[name]))


def load_robot(
    source: str | os.PathLike[str],
    *,
    locked_joints: Sequence[str] | None = None,
    locked_configuration: Sequence[float] | None = None,
    gravity: float | Sequence[float] | None = None,
    package_dirs: Sequence[str] = (),
) -> Robot:
    """Load a fixed-base arm as the nominal model of eq. 2.

    Parameters
    ----------
    source : str or path
        ``"two_link"`` (the paper's Table 1 arm, shipped with the package), an
        example-robot-data name (``"ur5"``, ``"panda"``, ...), or a path to a URDF file.
    locked_joints : sequence of str, optional
        Joints to lock (remove from the model) at ``locked_configuration``. Default: none,
        except Panda's two finger joints when Panda is loaded by name.
    locked_configuration : sequence of float, optional
        Full configuration ``(nq,)`` of the unreduced model at which joints are locked
        (default: Pinocchio's neutral configuration).
    gravity : float or sequence of 3 floats, optional
        Magnitude along −z [m/s²] or a vector. Default: 9.8 for the built-in arm (Table 1),
        otherwise 9.81 (Pinocchio's default).
    package_dirs : sequence of str
        Extra folders where ``package://`` URIs of a user URDF are resolved.

    Returns
    -------
    Robot

    Raises
    ------
    RobotLoadError
        The source is unknown, missing, malformed, floating-base, has mimic joints or
        continuous joints.
    """
    name, urdf, pkg_dirs, default_locked = _resolve_source(source)
    pkg_dirs = [*pkg_dirs, *map(str, package_dirs)]
    lock = tuple(default_locked if locked_joints is None else locked_joints)
    _check_urdf_text(urdf, set(lock))
    try:
        with quiet_stderr():
            full_model = pin.buildModelFromUrdf(str(urdf))
    except (ValueError, RuntimeError) as exc:
        raise RobotLoadError(f"Pinocchio could not parse URDF {urdf}: {exc}") from exc
    model = full_model
    locked_ids: tuple[int, ...] = ()
    q_lock = pin.neutral(full_model)
    if lock:
        unknown = [j for j in lock if not full_model.existJointName(j)]
        if unknown:
            names = [full_model.names[i] for i in range(1, full_model.njoints)]
            raise InvalidInputError(
                f"Cannot lock joints {unknown}: robot {name!r} has joints {names}"
            )
        if locked_configuration is not None:
            q_lock = np.asarray(locked_configuration, dtype=float)
            if q_lock.shape != (full_model.nq,):
                raise InvalidInputError(
                    f"locked_configuration must have shape ({full_model.nq},), got {q_lock.shape}"
                )
        locked_ids = tuple(int(full_model.getJointId(j)) for j in lock)
        model = pin.buildReducedModel(full_model, list(locked_ids), q_lock)
    _check_model(model, urdf)
    if model.nv == 0:
        raise RobotLoadError(f"Robot {name!r} ({urdf}) has no joint left to control")

    grav = gravity if gravity is not None else _BUILTIN_GRAVITY.get(name, 9.81)
    model.gravity.linear = gravity_vector(grav)
    if lock:
        full_model.gravity.linear = model.gravity.linear
    return Robot(
        name=name,
        model=model,
        urdf_path=urdf,
        package_dirs=pkg_dirs,
        locked_joints=lock,
        _full_model=full_model if lock else None,
        _locked_ids=locked_ids,
        _locked_q=q_lock if lock else None,
    )


def _erd_names() -> list[str]:
    try:
        from example_robot_data.robots_loader import ROBOTS
    except ImportError:  # pragma: no cover - a runtime dependency
        return []
    return sorted(ROBOTS)


def _resolve_source(source: str | os.PathLike[str]) -> tuple[str, Path, list[str], tuple[str, ...]]:
    """Return (name, urdf path, package dirs, default locked joints) for a source."""
    if not isinstance(source, str | os.PathLike):
        raise InvalidInputError(
            f"Robot source must be a name or a URDF path, got {type(source).__name__}"
        )
    text = os.fspath(source)
    if text in BUILTIN_ROBOTS:
        return text, builtin_urdf_path(text), [], ()
    looks_like_path = text.endswith((".urdf", ".xml")) or os.sep in text or "/" in text
    if looks_like_path:
        path = Path(text).expanduser()
        if not path.is_file():
            raise RobotLoadError(f"URDF file {path} does not exist")
        return path.stem, path.resolve(), [str(path.resolve().parent)], ()
    erd = _erd_names()
    if text in erd:
        from example_robot_data.robots_loader import ROBOTS

        loader = ROBOTS[text]()
        if getattr(loader, "free_flyer", False):
            raise RobotLoadError(
                f"example-robot-data robot {text!r} is floating-base; afbdsc-nlink controls "
                "fixed-base arms only"
            )
        urdf = Path(loader.df_path)
        dirs = _erd_package_dirs(urdf)
        return text, urdf, dirs, _DEFAULT_LOCKED.get(text, ())
    candidates = [*BUILTIN_ROBOTS, *erd]
    close = difflib.get_close_matches(text, candidates, n=3, cutoff=0.5)
    hint = f"; did you mean {close}?" if close else ""
    raise RobotLoadError(
        f"Unknown robot {text!r}: not a built-in robot {sorted(BUILTIN_ROBOTS)}, not an "
        f"example-robot-data name and not a URDF file{hint}"
    )


def _erd_package_dirs(urdf: Path) -> list[str]:
    """Folders that resolve example-robot-data's ``package://`` URIs."""
    for parent in urdf.parents:
        if parent.name == "robots":
            return [str(parent), str(parent.parent), str(parent.parent.parent)]
    return [str(urdf.parent)]


def _check_urdf_text(urdf: Path, locked: set[str]) -> None:
    """Refuse malformed XML, floating roots, mimic and continuous joints by reading the file.

    Joints in ``locked`` are removed from the model, so their type does not matter.
    """
    try:
        root = ET.parse(urdf).getroot()
    except ET.ParseError as exc:
        raise RobotLoadError(f"URDF {urdf} is not well-formed XML: {exc}") from exc
    if root.tag != "robot":
        raise RobotLoadError(f"URDF {urdf} has root element <{root.tag}>, expected <robot>")
    for joint in root.iter("joint"):
        jname = joint.get("name", "?")
        jtype = joint.get("type", "?")
        if jname in locked:
            continue
        if jtype == "floating":
            raise RobotLoadError(
                f"URDF {urdf}: joint {jname!r} is floating; afbdsc-nlink controls fixed-base "
                "arms only"
            )
        if jtype == "planar":
            raise RobotLoadError(f"URDF {urdf}: joint {jname!r} is planar, which is not supported")
        if jtype == "continuous":
            raise RobotLoadError(
                f"URDF {urdf}: joint {jname!r} is continuous (Pinocchio gives it nq = 2, nv = 1); "
                "give it a 'revolute' type with limits to use it here"
            )
        if joint.find("mimic") is not None:
            raise RobotLoadError(
                f"URDF {urdf}: joint {jname!r} mimics another joint; mimic joints are not "
                "supported (lock it or remove the mimic tag)"
            )


def _check_model(model: pin.Model, urdf: Path) -> None:
    if model.nq != model.nv:
        raise RobotLoadError(
            f"URDF {urdf}: model has nq = {model.nq} != nv = {model.nv} (continuous or "
            "floating joints); only revolute and prismatic joints are supported"
        )
    for i in range(1, model.njoints):
        if model.joints[i].nv != 1:
            raise RobotLoadError(
                f"URDF {urdf}: joint {model.names[i]!r} ({model.joints[i].shortname()}) has "
                f"{model.joints[i].nv} degrees of freedom; only 1-dof joints are supported"
            )
