"""``afbdsc-nlink tune``: the folder it writes, and the options it refuses."""

import json

import pytest

from afbdsc_nlink.cli import main


def test_tune_refuses_a_plant_step_it_does_not_take(tmp_path, capsys):
    argv = ["tune", "--robot", "two_link", "--plant-dt", "5e-4", "--out", str(tmp_path / "t")]
    assert main(argv) == 2
    assert "--plant-dt 0.0005: tune steps the plant once per control period" in (
        capsys.readouterr().err
    )


def test_tune_writes_the_gains_the_table_the_figures_and_the_report(tmp_path):
    pytest.importorskip("optuna")
    out = tmp_path / "tune"
    argv = ["tune", "--robot", "two_link", "--duration", "1.2", "--trials", "2", "--runs", "2",
            "--workers", "1", "--report-runs", "2", "--quiet", "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    names = {p.name for p in out.iterdir()}
    assert {"gains.json", "trials.parquet", "history.png", "pareto.png", "report.md",
            "report.json", "tuning.json"} <= names  # fmt: skip
    rows = json.loads((out / "report.json").read_text())
    assert {(r["plants"], r["clipping"], r["subset"], r["gains"]) for r in rows} == {
        (p, c, s, g) for p in ("training", "held-out") for c in ("clipped", "not clipped")
        for s in ("all", "feasible") for g in ("paper", "tuned")
    }  # fmt: skip
    assert (tmp_path / "tune.db").is_file()  # the default storage, beside --out
