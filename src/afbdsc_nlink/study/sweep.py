"""``sweep``: many plants, several controllers, one table; here, in processes or on Dask.

The study's runs are cut into batches of ``batch_size`` runs of one controller
(:class:`~afbdsc_nlink.study.batches.BatchTask`); each batch is one call of the simulation loop
(:func:`~afbdsc_nlink.study.batches.simulate_draws`), and each of its rows is the run that
``track`` makes of the same plant, to the last bit. The cut depends only on the study, so the
table is the same bits whether the batches run here, in a local process pool, or as tasks on a
Dask cluster (:mod:`~afbdsc_nlink.study.executors`). With ``store=DIR`` every finished batch
is written to ``DIR`` at once, and a rerun of the same study reads them back and computes only
the rest (:mod:`~afbdsc_nlink.study.store`).
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from .._describe import describe
from .._validate import integer, vector
from .._version import __version__
from ..control import Controller
from ..control.spec import ControllerSpec
from ..errors import InvalidInputError, TorqueLimitWarning
from ..model import NominalModel, Robot, load_robot
from ..model.provenance import robot_source_of
from ..registry import controller_entry, engine_entry
from ..runs import torque_limit_of
from ..scenario import NOT_GIVEN, Scenario, scenario_of
from ..scenario_checks import check_progress, settle_window, whole_periods
from ..sim.disturbance import CheckedDisturbance
from ..sim.plant import engine_plants
from ..sim.plant_spec import refuse_friction, start_offsets
from ..sim.reference_input import as_reference, checked_samples, default_reference
from ..sim.signal_rows import check_delays
from ..sim.uncertainty import Uncertainty
from .batch_files import BatchLogs, batch_frame, batch_logs
from .batches import BatchTask
from .executors import check_executor, execute
from .limits import check_memory, study_bytes
from .store import open_store, store_batch, stored_batches, study_key
from .study import Study, require_sweep_extra

__all__ = ["signal_info", "signal_limit", "study_robot", "sweep"]

#: Runs per batch by default. Measured on Panda, AFBDSC, a payload on every plant, 256 runs
#: on 2 worker processes: 73k run-steps/s with 64, 84k with 128 (the per-sample Python
#: overhead is shared by more runs, and such a study still gives both workers a batch).
BATCH_SIZE = 128


def sweep(
    scenario: Scenario | Robot | str | os.PathLike[str],
    q_d: Any = NOT_GIVEN,
    duration: Any = NOT_GIVEN,
    *,
    runs: int = 100,
    seed: int = 0,
    executor: Any = None,
    workers: int | None = None,
    batch_size: int = BATCH_SIZE,
    store: str | os.PathLike[str] | None = None,
    progress: bool | Callable[[int, int], None] = True,
    **shorthands: Any,
) -> Study:
    """Run every controller of a scenario on ``runs`` sampled plants; the table of their metrics.

    ``sweep(scenario, runs=..., seed=...)``, or the flat form ``sweep(robot, q_d, duration,
    uncertainty=..., controllers=..., ...)`` with the words of ``track``
    (:func:`~afbdsc_nlink.scenario.scenario_of`). A row is ``track`` of its plant, to the last
    bit.

    Parameters
    ----------
    scenario : Scenario, or the robot of the flat form
        What is run: its ``uncertainty`` is the distribution of plants (default the nominal
        plant every time), its controllers those of the registry that run batched (a
        ``ControllerSpec``'s ``label`` is its name in the table), its ``timing`` the periods,
        metrics window and log (``log_every=k`` keeps every k-th sample of ``q`` and ``τ`` of
        every run in ``study.logs``; default none), its ``disturbance`` a function ``t ->
        (n,)``: the shape each run's ``uncertainty.disturbance`` amplitude scales. The robot
        (a Robot, not another model) is loaded once, here; every batch carries it (pickled),
        so a file changed during the study changes none of its runs. A torque limit clips the
        torque and gives the table a ``saturated_fraction`` column; without one the table's
        ``effort_ratio`` says how far the runs went past the URDF's effort limits, and one
        :class:`~afbdsc_nlink.errors.TorqueLimitWarning` says how many did.
    q_d, duration, **shorthands
        The flat form, as in :func:`~afbdsc_nlink.tracking.track` (``controllers`` is
        ``controller``; ``controller_options`` maps a controller name to its options).
    runs : int
        Plants sampled from the uncertainty; every controller sees the same ones.
    seed : int
        Seed of the sampling (a study is reproducible bit for bit).
    executor : None, concurrent.futures.Executor, dask.distributed.Client or str
        None: worker processes on this machine (``workers``, default one per core); an
        executor of yours; a Dask client or a scheduler address (``tcp://host:8786``),
        which sends each batch as a task.
    workers : int, optional
        Processes for ``executor=None`` (1: in this process).
    batch_size : int
        Runs stepped together (one controller per batch).
    store : path, optional
        A folder where each finished batch is written; rerunning the same study with the
        same ``store`` resumes. A folder holding another study is refused.
    progress : bool or callable(done, total)
        A progress bar over runs on stderr (default), none, or your callback (``done`` of
        ``total`` runs).

    Returns
    -------
    Study
    """
    pd = require_sweep_extra()
    sc = scenario_of(scenario, q_d, duration, **shorthands)
    _study_only(sc, "sweep")
    model, _ = study_robot(sc.robot)  # loaded once: every task carries this robot
    n = model.n
    timing, engine = sc.timing, sc.engine
    disturbance, disturbance_level = sc.disturbance, sc.disturbance_level
    specs = list(sc.specs)
    for spec in specs:
        if not controller_entry(spec.name).batched:
            raise InvalidInputError(
                f"controller {spec.name!r} has no batched form; a sweep cannot run it",
                field="controller", value=spec.name,
            )  # fmt: skip
    names = [spec.key for spec in specs]  # what the table calls each: its label or name
    runs = integer("runs", runs, minimum=1)
    seed = integer("seed", seed, minimum=0)
    batch_size = integer("batch_size", batch_size, minimum=1)
    check_progress(progress, bar=True)
    uncertainty = Uncertainty() if sc.uncertainty is None else sc.uncertainty
    period, t_settle = timing.dt, timing.t_settle
    if disturbance is not None:
        _check_disturbance(disturbance, n, uncertainty)
    _check_engine(engine, uncertainty)
    duration = float(sc.duration)
    steps = whole_periods(duration, period)
    settle_window(t_settle, duration)
    clip = torque_limit_of(model, sc.torque_limit)
    limit = None if clip is None else tuple(float(v) for v in clip)
    check_executor(executor)
    reference = default_reference(model) if sc.reference is None else as_reference(sc.reference, n)
    times = np.arange(steps + 1) * period
    seen = checked_samples(reference, times, n, model.joint_names)  # every sample the runs see
    for spec in specs:  # refuse bad gains and options here, not in a worker
        spec.build(model, period, limit)
    every = timing.log_every
    check_memory(study_bytes(runs, len(specs), n, steps, batch_size,
                             None if every is None else steps // every + 1),
                 f"a study of {runs} runs of {len(specs)} controller(s)")  # fmt: skip
    draws = uncertainty.draws(runs, seed)
    start_offsets(seen[0][0], draws)  # q(0) inside the divergence bound, refused here
    rate_limit = signal_limit(sc, n)
    check_delays(sc.sensing, sc.actuation, draws, steps)  # refused here, not in a worker
    gains = _shared(specs, "gains")
    settings = _shared(specs, "settings")

    tasks: list[BatchTask] = []
    for spec in specs:
        for start in range(0, runs, batch_size):
            stop = min(runs, start + batch_size)
            tasks.append(
                BatchTask(
                    batch=len(tasks), robot=model, reference=reference, controller=spec,
                    dt=period, duration=duration, t_settle=t_settle,
                    runs=tuple(range(start, stop)), draws=tuple(draws[start:stop]),
                    log_every=timing.log_every, torque_limit=limit, engine=engine,
                    substeps=timing.substeps, disturbance=disturbance,
                    disturbance_level=disturbance_level, sensing=sc.sensing,
                    actuation=sc.actuation, torque_rate_limit=rate_limit,
                    error_bound=sc.error_bound, torque_bound=sc.torque_bound,
                )
            )  # fmt: skip
    info: dict[str, Any] = {
        "robot": model.name,
        "n": n,
        "joint_names": list(model.joint_names),
        "robot_source": robot_source_of(model),  # how to load it again (None: by hand)
        "reference": describe(reference),
        "duration": duration,
        "dt": period,
        "plant_dt": period / timing.substeps,
        "engine": engine,
        "disturbance": None if disturbance is None else describe(disturbance),
        "disturbance_level": disturbance_level,
        "t_settle": t_settle,
        "runs": runs,
        "seed": seed,
        "controllers": names,
        "controller_specs": {spec.key: spec.describe() for spec in specs},
        "gains": None if gains is None else dict(vars(gains)),  # the shorthands given
        "settings": None if settings is None else {k: repr(v) for k, v in vars(settings).items()},
        "uncertainty": uncertainty.describe(),
        "varied": uncertainty.varied(),
        "torque_limit": None if limit is None else list(limit),
        "log_every": timing.log_every,
        "batch_size": batch_size,
        "version": __version__,
    }
    info.update(signal_info(sc))  # only what is not perfect: the keys of today's studies stay
    folder, key = None, ""
    if store is not None:
        key = study_key(info, tasks, model, seen, (tuple(specs), disturbance))
        folder = open_store(store, info, key)
    done: dict[int, tuple[Any, BatchLogs]] = {}
    if folder is not None:
        done = stored_batches(folder, tasks, key, pd)  # each checked whole, or computed again
    total = runs * len(specs)
    report = _progress(progress, total, f"sweep {model.name}")
    report(sum(len(tasks[i].runs) for i in done))
    pending = [t for t in tasks if t.batch not in done]
    for task, columns in execute(pending, executor, workers):
        frame, task_logs = batch_frame(task, columns, pd)
        if folder is not None:
            store_batch(folder, key, task, frame, task_logs)
        done[task.batch] = (frame, task_logs)
        report(len(task.runs))
    report(-1)
    table = pd.concat([done[t.batch][0] for t in tasks], ignore_index=True)
    logs = {k: v for t in tasks for k, v in batch_logs(t, done[t.batch][1]).items()}
    info["resumed_batches"] = len(tasks) - len(pending)
    if limit is None:
        _warn_over_effort(table, model.name)
    return Study(table, info, logs)


def signal_limit(sc: Scenario, n: int) -> tuple[float, ...] | None:
    """The scenario's torque-rate limit as ``(n,)`` values [N·m/s] (None: the robot's)."""
    if sc.torque_rate_limit is None:
        return None
    return tuple(float(v) for v in vector("torque_rate_limit", sc.torque_rate_limit, n))


def signal_info(sc: Scenario) -> dict[str, Any]:
    """The study's sensing, actuation, rate limit and bounds, where given (for ``info``)."""
    out: dict[str, Any] = {}
    if sc.sensing is not None and not sc.sensing.perfect:
        out["sensing"] = sc.sensing.describe()
    if sc.actuation is not None and not sc.actuation.perfect:
        out["actuation"] = sc.actuation.describe()
    for name in ("torque_rate_limit", "error_bound", "torque_bound"):
        value = getattr(sc, name)
        if value is not None:
            out[name] = list(value) if isinstance(value, tuple) else value
    return out


def _study_only(sc: Scenario, verb: str) -> None:
    """Refuse what a study cannot run: one plant's shorthands, a plant or controller object."""
    for name in ("model_error", "friction", "plant", "q0", "dq0"):
        if getattr(sc, name) is not None:
            raise InvalidInputError(
                f"{verb} samples its plants from the uncertainty; {name}= is one run's (give "
                "Uncertainty(inertia_scale=..., viscous_friction=..., q0_error=...))",
                field=name, value=getattr(sc, name),
            )  # fmt: skip
    if isinstance(sc.controller, Controller):
        raise InvalidInputError(
            f"{verb} runs controllers by name or ControllerSpec, not a Controller object",
            field="controller", value=sc.controller,
        )  # fmt: skip


def _shared(specs: Sequence[ControllerSpec], name: str) -> Any:
    """The gains (or settings) the named specs share, as the shorthand gave them (None: none)."""
    values = [getattr(s, name) for s in specs if getattr(s, name) is not None]
    return values[0] if values and all(v is values[0] for v in values) else None


def _check_disturbance(disturbance: Any, n: int, uncertainty: Uncertainty) -> None:
    """A disturbance function: callable ``t -> (n,)``, with amplitudes that are not all 0."""
    if not callable(disturbance):
        raise InvalidInputError(
            f"disturbance must be a callable t -> ({n},) (its amplitude is the "
            f"uncertainty's disturbance field), got {disturbance!r}"
        )
    CheckedDisturbance(disturbance, n)(0.0)  # the shape, type and arity, now
    if uncertainty.kind("disturbance") == "constant" and uncertainty.disturbance == 0.0:
        raise InvalidInputError(
            "disturbance= is the shape of each run's disturbance, scaled by the "
            "uncertainty's disturbance amplitude, which is 0 here: give "
            "Uncertainty(disturbance=1.0) to run it as it is, or a range of amplitudes"
        )


def _check_engine(engine: str, uncertainty: Uncertainty) -> None:
    """The engine models what the study varies; its extra is imported now, not in a worker."""
    if not engine_entry(engine).friction:
        for name in ("viscous_friction", "coulomb_friction"):
            if uncertainty.kind(name) != "constant" or getattr(uncertainty, name):
                refuse_friction(engine, f"uncertainty.{name}", getattr(uncertainty, name))
    engine_plants(engine)  # MissingExtraError without the engine's extra


def _warn_over_effort(table: Any, robot: str) -> None:
    """One warning for the study if any run asked more torque than the effort limits."""
    over = table["effort_ratio"].to_numpy(dtype=float) > 1.0
    if not over.any():
        return
    parts = []
    for name, group in table.groupby("controller", sort=False):
        ratio = group["effort_ratio"].to_numpy(dtype=float)
        if np.any(ratio > 1.0):
            parts.append(f"{name} {int(np.sum(ratio > 1.0))}/{ratio.size} (up to "
                         f"{np.nanmax(ratio):.2g}x)")  # fmt: skip
    warnings.warn(
        f"runs asked {robot}'s joints more torque than their URDF effort limits (not applied; "
        f"torque_limit='urdf' saturates, column effort_ratio): {', '.join(parts)}",
        TorqueLimitWarning,
        stacklevel=3,
    )


def study_robot(robot: Any, caller: str = "sweep") -> tuple[Robot, str | Robot]:
    """The study's robot, loaded here once, and its source (its name or path, or the object).

    The tasks carry the robot itself, never its source: a worker uses the robot the study
    was defined (and its store keyed) with, whatever the file holds by then. ``caller``
    names the function in the error for anything else (``sweep``, ``tune``).
    """
    if isinstance(robot, str | os.PathLike):
        model = load_robot(robot)
        text = os.fspath(robot)
        # A file goes to the workers by its absolute path (a Dask worker has another cwd).
        return model, os.path.abspath(text) if os.path.isfile(text) else text
    if isinstance(robot, Robot):
        return robot, robot
    kind = "a NominalModel that is not a Robot" if isinstance(robot, NominalModel) else ""
    raise InvalidInputError(
        f"{caller} needs a robot name, a URDF path or a Robot (load_robot), got "
        f"{kind or type(robot).__name__} (batched dynamics run on Pinocchio)"
    )


def _progress(progress: Any, total: int, label: str) -> Callable[[int], None]:
    """``report(k)``: k more runs done; ``report(-1)``: finished."""
    if callable(progress):
        count = [0]

        def call(k: int) -> None:
            if k >= 0:
                count[0] += k
                progress(count[0], total)

        return call
    if not progress:
        return lambda k: None
    from tqdm.auto import tqdm

    bar = tqdm(total=total, desc=label, unit="run", leave=True)

    def update(k: int) -> None:
        if k < 0:
            bar.close()
        elif k:
            bar.update(k)

    return update
