"""Figures a report can use: conditions in titles, grids, floored log axes, legends, files."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.figure import Figure

import afbdsc_nlink as A
from afbdsc_nlink.views import plots
from afbdsc_nlink.views.certificate import plot_certificate
from afbdsc_nlink.views.conditions import run_conditions, study_conditions
from afbdsc_nlink.views.save import DEFAULT_DPI, save_figure
from afbdsc_nlink.views.study import (
    error_distribution_figure,
    plot_error_distribution,
    plot_robustness_curve,
    robustness_curve_figure,
)
from synthetic_results import synthetic_result

#: The run's conditions, as ``track`` records them in ``info``.
INFO = {
    "robot": "arm", "controller": "afbdsc", "dt": 1e-3, "model_error": "0.2",
    "disturbance": "0.5", "disturbance_level": "acceleration", "friction": "None",
    "gains": {"k1": 50.0, "k2": 25.0, "tau_f": 0.04, "gamma1": 0.01, "gamma2": 0.01,
              "d0": 1.0, "sigma1": 2.0, "sigma2": 2.0},
    "settings": {"robust": "sign", "anti_windup": "bypass", "leakage": 0.0},
    "torque_limit": [87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0],
}  # fmt: skip


def synthetic(n: int = 7, duration: float = 2.0, dt: float = 1e-3, **info) -> A.TrackingResult:
    """A result built by hand (:func:`synthetic_result`) with this file's conditions."""
    return synthetic_result(n, duration, dt, info={**INFO, **info})


@pytest.fixture(scope="module")
def result() -> A.TrackingResult:
    return synthetic()


def study_of(torque_limit=None, runs: int = 40) -> A.Study:
    """A study built by hand: two controllers over the same plants, two fields varied."""
    pd = pytest.importorskip("pandas")
    rng = np.random.default_rng(3)
    scale, payload = rng.uniform(1.0, 2.0, runs), rng.uniform(0.0, 3.0, runs)
    info = {
        "robot": "panda", "runs": runs, "duration": 10.0, "seed": 0, "t_settle": 1.0,
        "controllers": ["afbdsc", "pd_gravity"], "varied": ["inertia_scale", "payload"],
        "uncertainty": {"inertia_scale": [1.0, 2.0], "payload": [0.0, 3.0],
                        "disturbance": 0.0},
        "torque_limit": torque_limit, "gains": None, "settings": None,
        "controller_specs": {"afbdsc": {"controller": "afbdsc", "gains": None, "settings": None},
                             "pd_gravity": {"controller": "pd_gravity", "gains": None,
                                            "settings": None}},
    }  # fmt: skip
    frames = []
    for j, name in enumerate(info["controllers"]):
        frames.append(pd.DataFrame({
            "run": np.arange(runs), "controller": name, "inertia_scale": scale,
            "payload": payload, "diverged": False,
            "required_effort": 0.5 + 0.3 * scale,
            "error": (1e-3 * (j + 1)) * scale**3,
        }))  # fmt: skip
    table = pd.concat(frames, ignore_index=True)
    study = A.Study(table, info)
    return A.Study(table.rename(columns={"error": study.error_column}), info)


def _suptitle(fig: Figure) -> str:
    return fig.get_suptitle()


def _figures(result, study) -> list[Figure]:
    return [
        *(result.plot(kind) for kind in plots.KINDS),
        plots.tracking_figure(result),
        plots.errors_figure({"afbdsc": result}),
        robustness_curve_figure(study, "inertia_scale"),
        error_distribution_figure(study, 1e-2),
    ]


def test_every_figure_is_returned_and_pyplot_is_untouched(result):
    import matplotlib.pyplot as plt

    before = plt.get_fignums()
    figures = _figures(result, study_of())
    assert all(isinstance(fig, Figure) for fig in figures)
    assert plt.get_fignums() == before


@pytest.mark.parametrize("kind", plots.KINDS)
def test_a_run_title_names_robot_plant_controller_changed_gains_limit_and_anti_windup(result, kind):
    title = _suptitle(result.plot(kind)).replace("\n", " ")
    for part in ("arm", "model error 0.2", "disturbance 0.5 rad/s²", "afbdsc", "k1 = 50",
                 "torque clipped at ±[87×4, 12×3] N·m", "anti-windup bypass"):  # fmt: skip
        assert part in title, (part, title)
    assert "k2" not in title  # a default gain is not repeated


