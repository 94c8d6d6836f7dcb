"""``afbdsc-nlink bench``: step latency, closed-loop speed and memory, against speed targets.

The benchmarks live in the source tree's ``benchmarks/`` folder (with the plain reference
implementation they are compared against); this command runs them and writes one JSON file.
"""

from __future__ import annotations

import argparse
import importlib
import json
import platform
import sys
import time
from pathlib import Path
from typing import Any

from ..errors import InvalidInputError
from .outputs import check_file_target, write_text_atomic

__all__ = ["add_parser", "run"]

#: Where ``benchmarks/`` is in a source checkout (src/afbdsc_nlink/cli/bench.py).
_DEFAULT_DIR = Path(__file__).resolve().parents[3] / "benchmarks"

#: The speed targets on a 2-core machine.
TARGETS = {
    "panda_step_over_crba_nle_max": 15.0,
    "panda_closed_loop_steps_per_s_min": 15_000.0,
    "step_n30_over_n2_max": 6.0,
    "plain_over_ours_min": 3.0,
    "callable_over_sine_min": 0.9,
    "sweep_run_steps_per_s_min": 100_000.0,  # a 256-run Panda study, 2 cores
    "sweep_over_one_by_one_min": 5.0,
    "tune_over_sweeps_max": 1.5,  # Optuna's overhead over the same runs as plain sweeps
}


def add_parser(sub: Any) -> None:
    """Register ``bench`` on the sub-parsers."""
    p = sub.add_parser(
        "bench",
        help="benchmark the controller step, the closed loop and memory; print and write JSON",
        description=(
            "Time the AFBDSC step for n = 2 .. 30 against Pinocchio's crba + nonLinearEffects, "
            "the 1 kHz closed loop of the two-link arm, UR5 and Panda, a plain q_d(t) function "
            "against a SineReference, Panda on our plant and on MuJoCo, a plain numpy + "
            "Pinocchio implementation of the same workload, the memory of a 600 s run, and a "
            "256-run Panda study (sweep) against the same runs one by one and on Dask, and a short "
            "tune (3 trials x 8 plants x 1 s of Panda) against the same runs as sweeps."
        ),
    )
    p.add_argument("--quick", action="store_true", help="tiny sizes (seconds, for CI)")
    p.add_argument(
        "--out",
        type=Path,
        default=Path("afbdsc-out/bench.json"),
        help="JSON file (default afbdsc-out/bench.json), checked before the runs",
    )
    p.add_argument(
        "--only",
        default="step,closed_loop,reference,engines,memory,sweep,tune",
        help="comma-separated subset of step, closed_loop, reference, engines, memory, sweep, tune",
    )
    p.add_argument(
        "--benchmarks-dir", type=Path, default=_DEFAULT_DIR, help="the benchmarks/ folder"
    )
    p.set_defaults(func=run)


def _modules(folder: Path) -> dict[str, Any]:
    if not (folder / "bench_step.py").is_file():
        raise InvalidInputError(
            f"No benchmarks in {folder}: 'afbdsc-nlink bench' runs from a source checkout "
            "(or pass --benchmarks-dir)"
        )
    if str(folder) not in sys.path:
        sys.path.insert(0, str(folder))
    return {
        "step": importlib.import_module("bench_step"),
        "closed_loop": importlib.import_module("bench_closed_loop"),
        "reference": importlib.import_module("bench_reference"),
        "engines": importlib.import_module("bench_engines"),
        "memory": importlib.import_module("bench_memory"),
        "sweep": importlib.import_module("bench_sweep"),
        "tune": importlib.import_module("bench_tune"),
    }


