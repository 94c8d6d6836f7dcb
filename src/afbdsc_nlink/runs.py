"""Runs as data: a frozen :class:`RunSpec`, ``run(spec)``, and ``run_many`` on any executor.

A spec holds everything a closed-loop run is made of (the robot or its source, the reference,
the controller and its parameters, the model error, the disturbance, the periods, the horizon,
the initial state) and pickles, so that it crosses to a worker process or a Dask cluster
unchanged; ``run(spec)`` there gives the same numbers as here (a run is deterministic).
:func:`~afbdsc_nlink.tracking.track` is ``run(RunSpec(...))``.
"""

from __future__ import annotations

import concurrent.futures as cf
import math
import os
import warnings
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any, Literal

import numpy as np

from ._describe import describe
from ._validate import choice, integer, is_dask_client, number
from .control import CONTROLLERS, AfbdscGains, AfbdscSettings, Controller, make_controller
from .control.base import torque_limit_of
from .control.spec import ControllerSpec, as_spec
from .errors import (
    DivergenceError,
    InvalidInputError,
    ReferenceLimitWarning,
    TorqueLimitWarning,
)
from .model import NominalModel, load_robot
from .model.provenance import joint_types_of, robot_source_of
from .model.reload import robot_identity
from .registry import engine_entry, engine_names
from .results import TrackingResult
from .results.metrics import effort_ratios
from .sim import (
    Plant,
    PlantRows,
    Reference,
    as_reference,
    simulate,
)
from .sim.batch_plant import BatchPlant
from .sim.plant import UncertainPlant, check_plant, engine_plants
from .sim.reference_input import checked_samples, default_reference
from .sim.timing import Timing
from .sim.uncertainty import (
    DisturbanceSpec,
    Friction,
    ModelError,
    Uncertainty,
)

__all__ = [
    "ENGINES",
    "ReferenceLimitWarning",
    "RunSpec",
    "run",
    "run_many",
    "torque_limit_of",
]

#: The physics engines a run can build its plant with.
ENGINES = engine_names()

#: Samples of the reference checked against the joint limits before a run.
_LIMIT_CHECK_SAMPLES = 501


