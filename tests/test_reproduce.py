"""The paper reproduction on a short horizon: claims C3, C4, erratum E1, the files written."""

import json

import numpy as np
import pytest

import afbdsc_nlink as A
from afbdsc_nlink import cli
from afbdsc_nlink.paper import (
    CASES,
    METRICS,
    MODELS,
    SENSITIVITY_CASES,
    SMOOTH_CASE,
    reproduce,
    run_case,
)

#: Short horizon [s]: long enough for the 40 % error, k1 = 200 and E1 to show on `printed`.
HORIZON = 4.0
#: E1 at 4 s: the printed sign is at least this many times worse (≈ 6.7× here, ≈ 2000× at 20 s).
E1_FACTOR_SHORT = 3.0
FIGURES = (
    "fig4.png",
    "fig5.png",
    "fig6a.png",
    "fig6b.png",
    "afbdsc_vs_bafc.png",
    "tracking_error.png",
)
CASE_KEYS = {
    "fig4_afbdsc",
    "fig5_bafc",
    "fig6a_afbdsc_40",
    "fig6b_afbdsc_40_k1_200",
    "printed_adaptation_sign",
}


@pytest.fixture(scope="module")
def short(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce")
    return reproduce(out, horizon=HORIZON, progress=False, html=False)


def test_metrics_json_has_exactly_the_specified_keys(short):
    data = json.loads((short.out_dir / "metrics.json").read_text())
    assert set(data) == set(MODELS)
    for model in MODELS:
        assert set(data[model]) == CASE_KEYS
        for case in CASE_KEYS:
            m = data[model][case]
            assert set(m) == set(METRICS)
            for key in METRICS[:-1]:
                assert len(m[key]) == 2 and all(np.isfinite(m[key]))
            assert isinstance(m["theta_norm_final"], float)


def test_figures_report_and_runs_are_written(short):
    for name in (*FIGURES, "smooth_variant.png"):
        path = short.out_dir / name
        assert path.is_file() and path.stat().st_size > 20_000, name
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    text = (short.out_dir / "report.md").read_text()
    for word in ("C1", "C2", "C3", "C4", "E1", "E2", "E3", "E4", "E5", "Run time"):
        assert word in text
    for model in MODELS:
        for case in (*CASES, SMOOTH_CASE):
            assert (short.out_dir / "runs" / model / f"{case.name}.npz").is_file()


def test_report_embeds_the_figures_and_cites_the_docs(short):
    text = (short.out_dir / "report.md").read_text()
    for name in (*FIGURES, "smooth_variant.png"):
        assert f"]({name})" in text, name  # a relative link, next to its numbers
    assert "![Fig. 4](fig4.png)" in text
    assert "spec" not in text.lower()
    assert "docs/protocol.md" in text and "docs/errata.md" in text
    # The sensitivity table holds relative changes: no units in its header.
    sens = text.split("## Sensitivity")[1].split("\n\n")[1:3]
    header = next(line for part in sens for line in part.splitlines() if line.startswith("|"))
    assert "[rad]" not in header and "N·m" not in header
    # C3 carries its margin, computed: "+x.x % / +y.y %" on every model.
    c3 = text.split("### C3")[1].split("###")[0]
    assert c3.count(" %)") >= len(MODELS)


def test_saved_run_reloads_to_the_reported_metrics(short):
    data = json.loads((short.out_dir / "metrics.json").read_text())
    res = A.TrackingResult.load(short.out_dir / "runs" / "printed" / "fig4_afbdsc.npz")
    for key in METRICS:
        np.testing.assert_array_equal(res.metrics[key], data["printed"]["fig4_afbdsc"][key])
    assert res.t[-1] == pytest.approx(HORIZON)
    np.testing.assert_array_equal(res.q[0], [0.0, 0.0])
    np.testing.assert_array_equal(res.dq[0], [0.0, 0.0])


def test_c3_forty_percent_model_error_enlarges_tracking_error(short):
    m = short.metrics["printed"]
    assert np.all(np.asarray(m["fig6a_afbdsc_40"]["rmse"]) > np.asarray(m["fig4_afbdsc"]["rmse"]))
    assert short.verdict("C3", "printed").holds


def test_c4_k1_200_restores_tracking_on_both_models(short):
    for model in MODELS:
        m = short.metrics[model]
        assert np.all(
            np.asarray(m["fig6b_afbdsc_40_k1_200"]["rmse"])
            < np.asarray(m["fig6a_afbdsc_40"]["rmse"])
        )
        assert short.verdict("C4", model).holds


def test_e1_printed_adaptation_sign_is_clearly_worse_on_printed_model(short):
    m = short.metrics["printed"]
    bad, good = m["printed_adaptation_sign"], m["fig4_afbdsc"]
    ratio = max(bad["max_abs_error"]) / max(good["max_abs_error"])
    assert ratio > E1_FACTOR_SHORT
    assert bad["theta_norm_final"] > E1_FACTOR_SHORT * good["theta_norm_final"]


def test_smooth_variant_cuts_chattering_and_keeps_tracking(short):
    for model in MODELS:
        sign = short.smooth_metrics[model]["fig4_afbdsc"]
        smooth = short.smooth_metrics[model][SMOOTH_CASE.name]
        tv = np.asarray(sign["tau_total_variation"]) / np.asarray(smooth["tau_total_variation"])
        rmse = np.asarray(smooth["rmse"]) / np.asarray(sign["rmse"])
        assert np.all(tv > 10.0), tv
        assert np.all(rmse < 1.5), rmse


def test_sensitivity_reruns_are_written_and_reported(short):
    data = json.loads((short.out_dir / "sensitivity.json").read_text())
    assert set(data) == set(MODELS)
    for model in MODELS:
        assert set(data[model]) == {c.name for c in SENSITIVITY_CASES}
    assert "## Sensitivity" in (short.out_dir / "report.md").read_text()


def test_slotine_li_and_sliding_mode_are_reported_beside_bafc(short):
    data = json.loads((short.out_dir / "baselines.json").read_text())
    assert set(data) == {"slotine_li", "sliding_mode"}
    saved = A.TrackingResult.load(short.out_dir / "runs" / "physical" / "fig5_bafc.npz")
    assert len(data["slotine_li"]["rmse"]) == saved.q.shape[1] == 2
    text = (short.out_dir / "report.md").read_text()
    assert "## Beside BAFC: Slotine–Li and sliding mode" in text
    assert "| slotine_li |" in text and "| BAFC (Fig. 5) |" in text


def test_report_certifies_fig4_and_links_its_figures(short):
    text = (short.out_dir / "report.md").read_text()
    section = text.split("## Theorem 1 along Fig. 4's run")[1].split("\n## ")[0]
    cert = short.certificates["physical"]  # the paper's gains: the transient fails, then holds
    assert 0.1 < cert.holds_from < 0.3
    assert f"physical: **certified from t = {cert.holds_from:.4g} s**" in section
    assert "printed: " in section
    for model in MODELS:
        name = f"certificate_fig4_{model}.png"
        assert f"]({name})" in section
        assert (short.out_dir / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_workers_give_results_identical_to_serial(tmp_path):
    kwargs = dict(
        horizon=1.5, models=("printed",), progress=False, html=False, figures=False,
        sensitivity=False,
    )  # fmt: skip
    reproduce(tmp_path / "serial", workers=1, **kwargs)
    reproduce(tmp_path / "parallel", workers=2, **kwargs)
    for case in (*CASES, SMOOTH_CASE):
        a = A.TrackingResult.load(tmp_path / "serial" / "runs" / "printed" / f"{case.name}.npz")
        b = A.TrackingResult.load(tmp_path / "parallel" / "runs" / "printed" / f"{case.name}.npz")
        for name in ("t", "q", "dq", "tau", "theta_norm"):
            np.testing.assert_array_equal(getattr(a, name), getattr(b, name))


def test_run_case_starts_at_rest_with_the_paper_preset():
    res = run_case("physical", CASES[0], horizon=0.01)
    assert res.info["rules"] == 625 and res.info["structure"] == "coupled"
    np.testing.assert_array_equal(res.q[0], 0.0)
    np.testing.assert_array_equal(res.dq[0], 0.0)


def test_cli_reproduce_writes_outputs(tmp_path, capsys):
    out = tmp_path / "cli"
    status = cli.main(
        ["reproduce", "--out", str(out), "--horizon", "1.5", "--models", "printed", "--no-html",
         "--no-smooth", "--no-sensitivity", "--quiet", "--workers", "1"]
    )  # fmt: skip
    assert status == 0
    assert set(json.loads((out / "metrics.json").read_text())) == {"printed"}
    assert (out / "fig4.png").is_file() and (out / "report.md").is_file()
    assert "C1" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"horizon": 1.0}, "horizon must be a finite number > 1 s"),
        ({"models": ("printed", "urdf")}, "paper model must be one of"),
        ({"models": ()}, "at least one"),
        ({"workers": 0}, "workers must be an integer >= 1"),
    ],
)
def test_reproduce_refuses_bad_arguments(tmp_path, kwargs, match):
    with pytest.raises(A.InvalidInputError, match=match):
        reproduce(tmp_path, progress=False, **kwargs)


