"""The closed-loop result: time series, the metrics of SPEC section 3, save and load."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .errors import InvalidInputError

__all__ = ["TrackingResult", "compute_metrics"]

#: Samples at t >= t_settle − this fraction of a period count as "after t_settle" (float slack).
_TIME_SLACK = 1e-6


def compute_metrics(
    t: np.ndarray,
    e: np.ndarray,
    tau: np.ndarray,
    theta_norm: np.ndarray,
    t_settle: float = 1.0,
    saturated: np.ndarray | None = None,
) -> dict[str, Any]:
    """The metrics of SPEC section 3 (per-joint lists, except ``theta_norm_final``).

    Parameters
    ----------
    t : (K,)
        Sample times [s].
    e : (K, n)
        Tracking error ``q − q_d`` [rad].
    tau : (K, n)
        Applied torque [N·m].
    theta_norm : (K,)
        Norm of all adaptive weights.
    t_settle : float
        Start of the "after" window [s]; the keys say ``after_1s`` for the default 1 s.
    saturated : (K, n) bool, optional
        Where the torque was clipped by an actuator limit.

    Returns
    -------
    dict
        ``rmse_after_1s``, ``max_abs_error_after_1s`` [rad]; ``max_abs_tau`` over the whole
        run [N·m]; ``tau_total_variation_after_1s`` ``Σ|τ_{k+1} − τ_k|`` over the window
        [N·m]; ``theta_norm_final``; and ``saturated_fraction`` per joint when known.
    """
    if t.size == 0:
        raise InvalidInputError("Cannot compute metrics of an empty result")
    dt = float(t[1] - t[0]) if t.size > 1 else 1.0
    window = t >= t_settle - _TIME_SLACK * dt
    if not window.any():
        window = np.zeros_like(window)
        window[-1] = True
    ew = e[window]
    tw = tau[window]
    out: dict[str, Any] = {
        "rmse_after_1s": np.sqrt(np.mean(ew * ew, axis=0)).tolist(),
        "max_abs_error_after_1s": np.max(np.abs(ew), axis=0).tolist(),
        "max_abs_tau": np.max(np.abs(tau), axis=0).tolist(),
        "tau_total_variation_after_1s": np.sum(np.abs(np.diff(tw, axis=0)), axis=0).tolist(),
        "theta_norm_final": float(theta_norm[-1]),
    }
    if saturated is not None:
        out["saturated_fraction"] = np.mean(saturated, axis=0).tolist()
    return out


@dataclass
class TrackingResult:
    """A closed-loop run, logged at the control samples (every ``log_every``-th one).

    Attributes
    ----------
    t : (K,)
        Sample times [s].
    q, dq : (K, n)
        Joint positions [rad] and velocities [rad/s] of the plant.
    q_d, dq_d : (K, n)
        Reference positions and velocities.
    tau : (K, n)
        Torque applied over the period that starts at each sample [N·m].
    theta_norm : (K,)
        Norm of all adaptive weights (0 for non-adaptive controllers).
    saturated : (K, n) bool or None
        Where the torque was clipped by actuator limits (None without limits).
    info : dict
        What produced the run (robot, controller, gains, settings, dt, ...), JSON-able.
    """

    t: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    q_d: np.ndarray
    dq_d: np.ndarray
    tau: np.ndarray
    theta_norm: np.ndarray
    saturated: np.ndarray | None = None
    info: dict[str, Any] = field(default_factory=dict)

    _ARRAYS = ("t", "q", "dq", "q_d", "dq_d", "tau", "theta_norm")

    @property
    def e(self) -> np.ndarray:
        """Tracking error ``q − q_d``, ``(K, n)`` [rad] (eq. 16)."""
        return self.q - self.q_d

    @property
    def n(self) -> int:
        """Number of joints."""
        return int(self.q.shape[1])

    def metrics_at(self, t_settle: float = 1.0) -> dict[str, Any]:
        """The metrics of SPEC section 3 with a chosen settling time [s]."""
        return compute_metrics(
            self.t, self.e, self.tau, self.theta_norm, t_settle, saturated=self.saturated
        )

    @property
    def metrics(self) -> dict[str, Any]:
        """The metrics of SPEC section 3 (window t >= 1 s); see :func:`compute_metrics`."""
        return self.metrics_at(1.0)

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write every array and ``info`` to ``.npz``; :meth:`load` returns them bit for bit."""
        p = Path(path)
        if p.suffix != ".npz":
            p = p.with_suffix(p.suffix + ".npz") if p.suffix else p.with_suffix(".npz")
        p.parent.mkdir(parents=True, exist_ok=True)
        arrays = {name: getattr(self, name) for name in self._ARRAYS}
        if self.saturated is not None:
            arrays["saturated"] = self.saturated
        np.savez(p, **arrays, info=np.array(json.dumps(self.info, default=_json_default)))
        return p

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> TrackingResult:
        """Read a result written by :meth:`save`."""
        p = Path(path)
        if not p.is_file():
            raise InvalidInputError(f"No result file {p}")
        with np.load(p, allow_pickle=False) as data:
            missing = [k for k in (*cls._ARRAYS, "info") if k not in data]
            if missing:
                raise InvalidInputError(f"{p} is not a TrackingResult file: missing {missing}")
            arrays = {k: data[k] for k in cls._ARRAYS}
            saturated = data["saturated"] if "saturated" in data else None
            info = json.loads(str(data["info"]))
        return cls(**arrays, saturated=saturated, info=info)

    def truncated(self, count: int) -> TrackingResult:
        """The first ``count`` samples (a copy)."""
        sat = None if self.saturated is None else self.saturated[:count].copy()
        arrays = {k: getattr(self, k)[:count].copy() for k in self._ARRAYS}
        return TrackingResult(**arrays, saturated=sat, info=dict(self.info))

    def animate(self, robot: Any = None, **kwargs: Any) -> Path | str:
        """Animate this run in meshcat; see :func:`afbdsc_nlink.viz.animate` for the options.

        ``result.animate(html="run.html")`` writes one offline HTML file;
        ``result.animate(live=True)`` serves it on 127.0.0.1. Needs the ``viz`` extra.
        """
        from .viz import animate

        return animate(self, robot, **kwargs)

    def __repr__(self) -> str:
        span = f"{self.t[0]:.3f}..{self.t[-1]:.3f} s" if self.t.size else "empty"
        ctrl = self.info.get("controller")
        return f"TrackingResult(n={self.n}, samples={self.t.size}, t={span}, controller={ctrl})"


def _json_default(obj: object) -> object:
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, Path):
        return str(obj)
    return repr(obj)
