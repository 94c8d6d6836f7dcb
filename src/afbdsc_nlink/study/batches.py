"""One batch of a study as data: :class:`BatchTask`, and :func:`run_batch` that a worker calls.

A task is everything a worker needs (the robot or its name, the reference, one controller and
its parameters, the plants of some runs) and pickles; ``run_batch(task)`` returns plain numpy
columns, one row per run, so a worker needs neither pandas nor the parent's state. A batch's
numbers depend only on the task, not on where it runs: the same bits on this machine, in a
process pool or on a Dask worker.

A task's sensing and actuation are the study's :class:`~afbdsc_nlink.sim.sensing.Sensing`
and :class:`~afbdsc_nlink.sim.actuation.Actuation`; each run gets its own seed and its draw's
signal fields (:func:`signal_rows`), and a row is ``simulate`` of its plant with its row's
settings, to the last bit, noise and all.

A study whose reference is a :class:`~afbdsc_nlink.sim.task_reference.TaskReference` gets the
task-space metrics (:data:`~afbdsc_nlink.results.task_metrics.TASK_METRICS`) as columns too,
accumulated in the loop at every sample (no log is kept for them): a row's are
``task_metrics`` of its run's ``track`` result, to the last bit.
"""

from __future__ import annotations

import functools
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..control import Controller
from ..control.batch import batched
from ..control.spec import ControllerSpec
from ..errors import InvalidInputError
from ..model import NominalModel, Robot, load_robot
from ..model.batch import BatchDynamics
from ..results.metrics import effort_ratios, metric_names
from ..results.task_metrics import TASK_METRICS, TaskMetricsStream
from ..sim import BatchPlant, closed_loop
from ..sim.actuation import Actuation
from ..sim.feasibility import effort_limits, effort_metrics, required_demands, worst_joint
from ..sim.loop import DIVERGENCE_BOUND, LoopResult
from ..sim.plant import engine_plants
from ..sim.plant_spec import start_offsets
from ..sim.reference import Reference
from ..sim.sensing import Sensing
from ..sim.signal_rows import signal_rows
from ..sim.simulate import rate_limit_of
from ..sim.task_reference import TaskReference
from ..sim.uncertainty import DRAW_FIELDS, PlantDraw

__all__ = [
    "RATE_COLUMNS",
    "BatchTask",
    "run_batch",
    "signal_rows",
    "simulate_draws",
    "task_columns",
]

#: The torque-rate columns of every study's table (NaN where the robot has no known limit):
#: the worst joint's largest commanded rate [N·m/s], its fraction of sample pairs above the
#: limit, and the plant's required rate along q_d (:mod:`~afbdsc_nlink.sim.feasibility`).
RATE_COLUMNS = ("max_tau_rate", "rate_exceeded_fraction", "required_rate")


def task_columns(reference: Reference) -> tuple[str, ...]:
    """The task-space columns of a study on ``reference``: :data:`TASK_METRICS` or none."""
    return tuple(TASK_METRICS) if isinstance(reference, TaskReference) else ()


@dataclass(frozen=True, eq=False)
class BatchTask:
    """The runs ``runs`` of one controller on their plants ``draws``.

    Attributes
    ----------
    batch : int
        Index of the batch in its study (the store's file name).
    robot : Robot, str or path
        The robot (what ``sweep`` and ``tune`` give: the worker uses exactly it, pickled), or
        a name or URDF path, loaded on the worker (once per process, again if the file
        changed).
    reference : Reference
    controller : ControllerSpec
        The controller and its parameters (a name of the registry with a batched form).
    dt, duration, t_settle : float
    runs : tuple of int
        The study's run numbers of the rows.
    draws : tuple of PlantDraw
    log_every : int or None
    torque_limit : tuple of n floats or None
        Actuator limits [N·m]; the torque is clipped (``saturated_fraction`` is then a column).
    divergence_bound : float
    engine : {"pinocchio", "mujoco"}
        Our batched plant, or one MuJoCo plant per run.
    substeps : int
        Plant steps per control period (``dt / plant_dt``).
    disturbance : callable t -> (n,), optional
        The disturbance's shape, scaled by each run's amplitude (default the paper's sine).
    disturbance_level : {"acceleration", "torque"}
    sensing : Sensing, optional
        The study's (each run's is :func:`signal_rows`'); None: perfect, unless a draw's
        ``q_noise``, ``dq_noise`` or ``sensing_delay`` is not 0.
    actuation : Actuation, optional
        The study's, as ``sensing``; None: perfect, unless a draw's ``actuation_delay``.
    torque_rate_limit : tuple of n floats, optional
        The limit [N·m/s] of ``rate_exceeded_fraction`` and ``required_rate``; default the
        robot's (``Robot.torque_rate_limit``), none if unknown.
    error_bound, torque_bound : float, optional
        A run whose true ``|q − q_d|`` [rad] or commanded ``|τ|`` [N·m] reaches them is
        diverged (:func:`~afbdsc_nlink.sim.loop.closed_loop`).
    """

    batch: int
    robot: str | os.PathLike[str] | Robot
    reference: Reference
    controller: ControllerSpec
    dt: float
    duration: float
    t_settle: float
    runs: tuple[int, ...]
    draws: tuple[PlantDraw, ...]
    log_every: int | None = None
    torque_limit: tuple[float, ...] | None = None
    divergence_bound: float = DIVERGENCE_BOUND
    engine: str = "pinocchio"
    substeps: int = 1
    disturbance: Any = None
    disturbance_level: str = "acceleration"
    extra: Mapping[str, Any] = field(default_factory=dict)
    sensing: Sensing | None = None
    actuation: Actuation | None = None
    torque_rate_limit: tuple[float, ...] | None = None
    error_bound: float | None = None
    torque_bound: float | None = None

    def __post_init__(self) -> None:
        for name, kind in (("sensing", Sensing), ("actuation", Actuation)):
            value = getattr(self, name)
            if value is not None and not isinstance(value, kind):
                raise InvalidInputError(
                    f"BatchTask {name} must be a {kind.__name__}(...) or None, got {value!r}"
                )


