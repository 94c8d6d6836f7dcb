"""``tune``: search the AFBDSC's gains and settings with Optuna over sampled uncertain plants.

A trial is one batched sweep of the same seeded plants (``runs`` draws of ``uncertainty``);
its two objectives (:mod:`~afbdsc_nlink.tuning.objective`) are the 95th percentile of
``max |e|`` after ``t_settle`` over the feasible plants and the median ``TV(τ)``. The study is
multi-objective (a Pareto front: error against chattering) with a seeded ``TPESampler``.
Optuna's pruners are single-objective only, so the pruning is ours: the plants are cut into
``stages`` equal parts in a fixed order; after each part but the last, a trial whose error so
far is above the median of the completed trials' error at the same stage is told PRUNED and
its remaining batches are not run (the median stopping rule on the error objective, after 5
completed trials).

Trials run through Optuna's ask/tell: ``parallel`` trials are in flight at once, each in a
thread of this process that sends its batches to one shared executor (worker processes, any
``concurrent.futures`` executor, or a Dask cluster). With ``parallel=1`` a tune is
reproducible from its seed: the same call gives the same trials on any number of workers (a
row does not depend on its batch). With more, the sampler proposes trials before others have
finished (constant liar) and the pruning sees whatever has finished: the trials depend on
timing.
"""

from __future__ import annotations

import concurrent.futures as cf
import json
import math
import os
import warnings
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from .._log import get_logger
from .._validate import integer, number
from .._version import __version__
from ..control.spec import ControllerSpec
from ..errors import InvalidInputError
from ..model import Robot
from ..registry import controller_entry
from ..runs import torque_limit_of
from ..sim.reference_input import as_reference, checked_samples, default_reference
from ..sim.uncertainty import Uncertainty
from ..study.executors import check_executor
from ..study.study import require_sweep_extra
from .extra import require_tune_extra
from .identity import ensure_paper_trial, tune_identity
from .pool import BatchExecutor, robot_of
from .result import Tuning, describe_uncertainty
from .space import controller_of, paper_point, resolve_space, suggest
from .storage import checked_storage, masked, open_study
from .trial import TunePlan, check_tune_progress, evaluate

__all__ = ["PRUNE_STARTUP", "tune"]

_log = get_logger(__name__)

#: Completed trials a stage needs before the pruning rule applies there.
PRUNE_STARTUP = 5