def _verdicts(results: dict[str, list[dict]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    step = {r["case"]: r for r in results.get("step", [])}
    if "panda" in step:
        ratio = step["panda"]["step_over_crba_nle"]
        out["panda_step_over_crba_nle"] = {
            "value": ratio, "target": f"<= {TARGETS['panda_step_over_crba_nle_max']:g}",
            "met": ratio <= TARGETS["panda_step_over_crba_nle_max"],
        }  # fmt: skip
    if "chain30" in step and "chain2" in step:
        ratio = step["chain30"]["step_us"] / step["chain2"]["step_us"]
        out["step_n30_over_n2_per_joint"] = {
            "value": ratio, "target": f"< {TARGETS['step_n30_over_n2_max']:g}",
            "met": ratio < TARGETS["step_n30_over_n2_max"],
        }  # fmt: skip
    loop = {r["robot"]: r for r in results.get("closed_loop", [])}
    if "panda" in loop:
        rate = loop["panda"]["steps_per_s"]
        out["panda_closed_loop_steps_per_s"] = {
            "value": rate, "target": f">= {TARGETS['panda_closed_loop_steps_per_s_min']:g}",
            "met": rate >= TARGETS["panda_closed_loop_steps_per_s_min"],
        }  # fmt: skip
    if loop:
        worst = min(r["plain_over_ours"] for r in loop.values())
        out["plain_over_ours_closed_loop_min"] = {
            "value": worst, "target": f">= {TARGETS['plain_over_ours_min']:g}",
            "met": worst >= TARGETS["plain_over_ours_min"],
        }  # fmt: skip
    for r in results.get("reference", []):
        ratio = r["callable_over_sine"]
        out["callable_over_sine_reference"] = {
            "value": ratio, "target": f">= {TARGETS['callable_over_sine_min']:g}",
            "met": ratio >= TARGETS["callable_over_sine_min"],
        }  # fmt: skip
    sweep = results.get("sweep", [])
    if sweep:
        study = sweep[0]
        out["sweep_run_steps_per_s"] = {
            "value": study["run_steps_per_s"],
            "target": f">= {TARGETS['sweep_run_steps_per_s_min']:g}",
            "met": study["run_steps_per_s"] >= TARGETS["sweep_run_steps_per_s_min"],
        }
        out["sweep_over_one_by_one"] = {
            "value": study["over_one_by_one"],
            "target": f">= {TARGETS['sweep_over_one_by_one_min']:g}",
            "met": study["over_one_by_one"] >= TARGETS["sweep_over_one_by_one_min"],
        }
    tune = results.get("tune", [])
    if len(tune) > 1:
        ratio = tune[1]["tune_over_sweeps"]
        out["tune_over_sweeps"] = {
            "value": ratio, "target": f"<= {TARGETS['tune_over_sweeps_max']:g}",
            "met": ratio <= TARGETS["tune_over_sweeps_max"],
        }  # fmt: skip
    return out


def run(args: argparse.Namespace) -> int:
    """Run ``bench``; returns the exit status (0 even when a target is missed)."""
    wanted = [w.strip() for w in args.only.split(",") if w.strip()]
    out = check_file_target(args.out, "--out")  # before the benchmarks, not after
    mods = _modules(args.benchmarks_dir)
    unknown = sorted(set(wanted) - set(mods))
    if unknown or not wanted:
        raise InvalidInputError(f"Unknown benchmark(s) {unknown}; choose from {sorted(mods)}")
    results: dict[str, list[dict]] = {}
    started = time.perf_counter()
    for name in wanted:
        print(f"== {name} ==", flush=True)
        rows = mods[name].run(quick=args.quick)
        results[name] = rows
        print(mods[name].table(rows), flush=True)
    verdicts = _verdicts(results)
    if verdicts:
        print("== targets ==")
        for key, v in verdicts.items():
            print(f"{key:>34}: {v['value']:10.3g}  (target {v['target']}) "
                  f"{'met' if v['met'] else 'MISSED'}")  # fmt: skip
    doc = {
        "quick": args.quick,
        "machine": {"python": platform.python_version(), "platform": platform.platform()},
        "wall_time_s": time.perf_counter() - started,
        "results": results,
        "targets": verdicts,
    }
    write_text_atomic(out, json.dumps(doc, indent=2) + "\n")
    print(f"wrote {out}", file=sys.stderr)
    return 0
