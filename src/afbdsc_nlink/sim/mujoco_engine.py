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
from .plant_spec import PlantSpec, plant_specs, refuse_friction
from .uncertainty import ModelError, PlantDraw

__all__ = ["mujoco_plant_of", "mujoco_plants"]


def mujoco_plant_of(model: NominalModel, spec: PlantSpec) -> Plant:
    """The MuJoCo plant of one :class:`~afbdsc_nlink.sim.plant_spec.PlantSpec`.

    The draw's inertia scale and payload are a perturbed copy of the robot, its amplitude the
    paper's ``a sin 2t`` (or the spec's shape scaled by it); ``model_error`` is passed on
    (:class:`MujocoPlant` scales the robot's inertias by ``1 + δ``). MuJoCo's plant has no
    friction model of ours (refused).
    """
    if not isinstance(model, Robot):
        raise InvalidInputError(
            "engine='mujoco' compiles MuJoCo's model from the robot's URDF: it needs a Robot "
            f"(load_robot), got {type(model).__name__}; use engine='pinocchio' for this model"
        )
    draw = spec.draw
    if spec.friction is not None:
        refuse_friction("mujoco", "friction", spec.friction)
    for name in ("viscous_friction", "coulomb_friction"):
        if getattr(draw, name):
            refuse_friction("mujoco", f"uncertainty.{name}", getattr(draw, name))
    model_error = spec.model_error
    c, m = draw.inertia_scale, draw.payload
    if m > 0.0:
        model_error = model.perturbed(c, Payload(m))
    elif c != 1.0:
        model_error = model.perturbed(c)
    a = float(draw.disturbance)
    disturbance: Any = spec.shape
    if disturbance is not None:  # a shape, scaled by the draw's amplitude (as BatchPlant)
        disturbance = None if a == 0.0 else disturbance if a == 1.0 else _scaled(disturbance, a)
    elif a != 0.0:
        disturbance = a
    return MujocoPlant(model, model_error, disturbance, spec.disturbance_level)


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

    ``draws=None``: one run described by ``track``'s shorthands alone
    (:func:`~afbdsc_nlink.sim.plant_spec.plant_specs` reads and checks them).
    """
    specs = plant_specs(
        robot, draws, model_error=model_error, disturbance=disturbance,
        disturbance_level=disturbance_level, friction=friction,
    )  # fmt: skip
    return PlantRows([mujoco_plant_of(robot, spec) for spec in specs])