def tune(
    robot: Robot | str | os.PathLike[str],
    q_d: Any = None,
    duration: float = 5.0,
    *,
    uncertainty: Uncertainty,
    runs: int = 64,
    trials: int = 100,
    controller: str = "afbdsc",
    torque_limit: Sequence[float] | np.ndarray | str | None = "urdf",
    seed: int = 0,
    storage: str | None = None,
    executor: Any = None,
    space: Mapping[str, Any] | None = None,
    workers: int | None = None,
    parallel: int = 1,
    stages: int = 2,
    prune: bool = True,
    study_name: str | None = None,
    dt: float = 1e-3,
    t_settle: float = 1.0,
    progress: bool | Callable[[dict[str, Any]], None] = True,
) -> Tuning:
    """Search the gains and settings of ``controller`` for ``robot`` over uncertain plants.

    Parameters
    ----------
    robot : Robot, str or path
        As ``sweep`` takes it.
    q_d : reference, optional
        As in ``track``; default :func:`~afbdsc_nlink.sim.reference_input.default_reference`.
    duration : float
        Horizon of every run [s].
    uncertainty : Uncertainty
        The distribution of the training plants.
    runs : int
        Training plants, the same ``runs`` draws (seeded by ``seed``) for every trial.
    trials : int
        The study's total of finished trials (complete, pruned, or refused by the controller):
        a call on a storage that already holds ``k`` runs ``trials - k`` more (none if
        ``k >= trials``).
    controller : {"afbdsc", "bafc"}
    torque_limit : "urdf", (n,) or None
        Actuator saturation of every run, as in ``sweep`` (default: the URDF's effort).
    seed : int
        Seeds the plants and the sampler; trial 0 is the paper's gains when the space holds
        them.
    storage : str, optional
        An Optuna storage URL: ``"sqlite:///tune.db"`` (a file: a second call continues the
        tune), a PostgreSQL or MySQL URL (several machines' tunes share the study). None: in
        memory.
    executor : None, concurrent.futures.Executor, dask.distributed.Client or str
        Where the batches run, as in ``sweep``: None is ``workers`` local processes for the
        whole tune; a Dask client or scheduler address sends each batch as a task.
    space : mapping, optional
        Overrides of :data:`~afbdsc_nlink.tuning.space.DEFAULT_SPACE` (see
        :mod:`~afbdsc_nlink.tuning.space`).
    workers : int, optional
        Local processes for ``executor=None`` (default one per core; 1: in this process).
    parallel : int
        Trials in flight at once (1: reproducible).
    stages : int
        Pruning stages (parts of the plants); 1 disables the pruning as ``prune=False`` does.
    prune : bool
        Stop a trial whose first stages are worse than the median.
    study_name : str, optional
        Default: one derived from the robot and everything the trials depend on, so a call
        with the same arguments and storage continues the same study.
    dt, t_settle : float
        Control period and start of the metrics window [s].
    progress : bool or callable(row)
        One INFO record per finished trial on the ``afbdsc_nlink.tuning.search`` logger
        (default; ``logging.basicConfig(level=logging.INFO)`` shows them, the command line
        does), none, or your callback with the trial's table row as a dict.

    Returns
    -------
    Tuning
    """
    optuna = require_tune_extra()
    require_sweep_extra()
    model, source = robot_of(robot)
    n = model.n
    if not isinstance(uncertainty, Uncertainty):
        raise InvalidInputError(
            f"uncertainty must be an Uncertainty(...), got {type(uncertainty).__name__}"
        )
    runs = integer("runs", runs, minimum=1)
    trials = integer("trials", trials, minimum=1)
    seed = integer("seed", seed, minimum=0)
    parallel = integer("parallel", parallel, minimum=1)
    stages = integer("stages", stages, minimum=1)
    dt = number("dt", dt, minimum=0.0, unit="s")
    t_settle = number("t_settle", t_settle, minimum=0.0, strict=False, unit="s")
    duration = number("duration", duration, minimum=0.0, unit="s")
    periods = duration / dt
    if periods < 1 or abs(periods - round(periods)) > 1e-6 * max(1.0, periods):
        raise InvalidInputError(
            f"duration {duration} s must be a whole number (>= 1) of control periods dt = {dt} s"
        )
    if t_settle >= duration:
        raise InvalidInputError(
            f"t_settle = {t_settle:g} s is not before the end of the runs ({duration:g} s)"
        )
    entry = controller_entry(controller)
    if not (entry.takes_gains and entry.batched):
        raise InvalidInputError(
            f"tune searches AfbdscGains: controller must be afbdsc or bafc, got {controller!r}"
        )
    check_executor(executor)
    storage = checked_storage(storage)  # before Optuna: the scheme, the folder, the file
    check_tune_progress(progress)
    clip = torque_limit_of(model, torque_limit)
    limit = None if clip is None else tuple(float(v) for v in clip)
    reference = default_reference(model) if q_d is None else as_reference(q_d, n)
    times = np.arange(round(periods) + 1) * dt
    samples = checked_samples(reference, times, n, model.joint_names)
    resolved = resolve_space(space, dt, clipped=limit is not None)
    draws = tuple(uncertainty.draws(runs, seed))
    stages = min(stages, runs) if prune else 1
    cuts = np.linspace(0, runs, stages + 1).round().astype(int)
    stage_bounds = tuple((int(a), int(b)) for a, b in zip(cuts[:-1], cuts[1:], strict=True))

    described: dict[str, Any] = {
        "default_reference": q_d is None,
        "duration": duration,
        "dt": dt,
        "t_settle": t_settle,
        "runs": runs,
        "seed": seed,
        "controller": controller,
        "uncertainty": describe_uncertainty(uncertainty),
        "torque_limit": None if limit is None else list(limit),
        "space": {k: list(v) if isinstance(v, tuple) else v for k, v in resolved.items()},
        "stages": [list(b) for b in stage_bounds],
        "version": __version__,
    }
    config, key = tune_identity(model, source, reference, samples, described)
    name = study_name or f"afbdsc-tune-{model.name}-{key[:12]}"

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        sampler = optuna.samplers.TPESampler(seed=seed, constant_liar=parallel > 1)
    optuna.logging.set_verbosity(optuna.logging.WARNING)

    def create(where: Any) -> Any:
        return optuna.create_study(
            storage=where, study_name=name, directions=["minimize", "minimize"],
            sampler=sampler, load_if_exists=True,
        )  # fmt: skip

    def setup(study: Any) -> None:
        held = study.user_attrs.get("config_key")
        if held is None:
            study.set_user_attr("config_key", key)
            study.set_user_attr("config", json.loads(json.dumps(config, default=repr)))
            study.set_user_attr("objectives", ["error_p95", "tv_median"])
        elif held != key:
            raise InvalidInputError(
                f"storage {masked(storage)!r} holds a study {name!r} of another tune (other "
                "robot, reference, plants, space or timing); give another study_name or storage"
            )
        ensure_paper_trial(study, paper_point(resolved), optuna)  # again if killed in it

    study = open_study(optuna, storage, create, setup)

    state = optuna.trial.TrialState
    finished = [
        t for t in study.trials
        if t.state in (state.COMPLETE, state.PRUNED) or "refused" in t.user_attrs
    ]  # fmt: skip
    todo = max(0, trials - len(finished))
    if todo:
        with BatchExecutor(executor, workers) as (where, count):
            plan = TunePlan(
                robot=model, reference=reference, controller=controller, duration=duration,
                dt=dt, t_settle=t_settle, draws=draws, torque_limit=limit,
                stages=stage_bounds,
                batch_size=max(1, math.ceil(max(b - a for a, b in stage_bounds) / count)),
            )  # fmt: skip
            _search(optuna, study, plan, model, resolved, todo, parallel, where, prune, progress)
    return Tuning(study=study, config=config, space=resolved, robot=model, q_d=q_d,
                  uncertainty=uncertainty, storage=storage)  # fmt: skip


