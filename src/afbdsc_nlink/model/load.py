"""Loading a robot: a URDF path, an example-robot-data name or the built-in Table 1 arm.

``load_robot`` turns a source into a :class:`~afbdsc_nlink.model.robot.Robot`. Every model
here has ``nq == nv == n``: revolute and prismatic joints only. Continuous joints
(``nq = 2``, ``nv = 1`` in Pinocchio), floating bases and mimic joints are refused with an
error that names the file and the joint.

Physically impossible models are refused at load, with a :class:`RobotLoadError` that names
the file, the link or joint and what was expected: a zero joint axis, a negative or
non-finite mass, an inertia tensor that is not positive semidefinite or breaks the triangle
inequality, a non-finite origin or axis, and a joint that moves no mass (a singular
``M0``). What the URDF parser itself printed on the C++ stderr goes into the error instead
of the terminal.
"""

from __future__ import annotations

import difflib
import math
import os
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from importlib import resources
from pathlib import Path

import numpy as np
import pinocchio as pin

from .._validate import vector
from ..errors import InvalidInputError, RobotLoadError
from .robot import Robot, captured_stderr, gravity_vector

__all__ = ["BUILTIN_ROBOTS", "builtin_urdf_path", "load_robot"]

#: Robots shipped inside the package (name -> file in ``afbdsc_nlink/robots``).
BUILTIN_ROBOTS: dict[str, str] = {"two_link": "two_link.urdf"}

#: Gravity [m/s²] of the built-in robots (the paper's Table 1 uses g = 9.8).
_BUILTIN_GRAVITY = {"two_link": 9.8}

#: Joints locked by default when an example-robot-data arm is loaded by name.
_DEFAULT_LOCKED = {"panda": ("panda_finger_joint1", "panda_finger_joint2")}

#: A working pose of arms loaded by name, for the default reference [rad]: UR's elbow-up pose
#: (upper arm up, forearm level, tool down), so the motion stays above the table. At q = 0 a
#: UR arm lies stretched at shoulder height and a sine about it dips below the base plane.
_UR_HOME = (0.0, -math.pi / 2, math.pi / 2, -math.pi / 2, -math.pi / 2, 0.0)
_DEFAULT_HOME = {"ur3": _UR_HOME, "ur5": _UR_HOME, "ur10": _UR_HOME}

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
        The source is unknown, missing, a directory, URDF text instead of a path, malformed,
        refused by the URDF parser (its reason is in the message), floating-base, has mimic
        joints or continuous joints, or is physically impossible: a zero joint axis, a
        negative or non-finite mass, an inertia tensor that is not positive semidefinite or
        breaks the triangle inequality, a non-finite origin or axis, or a joint that moves
        no mass (``M0`` singular at every tested configuration).
    """
    name, urdf, pkg_dirs, default_locked = _resolve_source(source)
    pkg_dirs = [*pkg_dirs, *map(str, package_dirs)]
    if isinstance(locked_joints, str | bytes):
        raise InvalidInputError(
            f"locked_joints must be a sequence of joint names, got the string {locked_joints!r} "
            f"(write locked_joints=[{locked_joints!r}])"
        )
    lock = tuple(default_locked if locked_joints is None else locked_joints)
    _check_urdf_text(urdf, set(lock))
    full_model = _build_model(urdf)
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
            q_lock = vector("locked_configuration", locked_configuration, broadcast=False)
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
    robot = Robot(
        name=name,
        model=model,
        urdf_path=urdf,
        package_dirs=pkg_dirs,
        locked_joints=lock,
        _full_model=full_model if lock else None,
        _locked_ids=locked_ids,
        _locked_q=q_lock if lock else None,
        home=_DEFAULT_HOME.get(name) if model.nv == 6 else None,
    )
    # After building the Robot, to reuse its Data (createData costs more than the check).
    _check_mass_matrix(model, robot.data, urdf, lock)
    return robot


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
    if not isinstance(text, str):
        raise InvalidInputError(
            f"Robot source must be a name or a URDF path, got a bytes path {text!r}"
        )
    if text in BUILTIN_ROBOTS:
        return text, builtin_urdf_path(text), [], ()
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
    looks_like_path = text.endswith((".urdf", ".xml")) or os.sep in text or "/" in text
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
    _refuse_directory(Path(text))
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


def _check_urdf_text(urdf: Path, locked: set[str]) -> None:
    """Refuse, by reading the XML, what the model cannot be or what is physically impossible.

    Malformed XML, floating and planar joints, mimic and continuous joints, non-finite
    origins and axes, zero axes of moving joints, and impossible masses or inertias of the
    links a moving joint carries. Joints in ``locked`` are removed from the model, so their
    type and axis do not matter (their origin does: it stays in the model).
    """
    root = _parse_urdf(urdf)
    joints = root.findall("joint")  # direct children: not a <transmission>'s <joint>
    for joint in joints:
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


def _configurations(model: pin.Model) -> list[np.ndarray]:
    """Neutral and seeded random configurations inside the joint limits."""
    lower = np.asarray(model.lowerPositionLimit, dtype=float)
    upper = np.asarray(model.upperPositionLimit, dtype=float)
    finite = np.isfinite(lower) & np.isfinite(upper) & (upper >= lower)
    finite &= (upper - lower) < 1e6  # Pinocchio's "no limit" is ±max float
    lower = np.where(finite, lower, -np.pi)
    upper = np.where(finite, upper, np.pi)
    rng = np.random.default_rng(_CONFIGURATION_SEED)
    return [
        pin.neutral(model),
        *(rng.uniform(lower, upper) for _ in range(_N_RANDOM_CONFIGURATIONS)),
    ]


def _check_mass_matrix(model: pin.Model, data: pin.Data, urdf: Path, locked: Sequence[str]) -> None:
    """Refuse a model whose ``M0`` is singular at every tested configuration.

    Singular everywhere means that some joint (or combination of joints) moves no mass: the
    forward dynamics ``M0⁻¹ (τ − h0)`` do not exist. A singularity at some tested
    configurations only (an idealised point mass on a joint axis at one pose) is a property
    of that pose, not of the model, and is accepted.
    """
    names = [model.names[i] for i in range(1, model.njoints)]  # one dof per joint (checked)
    small_diagonal = np.ones(model.nv, dtype=bool)
    ratios: list[float] = []
    matrices: list[np.ndarray] = []
    for q in _configurations(model):
        upper = np.triu(pin.crba(model, data, q))
        mass = upper + np.triu(upper, 1).T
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
    if small_diagonal.any():
        culprits = [names[i] for i in np.flatnonzero(small_diagonal)]
        one = len(culprits) == 1
        what = f"joint {culprits[0]!r} moves" if one else f"joints {culprits} move"
        cause = "its M0 diagonal entry is ~0" if one else "their M0 diagonal entries are ~0"
        expected = (
            "expected every moving joint to carry a link with mass > 0 and a proper inertia; "
            f"give {'it' if one else 'them'} one, or lock {'it' if one else 'them'}"
        )
        suggestion = culprits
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
        f"load_robot(..., locked_joints={lock!r})"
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
