"""The closed-loop result: the logged time series, the metrics of every sample, save and load."""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InvalidInputError
from .metrics import compute_metrics, warn_empty_window

__all__ = ["TrackingResult"]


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
    summary : dict or None
        The metrics of the default window (t >= 1 s) accumulated over *every* control
        sample while the run was simulated, whatever ``log_every`` kept; ``metrics``
        returns it. ``None`` for a result built by hand: the metrics then come from the log.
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
    summary: dict[str, Any] | None = None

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
        """The metrics (``docs/protocol.md``) of the logged samples with window ``t >= t_settle``.

        Keys are named after ``t_settle`` (``rmse_after_0.5s``). Computed from the log: with
        ``log_every > 1`` that is every ``log_every``-th sample; :attr:`metrics` is exact.
        """
        return compute_metrics(
            self.t, self.e, self.tau, self.theta_norm, t_settle, saturated=self.saturated
        )

    @property
    def metrics(self) -> dict[str, Any]:
        """The metrics of window t >= 1 s over every control sample (``docs/protocol.md``)."""
        if self.summary is not None:
            summary = dict(self.summary)
            if any(math.isnan(v) for v in summary.get("rmse_after_1s", [])):
                warn_empty_window(1.0, float(self.t[-1]) if self.t.size else 0.0)
            return summary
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
        if self.summary is not None:
            arrays["summary"] = np.array(json.dumps(self.summary))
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
            summary = json.loads(str(data["summary"])) if "summary" in data else None
        return cls(**arrays, saturated=saturated, info=info, summary=summary)

    def truncated(self, count: int, summary: dict[str, Any] | None = None) -> TrackingResult:
        """The first ``count`` logged samples (a copy), with the metrics ``summary`` of those."""
        sat = None if self.saturated is None else self.saturated[:count].copy()
        arrays = {k: getattr(self, k)[:count].copy() for k in self._ARRAYS}
        return TrackingResult(**arrays, saturated=sat, info=dict(self.info), summary=summary)

    def animate(self, robot: Any = None, **kwargs: Any) -> Path | str:
        """Animate this run in meshcat; see :func:`afbdsc_nlink.views.meshcat.animate`.

        ``result.animate(html="run.html")`` writes one offline HTML file;
        ``result.animate(live=True)`` serves it on 127.0.0.1. Needs the ``viz`` extra.
        """
        from ..views.meshcat import animate  # the view layer, imported only when asked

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
