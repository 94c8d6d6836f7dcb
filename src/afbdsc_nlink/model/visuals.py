"""A robot's visual geometry, loaded from its URDF to match its (reduced, welded) model."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import pinocchio as pin

from ..errors import RobotLoadError
from .reduction import reduce_model
from .stderr import quiet_stderr

if TYPE_CHECKING:
    from .robot import Robot

__all__ = ["visual_model_of"]


def visual_model_of(robot: Robot) -> Any:
    """The visual ``GeometryModel`` of ``robot``, reduced and placed as its model is.

    Built on the full model (before joints were locked), reduced with the same locked joints
    and configuration; for an arm cut out with ``chain``, the geometry fixed to the URDF's
    world is re-expressed in the frame of the welded root link.

    Raises
    ------
    RobotLoadError
        The robot has no URDF, or a mesh cannot be found or read.
    """
    if robot.urdf_path is None:
        raise RobotLoadError(f"Robot {robot.name!r} has no URDF to load visuals from")
    full = robot.full_model
    try:
        with quiet_stderr():
            geom = pin.buildGeomFromUrdf(
                full, str(robot.urdf_path), pin.GeometryType.VISUAL,
                package_dirs=robot.package_dirs,
            )  # fmt: skip
    except (ValueError, RuntimeError, OSError) as exc:  # a mesh not found, unreadable
        raise RobotLoadError(
            f"Robot {robot.name!r}: the visuals of {robot.urdf_path} cannot be loaded "
            f"({' '.join(str(exc).split())}); give package_dirs (--package-dir) the "
            "folder that holds its meshes' package"
        ) from exc
    locked_ids, locked_q, base = robot.reduction
    if locked_ids:
        _, geom = reduce_model(full, locked_ids, locked_q, geom)
    if base is not None:  # a cut-out chain: the world is its root link
        world = base.inverse()
        for obj in geom.geometryObjects:
            if obj.parentJoint == 0:
                obj.placement = world * obj.placement
    return geom