@dataclass(frozen=True, eq=False)
class RunSpec:
    """Everything one closed-loop run is made of; ``run(spec)`` simulates it.

    Parameters
    ----------
    robot : str, path or NominalModel
        What :func:`~afbdsc_nlink.model.load_robot` accepts (``"two_link"``, ``"ur5"``, a
        URDF path), or a model object (a :class:`~afbdsc_nlink.model.Robot` pickles).
    reference : Reference, callable, (t, q) samples, constant (n,) or None
        ``q_d``; None: :func:`~afbdsc_nlink.sim.reference_input.default_reference` of the robot. A
        plain function pickles only with cloudpickle (Dask uses it); a ``Reference`` object
        pickles anywhere.
    duration : float
        Horizon [s]; a whole number of control periods.
    controller : str, ControllerSpec or Controller
        A name of :data:`~afbdsc_nlink.control.CONTROLLERS`, a
        :class:`~afbdsc_nlink.control.spec.ControllerSpec` (the name with its gains, settings
        and options), or a controller object.
    gains, settings : AfbdscGains, AfbdscSettings, optional
        Shorthands of a name's spec: for ``afbdsc`` and ``bafc``.
    controller_options : mapping
        Shorthand of a name's spec: the other controllers' options (``kp``, ``kd``).
    model_error : float, (δM, δh) or NominalModel, optional
        ``ΔM = δM M0``, ``Δh = δh h0``, or the true model.
    disturbance : float or callable, optional
        ``d(t)``; a number is the amplitude of the paper's ``sin 2t`` on every joint.
    disturbance_level : {"acceleration", "torque"}
    uncertainty : Uncertainty, optional
        The plant in the fields a study samples, each a constant
        (``Uncertainty(inertia_scale=1.3, payload=2.0, disturbance=0.5, ...)``): the same plant
        as a row of ``sweep`` with those fields, to the last bit. ``model_error``,
        ``disturbance`` and ``friction`` are shorthands beside it (one of each kind).
    friction : Friction or (viscous, coulomb), optional
        Joint friction of the plant, ``−b q̇ − f_c sgn(q̇)`` [N·m·s/rad, N·m]; the nominal
        model lacks it.
    plant : Plant, optional
        A plant to drive instead of building one from ``model_error`` and ``disturbance``.
    engine : {"pinocchio", "mujoco"}
        The physics engine of the plant built from ``model_error`` and ``disturbance``:
        ``pinocchio`` (:class:`~afbdsc_nlink.sim.UncertainPlant`, our RK4) or ``mujoco``
        (:class:`~afbdsc_nlink.sim.mujoco_plant.MujocoPlant`, the ``mujoco`` extra: MuJoCo's
        RK4 on a model compiled from the same URDF; needs a Robot, and ``δM = δh``).
    timing : Timing, optional
        The control period, plant step, metrics window and log
        (:class:`~afbdsc_nlink.sim.timing.Timing`); ``dt``, ``plant_dt``, ``t_settle`` and
        ``log_every`` are its shorthands.
    dt, plant_dt : float
        Control period and plant step [s] (default ``dt = 1 ms``, ``plant_dt = dt``).
    q0, dq0 : (n,), optional
        Initial state (default on the reference).
    torque_limit : (n,), "urdf" or None
    log_every : int
    t_settle : float
        Start of the metrics window [s].
    seed : int or None
        For the randomised parts of a study (which plant a sweep samples); a run itself is
        deterministic. Stored in ``result.info``.
    label : str
        A name for the run (stored in ``result.info``).
    info : mapping
        Extra JSON-able entries for ``result.info``.
    """

    robot: str | os.PathLike[str] | NominalModel
    reference: Any = None
    duration: float = 10.0
    controller: str | ControllerSpec | Controller = "afbdsc"
    gains: AfbdscGains | None = None
    settings: AfbdscSettings | None = None
    controller_options: Mapping[str, Any] = field(default_factory=dict)
    model_error: ModelError = None
    disturbance: DisturbanceSpec = None
    disturbance_level: Literal["acceleration", "torque"] = "acceleration"
    friction: Friction | tuple[float, float] | None = None
    plant: Plant | None = None
    uncertainty: Uncertainty | None = None
    dt: float | None = None
    plant_dt: float | None = None
    q0: Sequence[float] | np.ndarray | None = None
    dq0: Sequence[float] | np.ndarray | None = None
    torque_limit: Sequence[float] | np.ndarray | Literal["urdf"] | None = None
    log_every: int = 1
    t_settle: float = 1.0
    seed: int | None = None
    label: str = ""
    info: Mapping[str, Any] = field(default_factory=dict)
    engine: Literal["pinocchio", "mujoco"] = "pinocchio"
    timing: Timing | None = None

    def __post_init__(self) -> None:
        for name in ("controller_options", "info"):  # None: none
            value = getattr(self, name)
            if not isinstance(value, Mapping | None):
                raise InvalidInputError(f"{name} must be a mapping, got {type(value).__name__}")
            object.__setattr__(self, name, {} if value is None else value)
        number("duration", self.duration, minimum=0.0, unit="s")
        if self.timing is not None:
            if not isinstance(self.timing, Timing):
                raise InvalidInputError(
                    f"timing must be a Timing(...), got {type(self.timing).__name__}"
                )
            if (
                self.dt is not None
                or self.plant_dt is not None
                or self.log_every != 1
                or self.t_settle != 1.0
            ):
                raise InvalidInputError(
                    "Give either timing= or its shorthands dt, plant_dt, t_settle, log_every, "
                    "not both"
                )
            timing = self.timing
            object.__setattr__(self, "dt", timing.dt)
            object.__setattr__(self, "plant_dt", timing.plant_dt)
            object.__setattr__(self, "t_settle", timing.t_settle)
            object.__setattr__(
                self, "log_every", 1 if timing.log_every is None else timing.log_every
            )
        if isinstance(self.controller, ControllerSpec):
            spec = as_spec(self.controller, self.gains, self.settings, self.controller_options)
            object.__setattr__(self, "controller", spec.name)
            object.__setattr__(self, "gains", spec.gains)
            object.__setattr__(self, "settings", spec.settings)
            object.__setattr__(self, "controller_options", spec.options)
        if self.dt is not None:
            number("control period dt", self.dt, minimum=0.0, unit="s")
        integer("log_every", self.log_every, minimum=1)
        number("t_settle", self.t_settle, minimum=0.0, strict=False, unit="s")
        choice("disturbance_level", self.disturbance_level, ("acceleration", "torque"))
        choice("engine", self.engine, ENGINES)
        if self.seed is not None:
            integer("seed", self.seed)
        if not isinstance(self.controller, str | Controller):
            raise InvalidInputError(
                f"controller must be a name {list(CONTROLLERS)}, a ControllerSpec or a "
                "Controller, got "
                f"{type(self.controller).__name__}"
            )
        if isinstance(self.controller, str) and self.controller not in CONTROLLERS:
            raise InvalidInputError(
                f"Unknown controller {self.controller!r}; choose one of {list(CONTROLLERS)}"
            )
        if self.uncertainty is not None:
            if not isinstance(self.uncertainty, Uncertainty):
                raise InvalidInputError(
                    "uncertainty must be an Uncertainty(...) of constants, got "
                    f"{type(self.uncertainty).__name__}"
                )
            self.uncertainty.draw()  # constants only: one plant
        if self.plant is not None and (
            self.model_error is not None
            or self.disturbance is not None
            or self.friction is not None
            or self.uncertainty is not None
        ):
            raise InvalidInputError(
                "Give either plant= or model_error/disturbance/friction/uncertainty (which "
                "build the plant), not both"
            )
        if self.friction is not None and not engine_entry(self.engine).friction:
            raise InvalidInputError(
                "friction is modelled by the pinocchio engine's plant only; use "
                "engine='pinocchio' (MuJoCo's own dof_damping/frictionloss are not mapped)"
            )
        if self.plant is not None and self.engine != "pinocchio":
            raise InvalidInputError(
                f"Give either plant= or engine={self.engine!r} (which builds the plant), not both"
            )
        object.__setattr__(self, "controller_options", dict(self.controller_options))
        object.__setattr__(self, "info", dict(self.info))

    def replace(self, **changes: Any) -> RunSpec:
        """A copy with some fields changed."""
        return replace(self, **changes)


