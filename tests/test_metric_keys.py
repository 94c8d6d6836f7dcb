"""Metrics: keys that do not name the window, joints and units, a table, old keys and files."""

import json
import pickle
import warnings
import zipfile
from pathlib import Path

import numpy as np
import pytest

import afbdsc_nlink as A

REF2 = A.SineReference([0.3, 0.5], 1.0)
DATA = Path(__file__).parent / "data"
#: Written by the release whose keys named the window: two_link, 1.5 s, t_settle = 0.5 s.
OLD_RESULT = DATA / "result_old_keys.npz"
OLD_STUDY = DATA / "study_old_columns.parquet"
KEYS = ["rmse", "max_abs_error", "max_abs_tau", "tau_total_variation"]


@pytest.fixture(scope="module")
def run(two_link):
    return A.track(two_link, REF2, 1.2, t_settle=0.5, torque_limit=[80.0, 20.0])


def test_the_keys_are_the_same_whatever_the_window(two_link, run):
    other = A.track(two_link, REF2, 1.2, t_settle=1.0)
    assert list(run.metrics)[:4] == KEYS == list(other.metrics)[:4]
    assert run.info["t_settle"] == 0.5 and other.info["t_settle"] == 1.0
    assert run.metrics.window_s == 0.5 and other.metrics.window_s == 1.0


def test_metrics_know_their_joints_and_units(run):
    m = run.metrics
    assert m.joints == ("joint1", "joint2")
    assert m.units["rmse"] == "rad" and m.units["max_abs_tau"] == "N·m"
    assert m.units["saturated_fraction"] == "" and len(m["rmse"]) == 2


def test_a_prismatic_joint_has_its_errors_in_metres_and_its_forces_in_newtons():
    m = A.Metrics(
        {"rmse": [0.1, 0.2], "max_abs_tau": [1.0, 2.0]}, joints=["turn", "slide"],
        joint_types=["revolute", "prismatic"],
    )  # fmt: skip
    assert m.joint_units("rmse") == ("rad", "m") and m.joint_units("max_abs_tau") == ("N·m", "N")
    assert m.units == {"rmse": "rad or m", "max_abs_tau": "N·m or N"}


def test_the_summary_is_a_table_of_joints_on_both_results(run):
    table = run.summary()
    assert list(table.index) == ["joint1", "joint2"] and table.index.name == "joint"
    assert list(table.columns)[:4] == KEYS
    assert table.loc["joint2", "rmse"] == run.metrics["rmse"][1]
    assert table.attrs["units"]["tau_total_variation"] == "N·m" and table.attrs["window_s"] == 0.5
    assert table.attrs["run"]["theta_norm_final"] == run.metrics["theta_norm_final"]
    assert callable(A.Study.summary) and callable(A.TrackingResult.summary)


def test_metrics_are_a_dict_that_pickles_and_dumps_to_json(run):
    m = run.metrics
    back = pickle.loads(pickle.dumps(m))
    assert back == m and back.joints == m.joints and back.window_s == m.window_s
    assert json.loads(json.dumps(m)) == json.loads(json.dumps(dict(m)))
    assert isinstance(m, dict)


def test_an_old_key_of_this_window_reads_with_a_deprecation_warning(run):
    with pytest.warns(DeprecationWarning, match=r"metrics\['rmse'\].*t >= 0\.5 s"):
        value = run.metrics["rmse_after_0.5s"]
    assert value == run.metrics["rmse"]


def test_an_old_key_of_another_window_names_the_new_key_and_the_window(run):
    with pytest.raises(
        A.MetricKeyError, match=r"window is t >= 0\.5 s, not 1 s.*metrics\['rmse'\]"
    ):
        run.metrics["rmse_after_1s"]
    assert issubclass(A.MetricKeyError, KeyError) and issubclass(A.MetricKeyError, A.AfbdscError)


def test_an_unknown_key_names_the_metrics_and_close_matches(run):
    with pytest.raises(A.MetricKeyError, match=r"no metric 'rmes'.*did you mean \['rmse'\]"):
        run.metrics["rmes"]


