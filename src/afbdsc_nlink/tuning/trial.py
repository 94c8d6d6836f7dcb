"""One trial of a tune: its plants in stages, the batches of each, pruned after a bad stage."""

from __future__ import annotations

import os
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..control.spec import ControllerSpec
from ..model import Robot
from ..sim.reference import Reference
from ..sim.uncertainty import PlantDraw
from ..study import BatchTask
from ..study.executors import execute
from .objective import objectives, rate_attrs, should_prune

__all__ = ["PRUNE_STARTUP", "TunePlan", "evaluate"]


#: Completed trials a stage needs before the pruning rule applies there (by default).
PRUNE_STARTUP = 5


@dataclass(frozen=True, eq=False)
class TunePlan:
    """What every trial of a tune runs: the plants, the reference, the timing, the cut.

    Attributes
    ----------
    robot : str, path or Robot
        What a batch task carries.
    reference : Reference
    controller : str
        A controller whose gains a tune searches: ``afbdsc``, ``bafc``, ``slotine_li``,
        ``sliding_mode`` (:func:`~afbdsc_nlink.tuning.space.spec_of` builds its trials).
    duration, dt, t_settle : float
        [s].
    draws : tuple of PlantDraw
        The training plants, in the order their stages run.
    torque_limit : tuple of n floats or None
        [N·m]; the torque is clipped.
    stages : tuple of (start, stop)
        The plants of each pruning stage.
    batch_size : int
        Runs per batch task.
    signals : mapping
        What every task gets of the scenario's signals: ``sensing``, ``actuation``,
        ``torque_rate_limit``, ``error_bound``, ``torque_bound`` (empty: perfect).
    """

    robot: str | os.PathLike[str] | Robot
    reference: Reference
    controller: str
    duration: float
    dt: float
    t_settle: float
    draws: tuple[PlantDraw, ...]
    torque_limit: tuple[float, ...] | None
    stages: tuple[tuple[int, int], ...]
    batch_size: int
    signals: Mapping[str, Any] = field(default_factory=dict)  # BatchTask's sensing=, ...

    def tasks(self, spec: ControllerSpec, stage: int) -> list[BatchTask]:
        """The batch tasks of one stage of a trial running ``spec``."""
        start, stop = self.stages[stage]
        out = []
        for a in range(start, stop, self.batch_size):
            b = min(stop, a + self.batch_size)
            out.append(
                BatchTask(
                    batch=a // self.batch_size, robot=self.robot, reference=self.reference,
                    controller=spec, dt=self.dt, duration=self.duration,
                    t_settle=self.t_settle, runs=tuple(range(a, b)),
                    draws=self.draws[a:b], torque_limit=self.torque_limit,
                    **self.signals,
                )
            )  # fmt: skip
        return out


def evaluate(
    plan: TunePlan,
    spec: ControllerSpec,
    others: Sequence[Sequence[float]],
    prune: bool,
    where: Any,
    startup: int = PRUNE_STARTUP,
) -> dict[str, Any]:
    """One trial: its stages in order, pruned after a bad one (runs in a thread).

    ``others`` are the completed trials' ``stage_errors``; ``startup`` how many of them a stage
    needs before the median rule prunes there. Returns ``pruned``, ``values`` (the two
    objectives) and the trial's user ``attrs``.
    """
    started = time.perf_counter()
    parts: list[dict[str, np.ndarray]] = []
    stage_errors: list[float] = []
    pruned = False
    for stage in range(len(plan.stages)):
        for _, columns in execute(plan.tasks(spec, stage), where, 1):
            parts.append(columns)
        error, tv, count = objectives(parts)
        stage_errors.append(error)
        last = stage == len(plan.stages) - 1
        if prune and not last and should_prune(error, stage, others, startup=startup):
            pruned = True
            break
    errs = np.concatenate([np.asarray(c["max_abs_error"], dtype=float) for c in parts])
    diverged = int(sum(int(np.sum(c["diverged"])) for c in parts))
    attrs = {
        "stage_errors": stage_errors,
        "plants_run": int(errs.size),
        "feasible_plants": count,
        "diverged": diverged,
        "within_1e-2": float(np.mean(np.nan_to_num(errs, nan=np.inf) <= 1e-2)),
        "wall_s": time.perf_counter() - started,
        **rate_attrs(parts),
    }
    return {"pruned": pruned, "values": [error, tv], "attrs": attrs}
