"""The metrics come from every sample, whatever is logged; a short run says it is short."""

import warnings

import numpy as np
import pytest

import afbdsc_nlink as A

REF2 = A.SineReference([0.3, 0.5], 1.0)


def test_log_every_does_not_change_the_metrics(two_link):
    kw = dict(model_error=0.2, disturbance=0.5, q0=np.zeros(2), dq0=np.zeros(2))
    full = A.track(two_link, REF2, 2.0, **kw)
    sparse = A.track(two_link, REF2, 2.0, log_every=10, **kw)
    assert sparse.t.size < full.t.size / 9
    assert sparse.metrics == full.metrics  # bit for bit: the same sums in the same order


def test_streamed_metrics_equal_the_metrics_of_the_full_log(two_link):
    res = A.track(two_link, REF2, 2.0, model_error=0.2, disturbance=0.5, torque_limit=[20, 5])
    # required_effort is the plant's along q_d, not a metric of the log
    streamed = {k: v for k, v in res.metrics.items() if not k.startswith("required_effort")}
    assert streamed == A.compute_metrics(
        res.t, res.e, res.tau, res.theta_norm, 1.0, saturated=res.saturated
    )


def test_metrics_survive_save_and_load(two_link, tmp_path):
    res = A.track(two_link, REF2, 1.5, log_every=7)
    back = A.TrackingResult.load(res.save(tmp_path / "r.npz"))
    assert back.metrics == res.metrics


def test_a_run_shorter_than_the_window_gives_nan_and_a_warning(two_link):
    res = A.track(two_link, REF2, 0.5)
    with pytest.warns(A.ShortRunWarning, match="before the metrics window"):
        m = res.metrics
    assert all(np.isnan(m["rmse"])) and np.isfinite(m["max_abs_tau"]).all()


def test_metrics_at_keeps_the_keys_and_records_its_window(two_link):
    res = A.track(two_link, REF2, 1.5)
    m = res.metrics_at(0.5)
    assert list(m)[:4] == ["rmse", "max_abs_error", "max_abs_tau", "tau_total_variation"]
    assert set(m) <= set(res.metrics)  # the log has no required effort (the plant's)
    assert m.window_s == 0.5 and res.metrics.window_s == 1.0
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert res.metrics_at(1.0)["rmse"] == res.metrics["rmse"]