def test_an_unclipped_run_says_so_and_default_gains_are_called_default():
    info = {"robot": "arm", "controller": "afbdsc", "gains": {"k1": 100.0}, "torque_limit": None}
    assert (
        run_conditions(info) == "arm · nominal plant · afbdsc (default gains) · torque not clipped"
    )


def test_a_true_model_and_a_disturbance_function_are_named_in_the_title(two_link):
    heavy = two_link.perturbed(1.3, A.Payload(1.0))
    res = A.track(two_link, A.default_reference(two_link), 0.2, model_error=heavy,
                  disturbance=lambda t: np.full(2, 0.1))  # fmt: skip
    assert res.info["model_error"]["robot"] == heavy.name  # plain data, no address
    line = run_conditions(res.info)
    assert f"model error {heavy.name}" in line and "disturbance <lambda>(t)" in line


def test_the_clipped_study_title_differs_from_the_unclipped_one():
    plain = robustness_curve_figure(study_of(), "inertia_scale")
    clipped = robustness_curve_figure(study_of([87.0] * 4 + [12.0] * 3), "inertia_scale")
    assert _suptitle(plain) != _suptitle(clipped)
    assert "torque not clipped" in _suptitle(plain)
    assert "torque clipped at ±[87×4, 12×3] N·m" in _suptitle(clipped).replace("\n", " ")
    assert "anti-windup none" in _suptitle(clipped).replace("\n", " ")


def test_a_study_title_names_the_plants_and_the_controllers():
    line = study_conditions(study_of().info)
    assert line.startswith("panda, 40 plants (inertia_scale ×1–2, payload 0–3 kg), 10 s, seed 0")
    assert "afbdsc, pd_gravity (default gains)" in line


def test_seven_joints_are_seven_rows_of_three_panels_in_the_written_figure(result):
    fig = plots.tracking_figure(result)
    rows = {round(ax.get_position().y0, 3) for ax in fig.axes}
    cols = {round(ax.get_position().x0, 3) for ax in fig.axes}
    assert (len(rows), len(cols)) == (7, 3)
    assert fig.axes[0].get_title() == "j1: q and q_d"


def test_two_joints_are_a_row_per_kind_and_a_column_per_joint():
    fig = plots.tracking_figure(synthetic(n=2))
    rows = {round(ax.get_position().y0, 3) for ax in fig.axes}
    cols = {round(ax.get_position().x0, 3) for ax in fig.axes}
    assert (len(rows), len(cols)) == (3, 2)


def test_fonts_are_readable_at_the_saved_size(result):
    fig = result.plot("error")
    sizes = [ax.title.get_fontsize() for ax in fig.axes] + [fig._suptitle.get_fontsize()]
    assert min(sizes) >= 9.0


def test_error_axes_are_floored_at_the_errors_scale_and_say_so():
    res = synthetic()
    res.q[5, :] = res.q_d[5, :] + 1e-15  # a near-zero sample, and e(0) = 0 exactly
    for fig in (res.plot("error"), plots.errors_figure({"a": res})):
        for ax in (a for a in fig.axes if a.get_visible()):
            low, high = ax.get_ylim()
            assert ax.get_yscale() == "log"
            assert 1e-7 < low < 1e-4 < high  # |e| runs to 1e-3 rad: its 1 % quantile, halved
            assert f"floor {low:.1e}" in ax.get_ylabel()


def _overlaps(a, b) -> bool:
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


def test_legends_are_outside_every_axes():
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    for fig in _figures(synthetic(n=5, duration=0.5), study_of()):
        canvas = FigureCanvasAgg(fig)  # this figure's own canvas: pyplot is not involved
        canvas.draw()
        legends = fig.legends + [ax.get_legend() for ax in fig.axes if ax.get_legend()]
        assert legends, fig.get_suptitle()
        renderer = canvas.get_renderer()
        for legend in legends:
            box = legend.get_window_extent(renderer)
            for ax in (a for a in fig.axes if a.get_visible()):
                assert not _overlaps(box, ax.get_window_extent(renderer)), fig.get_suptitle()


