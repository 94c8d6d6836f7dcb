"""``sweep``: many plants, several controllers, one table; here, in processes or on Dask.

The study's runs are cut into batches of ``batch_size`` runs of one controller
(:class:`~afbdsc_nlink.study.batches.BatchTask`); each batch is simulated together
(:func:`~afbdsc_nlink.sim.batch.simulate_batch`). The cut depends only on the study, so the
table is the same bits whether the batches run here, in a local process pool, or as tasks
on a Dask cluster. With ``store=DIR`` every finished batch is written to ``DIR`` at once, and
a rerun of the same study reads them back and computes only the rest.
"""

from __future__ import annotations

import concurrent.futures as cf
import hashlib
import json
import multiprocessing
import os
import pickle
import types
import uuid
import warnings
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .._validate import choice, integer, number
from .._version import __version__
from ..control import CONTROLLERS, AfbdscGains, AfbdscSettings, make_controller
from ..errors import InvalidInputError, TorqueLimitWarning
from ..model import NominalModel, Robot, load_robot
from ..results.metrics import metric_names
from ..runs import ENGINES, torque_limit_of
from ..sim.disturbance import CheckedDisturbance
from ..sim.reference import as_reference, checked_samples, default_reference
from ..sim.simulate import plant_substeps
from ..sim.uncertainty import DRAW_FIELDS as FIELDS
from ..sim.uncertainty import Uncertainty
from .batches import BatchTask, run_batch
from .study import Study, require_sweep_extra, write_parquet_atomic

__all__ = ["sweep"]

#: Runs per batch by default. Measured on Panda, AFBDSC, a payload on every plant, 256 runs
#: on 2 worker processes: 73k run-steps/s with 64, 84k with 128 (the per-sample Python
#: overhead is shared by more runs, and such a study still gives both workers a batch).
BATCH_SIZE = 128

_STORE_FILE = "study.json"

#: The layout of a stored batch; part of the store's key, so that batches written by a
#: release with other columns are never mixed into this one's table.
_STORE_FORMAT = 2


