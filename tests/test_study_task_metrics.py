"""A study on a task reference: every row's task-space metrics are its run's, to the last bit."""

import warnings

import numpy as np
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.results.task_metrics import TASK_METRICS, task_metrics, task_metrics_of_log
from afbdsc_nlink.sim.reference_input import default_reference
from afbdsc_nlink.sim.uncertainty import DRAW_FIELDS, PlantDraw
from afbdsc_nlink.study import Uncertainty, sweep
from afbdsc_nlink.study.batches import simulate_draws

pytestmark = pytest.mark.filterwarnings("ignore::afbdsc_nlink.errors.TorqueLimitWarning")

#: A study short enough to be a test, long enough for a window after ``t_settle = 1 s``.
DURATION = 1.4


@pytest.fixture(scope="module")
def line(ur5):
    p0 = A.frame_position(ur5)
    return A.task_reference(ur5, A.TaskPath.line(p0, p0 + [0.0, 0.05, 0.0], 0.1))


@pytest.fixture(scope="module")
def study(ur5, line):
    return sweep(
        ur5, line, DURATION, runs=3, seed=2, workers=1, progress=False,
        controllers=("afbdsc", "computed_torque"),
        uncertainty=Uncertainty(inertia_scale=(0.8, 1.3), payload=(0.0, 1.0), q0_error=0.01),
    )  # fmt: skip


def test_each_row_has_the_task_metrics_of_its_track_run(ur5, line, study):
    table = study.table
    for _, row in table.iterrows():
        draw = Uncertainty(**{name: float(row[name]) for name, *_ in DRAW_FIELDS})
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", A.TorqueLimitWarning)
            one = A.track(ur5, line, DURATION, controller=row["controller"], uncertainty=draw)
        expected = task_metrics(one, line, ur5)
        for key in TASK_METRICS:
            assert np.array_equal(row[key], expected[key]), (row["run"], row["controller"], key)


def test_the_task_columns_follow_the_rate_columns(study):
    columns = list(study.table.columns)
    at = columns.index("required_rate") + 1
    assert columns[at : at + len(TASK_METRICS)] == list(TASK_METRICS)


def test_the_summary_gives_the_median_and_worst_task_metrics(study):
    summary = study.summary()
    for name, group in study.table.groupby("controller"):
        for key in TASK_METRICS:
            values = group[key].to_numpy(dtype=float)
            assert summary.loc[name, f"median_{key}"] == np.median(values)
            assert summary.loc[name, f"worst_{key}"] == np.max(values)


def test_a_joint_space_study_has_no_task_columns(two_link):
    study = sweep(two_link, None, 0.2, runs=1, workers=1, progress=False, t_settle=0.1)
    assert not set(TASK_METRICS) & set(study.table.columns)
    assert not any(key in c for key in TASK_METRICS for c in study.summary().columns)


def test_the_loop_accumulates_what_the_full_log_gives_a_diverged_run_nan(ur5, line):
    draws = [PlantDraw(), PlantDraw(disturbance=1e9), PlantDraw(inertia_scale=1.2)]
    ctrl = A.make_controller("computed_torque", ur5)
    batch = simulate_draws(ur5, ctrl, line, DURATION, draws, log_every=1)
    from_log = task_metrics_of_log(ur5, batch.log.t, batch.log.q, line, 1.0)
    assert np.isfinite(batch.diverged_at[1])
    for key in TASK_METRICS:
        assert np.array_equal(batch.metrics[key], from_log[key], equal_nan=True), key
        assert np.isnan(batch.metrics[key][1]) and np.isfinite(batch.metrics[key][[0, 2]]).all()


def test_a_joint_reference_adds_no_task_metrics(two_link):
    batch = simulate_draws(
        two_link, A.make_controller("pd_gravity", two_link), default_reference(two_link), 0.1,
        [PlantDraw()],
    )  # fmt: skip
    assert not set(TASK_METRICS) & set(batch.metrics)
