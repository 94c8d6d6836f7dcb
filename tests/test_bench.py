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
    # A 0.3 s loop cannot judge the steps/s target: said so, neither met nor MISSED.
    rate = doc["targets"]["panda_closed_loop_steps_per_s"]
    assert rate["judged"] is False and rate["met"] is None and "5 s" in rate["why"]
    line = next(x for x in text.splitlines() if "panda_closed_loop_steps_per_s" in x)
    assert "not judged at --quick size" in line and "MISSED" not in line
    assert doc["targets"]["step_n30_over_n2_per_joint"]["value"] is None  # chain30 not run


def test_bench_sweep_quick_compares_the_study_with_one_by_one_and_dask(tmp_path, capsys):
    out = tmp_path / "bench.json"
    assert main(["bench", "--quick", "--only", "sweep", "--out", str(out)]) == 0
    doc = json.loads(out.read_text())
    cases = [r["case"] for r in doc["results"]["sweep"]]
    assert cases[0].startswith("study") and "one by one, track()" in cases
    assert {"dask 1 worker(s)", "dask 2 worker(s)"} <= set(cases)
    assert all(r["run_steps_per_s"] > 0 for r in doc["results"]["sweep"])
    assert set(doc["targets"]) >= {"sweep_run_steps_per_s", "sweep_over_one_by_one"}
    assert not any(doc["targets"][k]["judged"] for k in ("sweep_run_steps_per_s",
                                                         "sweep_over_one_by_one"))  # fmt: skip
    text = capsys.readouterr().out
    assert "run-steps/s" in text and "MISSED" not in text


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
    assert doc["targets"]["tune_over_sweeps"]["judged"] is False  # 2 trials of 0.1 s


def _results(step_ratio, loop_rate, study_rate, tune_ratio):
    """Benchmark rows as the scripts give them, with the values a target looks at."""
    return {
        "step": [{"case": "panda", "step_over_crba_nle": step_ratio, "step_us": 30.0},
                 {"case": "chain2", "step_us": 20.0}, {"case": "chain30", "step_us": 40.0}],
        "closed_loop": [{"robot": "panda", "steps_per_s": loop_rate, "plain_over_ours": 5.0}],
        "reference": [{"callable_over_sine": 1.0}],
        "sweep": [{"run_steps_per_s": study_rate, "over_one_by_one": 2.0}],
        "tune": [{}, {"tune_over_sweeps": tune_ratio}],
    }  # fmt: skip


@pytest.fixture
def speed_targets(monkeypatch):
    monkeypatch.syspath_prepend(str(BENCH))
    import speed_targets

    return speed_targets


def test_full_bench_judges_every_target_met_or_missed(speed_targets):
    verdicts = speed_targets.verdicts(_results(20.0, 16_000.0, 50_000.0, 1.2), quick=False)
    assert all(v["judged"] for v in verdicts.values())
    assert verdicts["panda_step_over_crba_nle"]["met"] is False  # 20 > 15
    assert verdicts["panda_closed_loop_steps_per_s"]["met"] is True
    assert verdicts["sweep_run_steps_per_s"]["met"] is False
    assert verdicts["tune_over_sweeps"]["met"] is True
    assert verdicts["step_n30_over_n2_per_joint"]["value"] == 2.0


def test_quick_bench_judges_only_the_step_timed_per_call(speed_targets):
    verdicts = speed_targets.verdicts(_results(20.0, 1_000.0, 500.0, 9.0), quick=True)
    unjudged = {k for k, v in verdicts.items() if not v["judged"]}
    assert unjudged == set(speed_targets.NOT_JUDGED_QUICK)
    assert all(verdicts[k]["met"] is None and verdicts[k]["why"] for k in unjudged)
    assert set(verdicts) - unjudged == {"panda_step_over_crba_nle"}
    assert verdicts["panda_step_over_crba_nle"]["met"] is False  # timed per call at any size


def test_bench_with_an_older_benchmarks_folder_names_the_missing_module(tmp_path, capsys):
    repo = Path(__file__).resolve().parents[1] / "benchmarks"
    for source in repo.glob("*.py"):
        if source.name != "speed_targets.py":
            (tmp_path / source.name).write_text(source.read_text(encoding="utf-8"), "utf-8")
    code = main(["bench", "--quick", "--benchmarks-dir", str(tmp_path), "--out",
                 str(tmp_path / "b.json")])  # fmt: skip
    line = capsys.readouterr().err.strip().splitlines()[-1]
    assert code == 2
    assert line.startswith(f"afbdsc-nlink bench: error: --benchmarks-dir {tmp_path} lacks "
                           "speed_targets.py")  # fmt: skip