def _check_reference(model: NominalModel, ref: Reference, duration: float) -> None:
    """Refuse a reference that is not finite; warn where it leaves the joint limits."""
    times = np.linspace(0.0, duration, _LIMIT_CHECK_SAMPLES)
    names = model.joint_names
    q, _, _ = checked_samples(ref, times, model.n, names)
    lower, upper = np.asarray(model.lower, float), np.asarray(model.upper, float)
    limited = upper > lower  # a <limit> without lower/upper reads 0..0: no position limit
    outside = limited & ((q < lower) | (q > upper))
    if outside.any():
        k, i = (int(v) for v in np.argwhere(outside)[0])
        warnings.warn(
            f"The reference leaves the limits of joint {names[i]!r} at t = {times[k]:.3f} s: "
            f"q_d = {q[k, i]:.4f} outside [{lower[i]:.4f}, {upper[i]:.4f}]",
            ReferenceLimitWarning,
            stacklevel=4,
        )


def run(spec: RunSpec, *, progress: Callable[[float], None] | None = None) -> TrackingResult:
    """Simulate one :class:`RunSpec`; the result's ``info`` records what it was.

    Raises
    ------
    DivergenceError
        With the partial result (``exc.result``).
    """
    if not isinstance(spec, RunSpec):
        raise InvalidInputError(f"run needs a RunSpec, got {type(spec).__name__}")
    model = spec.robot if isinstance(spec.robot, NominalModel) else load_robot(spec.robot)
    n = model.n
    duration = float(spec.duration)
    ref = default_reference(model) if spec.reference is None else as_reference(spec.reference, n)
    _check_reference(model, ref, duration)
    ctrl_spec = spec.controller
    if isinstance(ctrl_spec, Controller):
        ctrl = ctrl_spec
        if spec.gains is not None or spec.settings is not None or spec.controller_options:
            raise InvalidInputError(
                "Pass gains, settings and options to the controller object itself"
            )
        if spec.dt is not None and not math.isclose(ctrl.dt, spec.dt):
            raise InvalidInputError(f"controller.dt = {ctrl.dt} s differs from dt = {spec.dt} s")
        if ctrl.n != n:
            raise InvalidInputError(f"The controller has n = {ctrl.n} joints, the robot has {n}")
    else:  # the controller knows the run's actuators: its torque stays within them
        ctrl = make_controller(
            str(ctrl_spec), model, gains=spec.gains, settings=spec.settings,
            dt=1e-3 if spec.dt is None else spec.dt, torque_limit=spec.torque_limit,
            **spec.controller_options,
        )  # fmt: skip
    periods = duration / ctrl.dt
    # 1e-6 of a period per period: far below any horizon a user means (0.6 s at dt = 1 s is
    # 0.6 periods), above float32 rounding of the duration (np.float32(0.05) is 0.05 + 7e-10).
    if abs(periods - round(periods)) > 1e-6 * max(1.0, periods):
        raise InvalidInputError(
            f"duration {duration} s is not a whole number of control periods dt = {ctrl.dt} s "
            f"({periods:.6g} periods)"
        )
    plant: Any = spec.plant
    draw = None if spec.uncertainty is None else spec.uncertainty.draw()
    if plant is None:  # the engine's plant of this run (its registry entry's factory)
        plant = engine_plants(spec.engine)(
            model, None if draw is None else [draw], model_error=spec.model_error,
            disturbance=spec.disturbance, disturbance_level=spec.disturbance_level,
            friction=spec.friction,
        )  # fmt: skip
        if isinstance(plant, PlantRows) and len(plant.plants) == 1:
            plant = plant.plants[0]  # one plant of another engine: simulated as it is
    else:
        check_plant(plant)  # by behaviour: instance attributes count as well as properties
    limit = torque_limit_of(model, spec.torque_limit)
    if limit is None:  # a controller object that knows its actuators: the run counts them
        limit = getattr(ctrl, "torque_limit", None)
    info: dict[str, Any] = {
        "robot": model.name,
        "robot_source": robot_source_of(model),  # how to load it again (None: by hand)
        **robot_identity(model),  # its dynamics: load_robot() refuses another arm
        "joint_names": list(model.joint_names),
        "joint_types": joint_types_of(model),
        "n": n,
        "reference": describe(ref),
        "model_error": describe(spec.model_error),
        "disturbance": describe(getattr(plant, "disturbance", spec.disturbance)),
        "disturbance_level": spec.disturbance_level,
        "disturbance_sine": _disturbance_sine(plant),  # as numbers, for certify's eq. 6
        "friction": describe(spec.friction),
        "uncertainty": None if spec.uncertainty is None else spec.uncertainty.describe(),
        "engine": spec.engine if spec.plant is None else f"plant: {type(plant).__name__}",
    }
    info.update({k: describe(v) for k, v in ctrl.describe().items() if k != "controller"})
    if spec.seed is not None:
        info["seed"] = spec.seed
    if spec.label:
        info["label"] = spec.label
    info.update(describe(dict(spec.info)))
    q0 = spec.q0
    if draw is not None and draw.q0_error != 0.0:
        if q0 is not None:
            raise InvalidInputError("Give either q0 or the uncertainty's q0_error, not both")
        q0 = np.asarray(ref(0.0).q, dtype=float) + draw.q0_error
    result = simulate(
        plant, ctrl, ref, duration, q0=q0, dq0=spec.dq0, plant_dt=spec.plant_dt,
        torque_limit=limit, log_every=spec.log_every, progress=progress, info=info,
        t_settle=spec.t_settle,
    )  # fmt: skip
    if limit is None:
        _warn_over_effort(model, result, ctrl.name)
    return result


