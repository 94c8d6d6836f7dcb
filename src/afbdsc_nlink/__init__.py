"""afbdsc-nlink: the adaptive fuzzy backstepping dynamic-surface controller for any robot arm.

The public API in five lines::

    robot = load_robot("ur5")                               # or "two_link", "panda", a URDF
    ref = SineReference(amplitude=0.3, frequency=1.0, n=robot.n)
    result = track(robot, ref, 10.0, model_error=0.2, disturbance=0.5)
    print(result.metrics)                                   # docs/protocol.md
    result.save("run.npz"); TrackingResult.load("run.npz")

Controllers (``AFBDSC``, ``BAFC``, ``ComputedTorque``, ``PDGravity``) also work on their own:
``ctrl.reset()`` then ``tau = ctrl.step(t, q, dq, (q_d, dq_d, ddq_d))`` every control period.
What is run is one object, a ``Scenario(robot, reference, duration, controller=...,
timing=Timing(...), uncertainty=Uncertainty(...), torque_limit=...)``, checked once; the
verbs take it: ``track(scenario)``, ``sweep(scenario, runs=..., seed=...)`` gives a ``Study``
table (the ``sweep`` extra), ``tune(scenario, trials=...)`` a ``Tuning`` (the ``tune`` extra,
Optuna). The flat calls (``track(robot, ref, 10.0, model_error=0.2, dt=2e-3)``) build the
scenario through one table of shorthands (``ALIASES``). ``run_many(scenarios, executor)``.

The layers, each importing only those before it: ``model`` → ``fuzzy`` → ``control`` →
``results`` → ``sim`` → ``scenario``, ``runs``, ``tracking`` → ``study`` → ``tune`` → ``views`` →
``theorem`` (``certify``) → ``paper`` → ``cli``.
Below them, ``errors`` and ``registry`` (the controllers and engines by name, with what each
can do: ``controller_entry("afbdsc").takes_gains``) import only the standard library.
The names below are loaded on first use, so ``import afbdsc_nlink`` (and ``afbdsc-nlink --version``)
imports nothing heavy.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from ._version import __version__
from .errors import (
    AfbdscError,
    AfbdscWarning,
    DivergenceError,
    InvalidInputError,
    MetricKeyError,
    MimicJointWarning,
    MissingExtraError,
    PathInfeasibleError,
    ReferenceAccelerationWarning,
    ReferenceLimitWarning,
    RobotLoadError,
    ShortRunWarning,
    StoreWarning,
    TorqueLimitWarning,
)

if TYPE_CHECKING:
    from .control import (
        AFBDSC,
        BAFC,
        CONTROLLERS,
        AfbdscGains,
        AfbdscSettings,
        ComputedTorque,
        Controller,
        PDGravity,
        ReferenceSample,
        make_controller,
    )
    from .control.spec import ControllerSpec
    from .fuzzy import FuzzyNetwork, Universe
    from .model import (
        NominalModel,
        Payload,
        PrintedTwoLink,
        Robot,
        RobotInfo,
        ScaledModel,
        builtin_urdf_path,
        list_robots,
        load_chain,
        load_robot,
        nlink_chain_urdf,
    )
    from .registry import (
        ControllerEntry,
        EngineEntry,
        controller_entry,
        controller_names,
        engine_entry,
        engine_names,
    )
    from .results import Metrics, TrackingResult, compute_metrics, task_metrics
    from .runs import RunSpec, run, run_many
    from .scenario import ALIASES, Scenario, scenario_of
    from .sim import (
        BatchPlant,
        CallableReference,
        MinimumJerkReference,
        Plant,
        PlantRows,
        Reference,
        SampledReference,
        SineDisturbance,
        SineReference,
        TaskPath,
        TaskReference,
        UncertainPlant,
        default_reference,
        frame_position,
        read_task_path,
        reference_universes,
        simulate,
        task_reference,
    )
    from .sim.actuation import Actuation
    from .sim.mujoco_plant import MujocoPlant
    from .sim.sensing import Sensing
    from .sim.timing import Timing
    from .sim.uncertainty import Friction, Uncertainty
    from .study import Study, sweep
    from .theorem import Certificate, ErrorBound, certify
    from .tracking import track
    from .tuning import Tuning, tune
    from .tuning.search import Search
    from .views.meshcat import animate

#: Public name -> the module that defines it (imported on first access).
_WHERE = {
    **dict.fromkeys(
        ("AFBDSC", "BAFC", "CONTROLLERS", "AfbdscGains", "AfbdscSettings", "ComputedTorque",
         "Controller", "PDGravity", "ReferenceSample", "make_controller"),
        ".control",
    ),
    **dict.fromkeys(("FuzzyNetwork", "Universe"), ".fuzzy"),
    **dict.fromkeys(
        ("NominalModel", "Payload", "PrintedTwoLink", "Robot", "RobotInfo", "ScaledModel",
         "builtin_urdf_path", "load_chain", "load_robot", "nlink_chain_urdf", "list_robots"),
        ".model",
    ),
    **dict.fromkeys(
        ("ControllerEntry", "EngineEntry", "controller_entry", "controller_names",
         "engine_entry", "engine_names"),
        ".registry",  # the standard library only: names without numpy
    ),
    **dict.fromkeys(("Metrics", "TrackingResult", "compute_metrics", "task_metrics"), ".results"),
    **dict.fromkeys(("RunSpec", "run", "run_many"), ".runs"),
    **dict.fromkeys(("ALIASES", "Scenario", "scenario_of"), ".scenario"),
    "Search": ".tuning.search",
    **dict.fromkeys(
        ("CallableReference", "MinimumJerkReference", "Plant", "Reference", "SampledReference",
         "SineDisturbance", "SineReference", "UncertainPlant", "default_reference",
         "reference_universes", "simulate"),
        ".sim",
    ),
    "MujocoPlant": ".sim.mujoco_plant",  # imports mujoco: the mujoco extra
    "Friction": ".sim.uncertainty",
    **dict.fromkeys(("Study", "sweep"), ".study"),  # tables: the sweep extra
    "Uncertainty": ".sim.uncertainty",
    "Timing": ".sim.timing",
    "Sensing": ".sim.sensing",
    "Actuation": ".sim.actuation",
    "ControllerSpec": ".control.spec",
    **dict.fromkeys(("BatchPlant", "PlantRows"), ".sim"),
    **dict.fromkeys(
        ("TaskPath", "TaskReference", "frame_position", "read_task_path", "task_reference"),
        ".sim",  # task space: a path of a frame as a joint reference
    ),
    "track": ".tracking",
    **dict.fromkeys(("Tuning", "tune"), ".tuning"),  # Optuna on first tune: the tune extra
    "animate": ".views.meshcat",
    **dict.fromkeys(("Certificate", "ErrorBound", "certify"), ".theorem"),  # Theorem 1, checked
}  # fmt: skip

__all__ = [
    "ALIASES",
    "AFBDSC",
    "AfbdscError",
    "AfbdscGains",
    "AfbdscSettings",
    "Actuation",
    "AfbdscWarning",
    "BAFC",
    "BatchPlant",
    "CONTROLLERS",
    "CallableReference",
    "Certificate",
    "ComputedTorque",
    "Controller",
    "ControllerEntry",
    "ControllerSpec",
    "DivergenceError",
    "EngineEntry",
    "ErrorBound",
    "Friction",
    "FuzzyNetwork",
    "InvalidInputError",
    "MetricKeyError",
    "Metrics",
    "MimicJointWarning",
    "MinimumJerkReference",
    "MissingExtraError",
    "MujocoPlant",
    "NominalModel",
    "PDGravity",
    "PathInfeasibleError",
    "Payload",
    "Plant",
    "PlantRows",
    "PrintedTwoLink",
    "Reference",
    "ReferenceAccelerationWarning",
    "ReferenceLimitWarning",
    "ReferenceSample",
    "Robot",
    "RobotInfo",
    "RobotLoadError",
    "RunSpec",
    "Scenario",
    "Search",
    "SampledReference",
    "Sensing",
    "ScaledModel",
    "ShortRunWarning",
    "SineDisturbance",
    "SineReference",
    "StoreWarning",
    "Study",
    "TaskPath",
    "TaskReference",
    "Timing",
    "TorqueLimitWarning",
    "TrackingResult",
    "Tuning",
    "UncertainPlant",
    "Uncertainty",
    "Universe",
    "__version__",
    "animate",
    "builtin_urdf_path",
    "certify",
    "compute_metrics",
    "controller_entry",
    "controller_names",
    "default_reference",
    "engine_entry",
    "engine_names",
    "frame_position",
    "list_robots",
    "load_chain",
    "load_robot",
    "make_controller",
    "nlink_chain_urdf",
    "read_task_path",
    "reference_universes",
    "run",
    "scenario_of",
    "run_many",
    "simulate",
    "sweep",
    "task_metrics",
    "task_reference",
    "track",
    "tune",
]


#: The layers, importable as attributes (``afbdsc_nlink.paper.reproduce``).
_SUBPACKAGES = frozenset(
    (
        "registry",
        "model",
        "fuzzy",
        "control",
        "results",
        "sim",
        "runs",
        "tracking",
        "study",
        "tuning",
        "views",
        "theorem",
        "paper",
        "cli",
    )
)


def __getattr__(name: str) -> Any:
    """Import a public name's module on first use (PEP 562)."""
    if name in _SUBPACKAGES:
        return importlib.import_module(f".{name}", __name__)
    where = _WHERE.get(name)
    if where is None:
        raise AttributeError(f"module 'afbdsc_nlink' has no attribute {name!r}")
    value = getattr(importlib.import_module(where, __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
