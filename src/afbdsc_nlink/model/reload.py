"""Loading a robot again from what it recorded of its loading (a run's ``info``).

:func:`load_source` loads a :class:`~afbdsc_nlink.model.provenance.RobotSource` as it was
loaded; :func:`robot_from_info` does so from ``result.info["robot_source"]``, for
``animate()``, a result read from its file and a rerun.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from typing import Any

from ..errors import InvalidInputError, MimicJointWarning
from .chain import load_chain
from .load import load_robot
from .provenance import RobotSource
from .robot import Robot

__all__ = ["load_source", "robot_from_info"]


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


def robot_from_info(info: Mapping[str, Any]) -> Robot:
    """The robot a run's ``info`` was recorded on, loaded again from ``info["robot_source"]``.

    Raises
    ------
    InvalidInputError
        ``info`` records no source (a robot built by hand, or a result of a release that did
        not record it), or one that is not a description of a source.
    RobotLoadError
        The source does not load any more.
    """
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
    return robot