def _disturbance_sine(plant: Any) -> dict[str, Any] | None:
    """Our plant's disturbance as numbers (:meth:`BatchPlant.disturbance_sine`), else None."""
    rows = plant.rows if type(plant) is UncertainPlant else plant
    if isinstance(rows, BatchPlant) and rows.size == 1:
        return rows.disturbance_sine()
    return None


def _warn_over_effort(model: NominalModel, result: TrackingResult, controller: str) -> None:
    """Warn once if the run asked more torque than the model's effort limits (not applied)."""
    metrics = result.run_metrics if result.run_metrics is not None else {}
    if "max_abs_tau" not in metrics:
        return
    peak = np.asarray(metrics["max_abs_tau"], dtype=float)  # every sample, no window needed
    ratio = effort_ratios(model.effort_limit, peak)
    over = np.nan_to_num(ratio) > 1.0
    if over.any():
        i = int(np.nanargmax(ratio))
        effort = np.asarray(model.effort_limit, dtype=float)
        warnings.warn(
            f"{controller} asked {peak[i]:.4g} N·m of joint {model.joint_names[i]!r}, above its "
            f"effort limit {effort[i]:.4g} N·m (not applied; torque_limit='urdf' saturates at "
            f"the limits){f', and {int(over.sum()) - 1} more joint(s)' if over.sum() > 1 else ''}",
            TorqueLimitWarning,
            stacklevel=4,
        )


