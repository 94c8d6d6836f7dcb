"""Instructions per control step and per run-step, counted by valgrind's callgrind.

Run: ``python benchmarks/instructions.py [--quick] [--case NAME ...] [--keep DIR]``. Each case
runs in a fresh Python under ``valgrind --tool=callgrind``; inside it, after a warm-up run,
the same closed loop is run twice, ``short`` and ``long`` control samples, each between a call
of ``os.getppid()`` (callgrind's counters zeroed: ``--zero-before=os_getppid``) and one of
``os.getpgrp()`` (a dump: ``--dump-before=os_getpgrp``; two calls nothing else in a run makes,
and the script checks that there were exactly two dumps). The instructions per step are the
difference of the two dumps over the difference of their samples, so the set-up of a run
(building the controller and the plants, the first reference block) cancels, and both
measurements come from one process. Callgrind counts instructions, not seconds: the load of
a shared machine does not enter, and two processes of the same code agree to a few per cent
or better. A run-step is one control period of one run: the controller and four RK4 stages.

Cases (Panda, AFBDSC, 1 kHz, RK4 unless named):

* ``panda``: one run, ``track`` of Panda with inertias x1.3 and ``d = 0.5 sin 2t``;
* ``panda_payload``: one run, inertias x1.3, a 2 kg payload and ``d = 0.5 sin 2t``;
* ``two_link``: the paper's preset (coupled networks, 625 rules);
* ``ur5``: as ``panda``, on UR5; ``chain30``: as ``panda``, on a generated 30-joint chain;
* ``batch128``: a batch of 128 Panda runs (inertia 0.8-1.5, d 0-1), per run-step;
* ``batch128_payload``: the same with payloads 0-3 kg (every arm a model of its own);
* ``panda_signals`` and ``batch128_payload_signals``: ``panda`` and ``batch128_payload`` with
  a Panda's sensing and actuation (``Sensing.franka()``, ``Actuation.franka()``; each run of
  the batch its own seeds, as a study's rows).

Without valgrind on the PATH the script says so and exits with status 0 (nothing measured).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import warnings
from pathlib import Path

#: The samples of the two measured runs of a one-run case, and of a batch case (whose
#: samples are 128 run-steps each).
SHORT, LONG = 100, 400
BATCH_SHORT, BATCH_LONG = 20, 60
#: The same at --quick (Panda's one run only).
QUICK_SHORT, QUICK_LONG = 20, 60

#: Batch cases: their run-steps are batch size x samples.
BATCH = 128
BATCH_UNCERTAINTY = {"inertia_scale": (0.8, 1.5), "disturbance": (0.0, 1.0)}

CASES = (
    "panda", "panda_payload", "two_link", "ur5", "chain30", "batch128", "batch128_payload",
    "panda_signals", "batch128_payload_signals",
)  # fmt: skip


def _runner(case: str):
    """``run(samples)`` of a case (its set-up done here), and the runs per step."""
    import afbdsc_nlink as A
    from afbdsc_nlink.sim.signal_rows import signal_rows
    from afbdsc_nlink.study.batches import simulate_draws

    warnings.simplefilter("ignore")  # torque-limit warnings of sampled plants
    signals = case.endswith("_signals")
    sensing = A.Sensing.franka() if signals else None
    actuation = A.Actuation.franka() if signals else None
    case = case.removesuffix("_signals")
    if case.startswith("batch"):
        robot = A.load_robot("panda")
        ref = A.default_reference(robot)
        spec = dict(BATCH_UNCERTAINTY)
        if case.endswith("payload"):
            spec["payload"] = (0.0, 3.0)
        draws = A.Uncertainty(**spec).draws(BATCH, 0)

        def run_batch(samples: int) -> None:
            ctrl = A.make_controller("afbdsc", robot)
            rows = signal_rows(sensing, actuation, range(BATCH), draws, horizon=samples)
            simulate_draws(robot, ctrl, ref, samples * 1e-3, draws, t_settle=0.0,
                           sensing=rows[0], actuation=rows[1])  # fmt: skip

        return run_batch, BATCH
    if case == "two_link":
        return (lambda samples: A.track("two_link", None, samples * 1e-3, model_error=0.2,
                                        disturbance=0.5, t_settle=0.0)), 1  # fmt: skip
    name = "panda" if case.startswith("panda") else case
    robot = A.load_chain(30) if name == "chain30" else A.load_robot(name)
    ref = A.default_reference(robot)
    if case == "panda_payload":
        unc = A.Uncertainty(inertia_scale=1.3, payload=2.0, disturbance=0.5)
        return (lambda samples: A.track(robot, ref, samples * 1e-3, uncertainty=unc,
                                        t_settle=0.0)), 1  # fmt: skip
    return (lambda samples: A.track(robot, ref, samples * 1e-3, model_error=0.3, disturbance=0.5,
                                    t_settle=0.0, sensing=sensing,
                                    actuation=actuation)), 1  # fmt: skip


def inside(case: str, short: int, long: int) -> None:
    """The measured process: a warm-up, then the two runs between the marker calls."""
    run, _ = _runner(case)
    run(short)  # warm-up: imports, caches, first allocations
    for samples in (short, long):
        os.getppid()  # callgrind: zero the counters
        run(samples)
        os.getpgrp()  # callgrind: dump


def _dump_total(path: Path) -> int:
    text = path.read_text()
    found = re.search(r"^(?:summary|totals):\s+(\d+)", text, re.M)
    if found is None:
        raise RuntimeError(f"no instruction total in {path}")
    return int(found.group(1))


def measure(case: str, short: int, long: int, keep: Path | None = None) -> dict:
    """Run ``case`` under callgrind; instructions per step (and per run-step of a batch)."""
    runs = BATCH if case.startswith("batch") else 1
    folder = Path(tempfile.mkdtemp(prefix="afbdsc-callgrind-")) if keep is None else keep
    folder.mkdir(parents=True, exist_ok=True)
    out = folder / f"callgrind.{case}"
    command = [
        "valgrind", "--tool=callgrind", f"--callgrind-out-file={out}.%p",
        "--zero-before=os_getppid", "--dump-before=os_getpgrp", "--dump-instr=no",
        "--compress-strings=no", "--compress-pos=no",
        sys.executable, __file__, "--inside", case, str(short), str(long),
    ]  # fmt: skip
    # One thread for the BLAS and OpenMP pools: their idle workers spin after a call, and
    # callgrind counts their instructions in whichever dump is open then.
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env)
    dumps = sorted(folder.glob(f"callgrind.{case}.*.[0-9]*"), key=lambda p: int(p.suffix[1:]))
    if len(dumps) != 2:  # a marker called elsewhere would split a run: refuse the count
        raise RuntimeError(f"callgrind wrote {len(dumps)} dumps for {case}, expected 2")
    first, second = (_dump_total(p) for p in dumps)
    per_step = (second - first) / (long - short)
    row = {
        "case": case,
        "runs": runs,
        "samples": [short, long],
        "instructions": [first, second],
        "per_step": per_step,
        "per_run_step": per_step / runs,
        "profile": str(dumps[-1]) if keep is not None else None,
    }
    if keep is None:
        shutil.rmtree(folder, ignore_errors=True)
    return row


def run(quick: bool = False, cases: tuple[str, ...] | None = None) -> list[dict]:
    """Every case (``--quick``: Panda's one run only, with fewer samples) or the named ones."""
    if shutil.which("valgrind") is None:
        return []
    short, long = (QUICK_SHORT, QUICK_LONG) if quick else (SHORT, LONG)
    chosen = cases or (("panda",) if quick else CASES)
    return [measure(case, *_samples(case, short, long)) for case in chosen]


def _samples(case: str, short: int, long: int) -> tuple[int, int]:
    """The two runs' samples of ``case``: a batch's are fewer (each is 128 run-steps)."""
    if case.startswith("batch") and (short, long) == (SHORT, LONG):
        return BATCH_SHORT, BATCH_LONG
    return short, long


def table(rows: list[dict]) -> str:
    """The rows as a Markdown table."""
    if not rows:
        return "valgrind is not on the PATH: no instructions counted"
    lines = [
        "| case | runs | samples | instructions per step | per run-step |",
        "|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['case']} | {r['runs']} | {r['samples'][0]} -> {r['samples'][1]} | "
            f"{r['per_step'] / 1e3:,.1f}k | {r['per_run_step'] / 1e3:,.1f}k |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="Panda's one run, fewer samples")
    parser.add_argument("--case", action="append", choices=CASES, help="a case (repeatable)")
    parser.add_argument("--keep", type=Path, help="keep the callgrind dumps in this folder")
    parser.add_argument("--json", action="store_true", help="print the rows as JSON")
    parser.add_argument("--inside", nargs=3, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.inside:
        case, short, long = args.inside
        inside(case, int(short), int(long))
        return 0
    if shutil.which("valgrind") is None:
        print(table([]))
        return 0
    if args.keep is not None:
        short, long = (QUICK_SHORT, QUICK_LONG) if args.quick else (SHORT, LONG)
        chosen = tuple(args.case or (("panda",) if args.quick else CASES))
        rows = [measure(case, *_samples(case, short, long), args.keep) for case in chosen]
    else:
        rows = run(args.quick, tuple(args.case) if args.case else None)
    print(json.dumps(rows, indent=1) if args.json else table(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
