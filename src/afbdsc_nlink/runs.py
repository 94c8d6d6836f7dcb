"""One run of a :class:`~afbdsc_nlink.scenario.Scenario`: ``run``, and ``run_many`` on any executor.

A scenario holds everything a closed-loop run is made of and pickles, so that it crosses to a
worker process or a Dask cluster unchanged; ``run(scenario)`` there gives the same numbers as
here (a run is deterministic). :func:`~afbdsc_nlink.tracking.track` is ``run`` of the
scenario its call describes; ``RunSpec(...)`` is the flat form of one.
"""

from __future__ import annotations

import concurrent.futures as cf
import dataclasses
import math
import os
import warnings
from collections.abc import Callable, Iterable
from typing import Any, Literal

import numpy as np

from ._describe import describe
from ._memory import check_log_memory
from ._validate import choice, is_dask_client
from .control import Controller
from .control.base import torque_limit_of
from .errors import (
    DivergenceError,
    InvalidInputError,
    ReferenceLimitWarning,
    TorqueLimitWarning,
)
from .model import NominalModel, load_robot
from .model.provenance import joint_types_of, robot_source_of
from .model.reload import robot_identity
from .registry import engine_names
from .results import TrackingResult
from .results.metrics import effort_ratios
from .scenario import Scenario, scenario_of
from .scenario_checks import check_progress, whole_periods
from .sim import PlantRows, Reference, as_reference, simulate
from .sim.batch_plant import BatchPlant
from .sim.plant import UncertainPlant, engine_plants
from .sim.plant_spec import start_offsets
from .sim.reference_input import checked_samples, default_reference
from .sim.signal_rows import signal_rows
from .sim.timing import Timing
from .sim.uncertainty import PlantDraw, Uncertainty

__all__ = [
    "ENGINES",
    "ReferenceLimitWarning",
    "RunSpec",
    "Scenario",
    "run",
    "run_many",
    "torque_limit_of",
]

#: The physics engines a run can build its plant with.
ENGINES = engine_names()

#: Samples of the reference checked against the joint limits before a run.
_LIMIT_CHECK_SAMPLES = 501


class RunSpec(Scenario):
    """One run's :class:`~afbdsc_nlink.scenario.Scenario`, made from the flat form.

    ``RunSpec(robot, reference, duration, model_error=0.2, dt=2e-3)`` is the scenario of
    ``scenario_of(robot, reference, duration, ...)`` (the fields and the shorthands of
    :data:`~afbdsc_nlink.scenario.ALIASES`, as ``track`` takes them); kept for its callers.
    It pickles, and ``replace``s, as the plain ``Scenario`` it is.
    """

    def __new__(
        cls,
        robot: str | os.PathLike[str] | NominalModel,
        reference: Any = None,
        duration: float = 10.0,
        **shorthands: Any,
    ) -> RunSpec:
        """Build the scenario through the alias table, then hold its fields (checked again)."""
        sc = scenario_of(robot, reference, duration, **shorthands)
        self = object.__new__(cls)
        Scenario.__init__(self, **_fields_of(sc))
        return self

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        """Made whole by ``__new__``."""

    def __reduce__(self) -> Any:
        return (_scenario, (_fields_of(self),))


def _fields_of(sc: Scenario) -> dict[str, Any]:
    return {f.name: getattr(sc, f.name) for f in dataclasses.fields(Scenario)}


def _scenario(values: dict[str, Any]) -> Scenario:
    return Scenario(**values)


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


