"""Loading a robot: a URDF path, an example-robot-data name or the built-in Table 1 arm.

``load_robot`` turns a source into a :class:`~afbdsc_nlink.model.robot.Robot` of revolute,
prismatic and continuous joints (a continuous joint is ``nq = 2``, ``nv = 1`` in Pinocchio and
one unwrapped angle for the rest of the library). ``chain=(root_link, tip_link)`` cuts an arm
out of a bigger robot (a humanoid, a legged or mobile manipulator): the joints on the path
stay, every other one is locked, ``root_link`` is welded to the world. Mimic joints are locked
with one warning. A floating base without ``chain`` is refused with the candidate links.
Robots are found by example-robot-data name without building its ``RobotWrapper``
(:mod:`~afbdsc_nlink.model.erd`).

Physically impossible models are refused at load, with a :class:`RobotLoadError` that names
the file, the link or joint and what was expected: a zero joint axis, a negative or
non-finite mass, an inertia tensor that is not positive semidefinite or breaks the triangle
inequality, a non-finite origin or axis, and a joint that moves no mass (a singular
``M0``). What the URDF parser itself printed on the C++ stderr goes into the error instead
of the terminal.
"""

from __future__ import annotations

import contextlib
import difflib
import math
import os
import warnings
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from importlib import resources
from pathlib import Path

import numpy as np
import pinocchio as pin

from .._validate import vector
from ..errors import InvalidInputError, MimicJointWarning, RobotLoadError
from .erd import erd_names, resolve_erd
from .robot import Robot, captured_stderr, gravity_vector, reduce_model
from .tree import UrdfTree, weld_root

__all__ = ["BUILTIN_ROBOTS", "builtin_urdf_path", "load_robot"]

#: Robots shipped inside the package (name -> file in ``afbdsc_nlink/robots``).
BUILTIN_ROBOTS: dict[str, str] = {"two_link": "two_link.urdf"}

#: Gravity [m/s²] of the built-in robots (the paper's Table 1 uses g = 9.8).
_BUILTIN_GRAVITY = {"two_link": 9.8}

#: Joints locked by default when an example-robot-data arm is loaded by name.
_DEFAULT_LOCKED = {
    "panda": ("panda_finger_joint1", "panda_finger_joint2"),
    "panda_collision": ("panda_finger_joint1", "panda_finger_joint2"),
}

#: A working pose of arms loaded by name, for the default reference [rad]: UR's elbow-up pose
#: (upper arm up, forearm level, tool down), so the motion stays above the table. At q = 0 a
#: UR arm lies stretched at shoulder height and a sine about it dips below the base plane.
_UR_HOME = (0.0, -math.pi / 2, math.pi / 2, -math.pi / 2, -math.pi / 2, 0.0)
_DEFAULT_HOME = dict.fromkeys(
    ("ur3", "ur5", "ur10", "ur3_limited", "ur5_limited", "ur10_limited", "ur3_gripper",
     "ur5_gripper"),
    _UR_HOME,
)  # fmt: skip

#: Relative tolerance of the principal-moment checks of an inertia tensor (scale: the sum of
#: the absolute principal moments). URDF files store inertias as decimal text, often with 4
#: significant digits; rounding each entry by half a unit in the 4th digit moves the
#: principal moments by up to ~5e-4 of that scale, which can push a flat plate (the limit
#: case izz = ixx + iyy) or a thin rod (a zero moment) just across the bound. 1e-3 accepts that
#: rounding (the eigen-solver's own error is ~1e-16) and still refuses any real violation;
#: Panda's tightest link (panda_link2) has a margin of 3e-5 on the right side of the bound.
_INERTIA_RTOL = 1e-3

#: Smallest eigenvalue of ``M0``, relative to its largest, below which the nominal mass matrix
#: is singular. A joint that moves no mass has an exactly zero row and column of ``M0`` (two
#: joints producing the same motion, a zero combination), i.e. an eigenvalue at the level of
#: rounding, ~1e-16 of the largest; real arms sit far above: the most ill-conditioned model
#: we ship, the 200-link generated chain, has 1e-7 at its neutral pose, UR5 and Panda ~1e-3.
#: 1e-10 is six orders above rounding and three below that chain.
_MASS_MATRIX_RTOL = 1e-10

#: A joint axis shorter than this is a zero axis (an axis is a direction, written as numbers
#: of order 1; normalising a near-zero one would only amplify rounding).
_MIN_AXIS_NORM = 1e-9

