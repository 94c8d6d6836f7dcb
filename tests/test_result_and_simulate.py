"""Results save and load without loss; the simulator refuses what it cannot do."""

import numpy as np
import pytest

import afbdsc_nlink as A


@pytest.fixture(scope="module")
def result():
    robot = A.load_robot("two_link")
    return A.track(robot, A.SineReference([0.3, 0.5], 1.0), 1.5, q0=[0, 0], dq0=[0, 0],
                   model_error=0.2, disturbance=0.5)  # fmt: skip


def test_result_has_aligned_time_series(result):
    K = 1501
    assert result.t.shape == (K,) and result.t[-1] == pytest.approx(1.5)
    for name in ("q", "dq", "q_d", "dq_d", "tau", "e"):
        assert getattr(result, name).shape == (K, 2)
    assert result.theta_norm.shape == (K,) and result.theta_norm[0] > 0


def test_metrics_follow_spec_definitions(result):
    m = result.metrics
    window = result.t >= 1.0
    np.testing.assert_allclose(m["rmse"], np.sqrt(np.mean(result.e[window] ** 2, axis=0)))
    np.testing.assert_allclose(m["max_abs_tau"], np.abs(result.tau).max(axis=0))
    tv = np.abs(np.diff(result.tau[window], axis=0)).sum(axis=0)
    np.testing.assert_allclose(m["tau_total_variation"], tv)
    assert m["theta_norm_final"] == result.theta_norm[-1]


def test_save_then_load_is_lossless(result, tmp_path):
    path = result.save(tmp_path / "run.npz")
    back = A.TrackingResult.load(path)
    for name in ("t", "q", "dq", "q_d", "dq_d", "tau", "theta_norm"):
        np.testing.assert_array_equal(getattr(back, name), getattr(result, name))
    assert back.info == result.info
    assert back.metrics == result.metrics


def test_log_every_keeps_every_kth_and_last(two_link):
    res = A.track(two_link, A.SineReference([0.3, 0.5], 1.0), 0.105, log_every=10)
    np.testing.assert_allclose(res.t, [*np.arange(0, 0.101, 0.01), 0.105])


def test_plant_substeps_must_divide_control_period(two_link):
    with pytest.raises(A.InvalidInputError, match=r"plant step 0.0003 s must divide .* 0.001 s"):
        A.track(two_link, A.SineReference([0.3, 0.5]), 0.1, plant_dt=3e-4)


def test_plant_substeps_converge_to_same_trajectory(two_link):
    ref = A.SineReference([0.3, 0.5], 1.0)
    one = A.track(two_link, ref, 0.5, controller="computed_torque", q0=[0.1, 0.0])
    four = A.track(two_link, ref, 0.5, controller="computed_torque", q0=[0.1, 0.0],
                   plant_dt=2.5e-4)  # fmt: skip
    # RK4 error at h = 1 ms on this smooth loop is ~1e-12; both runs agree far below tracking error.
    np.testing.assert_allclose(one.q, four.q, atol=1e-9)


def test_divergence_raises_with_partial_result(two_link):
    # A ten-times-too-weak model makes computed torque useless under a huge torque disturbance.
    def shove(t):
        return np.array([1e6 * t, 0.0])

    with pytest.raises(A.DivergenceError) as info:
        A.track(two_link, A.SineReference([0.3, 0.5]), 2.0, controller="computed_torque",
                disturbance=shove, disturbance_level="torque")  # fmt: skip
    partial = info.value.result
    assert isinstance(info.value, RuntimeError)
    assert 0 < partial.t.size < 2001
    assert np.all(np.isfinite(partial.q))
    assert info.value.time > partial.t[-1]


def test_duration_must_be_positive(two_link):
    with pytest.raises(A.InvalidInputError, match="duration must be a finite number > 0 s"):
        A.track(two_link, A.SineReference([0.3, 0.5]), -1.0)