def test_a_horizon_whose_logs_do_not_fit_is_refused_before_the_folder_is_made(tmp_path):
    out = tmp_path / "out"
    with pytest.raises(A.InvalidInputError, match="horizon of at most"):
        reproduce(out, horizon=1e8, progress=False, html=False)
    assert not out.exists()


def test_cli_constants_agree_with_the_library():
    from afbdsc_nlink.cli import reproduce as cli_reproduce

    assert tuple(A.CONTROLLERS) == A.controller_names()
    assert cli_reproduce.MODELS == A.paper.MODELS
    assert cli_reproduce.PAPER_HORIZON == A.paper.PAPER_HORIZON


def test_figures_in_another_format_are_linked_by_the_report(tmp_path):
    import re

    rep = reproduce(
        tmp_path, horizon=1.5, models=["physical"], progress=False, html=False, smooth=False,
        sensitivity=False, figure_format="svg", dpi=80,
    )  # fmt: skip
    drawn = sorted(p.name for p in tmp_path.iterdir() if p.suffix in (".png", ".pdf", ".svg"))
    assert drawn and all(name.endswith(".svg") for name in drawn), drawn
    linked = re.findall(r"!\[[^]]*\]\(([^)]+)\)", (tmp_path / "report.md").read_text())
    assert "fig4.svg" in linked and "tracking_error.svg" in linked
    assert all((tmp_path / name).is_file() for name in linked)
    assert set(rep.files) >= set(linked)


def test_a_figure_format_it_cannot_write_is_refused_before_any_run(tmp_path):
    with pytest.raises(A.InvalidInputError, match="png, pdf or svg"):
        reproduce(tmp_path / "out", horizon=HORIZON, progress=False, figure_format="jpg")
    assert not (tmp_path / "out").exists()
