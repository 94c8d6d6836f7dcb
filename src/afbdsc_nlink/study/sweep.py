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
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from .._describe import describe
from .._validate import choice, integer, number
from .._version import __version__
from ..control import AfbdscGains, AfbdscSettings
from ..control.spec import ControllerSpec, as_spec
from ..errors import InvalidInputError, TorqueLimitWarning
from ..model import NominalModel, Robot, load_robot
from ..model.provenance import robot_source_of
from ..registry import CONTROLLER_ENTRIES, controller_entry, engine_entry
from ..runs import ENGINES, torque_limit_of
from ..sim.disturbance import CheckedDisturbance
from ..sim.plant import engine_plants
from ..sim.reference_input import as_reference, checked_samples, default_reference
from ..sim.timing import Timing
from ..sim.uncertainty import Uncertainty
from .batch_files import BatchLogs, batch_frame, batch_logs
from .batches import BatchTask
from .executors import check_executor, execute
from .limits import check_memory, check_progress, study_bytes
from .store import open_store, store_batch, stored_batches, study_key
from .study import Study, require_sweep_extra

__all__ = ["study_robot", "sweep"]

#: Runs per batch by default. Measured on Panda, AFBDSC, a payload on every plant, 256 runs
#: on 2 worker processes: 73k run-steps/s with 64, 84k with 128 (the per-sample Python
#: overhead is shared by more runs, and such a study still gives both workers a batch).
BATCH_SIZE = 128

#: Largest |q| [rad] or |q̇| [rad/s] of a sane run (as ``simulate``'s default).
_DIVERGENCE_BOUND = 1e4