@functools.lru_cache(maxsize=8)
def _load(source: str, stamp: tuple[int, int] | None) -> Robot:
    return load_robot(source)


def task_robot(task: BatchTask) -> Robot:
    """The task's robot (a name or path is loaded once per process, again if the file changed)."""
    if isinstance(task.robot, NominalModel):
        if not isinstance(task.robot, Robot):
            raise InvalidInputError(
                f"a sweep needs a Robot (load_robot), got {type(task.robot).__name__}"
            )
        return task.robot
    source = os.fspath(task.robot)
    try:
        info = os.stat(source)
        stamp: tuple[int, int] | None = (info.st_mtime_ns, info.st_size)
    except OSError:
        stamp = None  # a name, not a file
    return _load(source, stamp)


def simulate_draws(
    robot: Robot,
    controller: Controller,
    reference: Reference,
    duration: float,
    draws: Sequence[PlantDraw],
    *,
    engine: str = "pinocchio",
    substeps: int = 1,
    disturbance: Callable[[float], np.ndarray] | None = None,
    disturbance_level: str = "acceleration",
    t_settle: float = 1.0,
    divergence_bound: float = DIVERGENCE_BOUND,
    log_every: int | None = None,
    torque_limit: np.ndarray | None = None,
    sensing: tuple[Sensing, ...] | None = None,
    actuation: tuple[Actuation, ...] | None = None,
    torque_rate_limit: np.ndarray | None = None,
    error_bound: float | None = None,
    torque_bound: float | None = None,
) -> LoopResult:
    """Run ``controller`` (its batched form) on one plant per draw, together.

    Each run is the run ``track(robot, reference, duration, controller=..., uncertainty=...)``
    makes of its draw, to the last bit; the arguments are a study's, checked by ``sweep``.
    The metrics hold, besides the loop's, each plant's ``required_effort`` ``(B,)`` and
    ``required_effort_per_joint`` ``(B, n)`` (:mod:`~afbdsc_nlink.sim.feasibility`, against
    ``torque_limit`` or else the robot's effort limits), computed before the loop, and with
    a torque-rate limit (given, or the robot's) ``required_rate`` alike. ``sensing`` and
    ``actuation`` are one per draw (:func:`signal_rows`). On a
    :class:`~afbdsc_nlink.sim.task_reference.TaskReference` the metrics also hold the
    task-space ones (:data:`TASK_METRICS`, ``(B,)`` each) of the nominal model's frame.
    """
    plants = engine_plants(engine)(
        robot, draws, disturbance=disturbance, disturbance_level=disturbance_level
    )  # one per draw: ours as one BatchPlant, another engine's as PlantRows
    dynamics = (plants.dynamics if isinstance(plants, BatchPlant) else None) or BatchDynamics(robot)
    r0 = reference(0.0)
    q0 = np.asarray(r0.q, dtype=float) + start_offsets(r0.q, draws, bound=divergence_bound)[:, None]
    dq0 = np.repeat(np.asarray(r0.dq, dtype=float)[None], len(draws), axis=0)
    steps = int(round(duration / controller.dt))
    # Each plant's τ* along q_d, before the loop steps (and drops) them; as simulate does.
    rate_limit = rate_limit_of(torque_rate_limit, robot, robot.n)
    effort, rate = required_demands(
        plants, reference, np.arange(steps + 1) * controller.dt,
        effort_limits(torque_limit, robot), rate_limit,
    )  # fmt: skip
    task_stream = None
    if isinstance(reference, TaskReference):
        task_stream = TaskMetricsStream(
            robot, reference, len(draws), steps + 1, controller.dt, t_settle
        )
    result = closed_loop(
        plants, batched(controller, dynamics), reference, steps,
        q0, dq0, substeps=substeps, torque_limit=torque_limit, log_every=log_every,
        divergence_bound=divergence_bound, t_settle=t_settle, sensing=sensing,
        actuation=actuation, torque_rate_limit=rate_limit, error_bound=error_bound,
        torque_bound=torque_bound, task_stream=task_stream,
    )  # fmt: skip
    result.metrics.update(effort_metrics(effort, rate))
    return result


