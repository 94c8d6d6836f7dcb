"""Task-space metrics: the frame's position [mm] and orientation [deg] errors of a run."""

import warnings

import numpy as np
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.results.task_metrics import TASK_METRICS, frame_errors, task_metrics_of_log


@pytest.fixture(scope="module")
def line_run(ur5):
    p0 = A.frame_position(ur5)
    ref = A.task_reference(ur5, A.TaskPath.line(p0, p0 + [0.0, 0.05, 0.0], 0.1))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", A.TorqueLimitWarning)
        result = A.track(ur5, ref, 1.5, uncertainty=A.Uncertainty(q0_error=0.01))
    return ref, result


def test_an_offset_of_the_joints_is_the_distance_forward_kinematics_says(ur5, line_run):
    ref, _ = line_run
    t = ref.knots[:5]
    q = ref.samples(t)[0] + [0.0, 0.0, 0.0, 0.0, 0.0, 0.2]  # a turn of the last wrist joint
    position, orientation = frame_errors(ur5, t, q, ref)
    # tool0 lies on the last joint's axis: it turns in place, 0.2 rad = 11.46°.
    np.testing.assert_allclose(position, 0.0, atol=1e-9)
    np.testing.assert_allclose(np.degrees(orientation), np.degrees(0.2), rtol=1e-12)


def test_the_metrics_of_a_run_are_those_of_its_errors_in_the_window(ur5, line_run):
    ref, result = line_run
    metrics = A.task_metrics(result, ref, ur5, t_settle=0.5)
    position, orientation = frame_errors(ur5, result.t, result.q, ref)
    inside = result.t >= 0.5
    assert metrics["position_max_mm"] == pytest.approx(1e3 * position[inside].max(), rel=1e-15)
    assert metrics["position_rmse_mm"] == pytest.approx(
        1e3 * np.sqrt(np.mean(position[inside] ** 2)), rel=1e-12
    )
    assert metrics["orientation_max_deg"] == pytest.approx(
        np.degrees(orientation[inside].max()), rel=1e-12
    )
    assert set(metrics) == set(TASK_METRICS)


def test_the_initial_error_is_outside_the_window_and_inside_the_whole_run(ur5, line_run):
    ref, result = line_run
    whole = A.task_metrics(result, ref, ur5, t_settle=0.0)["position_max_mm"]
    settled = A.task_metrics(result, ref, ur5)["position_max_mm"]  # the run's t_settle, 1 s
    assert whole > 5.0 > 1.0 > settled  # 0.01 rad on each joint starts ~10 mm away


def test_a_batch_log_gives_each_row_the_metrics_of_its_run(ur5, line_run):
    ref, result = line_run
    log = np.stack([result.q, result.q_d], axis=1)  # (K, 2, n): the run, and a perfect one
    rows = task_metrics_of_log(ur5, result.t, log, ref, t_settle=1.0)
    one = A.task_metrics(result, ref, ur5, t_settle=1.0)
    for key in TASK_METRICS:
        assert rows[key][0] == one[key], key
    assert rows["position_max_mm"][1] < 1e-4  # q_d itself: the FK tolerance of the reference


def test_a_diverged_row_is_nan(ur5, line_run):
    ref, result = line_run
    q = np.array(result.q)[:, None, :].repeat(2, axis=1)
    q[-3:, 1] = np.nan
    rows = task_metrics_of_log(ur5, result.t, q, ref, t_settle=1.0)
    assert np.isfinite(rows["position_rmse_mm"][0]) and np.isnan(rows["position_rmse_mm"][1])


def test_a_log_of_the_wrong_shape_is_refused(ur5, line_run):
    ref, result = line_run
    with pytest.raises(A.InvalidInputError, match=r"q must have shape"):
        frame_errors(ur5, result.t, result.q[:, :3], ref)
