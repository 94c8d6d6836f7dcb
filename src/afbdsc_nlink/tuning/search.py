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
import math
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from .._log import get_logger
from .._validate import integer, meta, number
from .._version import __version__
from ..errors import InvalidInputError
from ..model import Robot
from ..registry import controller_entry
from ..runs import torque_limit_of
from ..scenario import NOT_GIVEN, Scenario, scenario_of
from ..scenario_checks import check_progress, settle_window, whole_periods
from ..sim.plant_spec import start_offsets
from ..sim.reference_input import as_reference, checked_samples, default_reference
from ..sim.signal_rows import check_delays
from ..sim.simulate import rate_limit_of
from ..sim.uncertainty import Uncertainty
from ..study.executors import check_executor
from ..study.study import require_sweep_extra
from ..study.sweep import signal_info, signal_limit
from .config import describe_uncertainty
from .extra import require_tune_extra
from .identity import open_tune_study, tune_identity
from .objective import RateConstraint, rate_constraint
from .pool import BatchExecutor, robot_of
from .result import Tuning
from .space import resolve_space, spec_of, suggest
from .storage import checked_storage
from .trial import TunePlan, evaluate

__all__ = ["PRUNE_STARTUP", "RateConstraint", "Search", "check_tunable", "tune"]

_log = get_logger(__name__)

#: Completed trials a stage needs before the pruning rule applies there.
PRUNE_STARTUP = 5


@dataclass(frozen=True)
class Search:
    """How a tune searches, beside what it runs (its :class:`~afbdsc_nlink.scenario.Scenario`).

    Parameters
    ----------
    space : mapping, optional
        Overrides of :data:`~afbdsc_nlink.tuning.space.DEFAULT_SPACE` (see
        :mod:`~afbdsc_nlink.tuning.space`).
    parallel : int
        Trials in flight at once (1: reproducible).
    stages : int
        Pruning stages (parts of the plants); 1 disables the pruning as ``prune=False`` does.
    prune : bool
        Stop a trial whose first stages are worse than the median.
    study_name : str, optional
        Default: one derived from the robot and everything the trials depend on, so a call
        with the same arguments and storage continues the same study.
    max_rate_exceeded : float, optional
        A constraint (Optuna's ``constraints_func``): a trial whose pooled fraction of
        commanded-torque samples above the robot's torque-rate limit (over its feasible
        plants; :func:`~afbdsc_nlink.tuning.objective.rate_attrs`) is above this, e.g.
        0.01, is infeasible, not merely worse; the best gains are then a feasible trial's.
        None: no constraint.
    """

    space: Mapping[str, Any] | None = None
    parallel: int = field(default=1, metadata=meta("trials in flight at once", "", 1.0, False))
    stages: int = field(default=2, metadata=meta("pruning stages", "", 1.0, False))
    prune: bool = True
    study_name: str | None = None
    max_rate_exceeded: float | None = field(
        default=None,
        metadata=meta("largest fraction of samples above the torque-rate limit", "", 0.0, False),
    )

    def __post_init__(self) -> None:
        integer("parallel", self.parallel, minimum=1)
        integer("stages", self.stages, minimum=1)
        if self.max_rate_exceeded is not None:
            value = number("max_rate_exceeded", self.max_rate_exceeded, minimum=0.0, strict=False)
            if value > 1.0:
                raise InvalidInputError(
                    f"max_rate_exceeded is a fraction in [0, 1], got {value!r}",
                    field="max_rate_exceeded", value=value,
                )  # fmt: skip
            object.__setattr__(self, "max_rate_exceeded", value)
        if self.space is not None and not isinstance(self.space, Mapping):
            raise InvalidInputError(
                f"space must be a mapping of overrides, got {self.space!r}", field="space"
            )


