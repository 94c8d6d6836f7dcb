"""Weight drift: without a safeguard ‖θ‖ keeps growing; σ-modification and projection bound it.

The paper's law has no leakage: under the persistent disturbance and the sign term's chatter the
weights drift (printed model, paper gains: ‖θ‖ = 16 at 60 s, 31 at 300 s, 62 at 600 s, while the
error stays ~3e-4 rad). To see it within a test we adapt ten times faster (Γ = 0.001), which
shows in 20 s what the paper's Γ shows in minutes.
"""

import numpy as np
import pytest

import afbdsc_nlink as A

FAST = A.AfbdscGains(gamma1=0.001, gamma2=0.001)
HORIZON = 20.0  # s


def norm_at(res, t):
    return float(res.theta_norm[np.searchsorted(res.t, t) - 1])


def run(settings):
    return A.track(A.PrintedTwoLink(), A.SineReference([0.3, 0.5], 1.0), HORIZON, q0=[0, 0],
                   dq0=[0, 0], model_error=0.2, disturbance=0.5, gains=FAST, settings=settings,
                   log_every=10)  # fmt: skip


@pytest.fixture(scope="module")
def unguarded():
    return run(A.AfbdscSettings())


def test_without_safeguard_weights_keep_growing(unguarded):
    assert norm_at(unguarded, 20.0) > 1.1 * norm_at(unguarded, 10.0)
    assert norm_at(unguarded, 20.0) > norm_at(unguarded, 15.0) > norm_at(unguarded, 10.0)


def test_sigma_modification_stops_the_drift(unguarded):
    res = run(A.AfbdscSettings(leakage=0.1))
    assert norm_at(res, 20.0) <= norm_at(res, 10.0)
    assert norm_at(res, 20.0) < 0.6 * norm_at(unguarded, 20.0)
    assert max(res.metrics["max_abs_error"]) < 2e-3  # tracking is kept


def test_projection_keeps_each_row_in_its_ball():
    res = run(A.AfbdscSettings(theta_max=5.0))
    # Two networks × two joints, each row ‖θ_i‖ <= 5 ⇒ total norm <= sqrt(4 · 25) = 10.
    assert res.theta_norm.max() <= 10.0 + 1e-9
    assert max(res.metrics["max_abs_error"]) < 2e-3
