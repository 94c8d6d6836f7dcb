"""Resolving a robot source (a built-in name, an example-robot-data name, a URDF path).

:func:`resolve_source` turns what :func:`~afbdsc_nlink.model.load.load_robot` was given into
the URDF file to parse, the folders of its ``package://`` URIs and what the library assumes
of a robot loaded by name: the joints locked by default, its working pose, its gravity and
the arm cut out of it (:data:`DEFAULT_CHAINS`). A source that is none of these is refused
with the reason (URDF text, a directory, a name too long, close matches of a misspelt name).
"""

from __future__ import annotations

import contextlib
import difflib
import math
import os
from importlib import resources
from pathlib import Path

from ..errors import InvalidInputError, RobotLoadError
from .erd import erd_names, resolve_erd

__all__ = [
    "BUILTIN_GRAVITY",
    "BUILTIN_ROBOTS",
    "DEFAULT_CHAINS",
    "DEFAULT_HOME",
    "DEFAULT_LOCKED",
    "builtin_urdf_path",
    "default_chain",
    "resolve_source",
]

#: Robots shipped inside the package (name -> file in ``afbdsc_nlink/robots``).
BUILTIN_ROBOTS: dict[str, str] = {"two_link": "two_link.urdf"}

#: Gravity [m/s²] of the built-in robots (the paper's Table 1 uses g = 9.8).
BUILTIN_GRAVITY = {"two_link": 9.8}

#: Joints locked by default when an example-robot-data arm is loaded by name.
DEFAULT_LOCKED = {
    "panda": ("panda_finger_joint1", "panda_finger_joint2"),
    "panda_collision": ("panda_finger_joint1", "panda_finger_joint2"),
}

#: A working pose of arms loaded by name, for the default reference [rad]: UR's elbow-up pose
#: (upper arm up, forearm level, tool down), so the motion stays above the table. At q = 0 a
#: UR arm lies stretched at shoulder height and a sine about it dips below the base plane.
_UR_HOME = (0.0, -math.pi / 2, math.pi / 2, -math.pi / 2, -math.pi / 2, 0.0)
DEFAULT_HOME = dict.fromkeys(
    ("ur3", "ur5", "ur10", "ur3_limited", "ur5_limited", "ur10_limited", "ur3_gripper",
     "ur5_gripper"),
    _UR_HOME,
)  # fmt: skip

#: The arm we cut out of each floating-base robot (or tree of several arms) we list.
DEFAULT_CHAINS: dict[str, tuple[str, str]] = {
    "talos": ("torso_2_link", "arm_left_7_link"),
    "g1": ("torso_link", "left_wrist_yaw_link"),
    "anymal_kinova": ("j2s6s200_link_base", "j2s6s200_link_6"),
    "b1_z1": ("link00", "link06"),
    "pr2": ("torso_lift_link", "l_wrist_roll_link"),
    "tiago": ("torso_lift_link", "arm_7_link"),
    "baxter": ("right_arm_mount", "right_wrist"),
    "bravo7_gripper": ("link1", "link7"),
    "so100": ("base", "gripper"),
    "so101": ("base_link", "gripper_link"),
}

#: Longest file name (one path component) on Linux, macOS and Windows.
_NAME_MAX = 255


def default_chain(name: str) -> tuple[str, str] | None:
    """Our chain for robot ``name`` (None if we list none)."""
    return DEFAULT_CHAINS.get(name)


def builtin_urdf_path(name: str) -> Path:
    """Path of a URDF shipped with the package (``"two_link"``)."""
    if name not in BUILTIN_ROBOTS:
        raise RobotLoadError(
            f"No built-in robot {name!r}; the built-in robots are {sorted(BUILTIN_ROBOTS)}"
        )
    return Path(str(resources.files("afbdsc_nlink") / "robots" / BUILTIN_ROBOTS[name]))