def tune(
    scenario: Scenario | Robot | str | os.PathLike[str],
    q_d: Any = NOT_GIVEN,
    duration: Any = NOT_GIVEN,
    *,
    trials: int = 100,
    runs: int = 64,
    seed: int = 0,
    storage: str | None = None,
    executor: Any = None,
    workers: int | None = None,
    search: Search | None = None,
    progress: bool | Callable[[int, int], None] = True,
    **shorthands: Any,
) -> Tuning:
    """Search the gains and settings of a scenario's controller over its uncertain plants.

    ``tune(scenario, trials=..., runs=...)``, or the flat form ``tune(robot, q_d, duration,
    uncertainty=..., controller=..., torque_limit=...)`` with the words of ``track``
    (:func:`~afbdsc_nlink.scenario.scenario_of`); the fields of :class:`Search` may be
    given flat too (``parallel=2``), not beside ``search=``.

    Parameters
    ----------
    scenario : Scenario, or the robot of the flat form
        What every trial runs: its one controller (by name; one with a batched form and
        AFBDSC gains or a tune space: ``afbdsc``, ``bafc``, ``slotine_li``, ``sliding_mode``;
        its gains are what is searched), its ``uncertainty`` (the distribution of the
        training plants; default the nominal one), its ``timing`` (``dt``, ``t_settle``; one
        plant step per period, no log) and its torque limit (default none, as in every verb:
        give ``torque_limit="urdf"`` to tune under the URDF's effort limits, where the
        anti-windup schemes act).
    q_d, duration, **shorthands
        The flat form, as in :func:`~afbdsc_nlink.tracking.track`.
    trials : int
        The study's total of finished trials (complete, pruned, or refused by the controller):
        a call on a storage that already holds ``k`` runs ``trials - k`` more (none if
        ``k >= trials``).
    runs : int
        Training plants, the same ``runs`` draws (seeded by ``seed``) for every trial.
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
    workers : int, optional
        Local processes for ``executor=None`` (default one per core; 1: in this process).
    search : Search, optional
        The space, the trials in flight, the pruning and the study's name.
    progress : bool or callable(done, total)
        One INFO record per finished trial on the ``afbdsc_nlink.tuning.search`` logger
        (default; ``logging.basicConfig(level=logging.INFO)`` shows them, the command line
        does), none, or your callback: ``done`` of this call's ``total`` trials (the
        trial's row is ``tuning.table`` after).

    Returns
    -------
    Tuning
    """
    optuna = require_tune_extra()
    require_sweep_extra()
    search = _search_of(search, shorthands)
    sc = scenario_of(scenario, q_d, duration, **shorthands)
    check_tunable(sc)
    model, source = robot_of(sc.robot)
    n = model.n
    uncertainty = Uncertainty() if sc.uncertainty is None else sc.uncertainty
    runs = integer("runs", runs, minimum=1)
    trials = integer("trials", trials, minimum=1)
    seed = integer("seed", seed, minimum=0)
    check_progress(progress, bar=True)
    dt, t_settle, duration = sc.timing.dt, sc.timing.t_settle, float(sc.duration)
    steps = whole_periods(duration, dt)
    settle_window(t_settle, duration)
    controller = sc.specs[0].name
    check_executor(executor)
    storage = checked_storage(storage)  # before Optuna: the scheme, the folder, the file
    clip = torque_limit_of(model, sc.torque_limit)
    limit = None if clip is None else tuple(float(v) for v in clip)
    reference = default_reference(model) if sc.reference is None else as_reference(sc.reference, n)
    times = np.arange(steps + 1) * dt
    samples = checked_samples(reference, times, n, model.joint_names)
    resolved = resolve_space(search.space, dt, clipped=limit is not None, controller=controller)
    draws = tuple(uncertainty.draws(runs, seed))
    start_offsets(samples[0][0], draws)  # q(0) inside the divergence bound, refused here
    stages = min(search.stages, runs) if search.prune else 1
    cuts = np.linspace(0, runs, stages + 1).round().astype(int)
    stage_bounds = tuple((int(a), int(b)) for a, b in zip(cuts[:-1], cuts[1:], strict=True))
    rate_limit = signal_limit(sc, n)
    allowed = search.max_rate_exceeded
    if allowed is not None and rate_limit is None and rate_limit_of(None, model, n) is None:
        raise InvalidInputError(
            f"max_rate_exceeded needs a torque-rate limit: {model.name} has none known; give "
            "torque_rate_limit=[...] N·m/s",
            field="max_rate_exceeded", value=allowed,
        )  # fmt: skip
    check_delays(sc.sensing, sc.actuation, draws, steps)  # refused here, not in a worker
    signals = {
        "sensing": sc.sensing, "actuation": sc.actuation, "torque_rate_limit": rate_limit,
        "error_bound": sc.error_bound, "torque_bound": sc.torque_bound,
    }  # fmt: skip

    described: dict[str, Any] = {
        "default_reference": sc.reference is None,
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
        **signal_info(sc),  # only what is given: the keys of today's tunes stay
    }
    if allowed is not None:
        described["max_rate_exceeded"] = allowed
    config, key = tune_identity(model, source, reference, samples, described)
    name = search.study_name or f"afbdsc-tune-{model.name}-{key[:12]}"
    study = open_tune_study(
        optuna, storage, name, key, config, resolved, seed, search.parallel, allowed
    )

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
                signals={k: v for k, v in signals.items() if v is not None},
            )  # fmt: skip
            _search(optuna, study, plan, model, resolved, todo, search.parallel, where,
                    search.prune, progress, allowed)  # fmt: skip
    return Tuning(study=study, config=config, space=resolved, robot=model, q_d=sc.reference,
                  uncertainty=uncertainty, storage=storage)  # fmt: skip


