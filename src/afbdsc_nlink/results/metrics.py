"""The metrics of a run (``docs/protocol.md``), computed from every sample, not from the log.

Per joint: RMSE and max ``|e|`` over ``t ≥ t_settle`` [rad]; max ``|τ|`` over the whole run
[N·m]; the total variation ``Σ|τ_{k+1} − τ_k|`` over consecutive samples both in the window
[N·m] (chattering); the fraction of samples whose torque was clipped; and the final ``‖θ‖``.
The keys (:data:`METRIC_NAMES`) are the same whatever the window; the window is
``result.info["t_settle"]`` (and :attr:`~afbdsc_nlink.results.Metrics.window_s`).

:class:`MetricsStream` accumulates them while a simulation runs, a block of samples at a time,
so they are the same whatever is logged; :func:`compute_metrics` computes them from arrays.
Both sum in sample order, so they agree bit for bit on the same samples.
"""

from __future__ import annotations

import math
import re
import warnings
from collections.abc import Mapping
from typing import Any

import numpy as np

from ..errors import InvalidInputError, ShortRunWarning

__all__ = [
    "METRIC_NAMES",
    "RATE_METRICS",
    "MetricsStream",
    "compute_metrics",
    "effort_ratios",
    "first_window_sample",
    "metric_names",
    "upgrade_keys",
    "windowed_key",
]

#: Samples at t >= t_settle − this fraction of a period count as "after t_settle" (float slack).
TIME_SLACK = 1e-6


#: The per-joint metrics a run and a study's table always have, in this order.
METRIC_NAMES = ("rmse", "max_abs_error", "max_abs_tau", "tau_total_variation")

#: The metrics of the commanded torque's rate ``|τ_c,k+1 − τ_c,k| / dt`` [N·m/s], over the whole
#: run: its largest value per joint and, with a rate limit, the fraction of the sample pairs
#: above it. On what the controller commands, before an actuation filters or limits it.
RATE_METRICS = ("max_tau_rate", "rate_exceeded_fraction")

#: The metrics measured over the window ``t >= t_settle`` (the others over the whole run).
WINDOWED = ("rmse", "max_abs_error", "tau_total_variation")

#: ``rmse_after_1s`` and the like: the keys of releases that named the window in the key.
_WINDOWED_KEY = re.compile(r"^(rmse|max_abs_error|tau_total_variation)_after_(.+)s$")


def metric_names(t_settle: float | None = None) -> tuple[str, ...]:
    """The keys of the per-joint metrics (:data:`METRIC_NAMES`).

    The same for every window: a ``t_settle`` [s] may be given (as callers written when the
    keys named it do) and changes nothing.
    """
    return METRIC_NAMES


def windowed_key(key: str) -> tuple[str, float] | None:
    """``(name, t_settle)`` of a key that names its window (``rmse_after_0.5s``), else None."""
    match = _WINDOWED_KEY.match(key)
    if match is None:
        return None
    try:
        return match.group(1), float(match.group(2))
    except ValueError:
        return None


def upgrade_keys(values: Mapping[str, Any]) -> tuple[dict[str, Any], float | None]:
    """Metrics whose keys name their window (an older file) under today's keys.

    Returns the metrics under :data:`METRIC_NAMES` and the window ``t_settle`` [s] their keys
    named (None if no key named one: the metrics are already today's).

    Raises
    ------
    InvalidInputError
        Two keys name different windows (``rmse_after_1s`` beside ``rmse_after_0.5s``).
    """
    out: dict[str, Any] = {}
    windows: set[float] = set()
    for key, value in values.items():
        old = windowed_key(key)
        if old is None:
            out[key] = value
        else:
            out[old[0]] = value
            windows.add(old[1])
    if len(windows) > 1:
        raise InvalidInputError(
            f"metrics name {len(windows)} windows ({sorted(windows)} s): expected one t_settle"
        )
    return out, (windows.pop() if windows else None)


def warn_empty_window(t_settle: float, t_end: float) -> None:
    """Say that a run ended before its metrics window (its error metrics are NaN)."""
    warnings.warn(
        f"The run ends at t = {t_end:g} s, before the metrics window t >= {t_settle:g} s "
        "starts: the error and chattering metrics are NaN",
        ShortRunWarning,
        stacklevel=3,
    )