def _search(
    optuna: Any,
    study: Any,
    plan: TunePlan,
    model: Robot,
    space: Mapping[str, Any],
    todo: int,
    parallel: int,
    where: Any,
    prune: bool,
    progress: Any,
) -> None:
    """The ask/tell loop: ``parallel`` trials in flight, told as they finish."""
    state = optuna.trial.TrialState
    report = _reporter(progress, todo)
    inflight: dict[cf.Future[Any], Any] = {}
    threads = cf.ThreadPoolExecutor(max_workers=parallel)
    try:
        while todo or inflight:
            while todo and len(inflight) < parallel:
                trial = study.ask()
                point = suggest(trial, space)
                todo -= 1
                try:  # a combination the controller refuses (checked here, not in a worker)
                    gains, settings = controller_of(point)
                    spec = ControllerSpec(plan.controller, gains, settings)
                    spec.build(model, plan.dt, plan.torque_limit)
                except InvalidInputError as exc:
                    trial.set_user_attr("refused", str(exc))
                    report(study.tell(trial, state=state.FAIL))
                    continue
                others = [
                    t.user_attrs.get("stage_errors", [])
                    for t in study.get_trials(deepcopy=False, states=(state.COMPLETE,))
                ]
                future = threads.submit(evaluate, plan, spec, others, prune, where, PRUNE_STARTUP)
                inflight[future] = trial
            done, _ = cf.wait(inflight, return_when=cf.FIRST_COMPLETED)
            for future in sorted(done, key=lambda f: inflight[f].number):
                trial = inflight[future]
                outcome = future.result()  # a batch that raised: the trial is told FAIL below
                del inflight[future]
                for k, v in outcome["attrs"].items():
                    trial.set_user_attr(k, v)
                if outcome["pruned"]:
                    frozen = study.tell(trial, state=state.PRUNED)
                else:
                    frozen = study.tell(trial, outcome["values"])
                report(frozen)
    except BaseException:
        for future, trial in inflight.items():
            future.cancel()
            study.tell(trial, state=state.FAIL, skip_if_finished=True)
        raise
    finally:  # interrupted: no wait for the trials in flight (the pool cancels their batches)
        threads.shutdown(wait=not inflight, cancel_futures=True)


def _reporter(progress: Any, total: int) -> Callable[[Any], None]:
    count = [0]

    def line(frozen: Any) -> None:
        count[0] += 1
        attrs = frozen.user_attrs
        if "refused" in attrs:
            if progress and not callable(progress):
                _log.info("tune: trial %d (%d/%d) refused by the controller: %s",
                          frozen.number, count[0], total, attrs["refused"])  # fmt: skip
            elif callable(progress):
                progress({"number": frozen.number, "state": frozen.state.name, **attrs})
            return
        if callable(progress):
            progress({"number": frozen.number, "state": frozen.state.name,
                      "values": frozen.values, **attrs})  # fmt: skip
            return
        if not progress:
            return
        values = (
            f"p95 {frozen.values[0]:.3g} rad, TV {frozen.values[1]:.3g} N·m"
            if frozen.values
            else f"pruned at p95 {attrs['stage_errors'][-1]:.3g} rad"
        )
        _log.info(
            "tune: trial %d (%d/%d) %s: %s; %d plants, %.1f s",
            frozen.number,
            count[0],
            total,
            frozen.state.name.lower(),
            values,
            attrs["plants_run"],
            attrs["wall_s"],
        )

    return line
