"""``afbdsc-nlink tune``: the folder it writes, and the options it refuses."""

import json

import pytest

from afbdsc_nlink.cli import main
from afbdsc_nlink.cli.run_folder import MANIFEST


def test_tune_refuses_a_plant_step_it_does_not_take(tmp_path, capsys):
    argv = ["tune", "--robot", "two_link", "--plant-dt", "5e-4", "--out", str(tmp_path / "t")]
    assert main(argv) == 2
    assert "error: --plant-dt: tune steps the plant once per control period" in (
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
    files = json.loads((out / MANIFEST).read_text())["files"]  # one folder, one manifest
    assert set(files) == names - {MANIFEST} and MANIFEST not in files


def test_track_runs_a_tunes_gains_file_with_no_other_flag(tmp_path, monkeypatch):
    pytest.importorskip("optuna")
    monkeypatch.chdir(tmp_path)  # track writes its default folder here
    out = tmp_path / "tune"
    argv = ["tune", "--robot", "two_link", "--duration", "1.2", "--trials", "3", "--runs", "2",
            "--workers", "1", "--report-runs", "0", "--quiet", "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    doc = json.loads((out / "gains.json").read_text())
    assert doc["tuned_under"] == {"torque_limit": "urdf", "dt": 1e-3, "t_settle": 1.0}
    assert main(["track", "--robot", "two_link", "--gains", str(out / "gains.json")]) == 0
    (manifest,) = [p for p in tmp_path.rglob(MANIFEST) if "tune" not in p.parts]
    assert json.loads(manifest.read_text())["arguments"]["torque_limit"] == "urdf"


def test_tune_refuses_a_sqlite_storage_inside_out_before_any_trial(tmp_path, capsys):
    pytest.importorskip("optuna")
    out = tmp_path / "tune"
    argv = ["tune", "--robot", "two_link", "--storage", f"sqlite:///{out / 'tune.db'}",
            "--out", str(out)]  # fmt: skip
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "--storage" in err and "is inside --out" in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_tune_refuses_a_controller_it_cannot_tune_naming_the_flag_and_making_nothing(
    tmp_path, capsys
):
    out = tmp_path / "new" / "tune"
    assert main(["tune", "--robot", "two_link", "--controllers", "pd_gravity", "--out", str(out)])
    err = capsys.readouterr().err
    assert err.startswith("afbdsc-nlink tune: error: --controllers: tune searches a controller's")
    assert not (tmp_path / "new").exists()  # the default storage's folder is not made


def test_tune_searches_a_baseline_whose_gains_file_track_runs(tmp_path, monkeypatch):
    pytest.importorskip("optuna")
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "tune"
    argv = ["tune", "--robot", "two_link", "--controllers", "slotine_li", "--duration", "1.2",
            "--trials", "2", "--runs", "2", "--workers", "1", "--report-runs", "0", "--quiet",
            "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    assert json.loads((out / "gains.json").read_text())["controller"] == "slotine_li"
    track = ["track", "--robot", "two_link", "--controllers", "slotine_li", "--quiet"]
    assert main([*track, "--gains", str(out / "gains.json"), "--duration", "1.2"]) == 0


def test_tune_under_a_file_in_the_out_path_is_refused_naming_out(tmp_path, capsys):
    pytest.importorskip("optuna")
    (tmp_path / "a-file").write_text("mine", encoding="utf-8")
    out = tmp_path / "a-file" / "runs" / "tune"
    argv = ["tune", "--robot", "two_link", "--duration", "0.3", "--t-settle", "0.1", "--trials",
            "1", "--runs", "1", "--workers", "1", "--quiet", "--out", str(out)]  # fmt: skip
    assert main(argv) == 2
    line = capsys.readouterr().err.strip().splitlines()[-1]
    assert line == (f"afbdsc-nlink tune: error: --out {out}: cannot create the folder "
                    f"{out.parent}: {tmp_path / 'a-file'} is a file, not a folder")  # fmt: skip
    assert (tmp_path / "a-file").read_text(encoding="utf-8") == "mine"