def _search_of(search: Search | None, shorthands: dict[str, Any]) -> Search:
    """``search``, or the one its fields given flat describe (taken out of ``shorthands``)."""
    flat = {f.name: shorthands.pop(f.name) for f in fields(Search) if f.name in shorthands}
    if search is None:
        return Search(**flat)
    if not isinstance(search, Search):
        raise InvalidInputError(f"search must be a Search(...), got {search!r}", field="search")
    if flat:
        name = next(iter(flat))
        raise InvalidInputError(
            f"Give either search= or its shorthand {name}=, not both", field=name,
            value=flat[name],
        )  # fmt: skip
    return search


def check_tunable(sc: Scenario) -> None:
    """Refuse what a tune's trials cannot run (they are a sweep's batches, one plant step).

    :func:`tune` calls it first; a caller that prepares files for a tune (its storage's
    folder) calls it before, so that nothing is made for a tune that cannot run.
    """
    for name in ("model_error", "friction", "plant", "q0", "dq0", "disturbance"):
        if getattr(sc, name) is not None:
            raise InvalidInputError(
                f"tune samples its plants from the uncertainty; {name}= is not a tune's",
                field=name, value=getattr(sc, name),
            )  # fmt: skip
    if sc.engine != "pinocchio" or sc.disturbance_level != "acceleration":
        which = "engine" if sc.engine != "pinocchio" else "disturbance_level"
        raise InvalidInputError(
            f"tune runs the pinocchio engine's plants with the paper's acceleration "
            f"disturbance; {which}={getattr(sc, which)!r} is not a tune's",
            field=which, value=getattr(sc, which),
        )  # fmt: skip
    for name in ("plant_dt", "log_every"):
        if getattr(sc.timing, name) is not None:
            raise InvalidInputError(
                f"tune steps the plant once per control period and logs nothing; leave "
                f"{name} out",
                field=f"timing.{name}", value=getattr(sc.timing, name),
            )  # fmt: skip
    specs = sc.specs
    entry = controller_entry(specs[0].name)
    if (
        len(specs) != 1
        or not ((entry.takes_gains or entry.tune_space is not None) and entry.batched)
        or (specs[0].gains is not None or specs[0].settings is not None or specs[0].options)
    ):
        raise InvalidInputError(
            "tune searches a controller's gains: controller must be one name, afbdsc, bafc, "
            f"slotine_li or sliding_mode (its gains are searched), got {[s.key for s in specs]}",
            field="controller", value=specs,
        )  # fmt: skip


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
    allowed: float | None = None,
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
                    spec = spec_of(plan.controller, point)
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
                if allowed is not None and hasattr(trial, "set_constraint"):
                    trial.set_constraint(
                        "rate_exceeded", rate_constraint(outcome["attrs"], allowed)
                    )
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
        if callable(progress):
            progress(count[0], total)
            return
        if "refused" in attrs:
            if progress:
                _log.info("tune: trial %d (%d/%d) refused by the controller: %s",
                          frozen.number, count[0], total, attrs["refused"])  # fmt: skip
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
