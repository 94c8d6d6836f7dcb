"""``bench --instructions``: instructions per step counted by callgrind, and judged."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from afbdsc_nlink.cli import main

BENCH = Path(__file__).resolve().parents[1] / "benchmarks"


@pytest.fixture
def instructions(monkeypatch):
    monkeypatch.syspath_prepend(str(BENCH))
    import instructions

    return instructions


def test_a_dump_total_is_read_from_its_summary_or_totals_line(instructions, tmp_path):
    for key in ("summary", "totals"):
        dump = tmp_path / key
        dump.write_text(f"events: Ir\n{key}: 123456\n")
        assert instructions._dump_total(dump) == 123456
    empty = tmp_path / "empty"
    empty.write_text("events: Ir\n")
    with pytest.raises(RuntimeError, match="no instruction total"):
        instructions._dump_total(empty)


def test_no_valgrind_is_said_not_counted(instructions):
    assert "valgrind is not on the PATH" in instructions.table([])


def test_a_batch_case_takes_fewer_samples(instructions):
    assert instructions._samples("batch128", instructions.SHORT, instructions.LONG) == (
        instructions.BATCH_SHORT,
        instructions.BATCH_LONG,
    )
    assert instructions._samples("panda", 20, 60) == (20, 60)


@pytest.mark.skipif(shutil.which("valgrind") is None, reason="needs valgrind")
def test_bench_instructions_quick_counts_panda_and_judges_the_target(tmp_path, capsys):
    out = tmp_path / "bench.json"
    assert main(["bench", "--instructions", "--quick", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "instructions per step" in text and "panda_instructions_per_step" in text
    doc = json.loads(out.read_text())
    (row,) = doc["results"]["instructions"]
    assert row["case"] == "panda" and row["samples"] == [20, 60]
    # A Panda step is a few hundred thousand instructions: Pinocchio's five calls alone are
    # about 100k, and a count of zero or of the whole process would be far outside.
    assert 1e5 < row["per_step"] < 2e6
    verdict = doc["targets"]["panda_instructions_per_step"]
    assert verdict["judged"] is True and verdict["target"] == "<= 300000"


def test_the_signal_cases_run_a_pandas_sensing_and_actuation(instructions, monkeypatch):
    # The case's runs are the plain case's with Sensing.franka() and Actuation.franka(): a
    # run of a few samples differs from the plain one (quantised, delayed, filtered).
    import afbdsc_nlink as A

    seen = []
    track = A.track
    monkeypatch.setattr(A, "track", lambda *a, **k: seen.append(k) or track(*a, **k))
    assert {"panda_signals", "batch128_payload_signals"} <= set(instructions.CASES)
    run, runs = instructions._runner("panda_signals")
    run(5)
    assert runs == 1
    assert seen[0]["sensing"] == A.Sensing.franka()
    assert seen[0]["actuation"] == A.Actuation.franka()


def test_callgrind_self_costs_are_grouped_by_library(monkeypatch):
    monkeypatch.syspath_prepend(str(BENCH))
    import callgrind_libraries as C

    assert C.group("/x/site-packages/numpy/_core/_multiarray_umath.so") == "numpy"
    assert C.group("/x/cmeel.prefix/lib/libpinocchio_default.so") == "Pinocchio with its bindings"
    assert C.group("/x/libeigenpy.so") == "Pinocchio with its bindings"
    assert C.group("/root/.pyenv/versions/3.11.7/lib/libpython3.11.so.1.0") == "CPython"
    assert C.group("/usr/lib/x86_64-linux-gnu/libm.so.6") == "libm"
    assert C.group("/usr/lib/x86_64-linux-gnu/libc.so.6") == "libc"
    assert C.group("???") == "other"
    line = " 67,510 ( 9.05%)  ???:ufunc_generic_fastcall [/x/numpy/_core/_umath.so]"
    count, function, obj = C.LINE.match(line).groups()
    assert (count, function, obj) == (
        "67,510",
        "???:ufunc_generic_fastcall",
        "/x/numpy/_core/_umath.so",
    )
