"""Refusing a URDF file by reading it: its XML, its physics, and what the URDF parser says.

:func:`parse_urdf` reads the ``<robot>`` element; :func:`check_urdf_text` refuses, from the
XML alone, what the model cannot be (floating and planar joints that stay moving, a link
with several parents) and what is physically impossible (non-finite origins and axes, a
zero axis on a moving joint, a negative or non-finite mass, an inertia tensor that is not
positive semidefinite or breaks the triangle inequality); :func:`build_model` runs
Pinocchio's URDF parser with its C++ stderr captured into the error, naming the joints of a
cycle where urdfdom only says that it found no root link.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..errors import RobotLoadError
from .stderr import captured_stderr
from .tree import UrdfTree

__all__ = ["build_model", "check_urdf_text", "parse_urdf"]

#: Relative tolerance of the principal-moment checks of an inertia tensor (scale: the sum of
#: the absolute principal moments). URDF files store inertias as decimal text, often with 4
#: significant digits; rounding each entry by half a unit in the 4th digit moves the
#: principal moments by up to ~5e-4 of that scale, which can push a flat plate (the limit
#: case izz = ixx + iyy) or a thin rod (a zero moment) just across the bound. 1e-3 accepts that
#: rounding (the eigen-solver's own error is ~1e-16) and still refuses any real violation;
#: Panda's tightest link (panda_link2) has a margin of 3e-5 on the right side of the bound.
_INERTIA_RTOL = 1e-3

#: A joint axis shorter than this is a zero axis (an axis is a direction, written as numbers
#: of order 1; normalising a near-zero one would only amplify rounding).
_MIN_AXIS_NORM = 1e-9

#: Joint types that move (floating and planar ones are refused before).
_MOVING_TYPES = ("revolute", "prismatic", "continuous")


def parse_urdf(urdf: Path) -> ET.Element:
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


def check_urdf_text(urdf: Path, locked: set[str], root: ET.Element, tree: UrdfTree) -> None:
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
    carried by another link) and refused by
    :func:`~afbdsc_nlink.model.mass_checks.check_mass_matrix` only if a joint then moves no
    mass. Zero principal moments (point masses, thin rods) are accepted: the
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


def build_model(urdf: Path) -> pin.Model:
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
