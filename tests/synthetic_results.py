"""Results built by hand for the figure and notebook tests (no simulation)."""

from collections.abc import Mapping
from typing import Any

import numpy as np

import afbdsc_nlink as A


def synthetic_result(
    n: int = 7, duration: float = 2.0, dt: float = 1e-3, info: Mapping[str, Any] | None = None
) -> A.TrackingResult:
    """Sines for q_d, a small error (0 at t = 0), a chattering τ; joints named ``j1``..."""
    t = np.arange(0.0, duration + dt / 2, dt)
    k = t.size
    q_d = 0.3 * np.sin(np.outer(t, np.arange(1, n + 1)))
    e = 1e-3 * np.outer(np.sin(5.0 * t), np.ones(n))
    tau = np.outer(np.cos(t), np.arange(1.0, n + 1)) + 5.0 * (-1.0) ** np.arange(k)[:, None]
    return A.TrackingResult(
        t=t, q=q_d + e, dq=np.zeros((k, n)), q_d=q_d, dq_d=np.zeros((k, n)), tau=tau,
        theta_norm=np.zeros(k),
        info={**(info or {}), "joint_names": [f"j{i + 1}" for i in range(n)]},
    )  # fmt: skip