#: ``M0`` is tested at the neutral configuration and at this many random ones inside the limits.
_N_RANDOM_CONFIGURATIONS = 3

#: Seed of those random configurations, so that a load is reproducible.
_CONFIGURATION_SEED = 20220225

#: Longest file name (one path component) on Linux, macOS and Windows.
_NAME_MAX = 255

#: Joint types that move (floating and planar ones are refused before).
_MOVING_TYPES = ("revolute", "prismatic", "continuous")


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
    chain: tuple[str, str] | None = None,
    flange: str | None = None,
) -> Robot:
    """Load a fixed-base arm (or an arm cut out of a bigger robot) as the nominal model of eq. 2.

    Parameters
    ----------
    source : str or path
        ``"two_link"`` (the paper's Table 1 arm, shipped with the package), an
        example-robot-data name (``"ur5"``, ``"panda"``, ...), or a path to a URDF file
        (any extension, or none).
    locked_joints : sequence of str, optional
        Joints to lock (remove from the model) at ``locked_configuration``. Default: none,
        except Panda's two finger joints when Panda is loaded by name. Mimic joints are
        always locked (one :class:`~afbdsc_nlink.errors.MimicJointWarning` names those the
        caller did not list).
    locked_configuration : sequence of float, optional
        Positions of the unreduced model at which joints are locked: joint angles ``(nv,)``
        (a continuous joint's angle) or Pinocchio's configuration ``(nq,)``. Default:
        Pinocchio's neutral configuration.
    gravity : float or sequence of 3 floats, optional
        Magnitude along −z [m/s²] or a vector, in the URDF's world (with ``chain``, it is
        re-expressed in the frame of ``root_link``). Default: 9.8 for the built-in arm
        (Table 1), otherwise 9.81 (Pinocchio's default).
    package_dirs : sequence of str
        Extra folders where ``package://`` URIs of a user URDF are resolved.
    chain : (str, str), optional
        ``(root_link, tip_link)``: keep only the moving joints on the path from
        ``root_link`` down to ``tip_link``, lock every other joint at
        ``locked_configuration``, and weld ``root_link`` to the world (its placement at the
        locked configuration becomes the fixed base). What hangs off the chain (a gripper
        beyond the tip, a camera on a link) stays rigidly attached to the link it is on.
        Needed for floating-base robots (humanoids, legged and mobile manipulators).
    flange : str, optional
        The frame a payload without a frame goes to and the viewer traces (default: the tip
        link of ``chain``, else the last joint's frame).

    Returns
    -------
    Robot
        ``n`` = Pinocchio's ``nv`` joints, in joint angles (see :meth:`Robot.configuration`).

    Raises
    ------
    RobotLoadError
        The source is unknown, missing, a directory, URDF text instead of a path, SDF,
        malformed, refused by the URDF parser (its reason is in the message), floating-base
        without ``chain`` (candidate links listed), or physically impossible: a zero joint
        axis, a negative or non-finite mass, an inertia tensor that is not positive
        semidefinite or breaks the triangle inequality, a non-finite origin or axis, or a
        joint that moves no mass (``M0`` singular at every tested configuration; the
        massless link named).
    InvalidInputError
        An unknown joint to lock, a chain link that is not in the URDF or a root link that is
        not above the tip, a ``locked_configuration`` of the wrong size, an unknown flange.
    """
    name, urdf, pkg_dirs, default_locked, floating = _resolve_source(source)
    pkg_dirs = [*pkg_dirs, *map(str, package_dirs)]
    if isinstance(locked_joints, str | bytes):
        raise InvalidInputError(
            f"locked_joints must be a sequence of joint names, got the string {locked_joints!r} "
            f"(write locked_joints=[{locked_joints!r}])"
        )
    if chain is not None and not (
        isinstance(chain, tuple | list)
        and len(chain) == 2
        and all(isinstance(c, str) for c in chain)
    ):
        raise InvalidInputError(
            f"chain must be (root_link, tip_link), two link names, got {chain!r}"
        )
    if flange is not None and not isinstance(flange, str):
        raise InvalidInputError(f"flange must be a frame name, got {type(flange).__name__}")
    root = _parse_urdf(urdf)
    tree = UrdfTree.from_root(root)
    tree.check_tree(urdf)
    lock = list(default_locked if locked_joints is None else locked_joints)
    cut: tuple[str, str] | None = None
    if chain is not None:
        cut = (str(chain[0]), str(chain[1]))
        on_path = tree.path(cut[0], cut[1], urdf)
        _refuse_floating_on_path(cut, on_path, tree, urdf)
        path = set(on_path)
        lock += [j for j in tree.joints if tree.moving(j) and j not in path and j not in lock]
    elif floating:
        raise RobotLoadError(
            f"example-robot-data robot {name!r} is floating-base; afbdsc-nlink controls "
            f"fixed-base arms: cut an arm out of it with chain=(root_link, tip_link)"
            f"{_chain_hint(name, tree, urdf)}"
        )
    mimics = [
        j.get("name", "?")
        for j in root.findall("joint")
        if j.find("mimic") is not None and j.get("type", "fixed") != "fixed"
    ]
    unlisted = [j for j in mimics if j not in lock]
    lock = list(dict.fromkeys([*lock, *unlisted]))  # each joint once
    _check_urdf_text(urdf, set(lock), root, tree)
    full_model = _build_model(urdf)
    model = full_model if cut is None else pin.Model(full_model)  # welded below: a copy
    locked_ids: tuple[int, ...] = ()
    q_lock = pin.neutral(full_model)
    if locked_configuration is not None:
        q_lock = _locked_configuration(full_model, locked_configuration)
    if lock:
        unknown = [j for j in lock if not full_model.existJointName(j)]
        if unknown:
            names = [full_model.names[i] for i in range(1, full_model.njoints)]
            raise InvalidInputError(
                f"Cannot lock joints {unknown}: robot {name!r} has joints {names}"
            )
        locked_ids = tuple(int(full_model.getJointId(j)) for j in lock)
        model, _ = reduce_model(full_model, locked_ids, q_lock)
    _check_model(model, urdf)
    if model.nv == 0:
        raise RobotLoadError(f"Robot {name!r} ({urdf}) has no joint left to control")

    grav = gravity if gravity is not None else _BUILTIN_GRAVITY.get(name, 9.81)
    full_model.gravity.linear = gravity_vector(grav)
    model.gravity.linear = full_model.gravity.linear
    base: pin.SE3 | None = None
    if cut is not None:
        full_data = full_model.createData()
        pin.framesForwardKinematics(full_model, full_data, q_lock)
        base = pin.SE3(full_data.oMf[full_model.getFrameId(cut[0], pin.FrameType.BODY)])
        weld_root(model, base)
    notes = _notes(model, unlisted)
    if unlisted:
        at = "their neutral position" if locked_configuration is None else "locked_configuration"
        warnings.warn(
            f"Robot {name!r}: mimic joint(s) {unlisted} locked at {at} (mimic joints are not "
            "controlled; pass them in locked_joints to silence this)",
            MimicJointWarning,
            stacklevel=2,
        )
    robot = Robot(
        name=name,
        model=model,
        urdf_path=urdf,
        package_dirs=pkg_dirs,
        locked_joints=tuple(lock),
        # The unwelded, unreduced model, for the visuals (and MuJoCo's locked joints).
        _full_model=full_model if lock or cut is not None else None,
        _locked_ids=locked_ids,
        _locked_q=q_lock if lock or cut is not None else None,
        home=_DEFAULT_HOME.get(name) if model.nv == 6 and cut is None else None,
        flange=flange if flange is not None else (cut[1] if cut is not None else None),
        chain=cut,
        notes=notes,
        _base=base,
    )
    # After building the Robot, to reuse its Data (createData costs more than the check).
    _check_mass_matrix(robot, urdf, tuple(lock), tree)
    return robot


