"""The closed loop converges with the defaults, on the built-in arm and on UR5.

Error bound after 1 s: with the paper's gains the robust term's ±5 rad/s² at 1 kHz keeps the
surface s within about 5·dt = 5e-3 rad/s of zero, so e ≈ s / k1 ≈ 5e-5 rad; the measured worst
joint is 1–3e-4 rad. We allow 2e-3 rad, ten times the measurement and far below the 0.3 rad
amplitude of the reference, so a lost sign or a broken filter (errors of 1e-2 .. 1 rad) fails.
"""

import numpy as np
import pytest

import afbdsc_nlink as A

ERROR_BOUND = 2e-3  # rad, after 1 s; see the module docstring


def test_two_link_converges_on_uncertain_plant(two_link):
    res = A.track(two_link, A.SineReference([0.3, 0.5], 1.0), 4.0, q0=[0, 0], dq0=[0, 0],
                  model_error=0.2, disturbance=0.5)  # fmt: skip
    assert max(res.metrics["max_abs_error"]) < ERROR_BOUND


def test_ur5_converges_with_defaults(ur5):
    res = A.track(ur5, A.default_reference(ur5), 3.0)
    assert max(res.metrics["max_abs_error"]) < ERROR_BOUND


def test_ur5_converges_on_uncertain_plant(ur5):
    res = A.track(ur5, A.default_reference(ur5), 3.0, model_error=0.2, disturbance=0.5)
    assert max(res.metrics["max_abs_error"]) < ERROR_BOUND


def test_ur5_from_off_reference_start_converges(ur5):
    # The 50 mrad start transient is learnt by the weights (‖θ‖ ≈ 35 instead of ≈ 2), which
    # leaves short blips of up to ~2e-3 rad later on; the RMSE stays at the on-reference level.
    ref = A.default_reference(ur5)
    # The start transient asks more than the wrist's 28 N·m (not applied here): said, once.
    with pytest.warns(A.TorqueLimitWarning, match="wrist_1_joint"):
        res = A.track(ur5, ref, 3.0, q0=ref(0.0).q + 0.05)
    assert np.max(np.abs(res.e[0])) == pytest.approx(0.05)
    assert max(res.metrics["rmse"]) < ERROR_BOUND / 2
    assert max(res.metrics["max_abs_error"]) < 0.05 / 10


def test_afbdsc_beats_computed_torque_on_heavier_plant(ur5):
    heavy = ur5.perturbed(inertia_scale=1.3, payload=A.Payload(2.0))
    ref = A.default_reference(ur5)
    ours = A.track(ur5, ref, 3.0, model_error=heavy).metrics
    ct = A.track(ur5, ref, 3.0, model_error=heavy, controller="computed_torque").metrics
    assert max(ours["rmse"]) < 0.1 * max(ct["rmse"])