def run(spec: Scenario, *, progress: Callable[[int, int], None] | None = None) -> TrackingResult:
    """Simulate the one run of a :class:`~afbdsc_nlink.scenario.Scenario`.

    The result's ``info`` records what it was; ``progress(done, total)`` is called as the
    control periods are done.

    Raises
    ------
    InvalidInputError
        For what only the robot can check (the reference, the initial state, the gains on
        this robot, the torque limit's size), ``.field`` naming it.
    DivergenceError
        With the partial result (``exc.result``).
    """
    if not isinstance(spec, Scenario):
        raise InvalidInputError(f"run needs a Scenario, got {type(spec).__name__}")
    check_progress(progress, bar=False)
    model = spec.robot if isinstance(spec.robot, NominalModel) else load_robot(spec.robot)
    n = model.n
    duration = float(spec.duration)
    timing = spec.timing
    ref = default_reference(model) if spec.reference is None else as_reference(spec.reference, n)
    _check_reference(model, ref, duration)
    if isinstance(spec.controller, Controller):
        ctrl = spec.controller
        if not math.isclose(ctrl.dt, timing.dt) and timing.dt != Timing().dt:
            raise InvalidInputError(
                f"controller.dt = {ctrl.dt} s differs from dt = {timing.dt} s",
                field="timing.dt", value=timing.dt,
            )  # fmt: skip
        if ctrl.n != n:
            raise InvalidInputError(
                f"The controller has n = {ctrl.n} joints, the robot has {n}", field="controller"
            )
    else:  # the controller knows the run's actuators: its torque stays within them
        specs = spec.specs
        if len(specs) != 1:
            raise InvalidInputError(
                f"track runs one controller, got {[s.key for s in specs]} (sweep runs several)",
                field="controller", value=specs,
            )  # fmt: skip
        ctrl = specs[0].build(model, timing.dt, spec.torque_limit)
    steps = whole_periods(duration, ctrl.dt)
    report = None if progress is None else _periods_done(progress, steps)
    plant: Any = spec.plant
    draw = None if spec.uncertainty is None else _one_draw(spec.uncertainty)
    if plant is None:  # the engine's plant of this run (its registry entry's factory)
        plant = engine_plants(spec.engine)(
            model, None if draw is None else [draw], model_error=spec.model_error,
            disturbance=spec.disturbance, disturbance_level=spec.disturbance_level,
            friction=spec.friction,
        )  # fmt: skip
        if isinstance(plant, PlantRows) and len(plant.plants) == 1:
            plant = plant.plants[0]  # one plant of another engine: simulated as it is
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
    if spec.label:
        info["label"] = spec.label
    info.update(describe(dict(spec.info)))
    q0 = spec.q0
    if draw is not None and draw.q0_error != 0.0:  # as a study's row: q_d(0) + q0_error
        q_d0 = np.asarray(ref(0.0).q, dtype=float)
        q0 = q_d0 + start_offsets(q_d0, [draw], spec.q0)[0]
    # The signals' seeds as given (a study's row r is this with sensing.for_run(r)), plus the
    # draw's noise and delays.
    sensed, actuated = signal_rows(
        spec.sensing, spec.actuation, [None], [draw or PlantDraw()], horizon=steps
    )
    log_every = 1 if timing.log_every is None else timing.log_every
    check_log_memory(steps, log_every, n, limited=limit is not None)  # before numpy allocates
    result = simulate(
        plant, ctrl, ref, duration, q0=q0, dq0=spec.dq0, plant_dt=timing.plant_dt,
        torque_limit=limit, log_every=log_every,
        progress=report, info=info, t_settle=timing.t_settle,
        sensing=None if sensed is None else sensed[0],
        actuation=None if actuated is None else actuated[0],
        torque_rate_limit=spec.torque_rate_limit, error_bound=spec.error_bound,
        torque_bound=spec.torque_bound,
    )  # fmt: skip
    if limit is None:
        _warn_over_effort(model, result, ctrl.name)
    return result


def _periods_done(progress: Callable[[int, int], None], steps: int) -> Callable[[float], None]:
    """The loop's ``f(fraction)`` as the verbs' ``progress(done, total)`` of control periods."""

    def report(fraction: float) -> None:
        progress(round(fraction * steps), steps)

    return report


def _one_draw(uncertainty: Uncertainty) -> PlantDraw:
    """The one plant of an uncertainty of constants (a range: refused, naming the field)."""
    try:
        return uncertainty.draw()
    except InvalidInputError as exc:
        raise exc.within("uncertainty") from None


def _disturbance_sine(plant: Any) -> dict[str, Any] | None:
    """Our plant's disturbance as numbers (:meth:`BatchPlant.disturbance_sine`), else None."""
    rows = plant.rows if type(plant) is UncertainPlant else plant
    if isinstance(rows, BatchPlant) and rows.size == 1:
        return rows.disturbance_sine()
    return None


def _warn_over_effort(model: NominalModel, result: TrackingResult, controller: str) -> None:
    """Warn once if the run asked more torque than the model's effort limits (not applied).

    The one effort warning of a run: the command line shows it as it is (its wording turns
    ``torque_limit='urdf'`` into ``--torque-limit urdf``).
    """
    metrics = result.run_metrics if result.run_metrics is not None else {}
    if "max_abs_tau" not in metrics:
        return
    peak = np.asarray(metrics["max_abs_tau"], dtype=float)  # every sample, no window needed
    ratio = effort_ratios(model.effort_limit, peak)
    over = np.nan_to_num(ratio) > 1.0
    if over.any():
        i = int(np.nanargmax(ratio))
        effort = np.asarray(model.effort_limit, dtype=float)
        unit = "N" if (joint_types_of(model) or [""] * model.n)[i] == "prismatic" else "N·m"
        warnings.warn(
            f"{controller} asked {peak[i]:.4g} {unit} of joint {model.joint_names[i]!r}, above "
            f"its effort limit {effort[i]:.4g} {unit} (not applied; torque_limit='urdf' "
            "saturates at the limits)"
            f"{f', and {int(over.sum()) - 1} more joint(s)' if over.sum() > 1 else ''}",
            TorqueLimitWarning,
            stacklevel=4,
        )


def _run_keep_partial(spec: Scenario) -> TrackingResult:
    try:
        return run(spec)
    except DivergenceError as exc:
        result = exc.result
        result.info["diverged_at"] = exc.time
        return result


def run_many(
    specs: Iterable[Scenario],
    executor: Any = None,
    *,
    on_divergence: Literal["partial", "raise"] = "partial",
    progress: Callable[[float], None] | None = None,
) -> list[TrackingResult]:
    """Run every spec, here or on an executor; the results in the order of ``specs``.

    Parameters
    ----------
    specs : iterable of Scenario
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
        if not isinstance(spec, Scenario):
            raise InvalidInputError(f"specs[{i}] must be a Scenario, got {type(spec).__name__}")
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
