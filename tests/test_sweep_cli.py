"""``afbdsc-nlink sweep`` writes the table, the summary and both figures, and refuses bad input."""

import json

import pytest

from afbdsc_nlink.cli import main
from afbdsc_nlink.study import Study

ARGS = ["sweep", "--robot", "two_link", "--runs", "6", "--duration", "1.5", "--workers", "1",
        "--controllers", "afbdsc,pd_gravity", "--inertia-scale", "1.0,2.0", "--payload", "0,1",
        "--quiet"]  # fmt: skip


def test_sweep_writes_table_summary_and_figures(tmp_path, capsys):
    out = tmp_path / "out"
    assert main([*ARGS, "--out", str(out), "--tolerance", "0.05"]) == 0
    study = Study.load(out / "study.parquet")
    assert len(study.table) == 12
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary["controllers"]) == {"afbdsc", "pd_gravity"}
    assert summary["tolerance"] == 0.05
    for name in ("error_distribution.png", "robustness_curve.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    printed = capsys.readouterr().out
    assert "| afbdsc |" in printed and "within 0.05 rad" in printed
    assert "| 0.0 % |" in printed  # within the two-link URDF's 200 and 100 N·m


@pytest.mark.parametrize(
    ("extra", "words"),
    [
        (["--payload", "0,1,2"], "--payload takes LOW,HIGH or one value"),
        (["--tolerance", "0"], "--tolerance must be a number > 0"),
        (["--curve", "friction"], "--curve friction: choose a field that varies"),
        (["--controllers", "afbdsc,lqr"], "Unknown controller 'lqr'"),
    ],
)
def test_sweep_refuses_bad_options(tmp_path, capsys, extra, words):
    assert main([*ARGS, "--out", str(tmp_path / "o"), *extra]) == 2
    assert words in capsys.readouterr().err
    assert not (tmp_path / "o").exists()