def _locked_configuration(model: pin.Model, value: Sequence[float]) -> np.ndarray:
    """``locked_configuration`` as Pinocchio's ``(nq,)``: given as such, or as angles ``(nv,)``."""
    q = vector("locked_configuration", value, broadcast=False)
    if q.shape == (model.nq,):
        return _check_unit_parts(model, q)
    if q.shape == (model.nv,):
        out = pin.neutral(model)
        for i in range(1, model.njoints):
            joint = model.joints[i]
            if joint.nq == joint.nv:
                out[joint.idx_q : joint.idx_q + joint.nq] = q[joint.idx_v : joint.idx_v + joint.nv]
            elif joint.nq == 2 and joint.nv == 1:
                out[joint.idx_q : joint.idx_q + 2] = np.cos(q[joint.idx_v]), np.sin(q[joint.idx_v])
            elif np.any(q[joint.idx_v : joint.idx_v + joint.nv]):
                raise InvalidInputError(
                    f"locked_configuration: joint {model.names[i]!r} ({joint.shortname()}) "
                    "cannot be given as angles; give Pinocchio's configuration of shape "
                    f"({model.nq},)"
                )
        return out
    shapes = (
        f"({model.nv},) joint angles or ({model.nq},)" if model.nq != model.nv else f"({model.nq},)"
    )
    raise InvalidInputError(f"locked_configuration must have shape {shapes}, got {q.shape}")


