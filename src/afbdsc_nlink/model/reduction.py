"""Pinocchio model surgery shared by the loader and the visuals: reduction and gravity."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pinocchio as pin

from .._validate import vector
from ..errors import InvalidInputError

__all__ = ["gravity_vector", "reduce_model"]


def reduce_model(
    full: pin.Model, locked_ids: Sequence[int], q_lock: np.ndarray, geom: Any = None
) -> tuple[pin.Model, Any]:
    """``pin.buildReducedModel`` that also takes a URDF whose joint and link share a name.

    ``buildReducedModel`` finds the frame of each joint by the joint's name alone; a link
    (BODY frame) or fixed joint of the same name makes that look-up ambiguous ("Several
    frames match the filter", e.g. example-robot-data's ``so100``: joint and link
    ``gripper``). Such frames (and any other duplicated frame name) are renamed to unique
    names in a copy of ``full`` for the reduction, and their names restored in the reduced
    model (and geometry) afterwards; frame indices of ``full`` are unchanged, so a geometry
    built on ``full`` reduces with it.

    Returns
    -------
    (pinocchio.Model, GeometryModel or None)
        The reduced model, and the reduced geometry if ``geom`` was given.
    """
    joint_names = {str(name) for name in full.names}
    counts: dict[str, int] = {}
    for frame in full.frames:
        counts[frame.name] = counts.get(frame.name, 0) + 1
    work = full
    renamed: dict[str, str] = {}
    for i, frame in enumerate(full.frames):
        own = frame.type == pin.FrameType.JOINT and full.names[frame.parentJoint] == frame.name
        if i == 0 or own or (frame.name not in joint_names and counts[frame.name] == 1):
            continue
        if work is full:
            work = pin.Model(full)  # a copy: the caller's model keeps its names
        temporary = f"__afbdsc_nlink_frame_{i}__"
        renamed[temporary] = frame.name
        work.frames[i].name = temporary
    ids = list(locked_ids)
    if geom is None:
        reduced, reduced_geom = pin.buildReducedModel(work, ids, q_lock), None
    else:
        reduced, reduced_geom = pin.buildReducedModel(work, geom, ids, q_lock)
    if renamed:
        for frame in reduced.frames:
            if frame.name in renamed:
                frame.name = renamed[frame.name]
    return reduced, reduced_geom


def gravity_vector(gravity: float | Sequence[float]) -> np.ndarray:
    """Gravity as a 3-vector [m/s²]: a magnitude along −z, or a vector."""
    try:
        g = vector("gravity", gravity)
    except InvalidInputError:
        g = np.full(4, np.nan)  # refused below with the value in the message
    if g.shape == (1,):
        g = np.array([0.0, 0.0, -g[0]])
    if g.shape != (3,) or not np.all(np.isfinite(g)):
        raise InvalidInputError(
            f"gravity must be a finite magnitude [m/s²] or a 3-vector, got {gravity!r}"
        )
    return g