def sweep(
    robot: Robot | str | os.PathLike[str],
    q_d: Any = None,
    duration: float = 10.0,
    *,
    runs: int = 100,
    seed: int = 0,
    uncertainty: Uncertainty | None = None,
    controllers: Sequence[str | ControllerSpec] | str | ControllerSpec = ("afbdsc",),
    timing: Timing | None = None,
    torque_limit: Sequence[float] | np.ndarray | str | None = None,
    engine: str = "pinocchio",
    disturbance: Callable[[float], np.ndarray] | None = None,
    disturbance_level: str = "acceleration",
    executor: Any = None,
    workers: int | None = None,
    batch_size: int = BATCH_SIZE,
    store: str | os.PathLike[str] | None = None,
    progress: bool | Callable[[int, int], None] = True,
    gains: AfbdscGains | None = None,
    settings: AfbdscSettings | None = None,
    controller_options: Mapping[str, Mapping[str, Any]] | None = None,
    dt: float | None = None,
    plant_dt: float | None = None,
    t_settle: float | None = None,
    log_every: int | None = None,
) -> Study:
    """Run every controller on ``runs`` sampled plants; return the table of their metrics.

    The plant, the controllers and the timing are the objects ``track`` takes
    (``Uncertainty``, names or ``ControllerSpec``, ``Timing``); a row is ``track`` of its
    plant, to the last bit.

    Parameters
    ----------
    robot : Robot, str or path
        What :func:`~afbdsc_nlink.tracking.track` accepts (a Robot, not another model; a
        chain or a robot with locked joints goes to the workers as it is). A name or path is
        loaded once, here; every batch carries that robot (pickled), so a file changed
        during the study changes none of its runs.
    q_d : reference, optional
        As in ``track``; default :func:`~afbdsc_nlink.sim.reference_input.default_reference`.
    duration : float
        Horizon of every run [s].
    runs : int
        Plants sampled from ``uncertainty``; every controller sees the same ones.
    seed : int
        Seed of the sampling (a study is reproducible bit for bit).
    uncertainty : Uncertainty
        The distribution of plants (default: the nominal plant every time).
    controllers : names, ControllerSpecs or "all"
        Of the registry's controllers that run batched (``afbdsc``, ``bafc``,
        ``computed_torque``, ``pd_gravity``); a ``ControllerSpec`` carries its own gains,
        and its ``label`` (default its name) is its name in the table: two specs of one
        controller (the paper's gains against others) run side by side with labels.
    timing : Timing, optional
        Control period, plant step, metrics window and log (``dt``, ``plant_dt``,
        ``t_settle`` and ``log_every`` are its shorthands). Default 1 ms, one RK4 step per
        period, ``t_settle = 1 s``, no log (``log_every=k`` keeps every k-th sample of ``q``
        and ``τ`` of every run in ``study.logs``).
    torque_limit : (n,), "urdf" or None
        Actuator saturation as in ``track``: the torque is clipped and the table gains a
        ``saturated_fraction`` column. Default none: the torque is not clipped, the table's
        ``effort_ratio`` says how far it went past the URDF's effort limits, and one
        :class:`~afbdsc_nlink.errors.TorqueLimitWarning` says how many runs did.
    engine : {"pinocchio", "mujoco"}
        The plants: our batched RK4 on Pinocchio (default), or one MuJoCo model per run (the
        ``mujoco`` extra); a row equals ``track(engine=...)`` on the same plant.
    disturbance : callable t -> (n,), optional
        The disturbance's shape, in place of the paper's ``sin 2t``; each run's is its
        ``uncertainty.disturbance`` amplitude times it (give ``Uncertainty(disturbance=1.0)``
        to run it as it is).
    disturbance_level : {"acceleration", "torque"}
        As in ``track``: ``f = M0(q) d`` (the paper's) or ``f = d``.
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
        A progress bar over runs on stderr (default), none, or your callback.
    gains, settings : optional
        Shorthands: the gains of every named controller that takes them (``afbdsc``,
        ``bafc``).
    controller_options : mapping, optional
        Shorthand: per controller name, its options: ``{"computed_torque": {"kp": 50.0}}``.
    dt, plant_dt, t_settle, log_every : optional
        Shorthands of ``timing``.

    Returns
    -------
    Study
    """
    pd = require_sweep_extra()
    model, _ = study_robot(robot)  # loaded once: every task carries this robot
    n = model.n
    timing = _timing(timing, dt=dt, plant_dt=plant_dt, t_settle=t_settle, log_every=log_every)
    specs = _specs(controllers, gains, settings, controller_options)
    names = [spec.key for spec in specs]  # what the table calls each: its label or name
    runs = integer("runs", runs, minimum=1)
    seed = integer("seed", seed, minimum=0)
    batch_size = integer("batch_size", batch_size, minimum=1)
    check_progress(progress)
    uncertainty = Uncertainty() if uncertainty is None else uncertainty
    if not isinstance(uncertainty, Uncertainty):
        raise InvalidInputError(
            f"uncertainty must be an Uncertainty(...), got {type(uncertainty).__name__}"
        )
    period, t_settle = timing.dt, timing.t_settle
    choice("engine", engine, ENGINES)
    choice("disturbance_level", disturbance_level, ("acceleration", "torque"))
    if disturbance is not None:
        _check_disturbance(disturbance, n, uncertainty)
    _check_engine(engine, uncertainty)
    duration = number("duration", duration, minimum=0.0, unit="s")
    periods = duration / period
    if periods < 1 or abs(periods - round(periods)) > 1e-6 * max(1.0, periods):
        raise InvalidInputError(
            f"duration {duration} s must be a whole number (>= 1) of control periods "
            f"dt = {period} s"
        )
    if t_settle >= duration:
        raise InvalidInputError(
            f"t_settle = {t_settle:g} s is not before the end of the runs ({duration:g} s): "
            "every error metric would be empty; give a longer duration or a smaller t_settle"
        )
    clip = torque_limit_of(model, torque_limit)
    limit = None if clip is None else tuple(float(v) for v in clip)
    check_executor(executor)
    reference = default_reference(model) if q_d is None else as_reference(q_d, n)
    times = np.arange(round(periods) + 1) * period
    seen = checked_samples(reference, times, n, model.joint_names)  # every sample the runs see
    for spec in specs:  # refuse bad gains and options here, not in a worker
        spec.build(model, period, limit)
    steps, every = round(periods), timing.log_every
    check_memory(study_bytes(runs, len(specs), n, steps, batch_size,
                             None if every is None else steps // every + 1),
                 f"a study of {runs} runs of {len(specs)} controller(s)")  # fmt: skip
    draws = uncertainty.draws(runs, seed)
    offsets = np.array([d.q0_error for d in draws])
    start_q = np.abs(seen[0][0][None, :] + offsets[:, None])
    if np.any(start_q >= _DIVERGENCE_BOUND):
        i = int(np.argmax(np.max(start_q, axis=1)))
        raise InvalidInputError(
            f"run {i}: q0_error = {offsets[i]:g} rad puts q(0) outside the divergence bound "
            f"|q| < {_DIVERGENCE_BOUND:g}"
        )

    tasks: list[BatchTask] = []
    for spec in specs:
        for start in range(0, runs, batch_size):
            stop = min(runs, start + batch_size)
            tasks.append(
                BatchTask(
                    batch=len(tasks), robot=model, reference=reference, controller=spec,
                    dt=period, duration=duration, t_settle=t_settle,
                    runs=tuple(range(start, stop)), draws=tuple(draws[start:stop]),
                    log_every=timing.log_every, torque_limit=limit,
                    divergence_bound=_DIVERGENCE_BOUND, engine=engine,
                    substeps=timing.substeps, disturbance=disturbance,
                    disturbance_level=disturbance_level,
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


def _timing(timing: Timing | None, **shorthands: Any) -> Timing:
    """The study's timing: ``timing`` or the one its shorthands describe (not both)."""
    given = {k: v for k, v in shorthands.items() if v is not None}
    if timing is None:
        return Timing(**given)
    if not isinstance(timing, Timing):
        raise InvalidInputError(f"timing must be a Timing(...), got {type(timing).__name__}")
    if given:
        raise InvalidInputError(
            f"Give either timing= or its shorthands {', '.join(given)}, not both"
        )
    return timing


def _specs(
    controllers: Any,
    gains: AfbdscGains | None,
    settings: AfbdscSettings | None,
    options: Mapping[str, Mapping[str, Any]] | None,
) -> list[ControllerSpec]:
    """One :class:`ControllerSpec` per controller; the shorthands go to those that take them."""
    if controllers == "all":
        controllers = [e.name for e in CONTROLLER_ENTRIES.values() if e.batched]
    elif isinstance(controllers, str | ControllerSpec):
        controllers = [controllers]
    if not isinstance(controllers, Iterable):
        raise InvalidInputError(
            f"controllers must be names, ControllerSpecs or 'all', got {controllers!r}"
        )
    items = list(controllers)
    if not items:
        raise InvalidInputError("controllers is empty; name at least one")
    for item in items:
        if not isinstance(item, str | ControllerSpec):
            raise InvalidInputError(
                f"controllers must be names or ControllerSpecs, got {type(item).__name__}"
            )
    names = [item if isinstance(item, str) else item.name for item in items]
    for name in names:
        if not controller_entry(name).batched:  # an unknown name: the choices
            raise InvalidInputError(
                f"controller {name!r} has no batched form; a sweep cannot run it"
            )
    keys = [item if isinstance(item, str) else item.key for item in items]
    if len(set(keys)) != len(keys):
        twice = sorted({k for k in keys if keys.count(k) > 1})
        raise InvalidInputError(
            f"controllers names {twice} twice ({keys}); two specs of one controller need "
            "labels of their own: ControllerSpec(name, gains=..., label='...')"
        )
    per_name = _options(options, names)
    takers = [n for n in names if controller_entry(n).takes_gains]
    if (gains is not None or settings is not None) and not takers:
        raise InvalidInputError(
            f"gains and settings are for controllers that take them; the controllers are {names}"
        )
    specs = []
    for item, name in zip(items, names, strict=True):
        if isinstance(item, ControllerSpec):
            if name in per_name:
                raise InvalidInputError(
                    f"{item!r} carries its own options; give them to the ControllerSpec"
                )
            specs.append(item)
            continue
        takes = name in takers
        specs.append(as_spec(name, gains if takes else None, settings if takes else None,
                             per_name.get(name)))  # fmt: skip
    return specs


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
                raise InvalidInputError(
                    f"friction is modelled by the pinocchio engine's plant only, not by "
                    f"{engine!r}; use engine='pinocchio'"
                )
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


def _options(
    controller_options: Mapping[str, Mapping[str, Any]] | None, names: Sequence[str]
) -> dict[str, dict[str, Any]]:
    if controller_options is None:
        return {}
    if not isinstance(controller_options, Mapping):
        raise InvalidInputError(
            "controller_options must map a controller name to its options, e.g. "
            f"{{'computed_torque': {{'kp': 50.0}}}}, got {type(controller_options).__name__}"
        )
    out = {}
    for name, value in controller_options.items():
        if name not in names:
            raise InvalidInputError(
                f"controller_options names {name!r}, which is not among the controllers {names}"
            )
        if not isinstance(value, Mapping):
            raise InvalidInputError(
                f"controller_options[{name!r}] must be a mapping of options (kp=..., kd=...), "
                f"got {value!r}"
            )
        out[name] = dict(value)
    return out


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
