"""Perturbed copies of a robot for uncertain plants: scaled inertias and a :class:`Payload`."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from .._validate import number, vector
from ..errors import InvalidInputError

if TYPE_CHECKING:
    from .robot import Robot

__all__ = ["Payload", "perturbed_copy"]


@dataclass(frozen=True)
class Payload:
    """A point mass rigidly attached to a frame of the robot (for perturbed plants).

    Parameters
    ----------
    mass : float
        Mass [kg], > 0.
    frame : str or None
        Name of the frame it is attached to; ``None`` means the robot's flange
        (:attr:`Robot.flange`: the tip of ``chain``, the frame named by ``flange=``, or the
        last joint's frame).
    offset : sequence of 3 floats
        Position of the mass in that frame [m].
    """

    mass: float
    frame: str | None = None
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        object.__setattr__(self, "mass", number("Payload mass", self.mass, minimum=0.0, unit="kg"))
        try:
            off = tuple(float(x) for x in vector("Payload offset", self.offset))
        except InvalidInputError:
            off = ()
        if len(off) != 3:
            raise InvalidInputError(
                f"Payload offset must be 3 finite numbers [m], got {self.offset}"
            )
        object.__setattr__(self, "offset", off)


def perturbed_copy(
    robot: Robot, inertia_scale: float = 1.0, payload: Payload | None = None
) -> Robot:
    """A copy of ``robot`` whose every link inertia is scaled and which may carry a payload.

    Parameters
    ----------
    robot : Robot
    inertia_scale : float
        Factor (> 0) applied to every link's mass and rotational inertia. Scaling all
        inertias by ``c`` scales ``M0`` and ``h0`` by exactly ``c``.
    payload : Payload or None
        A point mass added at a frame (default: at the robot's ``flange``).

    Returns
    -------
    Robot
        A new robot named ``<name>(perturbed)``; the visual model is shared.
    """
    inertia_scale = number("inertia_scale", inertia_scale, minimum=0.0)
    model = pin.Model(robot.model)
    for i in range(1, model.njoints):
        inertia = model.inertias[i]
        model.inertias[i] = pin.Inertia(
            inertia.mass * inertia_scale, inertia.lever, inertia.inertia * inertia_scale
        )
    if payload is not None:
        fid = robot.flange_frame_id if payload.frame is None else robot.frame_id(payload.frame)
        frame = model.frames[fid]
        joint = frame.parentJoint
        placement = frame.placement
        lever = placement.act(np.array(payload.offset))
        model.appendBodyToJoint(
            joint, pin.Inertia(payload.mass, lever, np.zeros((3, 3))), pin.SE3.Identity()
        )
    # The same robot on the new model (a new Data); not what the loader gives: no source.
    return replace(
        robot, name=f"{robot.name}(perturbed)", model=model, source=None,
        flange=robot.flange if robot.flange_named else None,
    )  # fmt: skip
