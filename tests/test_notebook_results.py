"""A result and a study in a notebook: figures returned (not written), tables and reprs."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.figure import Figure

import afbdsc_nlink as A


def synthetic(n: int = 7, duration: float = 2.0, dt: float = 1e-3) -> A.TrackingResult:
    """A result built by hand: sines for q_d, a small error, a torque that chatters."""
    t = np.arange(0.0, duration + dt / 2, dt)
    k = t.size
    q_d = 0.3 * np.sin(np.outer(t, np.arange(1, n + 1)))
    e = 1e-3 * np.outer(np.sin(5.0 * t), np.ones(n))
    tau = np.outer(np.cos(t), np.arange(1.0, n + 1)) + 5.0 * (-1.0) ** np.arange(k)[:, None]
    return A.TrackingResult(
        t=t, q=q_d + e, dq=np.zeros((k, n)), q_d=q_d, dq_d=np.zeros((k, n)), tau=tau,
        theta_norm=np.zeros(k),
        info={"robot": "arm", "controller": "afbdsc", "dt": dt, "model_error": "0.2",
              "joint_names": [f"j{i + 1}" for i in range(n)]},
    )  # fmt: skip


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


def test_torque_panel_draws_a_moving_average_over_the_thin_raw_signal(result):
    ax = result.plot("torque").axes[0]
    raw, mean = ax.lines[:2]
    assert raw.get_linewidth() < mean.get_linewidth() and raw.get_alpha() < 1.0
    assert mean.get_gid() == "torque_mean"
    y = np.asarray(mean.get_ydata())
    # the ±5 N·m chatter is averaged out: the mean follows cos(t) within a small ripple
    assert np.max(np.abs(y - np.cos(np.asarray(mean.get_xdata())))) < 0.2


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