def resolve_source(
    source: str | os.PathLike[str],
) -> tuple[str, Path, list[str], tuple[str, ...], bool, bool]:
    """Return (name, urdf path, package dirs, default locked joints, floating, by name).

    ``by name``: the source is a built-in or example-robot-data name (else a URDF path).
    """
    if not isinstance(source, str | os.PathLike):
        raise InvalidInputError(
            f"Robot source must be a name or a URDF path, got {type(source).__name__}"
        )
    text = os.fspath(source)
    if not isinstance(text, str):
        raise InvalidInputError(
            f"Robot source must be a name or a URDF path, got a bytes path {text!r}"
        )
    if text in BUILTIN_ROBOTS:
        return text, builtin_urdf_path(text), [], (), False, True
    if not text.strip():
        raise RobotLoadError(
            f"Robot source is {text!r}; expected a robot name such as 'two_link' or 'ur5', or "
            "the path of a URDF file"
        )
    if text.lstrip().startswith("<") or "<robot" in text:
        raise RobotLoadError(
            f"Robot source {_shorten(text)} looks like URDF text; expected a robot name or the "
            "path of a URDF file: write the text to a file (e.g. my_robot.urdf) and pass its path"
        )
    longest = max(len(part) for part in text.replace("\\", "/").split("/"))
    if longest > _NAME_MAX:
        raise RobotLoadError(
            f"Robot source {_shorten(text)} is too long (a name of {longest} characters); "
            "expected a robot name or the path of a URDF file (a file or folder name has at "
            f"most {_NAME_MAX} characters)"
        )
    if text.lower().endswith(".xacro"):
        raise RobotLoadError(
            f"Robot source {_shorten(text)} is a xacro file (a URDF macro, not a URDF): expand "
            "it first (xacro robot.urdf.xacro > robot.urdf) and pass the URDF"
        )
    looks_like_path = text.lower().endswith((".urdf", ".xml")) or os.sep in text or "/" in text
    erd = erd_names()
    if not looks_like_path and text not in erd and text not in BUILTIN_ROBOTS:
        with contextlib.suppress(OSError):
            looks_like_path = Path(text).expanduser().is_file()  # a file without extension
    if looks_like_path:
        path = Path(text).expanduser()
        _refuse_directory(path)
        try:
            is_file = path.is_file()
        except OSError as exc:  # e.g. a path longer than PATH_MAX
            raise RobotLoadError(
                f"URDF path {_shorten(text)} cannot be used: {exc.strerror or exc}; expected "
                "the path of a URDF file"
            ) from exc
        if not is_file:
            raise RobotLoadError(f"URDF file {path} does not exist")
        return path.stem, path.resolve(), [str(path.resolve().parent)], (), False, False
    if text in erd:
        found = resolve_erd(text)
        locked = DEFAULT_LOCKED.get(text, ())
        return text, found.urdf, list(found.package_dirs), locked, found.free_flyer, True
    _refuse_directory(Path(text))
    candidates = [*BUILTIN_ROBOTS, *erd]
    close = difflib.get_close_matches(text, candidates, n=3, cutoff=0.5)
    hint = f"; did you mean {close}?" if close else ""
    raise RobotLoadError(
        f"Unknown robot {text!r}: not a built-in robot {sorted(BUILTIN_ROBOTS)}, not an "
        f"example-robot-data name and not a URDF file{hint} (afbdsc_nlink.list_robots() "
        "lists the names that load)"
    )


def _shorten(text: str, keep: int = 60) -> str:
    """``repr`` of a source string, cut to ``keep`` characters for an error message."""
    if len(text) <= keep:
        return repr(text)
    return f"{text[:keep]!r}... ({len(text)} characters)"


def _refuse_directory(path: Path) -> None:
    """Refuse a directory given where a URDF file is expected, listing the URDFs inside."""
    try:
        is_dir = path.is_dir()
    except OSError:  # refused with the path's own reason by the caller
        return
    if not is_dir:
        return
    try:
        inside = sorted(p.name for p in path.iterdir() if p.suffix in (".urdf", ".xml"))
    except OSError:
        inside = []
    hint = f"; it holds {inside[:5]}" if inside else ""
    raise RobotLoadError(
        f"Robot source {path} is a directory; expected a robot name or the path of a URDF "
        f"file{hint}"
    )