def _refuse_floating_on_path(
    cut: tuple[str, str], path: list[str], tree: UrdfTree, urdf: Path
) -> None:
    """Refuse a chain whose own path holds a floating or planar joint (it would stay moving)."""
    bases = [j for j in path if tree.joints[j][0] in ("floating", "planar")]
    if bases:
        joint = bases[-1]
        jtype, parent, child = tree.joints[joint]
        raise RobotLoadError(
            f"URDF {urdf}: the path of chain={cut!r} contains {jtype} joint {joint!r} "
            f"(from {parent!r} to {child!r}); a chain keeps the joints on its path moving and "
            f"afbdsc-nlink controls revolute, continuous and prismatic joints: take a root "
            f"link below it, e.g. chain=({child!r}, {cut[1]!r})"
        )


#: Where the unit-norm parts of a joint's configuration are, by Pinocchio's short name:
#: (offset in the joint's ``nq`` entries, length, what it is). Continuous joints are the
#: ``RUB*`` ones (``(cos θ, sin θ)``).
_UNIT_PARTS = {
    "JointModelFreeFlyer": (3, 4, "quaternion (x, y, z, w)"),
    "JointModelSpherical": (0, 4, "quaternion (x, y, z, w)"),
    "JointModelPlanar": (2, 2, "(cos θ, sin θ) pair"),
}
_PAIR = (0, 2, "(cos θ, sin θ) pair")
_UNIT_EXAMPLE = {
    "quaternion (x, y, z, w)": "(0, 0, 0, 1) is no rotation",
    _PAIR[2]: "an angle θ is (cos θ, sin θ), (1, 0) at 0",
}

#: How far from 1 the norm of a ``(cos, sin)`` pair or a quaternion may be (decimal text
#: with 7 significant digits is within ~1e-7; a zero pair or quaternion is at 1).
_UNIT_NORM_TOL = 1e-6


def _check_unit_parts(model: pin.Model, q: np.ndarray) -> np.ndarray:
    """Refuse a ``(cos, sin)`` pair or quaternion of norm not ≈ 1 in a configuration ``(nq,)``.

    Pinocchio takes any such pair as given: a pair ``(0, 0)`` (``np.zeros(nq)``) or a zero
    quaternion gives a degenerate rotation and wrong locked inertias without any error.
    Accepted parts are normalised exactly.
    """
    out = np.array(q, dtype=float)
    for i in range(1, model.njoints):
        joint = model.joints[i]
        short = joint.shortname()
        if short.startswith("JointModelRUB"):
            part = _PAIR
        elif short in _UNIT_PARTS:
            part = _UNIT_PARTS[short]
        else:
            continue
        start = joint.idx_q + part[0]
        values = out[start : start + part[1]]
        norm = float(np.linalg.norm(values))
        if not abs(norm - 1.0) <= _UNIT_NORM_TOL:
            raise InvalidInputError(
                f"locked_configuration: joint {model.names[i]!r} ({short}) has the {part[2]} "
                f"{values.tolist()} (entries {start}..{start + part[1] - 1}) of norm {norm:.6g}; "
                f"expected norm 1 ({_UNIT_EXAMPLE[part[2]]}), or give joint angles of shape "
                f"({model.nv},)"
            )
        out[start : start + part[1]] = values / norm
    return out


def _chain_hint(name: str, tree: UrdfTree, urdf: Path) -> str:
    """A suggested chain (ours, for robots we list) and the candidate links of a tree."""
    from .catalog import default_chain

    known = default_chain(name)
    example = f"; e.g. load_robot({name!r}, chain={known!r})" if known is not None else ""
    roots, tips = tree.candidates(urdf=urdf)
    return (
        f"{example}; candidate root links (where the tree branches): {roots}; candidate tip "
        f"links (ends of moving joints): {tips}"
    )


