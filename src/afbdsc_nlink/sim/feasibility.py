"""Which plants are holdable at all: the torque a perfect controller would need along ``q_d``.

A plant's *required effort* is ``max_k max_i |τ*_i(t_k)| / limit_i`` over the control samples
``t_k`` of the run, where ``τ*(t) = ID(q_d, q̇_d, q̈_d) − f(t, q_d) + friction(q̇_d)`` is the
true plant's inverse dynamics along the reference, with its disturbance and friction: the
torque with which the plant would follow ``q_d`` exactly from ``q_d(0)`` (eq. 2 solved for
``τ``). It depends on the plant and ``q_d`` only, not on the controller, so a diverged run
has one too. Above 1, no controller can hold the plant on ``q_d`` within the limits; it is a
lower bound on the torque a controller needs (a controller also spends torque on its own
transient and on the initial error), hence the default threshold :data:`FEASIBLE_EFFORT`.

The limits (:func:`effort_limits`) are the run's ``torque_limit`` if it has one (the torque
is clipped there: that is what the actuators give), else the model's URDF effort limits;
a joint without a finite limit > 0 is not counted, and a plant with no such joint, or one
whose inverse dynamics is not known (a foreign plant without ``required_torque``), has NaN:
its feasibility is unknown. ``docs/design.md`` ("Feasibility") says how ``τ*`` is computed
for each kind of plant.

Beside it, the *required rate* ``max_k max_i |τ*_i(t_{k+1}) − τ*_i(t_k)| / (dt ρ_i)`` against a
torque-rate limit ``ρ`` [N·m/s] (libfranka's 1000 on a Panda): above 1 the interface must
distort even a perfect controller's torque. A plant is feasible in effort and, with a rate
limit, feasible in rate; both thresholds are :data:`FEASIBLE_EFFORT` (the same margin).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..model import NominalModel
from ..results.metrics import effort_ratios
from .batch_plant import BatchPlant
from .loop import BLOCK
from .plant import PlantRows
from .reference import Reference
from .reference_input import checked_samples

__all__ = [
    "FEASIBLE_EFFORT",
    "effort_limits",
    "effort_metrics",
    "required_demands",
    "required_effort",
    "required_torques",
    "worst_joint",
]

#: A plant is feasible when its required effort is at most this: the reference alone may use
#: 90 % of the actuators, leaving 10 % for what τ* leaves out (the controller's feedback on
#: its initial error and transient, the disturbance it has not yet learnt, its rounding).
FEASIBLE_EFFORT = 0.9


def effort_limits(torque_limit: np.ndarray | None, model: Any) -> np.ndarray | None:
    """The limits ``(n,)`` [N·m] a plant's required effort is measured against, or None.

    The run's ``torque_limit`` if given (the torque is clipped there), else ``model``'s
    effort limits when it is a :class:`~afbdsc_nlink.model.NominalModel` (the URDF's;
    :func:`~afbdsc_nlink.results.metrics.effort_ratios` ignores a joint whose limit is not
    finite and > 0), else None (no limits: the required effort is NaN).
    """
    if torque_limit is not None:
        return np.asarray(torque_limit, dtype=float)
    if isinstance(model, NominalModel):
        return np.asarray(model.effort_limit, dtype=float)
    return None


def required_torques(
    plants: Any, times: np.ndarray, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray
) -> np.ndarray:
    """``τ*`` ``(K, B, n)`` [N·m] of every plant along one trajectory ``(K, n)`` at ``times``.

    Our :class:`~afbdsc_nlink.sim.batch_plant.BatchPlant` inverts its own forward model
    (:meth:`~afbdsc_nlink.sim.batch_plant.BatchPlant.required_torque_along`); a foreign plant
    in :class:`~afbdsc_nlink.sim.plant.PlantRows` is asked ``required_torque(t, q, dq, ddq)``
    ``-> (n,)`` at each sample if it has one (MuJoCo's does, by ``mj_inverse``), else its
    ``τ*`` is NaN.
    """
    if isinstance(plants, BatchPlant):
        return plants.required_torque_along(times, q, dq, ddq)
    members = plants.plants if isinstance(plants, PlantRows) else [plants]
    out = np.full((len(times), len(members), q.shape[1]), np.nan)
    for j, plant in enumerate(members):
        inverse = getattr(plant, "required_torque", None)
        if callable(inverse):
            for k, t in enumerate(times):
                out[k, j] = inverse(float(t), q[k], dq[k], ddq[k])
    return out


def required_effort(
    plants: Any, reference: Reference, times: np.ndarray, limit: np.ndarray | None
) -> np.ndarray:
    """Per plant and joint, ``max_k |τ*_i(t_k)| / limit_i`` ``(B, n)`` over ``times`` ``(K,)``.

    Parameters
    ----------
    plants : BatchPlant or PlantRows
        The ``B`` plants of a run or a batch, before the loop steps them (a plant the loop
        dropped is no longer there).
    reference : Reference
        ``q_d``, evaluated at ``times`` a block of :data:`~afbdsc_nlink.sim.loop.BLOCK`
        samples at a time, as the loop does.
    times : (K,)
        The control samples [s].
    limit : (n,) or None
        :func:`effort_limits`; None gives NaN.

    Returns
    -------
    (B, n)
        NaN where the joint has no limit (or ``limit`` is None), or the plant no inverse
        dynamics; :func:`worst_joint` gives the plant's required effort.
    """
    return required_demands(plants, reference, times, limit, None)[0]


def required_demands(
    plants: Any,
    reference: Reference,
    times: np.ndarray,
    limit: np.ndarray | None,
    rate_limit: np.ndarray | None,
) -> tuple[np.ndarray, np.ndarray | None]:
    """:func:`required_effort` and the required rate ``(B, n)`` (None without a rate limit).

    The rate is ``max_k |τ*_{k+1} − τ*_k| / (t_{k+1} − t_k)`` over consecutive ``times``
    divided by ``rate_limit`` ``(n,)`` [N·m/s]; one pass over ``τ*`` for both.
    """
    n = int(plants.n)
    size = plants.size if isinstance(plants, BatchPlant) else len(plants.plants)
    if limit is None and rate_limit is None:
        return np.full((size, n), np.nan), None
    times = np.asarray(times, dtype=float)
    peak = np.zeros((size, n))
    peak_rate = np.zeros((size, n))
    last: np.ndarray | None = None
    for k0 in range(0, times.size, BLOCK):
        block = times[k0 : k0 + BLOCK]
        q, dq, ddq = checked_samples(reference, block, n)
        tau = required_torques(plants, block, q, dq, ddq)
        peak = np.maximum(peak, np.max(np.abs(tau), axis=0))  # NaN stays NaN
        if rate_limit is not None:
            span = times[max(k0 - 1, 0) : k0 + block.size]
            pairs = tau if last is None else np.concatenate((last[None], tau))
            if pairs.shape[0] > 1:
                rate = np.abs(np.diff(pairs, axis=0)) / np.diff(span)[:, None, None]
                peak_rate = np.maximum(peak_rate, np.max(rate, axis=0))
            last = tau[-1]
    effort = np.full((size, n), np.nan) if limit is None else effort_ratios(limit, peak)
    return effort, None if rate_limit is None else effort_ratios(rate_limit, peak_rate)


def worst_joint(ratios: np.ndarray) -> np.ndarray:
    """The largest value of each row ``(B, n) -> (B,)`` over the joints that are not NaN."""
    ratios = np.asarray(ratios, dtype=float)
    out = np.full(ratios.shape[0], np.nan)
    known = ~np.all(np.isnan(ratios), axis=1)
    out[known] = np.nanmax(ratios[known], axis=1)
    return out


def effort_metrics(
    ratios: np.ndarray, rate_ratios: np.ndarray | None = None
) -> dict[str, np.ndarray]:
    """The metrics of :func:`required_effort`'s ``(B, n)``, as the loop's metrics hold them.

    ``required_effort`` ``(B,)``, the worst joint's (a ``TrackingResult``'s float, a study's
    column), and ``required_effort_per_joint`` ``(B, n)``; NaN without limits. With the
    required rates of :func:`required_demands`, ``required_rate`` and
    ``required_rate_per_joint`` alike.
    """
    out = {"required_effort": worst_joint(ratios), "required_effort_per_joint": ratios}
    if rate_ratios is not None:
        out["required_rate"] = worst_joint(rate_ratios)
        out["required_rate_per_joint"] = rate_ratios
    return out
