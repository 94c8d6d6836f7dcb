"""afbdsc-nlink: the adaptive fuzzy backstepping dynamic-surface controller for any robot arm.

The public API in five lines::

    robot = load_robot("ur5")                               # or "two_link", "panda", a URDF
    ref = SineReference(amplitude=0.3, frequency=1.0, n=robot.n)
    result = track(robot, ref, 10.0, model_error=0.2, disturbance=0.5)
    print(result.metrics)                                   # SPEC section 3 metrics
    result.save("run.npz"); TrackingResult.load("run.npz")

Controllers (``AFBDSC``, ``BAFC``, ``ComputedTorque``, ``PDGravity``) also work on their own:
``ctrl.reset()`` then ``tau = ctrl.step(t, q, dq, (q_d, dq_d, ddq_d))`` every control period.
"""

from .chain import load_chain, nlink_chain_urdf
from .controllers import (
    AFBDSC,
    BAFC,
    AfbdscGains,
    AfbdscSettings,
    ComputedTorque,
    Controller,
    PDGravity,
)
from .errors import (
    AfbdscError,
    DivergenceError,
    InvalidInputError,
    MissingExtraError,
    RobotLoadError,
)
from .fuzzy import FuzzyNetwork, Universe
from .plant import SineDisturbance, UncertainPlant
from .reference import (
    CallableReference,
    MinimumJerkReference,
    Reference,
    ReferenceSample,
    SampledReference,
    SineReference,
)
from .result import TrackingResult, compute_metrics
from .robot import NominalModel, Payload, Robot, builtin_urdf_path, load_robot
from .simulate import simulate
from .track import (
    ReferenceLimitWarning,
    default_reference,
    make_controller,
    reference_universes,
    track,
)
from .two_link import PrintedTwoLink
from .viz import animate  # meshcat itself is imported only when animate is called

__version__ = "0.1.0"

__all__ = [
    "AFBDSC",
    "BAFC",
    "AfbdscError",
    "AfbdscGains",
    "AfbdscSettings",
    "CallableReference",
    "ComputedTorque",
    "Controller",
    "DivergenceError",
    "FuzzyNetwork",
    "InvalidInputError",
    "MinimumJerkReference",
    "MissingExtraError",
    "NominalModel",
    "PDGravity",
    "Payload",
    "PrintedTwoLink",
    "Reference",
    "ReferenceLimitWarning",
    "ReferenceSample",
    "Robot",
    "RobotLoadError",
    "SampledReference",
    "SineDisturbance",
    "SineReference",
    "TrackingResult",
    "UncertainPlant",
    "Universe",
    "__version__",
    "animate",
    "builtin_urdf_path",
    "compute_metrics",
    "default_reference",
    "load_chain",
    "load_robot",
    "make_controller",
    "nlink_chain_urdf",
    "reference_universes",
    "simulate",
    "track",
]