def _notes(model: pin.Model, mimics: list[str]) -> tuple[str, ...]:
    """What the loader assumed: mimic joints locked, limits 0..0 read as no position limit."""
    notes: list[str] = []
    if mimics:
        notes.append(f"mimic joints {mimics} are locked")
    lower = np.asarray(model.lowerPositionLimit, dtype=float)
    upper = np.asarray(model.upperPositionLimit, dtype=float)
    unlimited = [
        str(model.names[i])
        for i in range(1, model.njoints)
        if model.joints[i].nq == 1
        and lower[model.joints[i].idx_q] == 0.0 == upper[model.joints[i].idx_q]
    ]
    if unlimited:
        notes.append(
            f"joints {unlimited} have position limits 0..0 (a <limit> without lower/upper, or "
            "written so): read as no position limit"
        )
    return tuple(notes)


def _resolve_source(
    source: str | os.PathLike[str],
) -> tuple[str, Path, list[str], tuple[str, ...], bool]:
    """Return (name, urdf path, package dirs, default locked joints, floating) for a source."""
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
        return text, builtin_urdf_path(text), [], (), False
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
        return path.stem, path.resolve(), [str(path.resolve().parent)], (), False
    if text in erd:
        found = resolve_erd(text)
        locked = _DEFAULT_LOCKED.get(text, ())
        return text, found.urdf, list(found.package_dirs), locked, found.free_flyer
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


def _parse_urdf(urdf: Path) -> ET.Element:
    """The root ``<robot>`` element of a URDF file."""
    try:
        root = ET.parse(urdf).getroot()
    except ET.ParseError as exc:
        raise RobotLoadError(f"URDF {urdf} is not well-formed XML: {exc}") from exc
    except OSError as exc:
        raise RobotLoadError(
            f"URDF {urdf} cannot be read: {exc.strerror or exc}; expected a readable URDF file"
        ) from exc
    if root.tag != "robot":
        raise RobotLoadError(f"URDF {urdf} has root element <{root.tag}>, expected <robot>")
    return root


def _check_urdf_text(urdf: Path, locked: set[str], root: ET.Element, tree: UrdfTree) -> None:
    """Refuse, by reading the XML, what the model cannot be or what is physically impossible.

    Floating and planar joints, non-finite origins and axes, zero axes of moving joints,
    and impossible masses or inertias of the links a moving joint carries. Joints in
    ``locked`` are removed from the model, so their type and axis do not matter (their
    origin does: it stays in the model). Mimic joints are in ``locked`` already.
    """
    joints = root.findall("joint")  # direct children: not a <transmission>'s <joint>
    for joint in joints:
        jname = joint.get("name", "?")
        jtype = joint.get("type", "?")
        if jname in locked:
            continue
        if jtype in ("floating", "planar"):
            raise RobotLoadError(
                f"URDF {urdf}: joint {jname!r} is {jtype}; afbdsc-nlink controls fixed-base "
                "arms of revolute, continuous and prismatic joints: cut an arm out with "
                f"chain=(root_link, tip_link) (which locks the rest){_tree_candidates(tree, urdf)}"
            )
    for child, via in _link_parents(joints).items():
        if len(via) > 1:  # urdfdom keeps one of them silently
            raise RobotLoadError(
                f"URDF {urdf}: link {child!r} is the child of several joints "
                f"{[j for j, _ in via]}; expected one parent joint per link (a URDF is a tree)"
            )
    _check_joint_geometry(joints, urdf, locked)
    links = root.findall("link")
    for link in links:
        for part in link:  # <inertial>, <visual>, <collision>
            origin = part.find("origin")
            if origin is not None:
                where = f"link {link.get('name', '?')!r} <{part.tag}>"
                _vector3(origin, "xyz", urdf, where)
                _vector3(origin, "rpy", urdf, where)
    carried = _carried_links(joints, locked)
    for link in links:
        if link.get("name") in carried:
            _check_inertial(link, urdf)


def _tree_candidates(tree: UrdfTree, urdf: Path) -> str:
    roots, tips = tree.candidates(urdf=urdf)
    return f"; candidate root links: {roots}; candidate tip links: {tips}"


def _number(raw: str | None) -> float | None:
    """``raw`` as a float, or None if it is missing or not a number."""
    if raw is None:
        return None
    try:
        return float(raw)
    except ValueError:
        return None


