"""A result refuses a window it cannot have and a file whose metrics are malformed, by name."""

import io
import json
import zipfile

import numpy as np
import pytest

import afbdsc_nlink as A


@pytest.fixture(scope="module")
def result():
    return A.track("two_link", None, 0.05, t_settle=0.0)


@pytest.mark.parametrize("t_settle", [float("nan"), -1.0, float("inf"), "1", None])
def test_metrics_at_refuses_a_window_that_is_not_a_time(result, t_settle):
    with pytest.raises(A.InvalidInputError, match="t_settle must be a finite number >= 0"):
        result.metrics_at(t_settle)


def with_metrics(result, tmp_path, metrics):
    """The result's file with its ``metrics`` member replaced."""
    path = result.save(tmp_path / "run.npz")
    members = {}
    with zipfile.ZipFile(path) as zf:
        for name in zf.namelist():
            members[name] = zf.read(name)
    buffer = io.BytesIO()
    np.save(buffer, np.array(json.dumps(metrics)))
    members["metrics.npy"] = buffer.getvalue()
    with zipfile.ZipFile(path, "w") as zf:
        for name, data in members.items():
            zf.writestr(name, data)
    return path


@pytest.mark.parametrize(
    ("key", "value"),
    [("rmse", [1.0]), ("rmse", "abc"), ("max_abs_error", [1.0, "x"]), ("rmse", {"a": 1}),
     ("theta_norm_final", [[1.0, 2.0]]), ("rmse", [True, False])],
    ids=["short", "text", "text-entry", "object", "nested", "bools"],
)  # fmt: skip
def test_a_file_whose_metrics_are_malformed_is_refused_naming_the_key(result, tmp_path, key, value):
    metrics = {**result.run_metrics, key: value}
    path = with_metrics(result, tmp_path, metrics)
    with pytest.raises(A.InvalidInputError, match=rf"its metrics are inconsistent: '{key}'"):
        A.TrackingResult.load(path)


def test_a_file_with_its_own_metrics_loads(result, tmp_path):
    path = with_metrics(result, tmp_path, result.run_metrics)
    assert A.TrackingResult.load(path).run_metrics == result.run_metrics