def effort_ratios(effort_limit: np.ndarray, max_abs_tau: np.ndarray) -> np.ndarray:
    """``max |τ_i| / effort_i`` per joint, ``(..., n)``; NaN where the URDF gives no limit.

    The one measure of "asked more than the actuators give" (> 1) that a run's warning, a
    study's ``effort_ratio`` column and the command line report.
    """
    effort = np.asarray(effort_limit, dtype=float)
    known = np.isfinite(effort) & (effort > 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.asarray(max_abs_tau, dtype=float) / np.where(known, effort, np.nan)
    return np.where(known, ratio, np.nan)


def first_window_sample(dt: float, t_settle: float) -> int:
    """The first sample index ``k`` with ``k dt >= t_settle`` (up to :data:`TIME_SLACK`)."""
    dt, t_settle = float(dt), float(t_settle)
    threshold = t_settle - TIME_SLACK * dt
    k = max(0, math.ceil(threshold / dt))
    if k >= 2**52:  # past float's integers k*dt no longer moves with k: no run reaches it
        return k
    while k > 0 and (k - 1) * dt >= threshold:
        k -= 1
    while k * dt < threshold:
        k += 1
    return k


class MetricsStream:
    """Accumulates the metrics of ``B`` runs sampled together; a run may stop (diverge) early.

    Blocks are ``(c, R, n)`` for the ``R`` runs still going, named by their indices ``rows``
    into the batch; runs leave, none join. Every sum runs in sample order, element by
    element, so a run's metrics do not depend on the others (one run is ``B = 1``), and
    :func:`compute_metrics` gives the same bits from the arrays.

    Parameters
    ----------
    batch, n : int
        Runs and joints.
    dt, t_settle : float
        Sample period and start of the window [s].
    """

    def __init__(
        self,
        batch: int,
        n: int,
        dt: float,
        t_settle: float = 1.0,
        saturation: bool = False,
        rate_limit: np.ndarray | None = None,
    ) -> None:
        self.k_settle = first_window_sample(dt, t_settle)
        self.batch, self.n, self.dt, self.t_settle = batch, n, float(dt), float(t_settle)
        self.samples = np.zeros(batch, dtype=np.int64)
        self.window_samples = np.zeros(batch, dtype=np.int64)
        self._sumsq = np.zeros((batch, n))
        self._max_e = np.zeros((batch, n))
        self._max_tau = np.zeros((batch, n))
        self._tv = np.zeros((batch, n))
        self._last_tau = np.zeros((batch, n))
        self._window_started = False
        self._sat = np.zeros((batch, n)) if saturation else None
        self._max_rate = np.zeros((batch, n))
        self._last_cmd = np.zeros((batch, n))
        self._rate_pairs = np.zeros(batch, dtype=np.int64)
        self._rate_limit = None if rate_limit is None else np.asarray(rate_limit, dtype=float)
        self._over = np.zeros((batch, n))

    def add(
        self,
        k0: int,
        e: np.ndarray,
        tau: np.ndarray,
        rows: np.ndarray,
        saturated: np.ndarray | None = None,
        commanded: np.ndarray | None = None,
    ) -> None:
        """Samples ``k0 … k0 + c − 1`` of the runs ``rows``: ``e``, ``tau`` ``(c, R, n)``.

        ``saturated`` ``(c, R, n)``: where the torque was clipped (with ``saturation``).
        ``commanded`` ``(c, R, n)``: the torque the controller commanded, when an actuation
        made ``tau`` (what reached the joints) differ from it; the rates are of it.
        """
        count = e.shape[0]
        if count == 0:
            return
        cmd = tau if commanded is None else commanded
        pairs_c = np.concatenate((self._last_cmd[rows][None], cmd)) if k0 > 0 else cmd
        if pairs_c.shape[0] > 1:
            rate = np.abs(np.diff(pairs_c, axis=0)) / self.dt
            self._max_rate[rows] = np.maximum(self._max_rate[rows], np.max(rate, axis=0))
            self._rate_pairs[rows] += rate.shape[0]
            if self._rate_limit is not None:
                self._over[rows] += np.count_nonzero(rate > self._rate_limit, axis=0)
        self._last_cmd[rows] = cmd[-1]
        self._max_tau[rows] = np.maximum(self._max_tau[rows], np.max(np.abs(tau), axis=0))
        if self._sat is not None and saturated is not None:
            self._sat[rows] += np.count_nonzero(saturated, axis=0)
        self.samples[rows] += count
        first = max(0, self.k_settle - k0)
        if first >= count:
            return
        ew = e[first:]
        tw = tau[first:]
        self.window_samples[rows] += ew.shape[0]
        self._sumsq[rows] = np.add.reduce(
            np.concatenate((self._sumsq[rows][None], ew * ew)), axis=0
        )
        self._max_e[rows] = np.maximum(self._max_e[rows], np.max(np.abs(ew), axis=0))
        pairs = np.concatenate((self._last_tau[rows][None], tw)) if self._window_started else tw
        if pairs.shape[0] > 1:
            steps = np.abs(np.diff(pairs, axis=0))
            self._tv[rows] = np.add.reduce(np.concatenate((self._tv[rows][None], steps)), axis=0)
        self._last_tau[rows] = tw[-1]
        self._window_started = True

    def result(self, theta_norm_final: np.ndarray) -> dict[str, np.ndarray]:
        """The metrics of every run: per-joint ``(B, n)`` arrays and ``theta_norm_final`` ``(B,)``.

        NaN where a run's window is empty (it ended, or diverged, before ``t_settle``).
        """
        rmse, emax, tmax, tv = METRIC_NAMES
        empty = (self.window_samples == 0)[:, None]
        count = np.maximum(self.window_samples, 1)[:, None]
        none = (self.samples == 0)[:, None]
        out = {
            rmse: np.where(empty, np.nan, np.sqrt(self._sumsq / count)),
            emax: np.where(empty, np.nan, self._max_e),
            tmax: np.where(none, np.nan, self._max_tau),
            tv: np.where(empty, np.nan, self._tv),
            "theta_norm_final": np.asarray(theta_norm_final, dtype=float),
        }
        if self._sat is not None:
            samples = np.maximum(self.samples, 1)[:, None]
            out["saturated_fraction"] = np.where(none, np.nan, self._sat / samples)
        no_pair = (self._rate_pairs == 0)[:, None]
        out["max_tau_rate"] = np.where(no_pair, np.nan, self._max_rate)
        if self._rate_limit is not None:
            pairs = np.maximum(self._rate_pairs, 1)[:, None]
            out["rate_exceeded_fraction"] = np.where(no_pair, np.nan, self._over / pairs)
        return out


def compute_metrics(
    t: np.ndarray,
    e: np.ndarray,
    tau: np.ndarray,
    theta_norm: np.ndarray,
    t_settle: float = 1.0,
    saturated: np.ndarray | None = None,
    commanded: np.ndarray | None = None,
    rate_limit: np.ndarray | None = None,
) -> dict[str, Any]:
    """The metrics of samples ``t`` ``(K,)``, ``e`` and ``tau`` ``(K, n)``, ``theta_norm`` ``(K,)``.

    The window is ``t ≥ t_settle`` (inclusive, with a slack of 1e-6 of a sample period for
    rounding); the keys are the same whatever ``t_settle`` (:data:`METRIC_NAMES`). A window
    with no sample gives NaN and a :class:`~afbdsc_nlink.errors.ShortRunWarning`.

    Returns
    -------
    dict
        ``rmse``, ``max_abs_error`` [rad] over the window; ``max_abs_tau`` over the whole
        run [N·m]; ``tau_total_variation`` [N·m] over the window; ``theta_norm_final``; and
        ``saturated_fraction`` per joint when ``saturated`` is given; ``max_tau_rate``
        [N·m/s] of ``commanded`` (default ``tau``) over consecutive samples, and
        ``rate_exceeded_fraction`` with a ``rate_limit`` ``(n,)`` [N·m/s]
        (:data:`RATE_METRICS`).
    """
    t = np.asarray(t, dtype=float)
    if t.size == 0:
        raise InvalidInputError("Cannot compute metrics of an empty result")
    dt = float(t[1] - t[0]) if t.size > 1 else 1.0
    window = t >= t_settle - TIME_SLACK * dt
    rmse, emax, tmax, tv = METRIC_NAMES
    n = e.shape[1]
    out: dict[str, Any] = {}
    if window.any():
        ew, tw = e[window], tau[window]
        out[rmse] = np.sqrt(np.mean(ew * ew, axis=0)).tolist()
        out[emax] = np.max(np.abs(ew), axis=0).tolist()
        tv_value = np.sum(np.abs(np.diff(tw, axis=0)), axis=0).tolist()
    else:
        warn_empty_window(t_settle, float(t[-1]))
        out[rmse] = [float("nan")] * n
        out[emax] = [float("nan")] * n
        tv_value = [float("nan")] * n
    out[tmax] = np.max(np.abs(tau), axis=0).tolist()
    out[tv] = tv_value
    out["theta_norm_final"] = float(theta_norm[-1])
    if saturated is not None:
        out["saturated_fraction"] = np.mean(saturated, axis=0).tolist()
    cmd = np.asarray(tau if commanded is None else commanded, dtype=float)
    if cmd.shape[0] > 1:
        rate = np.abs(np.diff(cmd, axis=0)) / dt
        out["max_tau_rate"] = np.max(rate, axis=0).tolist()
        if rate_limit is not None:
            over = np.count_nonzero(rate > np.asarray(rate_limit, dtype=float), axis=0)
            out["rate_exceeded_fraction"] = (over / rate.shape[0]).tolist()
    else:
        out["max_tau_rate"] = [float("nan")] * n
        if rate_limit is not None:
            out["rate_exceeded_fraction"] = [float("nan")] * n
    return out
