"""The benchmarks run on a tiny size and produce their tables and JSON (never timed here)."""

import json
import sys
from pathlib import Path

import numpy as np
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.cli import main

BENCH = Path(__file__).resolve().parents[1] / "benchmarks"


@pytest.fixture
def bench_modules(monkeypatch):
    monkeypatch.syspath_prepend(str(BENCH))
    import bench_step
    import plain

    return bench_step, plain


def test_bench_cli_quick_prints_tables_and_writes_json(tmp_path, capsys):
    out = tmp_path / "bench.json"
    assert main(["bench", "--quick", "--only", "step,closed_loop", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "crba+nle [µs]" in text and "steps/s" in text and "== targets ==" in text
    doc = json.loads(out.read_text())
    cases = {r["case"] for r in doc["results"]["step"]}
    assert {"chain2", "two_link (coupled)", "panda"} <= cases
    for row in doc["results"]["step"]:
        assert row["step_us"] > 0 and row["crba_nle_us"] > 0 and row["plain_over_ours"] > 0
    robots = [r["robot"] for r in doc["results"]["closed_loop"]]
    assert robots == ["two_link", "ur5", "panda"]
    assert set(doc["targets"]) >= {"panda_step_over_crba_nle", "panda_closed_loop_steps_per_s"}


def test_bench_sweep_quick_compares_the_study_with_one_by_one_and_dask(tmp_path, capsys):
    out = tmp_path / "bench.json"
    assert main(["bench", "--quick", "--only", "sweep", "--out", str(out)]) == 0
    doc = json.loads(out.read_text())
    cases = [r["case"] for r in doc["results"]["sweep"]]
    assert cases[0].startswith("study") and "one by one, track()" in cases
    assert {"dask 1 worker(s)", "dask 2 worker(s)"} <= set(cases)
    assert all(r["run_steps_per_s"] > 0 for r in doc["results"]["sweep"])
    assert set(doc["targets"]) >= {"sweep_run_steps_per_s", "sweep_over_one_by_one"}
    assert "run-steps/s" in capsys.readouterr().out


def test_bench_rejects_unknown_benchmark(tmp_path, capsys):
    assert main(["bench", "--quick", "--only", "nope", "--out", str(tmp_path / "b.json")]) == 2
    assert "Unknown benchmark(s) ['nope']" in capsys.readouterr().err


def test_bench_without_benchmarks_folder_says_so(tmp_path, capsys):
    code = main(["bench", "--quick", "--benchmarks-dir", str(tmp_path), "--out",
                 str(tmp_path / "b.json")])  # fmt: skip
    assert code == 2 and "source checkout" in capsys.readouterr().err


def test_plain_implementation_is_the_same_workload(bench_modules):
    # The plain loop computes the same closed loop as the library (same law, gains, plant).
    _, plain = bench_modules
    sys.path.insert(0, str(BENCH))
    try:
        from common import simulate_ours, workload
    finally:
        sys.path.remove(str(BENCH))
    nominal, true, ref, q0, dq0 = workload("two_link")
    _, t, q, _ = plain.closed_loop(nominal, true, ref, 0.2, "coupled", 0.5, q0, dq0)
    ours = simulate_ours("two_link", 0.2)
    np.testing.assert_allclose(q, ours.q, rtol=0, atol=1e-9)


def test_long_run_result_size_is_bounded_by_log_every(two_link):
    # 120 s at 1 kHz keeping every 1000th sample: 121 rows, not 120,001.
    ref = A.SineReference([0.3, 0.5], 1.0)
    res = A.track(two_link, ref, 120.0, controller="computed_torque", log_every=1000)
    assert res.t.size == 121 and res.q.shape == (121, 2)
    assert res.t[-1] == pytest.approx(120.0)
    nbytes = sum(getattr(res, a).nbytes for a in ("t", "q", "dq", "q_d", "dq_d", "tau"))
    assert nbytes == 121 * 8 * (1 + 5 * 2)  # nothing kept per unlogged sample


def test_bench_tune_quick_reports_the_tune_against_the_same_sweeps(tmp_path):
    pytest.importorskip("optuna")
    out = tmp_path / "bench.json"
    assert main(["bench", "--quick", "--only", "tune", "--out", str(out)]) == 0
    doc = json.loads(out.read_text())
    cases = [r["case"] for r in doc["results"]["tune"]]
    assert cases[0].startswith("sweeps") and cases[1].startswith("tune")
    assert doc["results"]["tune"][1]["tune_over_sweeps"] > 0
    assert "tune_over_sweeps" in doc["targets"]