def run_batch(task: BatchTask) -> dict[str, np.ndarray]:
    """Simulate a batch; its table rows as columns of ``(runs,)`` arrays.

    Columns: ``run``, each uncertainty field, each metric as its worst joint's value,
    ``effort_ratio`` (the largest ``max |τ_i| / effort_i``), ``required_effort`` (the
    largest ``max |τ*_i| / limit_i`` of the plant along ``q_d``,
    :mod:`~afbdsc_nlink.sim.feasibility`), ``theta_norm_final``,
    the torque-rate columns :data:`RATE_COLUMNS`, on a task reference the task-space ones
    (:func:`task_columns`), ``diverged``, ``diverged_at_s`` and
    ``wall_time_s`` (the batch's wall time shared
    equally by its runs); with ``log_every``, also ``log_t`` ``(K,)``,
    ``log_q`` and ``log_tau`` ``(runs, K, n)`` (not table columns).
    """
    robot = task_robot(task)
    ctrl = task.controller.build(robot, task.dt, task.torque_limit)
    steps = int(round(task.duration / task.dt))
    sensing, actuation = signal_rows(
        task.sensing, task.actuation, task.runs, task.draws, horizon=steps
    )
    result = simulate_draws(
        robot, ctrl, task.reference, task.duration, task.draws, engine=task.engine,
        substeps=task.substeps, disturbance=task.disturbance,
        disturbance_level=task.disturbance_level, t_settle=task.t_settle,
        divergence_bound=task.divergence_bound, log_every=task.log_every,
        torque_limit=None if task.torque_limit is None else np.asarray(task.torque_limit),
        sensing=sensing, actuation=actuation,
        torque_rate_limit=(
            None if task.torque_rate_limit is None else np.asarray(task.torque_rate_limit)
        ),
        error_bound=task.error_bound, torque_bound=task.torque_bound,
    )  # fmt: skip
    count = len(task.runs)
    columns: dict[str, np.ndarray] = {"run": np.asarray(task.runs, dtype=np.int64)}
    for name, *_ in DRAW_FIELDS:
        columns[name] = np.array([getattr(d, name) for d in task.draws], dtype=float)
    for name in metric_names():
        values = result.metrics[name]
        # The worst joint; NaN only where every joint is NaN (an empty window).
        worst = np.full(count, np.nan)
        have = ~np.all(np.isnan(values), axis=1)
        worst[have] = np.nanmax(values[have], axis=1)
        columns[name] = worst
    # The largest max |τ_i| / effort_i over the joints with an effort limit (NaN: none): > 1
    # means the controller asked more than the arm's actuators give (the sweep does not clip).
    ratios = effort_ratios(robot.effort_limit, result.metrics["max_abs_tau"])
    ratio = np.full(count, np.nan)
    known = ~np.all(np.isnan(ratios), axis=1)
    ratio[known] = np.nanmax(ratios[known], axis=1)
    columns["effort_ratio"] = ratio
    # What a perfect controller would need along q_d (the plant's feasibility): the largest
    # max |τ*_i| / limit_i, against torque_limit if the study clips, else the effort limits.
    columns["required_effort"] = result.metrics["required_effort"]
    if "saturated_fraction" in result.metrics:
        columns["saturated_fraction"] = np.max(result.metrics["saturated_fraction"], axis=1)
    # The commanded torque's rate, and the plant's required one (NaN: no known rate limit).
    columns["max_tau_rate"] = worst_joint(result.metrics["max_tau_rate"])
    over = result.metrics.get("rate_exceeded_fraction")
    columns["rate_exceeded_fraction"] = (
        np.full(count, np.nan) if over is None else worst_joint(over)
    )
    columns["required_rate"] = result.metrics.get("required_rate", np.full(count, np.nan))
    for name in task_columns(task.reference):
        columns[name] = result.metrics[name]
    columns["theta_norm_final"] = result.metrics["theta_norm_final"]
    columns["diverged"] = np.isfinite(result.diverged_at)
    columns["diverged_at_s"] = result.diverged_at
    columns["wall_time_s"] = np.full(count, result.wall_time_s / count)
    if result.log is not None:  # (K, B, n) -> (B, K, n), NaN after a run stopped
        columns["log_t"] = result.log.t
        columns["log_q"] = np.ascontiguousarray(result.log.q.transpose(1, 0, 2))
        columns["log_tau"] = np.ascontiguousarray(result.log.tau.transpose(1, 0, 2))
    return columns