def test_robustness_curve_counts_the_plants_of_each_bin():
    study = study_of()
    fig = robustness_curve_figure(study, "inertia_scale", bins=4)
    counts = [t.get_text() for t in fig.axes[0].texts if t.get_gid() == "bin_count"]
    scale = study.table[study.table.controller == "afbdsc"]["inertia_scale"].to_numpy()
    edges = np.linspace(scale.min(), scale.max(), 5)
    expected = np.histogram(scale, edges)[0]
    assert counts == [f"n = {c}" for c in expected]
    assert sum(expected) == 40


def test_robustness_curve_names_the_other_fields_that_vary():
    label = robustness_curve_figure(study_of(), "inertia_scale").axes[0].get_xlabel()
    assert label.startswith("inertia_scale [×]")
    assert "payload 0–3 kg" in label.replace("\n", " ")
    label = robustness_curve_figure(study_of(), "payload").axes[0].get_xlabel()
    assert "inertia_scale ×1–2" in label.replace("\n", " ")


def test_the_torque_is_a_band_with_its_mean_not_a_line_per_sample(result):
    for ax in plots.tracking_figure(result).axes[2::3]:
        assert {c.get_gid() for c in ax.collections} == {"torque_band"}
        (mean,) = ax.lines
        assert mean.get_gid() == "torque_mean" and len(mean.get_xdata()) == 40  # 2 s / 50 ms


@pytest.mark.parametrize(
    ("suffix", "magic"), [(".png", b"\x89PNG"), (".pdf", b"%PDF"), (".svg", b"<?xml")]
)
def test_the_format_is_the_suffix(tmp_path, suffix, magic):
    out = plots.plot_tracking(synthetic(n=2, duration=0.5), tmp_path / f"run{suffix}")
    assert out == tmp_path / f"run{suffix}" and out.read_bytes().startswith(magic)
    if suffix == ".svg":
        assert b"<svg" in out.read_bytes()[:2000]


def test_an_unknown_suffix_is_refused_naming_the_formats(result, tmp_path):
    with pytest.raises(A.InvalidInputError, match=r"\.jpg.*\.png, \.pdf, \.svg|'jpg'.*\.png"):
        save_figure(result.plot(), tmp_path / "run.jpg")
    assert not list(tmp_path.iterdir())


def _png_size(path) -> tuple[int, int]:
    head = path.read_bytes()[16:24]
    return int.from_bytes(head[:4], "big"), int.from_bytes(head[4:], "big")


def test_dpi_sets_the_resolution_and_defaults_to_150(tmp_path):
    study = study_of()
    default = plot_robustness_curve(study, tmp_path / "a.png", "inertia_scale")
    sharp = plot_robustness_curve(study, tmp_path / "b.png", "inertia_scale", dpi=300)
    plot_error_distribution(study, tmp_path / "c.png", dpi=200)
    width = robustness_curve_figure(study, "inertia_scale").get_figwidth()
    assert DEFAULT_DPI == 150
    assert _png_size(default)[0] == round(width * 150)
    assert _png_size(sharp)[0] == round(width * 300)
    with pytest.raises(A.InvalidInputError, match="dpi"):
        plots.plot_errors({"a": synthetic(n=2)}, tmp_path / "d.png", dpi=0)


def test_the_certificate_figure_carries_the_run_conditions_and_a_floored_error_axis():
    import matplotlib.pyplot as plt

    before = plt.get_fignums()
    t = np.linspace(0.0, 5.0, 501)
    e = np.abs(np.sin(3.0 * t)) * 1e-3
    margins = {name: np.ones_like(t) for name in ("k1", "k2", "filter", "robust")}
    bounds = [("bound", np.full_like(t, 1e-2))]
    fig = plot_certificate(t, margins, np.ones_like(t), e, bounds, 0.0, 1.0, info=INFO)
    assert "k1 = 50" in fig.get_suptitle() and "Theorem 1" in fig.get_suptitle()
    low = fig.axes[2].get_ylim()[0]
    assert low > 1e-9 and "floor" in fig.axes[2].get_ylabel()
    assert plt.get_fignums() == before


def test_a_written_figure_carries_its_title_in_its_metadata(tmp_path):
    from PIL import Image

    res = synthetic(n=2, duration=0.5)
    out = plots.plot_tracking(res, tmp_path / "run.png", title="Fig. A")
    with Image.open(out) as image:
        title = image.info["Title"]
    assert title.startswith("Fig. A — arm · model error 0.2")
    assert title.endswith("torque clipped at ±[87×4, 12×3] N·m, anti-windup bypass")
