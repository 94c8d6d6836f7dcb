"""Loading a robot again from what it recorded of its loading (a run's ``info``).

:func:`load_source` loads a :class:`~afbdsc_nlink.model.provenance.RobotSource` as it was
loaded; :func:`robot_from_info` does so from ``result.info["robot_source"]``, for
``animate()``, a result read from its file and a rerun.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from typing import Any

from ..errors import InvalidInputError, MimicJointWarning, RobotLoadError
from .chain import load_chain
from .load import load_robot
from .provenance import RobotSource, dynamics_digest, dynamics_facts
from .robot import Robot

__all__ = ["changes_of", "load_source", "robot_from_info", "robot_identity"]

#: Differences named in a changed robot's message (the rest are counted).
_SHOWN_CHANGES = 4


def robot_identity(model: Any) -> dict[str, Any]:
    """``robot_digest`` and ``robot_dynamics`` of a run's ``info`` (None: not a ``Robot``).

    What :func:`robot_from_info` checks the robot it loads again against, and names the
    changes from.
    """
    return {"robot_digest": dynamics_digest(model), "robot_dynamics": dynamics_facts(model)}


def changes_of(before: Mapping[str, Any] | None, after: Mapping[str, Any] | None) -> list[str]:
    """What differs between two :func:`~afbdsc_nlink.model.provenance.dynamics_facts`, in words.

    ``["n: 2 -> 3", "mass of body 1 (joint 'j1'): 1.5 -> 3.5 kg", ...]``; empty when equal
    (or when ``before`` was not recorded).
    """
    if not isinstance(before, Mapping) or not isinstance(after, Mapping):
        return []
    out: list[str] = []
    if before.get("nv") != after.get("nv"):
        out.append(f"n: {before.get('nv')} -> {after.get('nv')} joints")
    if before.get("joints") != after.get("joints"):
        out.append(f"joints: {before.get('joints')} -> {after.get('joints')}")
    old, new = before.get("bodies") or [], after.get("bodies") or []
    names = list(after.get("joints") or [])
    for i, (a, b) in enumerate(zip(old, new, strict=False)):
        label = f"body {i + 1}" + (f" (joint {names[i]!r})" if i < len(names) else "")
        if a.get("mass") != b.get("mass"):
            out.append(f"mass of {label}: {a.get('mass'):g} -> {b.get('mass'):g} kg")
        for key, what in (("lever", "centre of mass"), ("inertia", "inertia"),
                          ("placement", "joint placement")):  # fmt: skip
            if a.get(key) != b.get(key):
                out.append(f"{what} of {label}")
    for key, what in (("lower", "lower position limits"), ("upper", "upper position limits"),
                      ("velocity", "velocity limits"), ("effort", "effort limits"),
                      ("gravity", "gravity"), ("chain", "chain"), ("flange", "flange"),
                      ("locked", "locked joints")):  # fmt: skip
        if before.get(key) != after.get(key):
            out.append(f"{what}: {before.get(key)} -> {after.get(key)}")
    return out


def load_source(source: RobotSource) -> Robot:
    """Load the robot again, as it was loaded (mimic-joint warnings said then, not again).

    Raises
    ------
    RobotLoadError
        The source does not load any more (a URDF file moved or changed).
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MimicJointWarning)
        if source.kind == "nlink_chain":
            params = dict(source.parameters)
            robot = load_chain(params.pop("n"), **params)
            if source.gravity is not None:
                robot.set_gravity(source.gravity)
            return robot
        assert source.source is not None  # checked at construction
        return load_robot(
            source.source,
            locked_joints=None if source.locked_joints is None else list(source.locked_joints),
            locked_configuration=source.locked_configuration,
            gravity=source.gravity,
            package_dirs=list(source.package_dirs),
            chain=source.chain,
            flange=source.flange,
        )


def robot_from_info(info: Mapping[str, Any], *, changed: str = "refuse") -> Robot:
    """The robot a run's ``info`` was recorded on, loaded again from ``info["robot_source"]``.

    The robot loaded is checked against the run's ``info["robot_digest"]`` (when the run
    recorded one): a URDF edited or replaced since the run loads another arm, which is
    refused (``changed="refuse"``, the default) or returned with a :class:`UserWarning`
    (``changed="warn"``), naming what changed; never returned silently.

    Raises
    ------
    InvalidInputError
        ``info`` records no source (a robot built by hand, or a result of a release that did
        not record it), or one that is not a description of a source; ``changed`` is not
        ``"refuse"`` or ``"warn"``.
    RobotLoadError
        The source does not load any more, or loads another robot than the run's.
    """
    if changed not in ("refuse", "warn"):
        raise InvalidInputError(f"changed must be 'refuse' or 'warn', got {changed!r}")
    data = info.get("robot_source")
    if data is None:
        raise InvalidInputError(
            f"result.info records no robot source for robot {info.get('robot')!r} (a robot "
            "built by hand, or a result of a release that did not record it): pass the robot"
        )
    robot = load_source(RobotSource.from_description(data))
    name = info.get("robot")
    if isinstance(name, str) and name:
        robot.name = name  # a robot renamed after loading keeps its name
    recorded = info.get("robot_digest")
    if isinstance(recorded, str) and recorded != dynamics_digest(robot):
        where = data.get("source") if isinstance(data, Mapping) else None
        changes = changes_of(info.get("robot_dynamics"), dynamics_facts(robot))
        said = "; ".join(changes[:_SHOWN_CHANGES]) or "its dynamics differ"
        if len(changes) > _SHOWN_CHANGES:
            said += f"; and {len(changes) - _SHOWN_CHANGES} more"
        message = (
            f"the robot {name!r} loaded again from {where!r} is not the run's: {said} (the "
            "file changed since the run); pass the run's robot yourself"
        )
        if changed == "refuse":
            raise RobotLoadError(message)
        warnings.warn(message, UserWarning, stacklevel=2)
    return robot
