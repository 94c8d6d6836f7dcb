"""The simulation layer: references, disturbances, the plant protocol, integrators, the loop.

``sim.mujoco_plant`` (``MujocoPlant``, MuJoCo as the plant) is not imported here: it imports
``mujoco``, the ``mujoco`` extra; ``run`` imports it for ``engine="mujoco"``.
"""

from .disturbance import Disturbance, SineDisturbance
from .integrators import RK4
from .plant import Plant, UncertainPlant
from .reference import (
    CallableReference,
    MinimumJerkReference,
    Reference,
    SampledReference,
    SineReference,
    as_reference,
    default_reference,
    reference_universes,
)
from .simulate import plant_substeps, simulate
from .uncertainty import Friction

__all__ = [
    "RK4",
    "CallableReference",
    "Disturbance",
    "Friction",
    "MinimumJerkReference",
    "Plant",
    "Reference",
    "SampledReference",
    "SineDisturbance",
    "SineReference",
    "UncertainPlant",
    "as_reference",
    "default_reference",
    "plant_substeps",
    "reference_universes",
    "simulate",
]