def _vector3(element: ET.Element, attr: str, urdf: Path, where: str) -> np.ndarray | None:
    """Attribute ``attr`` of ``element`` as 3 finite numbers (None if it is absent)."""
    raw = element.get(attr)
    if raw is None:
        return None
    values = [_number(part) for part in raw.split()]
    if len(values) != 3 or not all(v is not None and np.isfinite(v) for v in values):
        raise RobotLoadError(
            f"URDF {urdf}: {where} has <{element.tag} {attr}={raw!r}>, expected 3 finite numbers"
        )
    return np.array(values, dtype=float)


def _check_joint_geometry(joints: list[ET.Element], urdf: Path, locked: set[str]) -> None:
    """Refuse non-finite joint origins and axes, and a zero axis on a moving joint."""
    for joint in joints:
        jname = joint.get("name", "?")
        jtype = joint.get("type", "?")
        where = f"joint {jname!r}"
        origin = joint.find("origin")
        if origin is not None:
            _vector3(origin, "xyz", urdf, where)
            _vector3(origin, "rpy", urdf, where)
        axis_element = joint.find("axis")
        if axis_element is None:
            continue  # URDF default: (1, 0, 0)
        axis = _vector3(axis_element, "xyz", urdf, where)
        moving = jtype in _MOVING_TYPES and jname not in locked
        if moving and axis is not None and float(np.linalg.norm(axis)) < _MIN_AXIS_NORM:
            raise RobotLoadError(
                f"URDF {urdf}: joint {jname!r} ({jtype}) has <axis xyz="
                f"{axis_element.get('xyz')!r}>, expected a non-zero direction such as '0 0 1'"
            )


def _carried_links(joints: list[ET.Element], locked: set[str]) -> set[str]:
    """Names of the links downstream of a moving (not fixed, not locked) joint."""
    children: dict[str, list[str]] = {}
    starts: list[str] = []
    for joint in joints:
        parent = joint.find("parent")
        child = joint.find("child")
        if parent is None or child is None:
            continue  # the URDF parser refuses it with its own reason
        pname, cname = parent.get("link"), child.get("link")
        if pname is None or cname is None:
            continue
        children.setdefault(pname, []).append(cname)
        if joint.get("type", "fixed") != "fixed" and joint.get("name") not in locked:
            starts.append(cname)
    carried: set[str] = set()
    todo = list(starts)
    while todo:  # a visited set: a cycle (refused by the parser later) cannot loop here
        link = todo.pop()
        if link not in carried:
            carried.add(link)
            todo.extend(children.get(link, ()))
    return carried


def _check_inertial(link: ET.Element, urdf: Path) -> None:
    """Refuse a negative or non-finite mass and an impossible inertia tensor of a moving link.

    A link without ``<inertial>`` is massless; a zero mass is accepted here (a massless frame
    carried by another link) and refused by :func:`_check_mass_matrix` only if a joint then
    moves no mass. Zero principal moments (point masses, thin rods) are accepted: the
    built-in Table 1 arm has point masses.
    """
    inertial = link.find("inertial")
    if inertial is None:
        return
    lname = link.get("name", "?")
    mass_element = inertial.find("mass")
    raw_mass = mass_element.get("value") if mass_element is not None else None
    if raw_mass is None:
        raise RobotLoadError(
            f"URDF {urdf}: link {lname!r} has an <inertial> without <mass value=...>, expected "
            "a finite mass > 0 kg (the URDF parser would silently drop the whole <inertial>)"
        )
    mass = _number(raw_mass)
    if mass is None or not np.isfinite(mass) or mass < 0.0:
        shown = repr(raw_mass) if mass is None else mass
        raise RobotLoadError(
            f"URDF {urdf}: link {lname!r} has mass {shown}, expected a finite mass > 0 kg "
            "(or 0 for a massless link)"
        )
    inertia_element = inertial.find("inertia")
    keys = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
    if inertia_element is None:
        raise RobotLoadError(
            f"URDF {urdf}: link {lname!r} has an <inertial> without <inertia {' '.join(keys)}>, "
            "expected the 6 entries of its inertia tensor [kg·m²] (the URDF parser would "
            "silently drop the whole <inertial>)"
        )
    entries: dict[str, float] = {}
    for key in keys:
        raw = inertia_element.get(key)
        value = _number(raw)
        if value is None or not np.isfinite(value):
            found = f"<inertia {key}={raw!r}>" if raw is not None else f"<inertia> without {key}"
            raise RobotLoadError(
                f"URDF {urdf}: link {lname!r} has {found}, expected a finite number [kg·m²] "
                f"for each of {', '.join(keys)}"
            )
        entries[key] = value
    e = entries
    tensor = np.array(
        [
            [e["ixx"], e["ixy"], e["ixz"]],
            [e["ixy"], e["iyy"], e["iyz"]],
            [e["ixz"], e["iyz"], e["izz"]],
        ]
    )
    moments = np.linalg.eigvalsh(tensor)  # ascending
    tol = _INERTIA_RTOL * float(np.abs(moments).sum())
    shown_moments = ", ".join(f"{m:.6g}" for m in moments)
    if moments[0] < -tol:
        raise RobotLoadError(
            f"URDF {urdf}: link {lname!r} has an inertia tensor that is not positive "
            f"semidefinite: principal moments ({shown_moments}) kg·m², expected all >= 0"
        )
    if moments[2] > moments[0] + moments[1] + tol:  # the largest one is the only one at risk
        raise RobotLoadError(
            f"URDF {urdf}: link {lname!r} has principal moments of inertia ({shown_moments}) "
            f"kg·m² that break the triangle inequality ({moments[2]:.6g} > {moments[0]:.6g} + "
            f"{moments[1]:.6g}); expected each principal moment <= the sum of the other two, "
            "as for any rigid body"
        )


