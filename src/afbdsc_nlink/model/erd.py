"""example-robot-data by name, without building its ``RobotWrapper``.

example-robot-data's loader classes carry the file's location as class attributes
(``path``, ``urdf_subpath``, ``urdf_filename``, ``free_flyer``); instantiating one parses the
URDF, the meshes, the SRDF and the collision pairs, which takes seconds. Here only the path is
resolved (``getModelPath``), in milliseconds; :func:`~afbdsc_nlink.model.load.load_robot` then
parses the URDF once, itself.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from ..errors import RobotLoadError

__all__ = ["ErdSource", "erd_names", "resolve_erd"]


@dataclass(frozen=True)
class ErdSource:
    """Where an example-robot-data robot's URDF is.

    Attributes
    ----------
    name : str
        The example-robot-data name.
    urdf : Path
        The URDF file.
    package_dirs : tuple of str
        Folders that resolve its ``package://`` URIs.
    free_flyer : bool
        example-robot-data loads it with a floating base.
    """

    name: str
    urdf: Path
    package_dirs: tuple[str, ...]
    free_flyer: bool


def erd_names() -> list[str]:
    """The example-robot-data names, sorted (empty if the package is missing)."""
    try:
        from example_robot_data.robots_loader import ROBOTS
    except ImportError:  # pragma: no cover - a runtime dependency
        return []
    return sorted(ROBOTS)


def resolve_erd(name: str) -> ErdSource:
    """The URDF path, package folders and base kind of an example-robot-data robot.

    Raises
    ------
    RobotLoadError
        The robot is described in SDF (``cassie``), or its files are not installed.
    """
    from example_robot_data.robots_loader import ROBOTS
    from example_robot_data.utils import getModelPath

    cls = ROBOTS[name]
    filename = str(getattr(cls, "urdf_filename", "") or "")
    if not filename:
        sdf = getattr(cls, "sdf_filename", "") or "?"
        raise RobotLoadError(
            f"example-robot-data robot {name!r} is described in SDF ({sdf}), not URDF; "
            "afbdsc-nlink loads URDF files (convert it, e.g. with gz sdf -p, and pass the path)"
        )
    rel = os.path.join(str(cls.path), str(cls.urdf_subpath), filename)
    model_path = getattr(cls, "model_path", None)
    try:
        root = str(model_path) if model_path else str(getModelPath(rel))
    except OSError as exc:
        raise RobotLoadError(
            f"example-robot-data robot {name!r}: its URDF {rel} is not installed ({exc})"
        ) from exc
    urdf = Path(root) / rel
    if not urdf.is_file():
        raise RobotLoadError(f"example-robot-data robot {name!r}: {urdf} does not exist")
    dirs = [str(Path(root).parent.parent), *_package_dirs(urdf)]
    unique = tuple(dict.fromkeys(os.path.normpath(d) for d in dirs))
    return ErdSource(name, urdf, unique, bool(getattr(cls, "free_flyer", False)))


def _package_dirs(urdf: Path) -> list[str]:
    """Folders that resolve example-robot-data's ``package://`` URIs."""
    for parent in urdf.parents:
        if parent.name == "robots":
            return [str(parent), str(parent.parent), str(parent.parent.parent)]
    return [str(urdf.parent)]
