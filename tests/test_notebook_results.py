"""A result and a study in a notebook: figures returned (not written), tables and reprs."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.figure import Figure

import afbdsc_nlink as A
from synthetic_results import synthetic_result


def synthetic(n: int = 7, duration: float = 2.0, dt: float = 1e-3) -> A.TrackingResult:
    """A result built by hand (:func:`synthetic_result`): a small error, a chattering τ."""
    info = {"robot": "arm", "controller": "afbdsc", "dt": dt, "model_error": "0.2"}
    return synthetic_result(n, duration, dt, info=info)


@pytest.fixture(scope="module")
def result() -> A.TrackingResult:
    return synthetic()


@pytest.mark.parametrize("kind", ["tracking", "error", "torque"])
def test_plot_returns_a_figure_and_leaves_pyplot_alone(result, kind):
    import matplotlib.pyplot as plt

    before = plt.get_fignums()
    fig = result.plot(kind)
    assert isinstance(fig, Figure)
    assert plt.get_fignums() == before


def test_seven_joints_are_a_grid_of_two_rows_of_four_named_panels(result):
    fig = result.plot()
    shown = [ax for ax in fig.axes if ax.get_visible()]
    assert len(fig.axes) == 8 and len(shown) == 7
    assert [ax.get_title() for ax in shown] == [f"j{i}" for i in range(1, 8)]
    rows = {round(ax.get_position().y0, 3) for ax in shown}
    assert len(rows) == 2
    assert all(ax.get_xlabel() == "t [s]" for ax in shown)
    assert "afbdsc" in fig.get_suptitle() and "model error 0.2" in fig.get_suptitle()


def test_joints_picks_panels_by_name_or_index(result):
    fig = result.plot("error", joints=["j3", 0])
    assert [ax.get_title() for ax in fig.axes] == ["j3", "j1"]


def test_torque_panel_draws_a_min_max_band_and_its_mean(result):
    ax = result.plot("torque").axes[0]
    (mean,) = [line for line in ax.lines if line.get_gid() == "torque_mean"]
    (band,) = [c for c in ax.collections if c.get_gid() == "torque_band"]
    y = np.asarray(mean.get_ydata())
    # the ±5 N·m chatter is averaged out: the mean follows cos(t) within a small ripple
    assert np.max(np.abs(y - np.cos(np.asarray(mean.get_xdata())))) < 0.2
    # and the band spans it: about cos(t) ± 5 N·m
    low, high = band.get_paths()[0].vertices[:, 1].min(), band.get_paths()[0].vertices[:, 1].max()
    assert low < -3.5 and high > 5.5
    assert len(y) < result.t.size / 10  # one point per 50 ms window, not a line per sample


def test_error_axis_is_log_and_not_dragged_down_by_a_zero_error(result):
    e0 = synthetic()
    assert e0.e[0, 0] == 0.0
    ax = e0.plot("error").axes[0]
    assert ax.get_yscale() == "log"
    low, high = ax.get_ylim()
    assert low > high * 1e-7


def test_unknown_kind_or_joint_is_refused_naming_the_choices(result):
    with pytest.raises(A.InvalidInputError, match="tracking.*error.*torque"):
        result.plot("phase")
    with pytest.raises(A.InvalidInputError, match="j1"):
        result.plot(joints=["elbow"])


def test_plot_tracking_writes_the_same_panels_to_a_file(result, tmp_path):
    from afbdsc_nlink.views.plots import plot_tracking

    out = plot_tracking(result, tmp_path / "run.png", title="run")
    assert out.read_bytes().startswith(b"\x89PNG")


def test_to_pandas_long_form_is_one_row_per_sample_and_joint(result):
    pytest.importorskip("pandas")
    df = result.to_pandas()
    k, n = result.t.size, result.n
    assert list(df.columns) == ["t", "joint", "q", "q_d", "e", "tau"]
    assert df.shape == (k * n, 6)
    assert list(df["joint"].cat.categories) == [f"j{i}" for i in range(1, 8)]
    j4 = df[df["joint"] == "j4"]
    np.testing.assert_array_equal(j4["t"], result.t)
    for name, arr in (("q", result.q), ("q_d", result.q_d), ("e", result.e), ("tau", result.tau)):
        np.testing.assert_array_equal(j4[name], arr[:, 3])


def test_to_pandas_wide_form_is_one_row_per_sample(result):
    pytest.importorskip("pandas")
    df = result.to_pandas(wide=True)
    names = [f"j{i}" for i in range(1, 8)]
    assert list(df.columns) == ["t"] + [
        f"{q}[{j}]" for q in ("q", "q_d", "e", "tau") for j in names
    ]
    assert df.shape == (result.t.size, 1 + 4 * 7)
    np.testing.assert_array_equal(df["tau[j2]"], result.tau[:, 1])
    np.testing.assert_array_equal(df["e[j7]"], result.e[:, 6])


def test_to_pandas_without_pandas_names_the_sweep_extra(result, monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(A.MissingExtraError, match=r"afbdsc-nlink\[sweep\]"):
        result.to_pandas()


def test_result_repr_names_the_run_the_plant_and_the_worst_joints(result):
    text = repr(result)
    assert text.startswith("TrackingResult(afbdsc on arm, n = 7, 2001 samples over 2 s")
    assert "dt = 0.001 s" in text and "model error 0.2" in text
    assert "max |e| after 1s: 0.001 rad" in text and "rmse after 1s" in text
    assert "max |τ|: 12 N·m (j7)" in text
    assert len(text.splitlines()) <= 4


def test_result_repr_of_a_short_run_warns_nothing(result, recwarn):
    text = repr(result.truncated(10))
    assert "max |e| after 1s: nan" in text
    assert not recwarn.list


def test_result_html_is_a_table_of_the_same_facts(result):
    page = result._repr_html_()
    assert page.startswith("<table>") and page.endswith("</table>")
    assert "afbdsc" in page and "model error 0.2" in page and "12 N·m (j7)" in page


def test_robot_reprs_name_the_joints_and_the_source(two_link):
    text = repr(two_link)
    assert two_link.name in text and f"n={two_link.n}" in text
    assert all(name in text for name in two_link.joint_names)
    assert "urdf=" in text
    page = two_link._repr_html_()
    assert page.startswith("<table>") and str(two_link.urdf_path) in page


@pytest.fixture(scope="module")
def study():
    pytest.importorskip("pandas")
    pytest.importorskip("pyarrow")
    return A.sweep(
        "two_link", None, 0.3, runs=6, seed=1, t_settle=0.1, workers=1, progress=False,
        uncertainty=A.Uncertainty(inertia_scale=(0.8, 1.5), payload=(0.0, 1.0)),
        controllers=("afbdsc", "pd_gravity"),
    )  # fmt: skip


def test_study_repr_names_what_was_swept_and_the_summary(study):
    text = repr(study)
    head = text.splitlines()[0]
    assert head.startswith("Study(robot='two_link', runs=6, controllers=[afbdsc, pd_gravity]")
    assert "varied=[inertia_scale, payload]" in head and "rows=12" in head
    summary = study.summary()
    assert f"afbdsc: median max |e| {summary.loc['afbdsc', 'median']:.3g} rad" in text
    assert "pd_gravity: median" in text and " 0 diverged" in text


def test_study_html_is_a_table_with_the_headline(study):
    page = study._repr_html_()
    assert page.startswith("<table>") and "two_link" in page and "pd_gravity" in page
    assert "inertia_scale, payload" in page and "within 0.01 rad" in page


@pytest.mark.parametrize("method", ["plot_curve", "plot_distribution"])
def test_study_plots_return_figures_and_leave_pyplot_alone(study, method):
    import matplotlib.pyplot as plt

    before = plt.get_fignums()
    fig = getattr(study, method)()
    assert isinstance(fig, Figure)
    assert plt.get_fignums() == before
    assert "two_link" in fig.get_suptitle()


def test_study_plot_curve_takes_the_field(study):
    fig = study.plot_curve("payload", bins=3)
    assert fig.axes[0].get_xlabel().startswith("payload [kg]")
    with pytest.raises(A.InvalidInputError, match="no column"):
        study.plot_curve("mass")


def test_the_repr_names_a_true_model_and_a_disturbance_function(two_link):
    heavy = two_link.perturbed(1.3)
    res = A.track(two_link, A.default_reference(two_link), 0.2, model_error=heavy,
                  disturbance=lambda t: np.full(2, 0.1))  # fmt: skip
    text = repr(res)
    assert f"plant: model error {heavy.name}, disturbance <lambda>(t)" in text
    assert "0x" not in text and "0x" not in res._repr_html_()
