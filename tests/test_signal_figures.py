"""The figures of the signals: the torque rate of a run, what it saw, and the comparison."""

import numpy as np
import pandas as pd
import pytest

from afbdsc_nlink.views.signals import plot_signal_comparison
from synthetic_results import synthetic_result


@pytest.fixture
def sensed():
    """A hand-built run with what it saw (q 2 samples late) and commanded (τ before a filter)."""
    res = synthetic_result(n=2, info={"torque_rate_limit": [1000.0, 1000.0]})
    res.q_measured = np.vstack([res.q[:1], res.q[:1], res.q[:-2]])
    res.tau_commanded = res.tau.copy()
    res.tau = 0.5 * res.tau + 0.5 * np.vstack([res.tau[:1], res.tau[:-1]])
    return res


def test_the_torque_rate_panels_draw_commanded_applied_and_the_limit(sensed):
    fig = sensed.plot("torque_rate")
    ax = fig.axes[0]
    commanded, applied = ax.lines[0].get_ydata(), ax.lines[1].get_ydata()
    want = np.abs(np.diff(sensed.tau_commanded[:, 0])) / np.diff(sensed.t)
    assert np.allclose(commanded, np.where(want > 0, want, np.nan), equal_nan=True)
    assert np.nanmax(applied) < np.nanmax(commanded)  # the filter halves the jumps
    assert ax.lines[2].get_ydata()[0] == 1000.0 and ax.get_yscale() == "log"
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert any("commanded" in s for s in labels) and any("limit" in s for s in labels)


def test_the_error_panels_draw_what_the_controller_saw_beside_the_truth(sensed):
    fig = sensed.plot("error")
    lines = fig.axes[0].lines
    seen = np.abs(sensed.q_measured[:, 0] - sensed.q_d[:, 0])
    assert np.allclose(lines[1].get_ydata(), np.where(seen > 0, seen, np.nan), equal_nan=True)
    assert any("saw" in t.get_text() for t in fig.legends[0].get_texts())


def test_a_run_without_signals_draws_its_torque_rate_alone():
    fig = synthetic_result(n=2).plot("torque_rate")
    assert len(fig.axes[0].lines) == 1


def test_the_comparison_hatches_a_diverged_run_and_is_titled_in_its_file(tmp_path):
    from PIL import Image

    table = pd.DataFrame({
        "condition": ["clean", "clean", "delay", "delay"],
        "controller": ["a", "b", "a", "b"],
        "max_abs_error": [1e-4, 2e-4, 3e-4, np.nan],
        "max_tau_rate": [10.0, 2e4, 50.0, 3e4],
        "diverged": [False, False, False, True],
    })  # fmt: skip
    path = plot_signal_comparison(table, tmp_path / "c.png", title="What\npanda · clipped",
                                  rate_limit=1000.0)  # fmt: skip
    with Image.open(path) as image:
        assert "panda" in image.info["Title"]
    fig = plot_signal_comparison(table, title="What\npanda", rate_limit=1000.0)
    bars = [p for p in fig.axes[0].patches]
    assert [bool(b.get_hatch()) for b in bars] == [False, False, False, True]
    assert bars[3].get_y() + bars[3].get_height() == pytest.approx(fig.axes[0].get_ylim()[1])


def test_a_run_title_names_its_sensing_and_actuation_and_a_perfect_one_nothing():
    from afbdsc_nlink.sim.actuation import Actuation
    from afbdsc_nlink.sim.sensing import Sensing

    info = {"sensing": Sensing.franka().describe(), "actuation": Actuation.franka().describe()}
    title = synthetic_result(n=2, info=info).plot("error").get_suptitle()
    flat = " ".join(title.split())
    assert "q̇ differenced" in flat and "delay 1 samples" in flat
    assert "rate limit 1000 N·m/s" in flat and "low-pass 100 Hz" in flat
    assert "sensing" not in synthetic_result(n=2).plot("error").get_suptitle()


@pytest.fixture(scope="module")
def study():
    import afbdsc_nlink as A

    return A.sweep("two_link", None, 0.4, runs=4, seed=2, workers=1, progress=False, t_settle=0.2,
                   uncertainty=A.Uncertainty(inertia_scale=(0.8, 1.3), dq_noise=(0.0, 1e-2)),
                   controllers=("afbdsc", "computed_torque"))  # fmt: skip


def test_a_study_table_has_the_rate_columns_and_its_drawn_signal_ranges(study):
    table = study.table
    for column in ("max_tau_rate", "rate_exceeded_fraction", "required_rate", "dq_noise"):
        assert column in table.columns
    assert table["rate_exceeded_fraction"].isna().all()  # the two-link arm has no known limit
    assert table["max_tau_rate"].gt(0).all() and table["dq_noise"].nunique() == 4


def test_the_robustness_curve_draws_the_commanded_rate_with_the_limit(study):
    import afbdsc_nlink as A
    from afbdsc_nlink.views.study import robustness_curve_figure

    limited = A.Study(study.table, {**study.info, "torque_rate_limit": [1000.0, 1000.0]})
    fig = robustness_curve_figure(limited, "dq_noise", bins=2, metric="max_tau_rate")
    ax = fig.axes[0]
    assert "dτ/dt" in ax.get_ylabel() and "Commanded torque rate" in fig.get_suptitle()
    assert any(line.get_label() == "rate limit 1000 N·m/s" for line in ax.lines)
    with pytest.raises(A.InvalidInputError, match="metric must be one of"):
        robustness_curve_figure(limited, "dq_noise", metric="rmse")