def sweep(
    robot: Robot | str | os.PathLike[str],
    q_d: Any = None,
    duration: float = 10.0,
    *,
    runs: int = 100,
    seed: int = 0,
    uncertainty: Uncertainty | None = None,
    controllers: Sequence[str] | str = ("afbdsc",),
    executor: Any = None,
    workers: int | None = None,
    batch_size: int = BATCH_SIZE,
    store: str | os.PathLike[str] | None = None,
    gains: AfbdscGains | None = None,
    settings: AfbdscSettings | None = None,
    controller_options: Mapping[str, Mapping[str, Any]] | None = None,
    dt: float | None = None,
    plant_dt: float | None = None,
    engine: str = "pinocchio",
    disturbance: Callable[[float], np.ndarray] | None = None,
    disturbance_level: str = "acceleration",
    t_settle: float = 1.0,
    log_every: int | None = None,
    torque_limit: Sequence[float] | np.ndarray | str | None = None,
    progress: bool | Callable[[int, int], None] = True,
) -> Study:
    """Run every controller on ``runs`` sampled plants; return the table of their metrics.

    Parameters
    ----------
    robot : Robot, str or path
        What :func:`~afbdsc_nlink.tracking.track` accepts (a Robot, not another model).
    q_d : reference, optional
        As in ``track``; default :func:`~afbdsc_nlink.sim.reference.default_reference`.
    duration : float
        Horizon of every run [s].
    runs : int
        Plants sampled from ``uncertainty``; every controller sees the same ones.
    seed : int
        Seed of the sampling (a study is reproducible bit for bit).
    uncertainty : Uncertainty
        The distribution of plants (default: the nominal plant every time).
    controllers : names or "all"
        Of ``afbdsc``, ``bafc``, ``computed_torque``, ``pd_gravity``.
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
    gains, settings : optional
        Of ``afbdsc`` and ``bafc``, as in ``track``.
    controller_options : mapping, optional
        Per controller name, its options: ``{"computed_torque": {"kp": 50.0}}``.
    dt, t_settle : float
        Control period (default 1 ms) and start of the metrics window [s].
    plant_dt : float, optional
        Plant step [s], a whole fraction of ``dt`` (default ``dt``), as in ``track``.
    engine : {"pinocchio", "mujoco"}
        The plants: our batched RK4 on Pinocchio (default), or one MuJoCo model per run (the
        ``mujoco`` extra); a row equals ``track(engine=...)`` on the same plant.
    disturbance : callable t -> (n,), optional
        The disturbance's shape, in place of the paper's ``sin 2t``; each run's is its
        ``uncertainty.disturbance`` amplitude times it (give ``Uncertainty(disturbance=1.0)``
        to run it as it is).
    disturbance_level : {"acceleration", "torque"}
        As in ``track``: ``f = M0(q) d`` (the paper's) or ``f = d``.
    log_every : int, optional
        Also keep every ``log_every``-th sample of ``q`` and ``τ`` of every run
        (``study.logs``); default: metrics only, so a large study fits in memory.
    torque_limit : (n,), "urdf" or None
        Actuator saturation as in ``track``: the torque is clipped and the table gains a
        ``saturated_fraction`` column. Default none: the torque is not clipped, the table's
        ``effort_ratio`` says how far it went past the URDF's effort limits, and one
        :class:`~afbdsc_nlink.errors.TorqueLimitWarning` says how many runs did.
    progress : bool or callable(done, total)
        A progress bar over runs on stderr (default), none, or your callback.

    Returns
    -------
    Study
    """
    pd = require_sweep_extra()
    model, source = _robot(robot)
    n = model.n
    names = _controllers(controllers)
    runs = integer("runs", runs, minimum=1)
    seed = integer("seed", seed, minimum=0)
    batch_size = integer("batch_size", batch_size, minimum=1)
    uncertainty = Uncertainty() if uncertainty is None else uncertainty
    if not isinstance(uncertainty, Uncertainty):
        raise InvalidInputError(
            f"uncertainty must be an Uncertainty(...), got {type(uncertainty).__name__}"
        )
    period = 1e-3 if dt is None else number("dt", dt, minimum=0.0, unit="s")
    substeps = plant_substeps(period, plant_dt)
    choice("engine", engine, ENGINES)
    choice("disturbance_level", disturbance_level, ("acceleration", "torque"))
    if disturbance is not None:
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
    if engine == "mujoco":
        if (
            uncertainty.kind("viscous_friction") != "constant"
            or uncertainty.viscous_friction
            or (uncertainty.kind("coulomb_friction") != "constant" or uncertainty.coulomb_friction)
        ):
            raise InvalidInputError(
                "friction is modelled by the pinocchio engine's plant only; use "
                "engine='pinocchio' (MuJoCo's own dof_damping/frictionloss are not mapped)"
            )
        from ..sim.mujoco_plant import MujocoPlant  # noqa: F401 - the mujoco extra, now
    duration = number("duration", duration, minimum=0.0, unit="s")
    periods = duration / period
    if periods < 1 or abs(periods - round(periods)) > 1e-6 * max(1.0, periods):
        raise InvalidInputError(
            f"duration {duration} s must be a whole number (>= 1) of control periods "
            f"dt = {period} s"
        )
    t_settle = number("t_settle", t_settle, minimum=0.0, strict=False, unit="s")
    if t_settle >= duration:
        raise InvalidInputError(
            f"t_settle = {t_settle:g} s is not before the end of the runs ({duration:g} s): "
            "every error metric would be empty; give a longer duration or a smaller t_settle"
        )
    if log_every is not None:
        log_every = integer("log_every", log_every, minimum=1)
    options = _options(controller_options, names)
    if (gains is not None or settings is not None) and not {"afbdsc", "bafc"} & set(names):
        raise InvalidInputError(
            f"gains and settings are the AFBDSC's and BAFC's; the controllers are {names}"
        )
    clip = torque_limit_of(model, torque_limit)
    limit = None if clip is None else tuple(float(v) for v in clip)
    _check_executor(executor)
    reference = default_reference(model) if q_d is None else as_reference(q_d, n)
    times = np.arange(round(periods) + 1) * period
    seen = checked_samples(reference, times, n, model.joint_names)  # every sample the runs see
    for name in names:  # refuse bad gains and options here, not in a worker
        make_controller(name, model, **_controller_kwargs(name, gains, settings, options, period))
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
    for name in names:
        for start in range(0, runs, batch_size):
            stop = min(runs, start + batch_size)
            kwargs = _controller_kwargs(name, gains, settings, options, period)
            tasks.append(
                BatchTask(
                    batch=len(tasks), robot=source, reference=reference, controller=name,
                    gains=kwargs.get("gains"), settings=kwargs.get("settings"),
                    controller_options={k: v for k, v in kwargs.items()
                                        if k not in ("gains", "settings", "dt")},
                    dt=period, duration=duration, t_settle=t_settle,
                    runs=tuple(range(start, stop)), draws=tuple(draws[start:stop]),
                    log_every=log_every, torque_limit=limit,
                    divergence_bound=_DIVERGENCE_BOUND, engine=engine, substeps=substeps,
                    disturbance=disturbance, disturbance_level=disturbance_level,
                )
            )  # fmt: skip
    info: dict[str, Any] = {
        "robot": model.name,
        "n": n,
        "joint_names": list(model.joint_names),
        "reference": repr(reference),
        "duration": duration,
        "dt": period,
        "plant_dt": period / substeps,
        "engine": engine,
        "disturbance": None if disturbance is None else _describe(disturbance),
        "disturbance_level": disturbance_level,
        "t_settle": t_settle,
        "runs": runs,
        "seed": seed,
        "controllers": names,
        "uncertainty": uncertainty.describe(),
        "varied": uncertainty.varied(),
        "gains": None if gains is None else dict(vars(gains)),
        "settings": None if settings is None else {k: repr(v) for k, v in vars(settings).items()},
        "controller_options": {k: {o: repr(v) for o, v in d.items()} for k, d in options.items()},
        "torque_limit": None if limit is None else list(limit),
        "log_every": log_every,
        "batch_size": batch_size,
        "version": __version__,
    }
    folder = None
    if store is not None:
        key = _key(info, tasks, model, seen, (gains, settings, options, disturbance))
        folder = _open_store(store, info, key)
    done: dict[int, Any] = {}
    if folder is not None:
        done = _stored_batches(folder, tasks, pd)
    total = runs * len(names)
    report = _progress(progress, total, f"sweep {model.name}")
    report(sum(len(tasks[i].runs) for i in done))
    logs: dict[tuple[str, int], tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
    pending = [t for t in tasks if t.batch not in done]
    for task, columns in _execute(pending, executor, workers):
        frame, task_logs = _frame(task, columns, t_settle, pd)
        logs.update(task_logs)
        if folder is not None:
            _store_batch(folder, task.batch, frame)
        done[task.batch] = frame
        report(len(task.runs))
    report(-1)
    table = pd.concat([done[t.batch] for t in tasks], ignore_index=True)
    info["resumed_batches"] = len(tasks) - len(pending)
    if limit is None:
        _warn_over_effort(table, model.name)
    return Study(table, info, logs)


#: Largest |q| [rad] or |q̇| [rad/s] of a sane run (as ``simulate``'s default).
_DIVERGENCE_BOUND = 1e4


def _describe(fn: Any) -> str:
    """A stable description of a function (its repr would hold an address)."""
    if isinstance(fn, types.FunctionType):
        return f"function {fn.__module__}.{fn.__qualname__}"
    return repr(fn)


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


def _check_executor(executor: Any) -> None:
    """Refuse an executor of the wrong kind before anything is written."""
    if executor is None or isinstance(executor, cf.Executor) or _is_dask_client(executor):
        return
    if isinstance(executor, str):
        if "://" not in executor:
            raise InvalidInputError(
                f"executor {executor!r} is not a scheduler address (tcp://host:8786)"
            )
        return
    raise InvalidInputError(
        "executor must be None, a concurrent.futures.Executor, a dask.distributed Client or a "
        f"scheduler address, got {type(executor).__name__}"
    )


# --- the pieces ------------------------------------------------------------------------
def _robot(robot: Any) -> tuple[Robot, str | Robot]:
    """The robot here, and what a task carries (its name or path, or the object)."""
    if isinstance(robot, str | os.PathLike):
        model = load_robot(robot)
        text = os.fspath(robot)
        # A file goes to the workers by its absolute path (a Dask worker has another cwd).
        return model, os.path.abspath(text) if os.path.isfile(text) else text
    if isinstance(robot, Robot):
        return robot, robot
    kind = "a NominalModel that is not a Robot" if isinstance(robot, NominalModel) else ""
    raise InvalidInputError(
        f"sweep needs a robot name, a URDF path or a Robot (load_robot), got "
        f"{kind or type(robot).__name__} (batched dynamics run on Pinocchio)"
    )


def _controllers(controllers: Sequence[str] | str) -> list[str]:
    if controllers == "all":
        return list(CONTROLLERS)
    if isinstance(controllers, str):
        controllers = [controllers]
    if not isinstance(controllers, Iterable) or not all(isinstance(c, str) for c in controllers):
        raise InvalidInputError(
            f"controllers must be names of {list(CONTROLLERS)} or 'all', got {controllers!r}"
        )
    names = list(controllers)
    if not names:
        raise InvalidInputError("controllers is empty; name at least one")
    for name in names:
        if name not in CONTROLLERS:
            raise InvalidInputError(
                f"Unknown controller {name!r}; choose among {list(CONTROLLERS)} or 'all'"
            )
    if len(set(names)) != len(names):
        raise InvalidInputError(f"controllers names one twice: {names}")
    return names


def _controller_kwargs(
    name: str,
    gains: AfbdscGains | None,
    settings: AfbdscSettings | None,
    options: Mapping[str, Mapping[str, Any]],
    dt: float,
) -> dict[str, Any]:
    kwargs: dict[str, Any] = {"dt": dt, **options.get(name, {})}
    if name in ("afbdsc", "bafc"):
        kwargs["gains"] = gains
        kwargs["settings"] = settings
    return kwargs


def _frame(
    task: BatchTask, columns: dict[str, np.ndarray], t_settle: float, pd: Any
) -> tuple[Any, dict[tuple[str, int], tuple[np.ndarray, np.ndarray, np.ndarray]]]:
    """The table rows of a finished batch, in the table's column order, and its logs."""
    logs = {}
    if "log_q" in columns:
        t = columns.pop("log_t")
        q, tau = columns.pop("log_q"), columns.pop("log_tau")
        for i, r in enumerate(columns["run"]):
            logs[(task.controller, int(r))] = (t, q[i], tau[i])
    saturation = ["saturated_fraction"] if "saturated_fraction" in columns else []
    order = [
        "run", *(f[0] for f in FIELDS), *metric_names(t_settle), *saturation,
        "effort_ratio", "theta_norm_final", "diverged", "diverged_at_s", "wall_time_s",
    ]  # fmt: skip
    frame = pd.DataFrame({k: columns[k] for k in order})
    frame.insert(1, "controller", task.controller)
    return frame, logs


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


# --- where the batches run -------------------------------------------------------------
def _execute(
    tasks: Sequence[BatchTask], executor: Any, workers: int | None
) -> Iterator[tuple[BatchTask, dict[str, np.ndarray]]]:
    """Yield each task with its columns as it finishes."""
    if not tasks:
        return
    if isinstance(executor, str):
        yield from _on_dask_address(tasks, executor)
        return
    if _is_dask_client(executor):
        yield from _on_dask(tasks, executor)
        return
    if executor is not None:
        if not isinstance(executor, cf.Executor):
            raise InvalidInputError(
                "executor must be None, a concurrent.futures.Executor, a dask.distributed "
                f"Client or a scheduler address, got {type(executor).__name__}"
            )
        yield from _on_executor(tasks, executor)
        return
    count = (os.cpu_count() or 1) if workers is None else integer("workers", workers, minimum=1)
    count = min(count, len(tasks))
    if count == 1:
        for task in tasks:
            yield task, run_batch(task)
        return
    context = multiprocessing.get_context("spawn")  # no fork of a process holding threads
    with cf.ProcessPoolExecutor(max_workers=count, mp_context=context) as pool:
        yield from _on_executor(tasks, pool)


def _dumps(task: BatchTask) -> bytes:
    """The task for a process: cloudpickle if present (a lambda q_d crosses), else pickle."""
    try:
        import cloudpickle
    except ImportError:
        return pickle.dumps(task)
    return bytes(cloudpickle.dumps(task))


def _run_pickled(payload: bytes) -> dict[str, np.ndarray]:
    return run_batch(pickle.loads(payload))


def _on_executor(
    tasks: Sequence[BatchTask], executor: cf.Executor
) -> Iterator[tuple[BatchTask, dict[str, np.ndarray]]]:
    futures = {executor.submit(_run_pickled, _dumps(t)): t for t in tasks}
    try:
        for future in cf.as_completed(futures):
            yield futures[future], future.result()
    finally:
        for future in futures:
            future.cancel()


def _is_dask_client(obj: Any) -> bool:
    return type(obj).__module__.startswith("distributed") and hasattr(obj, "submit")


def _on_dask(
    tasks: Sequence[BatchTask], client: Any
) -> Iterator[tuple[BatchTask, dict[str, np.ndarray]]]:
    from distributed import as_completed

    futures = {}
    token = uuid.uuid4().hex[:12]  # two studies on one scheduler never share a task
    for task in tasks:
        future = client.submit(run_batch, task, pure=False, key=f"afbdsc-{token}-{task.batch}")
        futures[future.key] = (future, task)
    try:
        for future in as_completed([f for f, _ in futures.values()]):
            yield futures[future.key][1], future.result()
    finally:
        for future, _ in futures.values():
            future.cancel()


def _on_dask_address(
    tasks: Sequence[BatchTask], address: str
) -> Iterator[tuple[BatchTask, dict[str, np.ndarray]]]:
    try:
        from distributed import Client
    except ImportError:
        require_sweep_extra()
        raise
    try:
        client = Client(address, timeout=30)
    except (OSError, ValueError, TimeoutError) as exc:
        raise InvalidInputError(f"Cannot reach the Dask scheduler at {address!r}: {exc}") from exc
    with client:
        yield from _on_dask(tasks, client)


# --- the store: finished batches on disk -----------------------------------------------
def _key(
    info: Mapping[str, Any],
    tasks: Sequence[BatchTask],
    model: Robot,
    samples: tuple[np.ndarray, np.ndarray, np.ndarray],
    parameters: tuple[Any, ...],
) -> str:
    """A digest of what the study computes, not of where or how fast.

    The scalar description, the robot's dynamic parameters (every inertia, joint placement,
    limit and the gravity, exact bits), every reference sample the runs see, the controllers'
    parameters (pickled) and every sampled plant (exact float reprs).
    """
    digest = hashlib.sha256()
    described = {k: v for k, v in info.items() if k not in ("version", "reference")}
    digest.update(json.dumps({"format": _STORE_FORMAT, **described}, sort_keys=True,
                             default=repr).encode())  # fmt: skip
    digest.update(_model_bytes(model))
    for array in samples:
        digest.update(np.ascontiguousarray(array, dtype=float).tobytes())
    try:
        import cloudpickle  # a lambda disturbance is hashed by its code

        dumped = bytes(cloudpickle.dumps(parameters, protocol=4))
    except ImportError:
        dumped = pickle.dumps(parameters, protocol=4)
    digest.update(dumped)
    digest.update(repr([(t.controller, t.runs, t.draws) for t in tasks]).encode())
    return digest.hexdigest()[:20]


def _model_bytes(model: Robot) -> bytes:
    pm = model.model
    parts = [
        np.asarray(v, dtype=float)
        for v in (model.gravity, pm.effortLimit, pm.lowerPositionLimit, pm.upperPositionLimit)
    ]
    for i in range(1, pm.njoints):
        inertia = pm.inertias[i]
        parts += [
            np.array([inertia.mass]),
            np.asarray(inertia.lever, dtype=float),
            np.asarray(inertia.inertia, dtype=float),
            np.asarray(pm.jointPlacements[i].homogeneous, dtype=float),
        ]
    text = f"{model.name}|{list(model.joint_names)}|{pm.nq}|{pm.nv}|{model.flange}".encode()
    return text + b"".join(np.ascontiguousarray(p).tobytes() for p in parts)


def _open_store(store: str | os.PathLike[str], info: Mapping[str, Any], key: str) -> Path:
    folder = Path(store)
    marker = folder / _STORE_FILE
    if folder.exists() and not folder.is_dir():
        raise InvalidInputError(f"store {folder} is a file; name a folder")
    if folder.is_dir():
        for stale in folder.glob(".*.tmp"):  # a write that a kill interrupted
            stale.unlink(missing_ok=True)
    if marker.is_file():
        try:
            saved = json.loads(marker.read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            raise InvalidInputError(f"store {folder}: cannot read {marker.name}: {exc}") from exc
        if saved.get("key") != key:
            raise InvalidInputError(
                f"store {folder} holds another study (robot {saved.get('robot')!r}, runs "
                f"{saved.get('runs')}, seed {saved.get('seed')}); use another folder or delete "
                "it: batches of two studies are never mixed"
            )
        return folder
    if folder.is_dir() and any(folder.iterdir()):
        raise InvalidInputError(
            f"store {folder} is a folder with files but no {_STORE_FILE}: not a study's store; "
            "name an empty or new folder"
        )
    folder.mkdir(parents=True, exist_ok=True)
    text = json.dumps({"key": key, **info}, indent=2, default=repr)
    tmp = marker.with_name(f".{marker.name}.tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, marker)
    return folder


def _batch_path(folder: Path, batch: int) -> Path:
    return folder / f"batch-{batch:05d}.parquet"


def _stored_batches(folder: Path, tasks: Sequence[BatchTask], pd: Any) -> dict[int, Any]:
    done = {}
    for task in tasks:
        path = _batch_path(folder, task.batch)
        if path.is_file():
            frame = pd.read_parquet(path)
            if list(frame["run"]) != list(task.runs) or set(frame["controller"]) != {
                task.controller
            }:
                raise InvalidInputError(f"store {folder}: {path.name} does not hold its batch")
            done[task.batch] = frame
    return done


def _store_batch(folder: Path, batch: int, frame: Any) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    write_parquet_atomic(
        pa.Table.from_pandas(frame, preserve_index=False), _batch_path(folder, batch), pq
    )
