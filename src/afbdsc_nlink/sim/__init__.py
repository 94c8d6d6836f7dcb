"""The simulation layer: references, disturbances, the plant protocol, integrators, the loop.

``sim.mujoco_plant`` (``MujocoPlant``, MuJoCo as the plant) is not imported here: it imports
``mujoco``, the ``mujoco`` extra; ``run`` imports it for ``engine="mujoco"``.
"""

from .batch_plant import BatchPlant
from .disturbance import Disturbance, SineDisturbance
from .integrators import RK4
from .inverse_kinematics import frame_position
from .loop import closed_loop
from .plant import Plant, PlantRows, UncertainPlant, plant_of
from .reference import (
    CallableReference,
    MinimumJerkReference,
    Reference,
    SampledReference,
    SineReference,
)
from .reference_input import as_reference, default_reference, reference_universes
from .simulate import plant_substeps, simulate
from .task_file import read_task_path
from .task_path import TaskPath
from .task_reference import TaskReference, task_reference
from .uncertainty import Friction, PlantDraw, Uncertainty

__all__ = [
    "RK4",
    "BatchPlant",
    "CallableReference",
    "Disturbance",
    "Friction",
    "MinimumJerkReference",
    "Plant",
    "PlantDraw",
    "PlantRows",
    "Reference",
    "SampledReference",
    "SineDisturbance",
    "SineReference",
    "TaskPath",
    "TaskReference",
    "Uncertainty",
    "UncertainPlant",
    "as_reference",
    "closed_loop",
    "default_reference",
    "frame_position",
    "plant_of",
    "plant_substeps",
    "read_task_path",
    "reference_universes",
    "simulate",
    "task_reference",
]