def _run_keep_partial(spec: RunSpec) -> TrackingResult:
    try:
        return run(spec)
    except DivergenceError as exc:
        result = exc.result
        result.info["diverged_at"] = exc.time
        return result


def run_many(
    specs: Iterable[RunSpec],
    executor: Any = None,
    *,
    on_divergence: Literal["partial", "raise"] = "partial",
    progress: Callable[[float], None] | None = None,
) -> list[TrackingResult]:
    """Run every spec, here or on an executor; the results in the order of ``specs``.

    Parameters
    ----------
    specs : iterable of RunSpec
    executor : concurrent.futures.Executor or dask.distributed.Client, optional
        Where to run them (a ``ProcessPoolExecutor``, a Dask ``Client`` or its
        ``get_executor()``, …); None runs them one after the other here. Every run is
        deterministic and independent, so the results are the same bits either way.
    on_divergence : {"partial", "raise"}
        ``partial``: a diverging run gives its partial result with ``info["diverged_at"]``
        [s]; ``raise``: its :class:`~afbdsc_nlink.errors.DivergenceError` propagates.
    progress : callable(fraction), optional
        Called as runs finish.
    """
    items = list(specs)
    for i, spec in enumerate(items):
        if not isinstance(spec, RunSpec):
            raise InvalidInputError(f"specs[{i}] must be a RunSpec, got {type(spec).__name__}")
    choice("on_divergence", on_divergence, ("partial", "raise"))
    if is_dask_client(executor):
        executor = executor.get_executor()
    if executor is not None and not isinstance(executor, cf.Executor):
        raise InvalidInputError(
            "executor must be None, a concurrent.futures.Executor or a dask.distributed "
            f"Client, got {type(executor).__name__}"
        )
    if progress is not None and not callable(progress):
        raise InvalidInputError(f"progress must be a callable(fraction) or None, got {progress!r}")
    fn = _run_keep_partial if on_divergence == "partial" else run
    total = len(items)
    results: list[TrackingResult | None] = [None] * total
    if executor is None:
        for i, spec in enumerate(items):
            results[i] = fn(spec)
            if progress is not None:
                progress((i + 1) / total)
    else:
        futures = {executor.submit(fn, spec): i for i, spec in enumerate(items)}
        done = 0
        try:
            for future in cf.as_completed(futures):
                results[futures[future]] = future.result()
                done += 1
                if progress is not None:
                    progress(done / total)
        finally:
            for future in futures:
                future.cancel()
    return [r for r in results if r is not None]
