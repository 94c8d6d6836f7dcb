"""``track --json`` and ``sweep --json``: one JSON document on stdout, everything else on stderr."""

import json
import math

import pytest

from afbdsc_nlink.cli import main
from afbdsc_nlink.cli.json_output import jsonable


def test_track_json_is_the_only_thing_on_stdout(tmp_path, capsys):
    out = tmp_path / "out"
    argv = ["track", "--robot", "two_link", "--duration", "1.1", "--controllers",
            "afbdsc,pd_gravity", "--out", str(out), "--json"]  # fmt: skip
    assert main(argv) == 0
    captured = capsys.readouterr()
    doc = json.loads(captured.out)
    assert doc["command"] == "track" and set(doc["metrics"]) == {"afbdsc", "pd_gravity"}
    assert "RMSE" in captured.err  # the human table went to stderr


def test_track_json_metrics_are_the_results_own_mapping(tmp_path, capsys):
    out = tmp_path / "out"
    argv = ["track", "--robot", "two_link", "--duration", "1.1", "--out", str(out), "--json"]
    assert main(argv) == 0
    doc = json.loads(capsys.readouterr().out)
    written = json.loads((out / "metrics.json").read_text())
    assert doc["metrics"] == written  # whatever the keys are, the same as metrics.json


def test_track_json_names_the_conditions_and_the_files(tmp_path, capsys):
    out = tmp_path / "out"
    argv = ["track", "--robot", "two_link", "--duration", "1.1", "--out", str(out), "--json",
            "--k1", "150", "--torque-limit", "urdf"]  # fmt: skip
    assert main(argv) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["conditions"]["k1"] == 150.0 and doc["conditions"]["torque_limit"] == "urdf"
    assert doc["robot"] == {"name": "two_link", "n": 2, "joint_names": ["joint1", "joint2"]}
    assert doc["info"]["afbdsc"]["gains"]["k1"] == 150.0
    files = doc["outputs"]["files"]
    assert str(out / "metrics.json") in files and str(out / "result_afbdsc.npz") in files
    assert all((out / f.removeprefix(str(out) + "/")).exists() for f in files)


def test_sweep_json_is_the_only_thing_on_stdout(tmp_path, capsys):
    out = tmp_path / "out"
    argv = ["sweep", "--robot", "two_link", "--runs", "2", "--duration", "0.05",
            "--t-settle", "0.01", "--controllers", "pd_gravity", "--workers", "1",
            "--inertia-scale", "1.0,1.2", "--out", str(out), "--json"]  # fmt: skip
    assert main(argv) == 0
    captured = capsys.readouterr()
    doc = json.loads(captured.out)
    assert doc["command"] == "sweep" and set(doc["summary"]) == {"pd_gravity"}
    assert doc["summary"] == json.loads((out / "summary.json").read_text())["controllers"]
    assert doc["study"]["runs"] == 2 and doc["conditions"]["inertia_scale"] == "1.0,1.2"
    assert str(out / "study.parquet") in doc["outputs"]["files"]
    assert "| pd_gravity |" in captured.err  # the markdown table went to stderr


def test_json_is_strict_non_finite_numbers_are_null():
    doc = jsonable({"worst": math.inf, "x": [1.0, math.nan], "ok": 2.5})
    assert doc == {"worst": None, "x": [1.0, None], "ok": 2.5}
    json.dumps(doc, allow_nan=False)


def test_numpy_values_become_json_numbers():
    np = pytest.importorskip("numpy")
    assert jsonable({"a": np.float64(1.5), "b": np.arange(3)}) == {"a": 1.5, "b": [0, 1, 2]}


def test_without_json_the_table_is_on_stdout(tmp_path, capsys):
    argv = ["track", "--robot", "two_link", "--duration", "1.1", "--out", str(tmp_path / "o")]
    assert main(argv) == 0
    assert "RMSE" in capsys.readouterr().out