def _build_model(urdf: Path) -> pin.Model:
    """``pin.buildModelFromUrdf``, with the parser's stderr captured into the error."""
    try:
        with captured_stderr() as err:
            model = pin.buildModelFromUrdf(str(urdf))
    except (ValueError, RuntimeError) as exc:
        reason = _parser_reason(err.text)
        detail = reason if reason else str(exc)
        hint = _tree_hint(urdf)
        raise RobotLoadError(
            f"URDF {urdf}: the URDF parser refused the file: {detail}{hint}"
        ) from exc
    return model


def _link_parents(joints: list[ET.Element]) -> dict[str, list[tuple[str, str]]]:
    """Child link -> [(joint, parent link), ...] for the joints that name both links."""
    parents: dict[str, list[tuple[str, str]]] = {}
    for joint in joints:
        parent, child = joint.find("parent"), joint.find("child")
        pname = parent.get("link") if parent is not None else None
        cname = child.get("link") if child is not None else None
        if pname is not None and cname is not None:
            parents.setdefault(cname, []).append((joint.get("name", "?"), pname))
    return parents


def _tree_hint(urdf: Path) -> str:
    """Name the joints that form a cycle (urdfdom only says that it found no root link)."""
    try:
        parents = _link_parents(ET.parse(urdf).getroot().findall("joint"))
    except (ET.ParseError, OSError):  # pragma: no cover - read once already
        return ""
    for start in parents:
        path, link = [start], start
        while link in parents:
            link = parents[link][0][1]
            if link in path:
                cycle = [*path[path.index(link) :], link]
                loop = [parents[c][0][0] for c in cycle[:-1]]
                return (
                    f" (joints {loop} form a cycle of links {' <- '.join(cycle)}; expected a tree)"
                )
            path.append(link)
    return ""


#: urdfdom messages that only repeat that a more specific error came before.
_GENERIC_PARSER_LINES = ("joint xml is not initialized correctly",)


def _parser_reason(text: str, keep: int = 3) -> str:
    """The last meaningful lines of what urdfdom/Pinocchio printed, joined by ``"; "``.

    urdfdom prints ``Error:   <reason>`` followed by ``at line N in <source file>``; the
    source locations, the ``Error:`` prefix, blank lines, repeats and generic follow-ups
    are dropped.
    """
    reasons: list[str] = []
    for raw in text.splitlines():
        line = raw.strip()
        if not line or line.startswith("at line "):
            continue
        for prefix in ("Error:", "Warning:"):
            if line.startswith(prefix):
                line = line[len(prefix) :].strip()
        if line and line not in reasons:
            reasons.append(line[:400])
    specific = [r for r in reasons if r not in _GENERIC_PARSER_LINES] or reasons
    return "; ".join(specific[-keep:])


def _configurations(robot: Robot) -> list[np.ndarray]:
    """Joint angles ``(n,)``: neutral and seeded random ones inside the limits (±π without)."""
    lower, upper = robot.lower, robot.upper
    finite = np.isfinite(lower) & np.isfinite(upper) & (upper >= lower)
    finite &= (upper - lower) < 1e6  # Pinocchio's "no limit" is ±max float
    lower = np.where(finite, lower, -np.pi)
    upper = np.where(finite, upper, np.pi)
    rng = np.random.default_rng(_CONFIGURATION_SEED)
    return [
        robot.angles(pin.neutral(robot.model)),
        *(rng.uniform(lower, upper) for _ in range(_N_RANDOM_CONFIGURATIONS)),
    ]


