"""``afbdsc-nlink bench``: step latency, closed-loop speed and memory, against speed targets.

The benchmarks live in the source tree's ``benchmarks/`` folder (with the plain reference
implementation they are compared against, and their speed targets, ``speed_targets.py``); this
command runs them, judges the targets and writes one JSON file.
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
from .run_folder import check_file_target, write_text_atomic

__all__ = ["add_parser", "run"]

#: Where ``benchmarks/`` is in a source checkout (src/afbdsc_nlink/cli/bench.py).
_DEFAULT_DIR = Path(__file__).resolve().parents[3] / "benchmarks"

#: The timed benchmarks, ``benchmarks/bench_<name>.py``, in the order they run.
TIMED = ("step", "closed_loop", "reference", "engines", "memory", "sweep", "tune")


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
    p.add_argument(
        "--quick", action="store_true",
        help="tiny sizes (seconds, for CI); judges only the target a tiny size can (the Panda "
        "step against crba + nonLinearEffects, timed per call) and says why for the others "
        "(default: the full sizes)",
    )  # fmt: skip
    p.add_argument(
        "--out", type=Path, default=Path("afbdsc-out/bench.json"),
        help="JSON file (default afbdsc-out/bench.json), checked before the runs",
    )  # fmt: skip
    p.add_argument(
        "--only", default=",".join(TIMED),
        help=f"comma-separated subset of {', '.join(TIMED)} (default: all of them), or "
        "instructions (what --instructions runs)",
    )  # fmt: skip
    p.add_argument(
        "--instructions", action="store_true",
        help="count instructions per step (one Panda run) and per run-step (batches of 128) "
        "under valgrind's callgrind instead of timing (minutes; --quick: Panda's run only); "
        "says so and counts nothing without valgrind",
    )  # fmt: skip
    p.add_argument(
        "--benchmarks-dir", type=Path, default=_DEFAULT_DIR,
        help="the benchmarks/ folder (default: the repository's benchmarks/)",
    )  # fmt: skip
    p.set_defaults(func=run)


def _modules(folder: Path) -> dict[str, Any]:
    """The benchmark modules of ``folder`` by name, and its ``speed_targets`` as ``"targets"``.

    Raises
    ------
    InvalidInputError
        ``folder`` has no benchmarks, or lacks one of the modules this version runs (an older
        ``--benchmarks-dir``), named.
    """
    if not (folder / "bench_step.py").is_file():
        raise InvalidInputError(
            f"No benchmarks in {folder}: 'afbdsc-nlink bench' runs from a source checkout "
            "(or pass --benchmarks-dir)"
        )
    needed = [*(f"bench_{name}" for name in TIMED), "instructions", "speed_targets"]
    missing = [m for m in needed if not (folder / f"{m}.py").is_file()]
    if missing:
        raise InvalidInputError(
            f"--benchmarks-dir {folder} lacks {', '.join(f'{m}.py' for m in missing)}, which "
            "this version of 'afbdsc-nlink bench' runs: give the benchmarks/ folder of the "
            "same checkout"
        )
    if str(folder) not in sys.path:
        sys.path.insert(0, str(folder))
    modules = {name: importlib.import_module(f"bench_{name}") for name in TIMED}
    return {**modules, "instructions": importlib.import_module("instructions"),
            "targets": importlib.import_module("speed_targets")}  # fmt: skip


def run(args: argparse.Namespace) -> int:
    """Run ``bench``; returns the exit status (0 even when a target is missed)."""
    wanted = [w.strip() for w in args.only.split(",") if w.strip()]
    if getattr(args, "instructions", False):  # counted, not timed: on its own
        wanted = ["instructions"]
    out = check_file_target(args.out, "--out")  # before the benchmarks, not after
    mods = _modules(args.benchmarks_dir)
    targets = mods.pop("targets")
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
    verdicts = targets.verdicts(results, quick=args.quick)
    if verdicts:
        print("== targets ==")
        for key, v in verdicts.items():
            print(targets.verdict_line(key, v))
    machine = {"python": platform.python_version(), "platform": platform.platform()}
    doc = {"quick": args.quick, "machine": machine, "wall_time_s": time.perf_counter() - started,
           "results": results, "targets": verdicts}  # fmt: skip
    write_text_atomic(out, json.dumps(doc, indent=2) + "\n")
    print(f"wrote {out}", file=sys.stderr)
    return 0