def test_a_result_file_with_the_old_keys_loads_with_todays_keys_and_its_window():
    with zipfile.ZipFile(OLD_RESULT) as z:
        assert "summary.npy" in z.namelist()  # the member the old release wrote
    with np.load(OLD_RESULT) as data:
        old = json.loads(str(data["summary"]))
    result = A.TrackingResult.load(OLD_RESULT)
    assert result.info["t_settle"] == 0.5 and result.metrics.window_s == 0.5
    for key in ("rmse", "max_abs_error", "tau_total_variation"):
        assert result.metrics[key] == old[f"{key}_after_0.5s"]
    assert result.metrics["max_abs_tau"] == old["max_abs_tau"]


def test_an_old_result_file_saved_again_keeps_its_metrics_under_todays_keys(tmp_path):
    result = A.TrackingResult.load(OLD_RESULT)
    again = A.TrackingResult.load(result.save(tmp_path / "again.npz"))
    assert again.metrics == result.metrics and again.info["t_settle"] == 0.5


def test_a_result_pickled_with_the_old_field_unpickles_with_todays_keys(run):
    state = dict(run.__dict__)
    state["summary"] = {f"{k}_after_0.5s" if k in ("rmse", "max_abs_error") else k: v
                        for k, v in state.pop("run_metrics").items()}  # fmt: skip
    state["info"] = {k: v for k, v in state["info"].items() if k != "t_settle"}
    old = A.TrackingResult.__new__(A.TrackingResult)
    old.__setstate__(state)
    assert old.metrics == run.metrics and old.info["t_settle"] == 0.5


def test_a_study_file_with_the_old_columns_loads_with_todays_columns():
    pytest.importorskip("pyarrow")
    study = A.Study.load(OLD_STUDY)
    assert study.t_settle == 0.5 and study.error_column == "max_abs_error"
    assert {"rmse", "max_abs_error", "tau_total_variation"} <= set(study.table.columns)
    assert not [c for c in study.table.columns if "_after_" in c]
    assert list(study.summary().index) == ["afbdsc", "pd_gravity"]


def test_a_study_column_that_names_another_window_is_refused(tmp_path):
    pytest.importorskip("pyarrow")
    study = A.Study.load(OLD_STUDY)
    study.table = study.table.rename(columns={"rmse": "rmse_after_2s"})
    with pytest.raises(A.InvalidInputError, match=r"'rmse_after_2s' names the window t >= 2 s"):
        A.Study.load(study.save(tmp_path / "s.parquet"))


def test_the_study_table_uses_the_metric_keys(two_link):
    pytest.importorskip("pyarrow")
    study = A.sweep(two_link, REF2, 0.6, runs=2, t_settle=0.3, progress=False, workers=1)
    assert set(KEYS) <= set(study.table.columns) and study.info["t_settle"] == 0.3
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        one = A.track(two_link, REF2, 0.6, t_settle=0.3)
    assert max(one.metrics["rmse"]) == pytest.approx(study.table["rmse"].iloc[0], rel=1e-12)


def test_the_repr_gives_a_prismatic_joints_error_in_metres():
    t = np.arange(1500) * 1e-3
    q = np.zeros((t.size, 2))
    e = np.tile([1e-3, 4e-3], (t.size, 1))
    result = A.TrackingResult(
        t=t, q=q + e, dq=q, q_d=q, dq_d=q, tau=np.tile([1.0, 9.0], (t.size, 1)),
        theta_norm=np.zeros(t.size),
        info={"robot": "slider", "joint_names": ["turn", "slide"],
              "joint_types": ["revolute", "prismatic"]},
    )  # fmt: skip
    text = repr(result)
    assert "max |e| after 1s: 0.004 m (slide)" in text and "max |τ|: 9 N (slide)" in text
    assert result.metrics.joint_units("max_abs_error") == ("rad", "m")