def _check_mass_matrix(robot: Robot, urdf: Path, locked: Sequence[str], tree: UrdfTree) -> None:
    """Refuse a model whose ``M0`` is singular at every tested configuration.

    Singular everywhere means that some joint (or combination of joints) moves no mass: the
    forward dynamics ``M0⁻¹ (τ − h0)`` do not exist. A singularity at some tested
    configurations only (an idealised point mass on a joint axis at one pose) is a property
    of that pose, not of the model, and is accepted. A joint that moves no mass is named
    with the massless link it carries (e.g. a gripper finger without ``<inertial>``).
    """
    names = robot.joint_names
    small_diagonal = np.ones(robot.n, dtype=bool)
    ratios: list[float] = []
    matrices: list[np.ndarray] = []
    for q in _configurations(robot):
        mass = robot.mass_matrix(q)
        mass = np.triu(mass) + np.triu(mass, 1).T
        if not np.all(np.isfinite(mass)):
            raise RobotLoadError(
                f"URDF {urdf}: the mass matrix M0 has non-finite entries at q = {q.round(3)}; "
                "expected finite masses, inertias and origins"
            )
        eig = np.linalg.eigvalsh(mass)
        scale = max(float(eig[-1]), 0.0)
        if scale > 0.0 and eig[0] > _MASS_MATRIX_RTOL * scale:
            return  # regular at this configuration: every joint moves some mass
        small_diagonal &= np.diag(mass) <= _MASS_MATRIX_RTOL * scale
        ratios.append(float(eig[0]) / scale if scale > 0.0 else 0.0)
        matrices.append(mass)
    chain_hint = ""
    if small_diagonal.any():
        culprits = [names[i] for i in np.flatnonzero(small_diagonal)]
        links = [tree.joints[j][2] for j in culprits if j in tree.joints]
        one = len(culprits) == 1
        what = f"joint {culprits[0]!r} moves" if one else f"joints {culprits} move"
        cause = (
            f"the link{'' if len(links) == 1 else 's'} {links[0] if len(links) == 1 else links!r}"
            f" {'it carries is' if one else 'they carry are'} massless: "
            f"{'its M0 diagonal entry is' if one else 'their M0 diagonal entries are'} ~0"
            if links
            else ("its M0 diagonal entry is ~0" if one else "their M0 diagonal entries are ~0")
        )
        expected = (
            "expected every moving joint to carry a link with mass > 0 and a proper inertia; "
            f"give {'it' if one else 'them'} one, or lock {'it' if one else 'them'}"
        )
        suggestion = culprits
        parent = tree.joints[culprits[0]][1] if culprits[0] in tree.joints else None
        if parent is not None and robot.chain is None:
            top = tree.root_link()
            if top is not None and top != parent:
                chain_hint = (
                    f", or keep the arm up to the link they hang from: chain=({top!r}, {parent!r})"
                )
    else:  # no zero diagonal: several joints produce the same motion
        null = np.abs(np.linalg.eigh(matrices[0])[1][:, 0])
        culprits = [names[i] for i in np.flatnonzero(null > 0.1 * null.max())]
        what = f"joints {culprits} together move"
        cause = "they produce the same motion"
        expected = "expected joints whose motions differ; lock one of them"
        suggestion = culprits[-1:]
    lock = [*locked, *suggestion]
    raise RobotLoadError(
        f"URDF {urdf}: {what} no mass ({cause}): the mass matrix M0 is singular at the neutral "
        f"configuration and at {_N_RANDOM_CONFIGURATIONS} random ones inside the limits "
        f"(smallest/largest eigenvalue {max(ratios):.2g} <= {_MASS_MATRIX_RTOL:g}); {expected}: "
        f"load_robot(..., locked_joints={lock!r}){chain_hint}"
    )


def _check_model(model: pin.Model, urdf: Path) -> None:
    for i in range(1, model.njoints):
        if model.joints[i].nv != 1:
            raise RobotLoadError(
                f"URDF {urdf}: joint {model.names[i]!r} ({model.joints[i].shortname()}) has "
                f"{model.joints[i].nv} degrees of freedom; only 1-dof joints are supported"
            )
