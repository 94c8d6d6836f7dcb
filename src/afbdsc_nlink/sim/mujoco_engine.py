"""The ``mujoco`` engine: one :class:`~afbdsc_nlink.sim.mujoco_plant.MujocoPlant` per run.

:func:`mujoco_plants` is the engine's entry in the registry (``ENGINE_ENTRIES["mujoco"]``):
it turns the plants a run or a study describes (a :class:`PlantDraw` each, or ``track``'s
shorthands) into MuJoCo models of the same arm, stepped by the loop through
:class:`~afbdsc_nlink.sim.plant.PlantRows`. Importing it imports MuJoCo (the ``mujoco`` extra).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, Literal

import numpy as np

from ..errors import InvalidInputError
from ..model import NominalModel, Payload, Robot
from .mujoco_plant import MujocoPlant
from .plant import Plant, PlantRows
from .uncertainty import DisturbanceSpec, ModelError, PlantDraw

__all__ = ["mujoco_plant_of", "mujoco_plants"]


def mujoco_plant_of(
    model: NominalModel,
    model_error: ModelError = None,
    disturbance: DisturbanceSpec = None,
    disturbance_level: Literal["acceleration", "torque"] = "acceleration",
    draw: PlantDraw | None = None,
) -> Plant:
    """The MuJoCo plant of one run: the shorthands of ``track`` and/or a draw.

    A :class:`~afbdsc_nlink.sim.uncertainty.PlantDraw` becomes the same arm compiled by
    MuJoCo: its inertia scale and payload a perturbed copy of the robot, its amplitude the
    paper's ``a sin 2t``. MuJoCo's plant has no friction model of ours (refused).
    """
    if not isinstance(model, Robot):
        raise InvalidInputError(
            "engine='mujoco' compiles MuJoCo's model from the robot's URDF: it needs a Robot "
            f"(load_robot), got {type(model).__name__}; use engine='pinocchio' for this model"
        )
    if draw is not None:
        if draw.viscous_friction or draw.coulomb_friction:
            raise InvalidInputError(
                "friction is modelled by the pinocchio engine's plant only; use "
                "engine='pinocchio' (MuJoCo's own dof_damping/frictionloss are not mapped)"
            )
        c, m = draw.inertia_scale, draw.payload
        if (c != 1.0 or m != 0.0) and model_error is not None:
            raise InvalidInputError(
                "Give either model_error or the uncertainty's inertia_scale/payload, not both"
            )
        if m > 0.0:
            model_error = model.perturbed(c, Payload(m))
        elif c != 1.0:
            model_error = model.perturbed(c)
        a = float(draw.disturbance)
        if callable(disturbance):  # a shape, scaled by the draw's amplitude (as BatchPlant)
            disturbance = None if a == 0.0 else disturbance if a == 1.0 else _scaled(disturbance, a)
        elif a != 0.0:
            if disturbance is not None:
                raise InvalidInputError(
                    "Give either disturbance or the uncertainty's disturbance, not both"
                )
            disturbance = a
    return MujocoPlant(model, model_error, disturbance, disturbance_level)


class _scaled:  # noqa: N801 - a function object: a * d(t), picklable
    """``a d(t)``: a study's amplitude times a disturbance function."""

    def __init__(self, fn: Callable[[float], np.ndarray], amplitude: float) -> None:
        self.fn, self.amplitude = fn, amplitude

    def __call__(self, t: float) -> np.ndarray:
        return self.amplitude * np.asarray(self.fn(t), dtype=float)

    def __repr__(self) -> str:
        return f"{self.amplitude!r} * {self.fn!r}"


def mujoco_plants(
    robot: NominalModel,
    draws: Sequence[PlantDraw] | None,
    *,
    model_error: ModelError = None,
    disturbance: Any = None,
    disturbance_level: Literal["acceleration", "torque"] = "acceleration",
    friction: Any = None,
) -> PlantRows:
    """The ``mujoco`` engine's plants: one MuJoCo model per draw, stepped by the loop.

    ``draws=None``: one run described by ``track``'s shorthands alone.
    """
    if friction is not None:
        raise InvalidInputError(
            "friction is modelled by the pinocchio engine's plant only; use "
            "engine='pinocchio' (MuJoCo's own dof_damping/frictionloss are not mapped)"
        )
    rows = [None] if draws is None else list(draws)
    return PlantRows(
        [mujoco_plant_of(robot, model_error, disturbance, disturbance_level, d) for d in rows]
    )
