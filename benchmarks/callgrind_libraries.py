"""The self cost of callgrind dumps grouped by library, per step: where the instructions go.

Run: ``python benchmarks/callgrind_libraries.py SHORT_DUMP LONG_DUMP STEPS [--top N]``, two
dumps of ``instructions.py --keep DIR`` (``callgrind.CASE.PID.1`` and ``.2``) and the
run-steps between them (the difference of their samples, times the runs of a batch). Each
function's self cost (``callgrind_annotate``'s exclusive count) is summed by the shared
object it lives in, the short dump's subtracted from the long one's and divided by the
steps, so a run's set-up cancels as in ``instructions.py``. ``--top N`` also prints the N
costliest C functions per step. The frames open when the counters were zeroed (``main``
down to the measured call, and code callgrind names no object for) are listed with the whole
dump; their own cost is the total less every other function's, given as "unattributed".
"""

from __future__ import annotations

import argparse
import collections
import re
import subprocess
import sys

#: A library's group, by a substring of its shared object's path (the first that matches).
GROUPS = (
    ("numpy", "numpy"),
    ("Pinocchio with its bindings", "pinocchio"),
    ("Pinocchio with its bindings", "eigenpy"),
    ("Pinocchio with its bindings", "boost_python"),
    ("CPython", "python3"),
    ("CPython", "libpython"),
    ("libm", "libm."),
    ("libc", "libc."),
    ("libc", "ld-linux"),
)
LINE = re.compile(r"^\s*([\d,]+)\s+\([^)]*\)\s+(.*?)\s+\[(.*)\]\s*$")


def self_costs(dump: str) -> tuple[dict[tuple[str, str], int], set[tuple[str, str]]]:
    """``{(function, object): self instructions}`` of one dump, and the open frames' keys.

    The frames open when the counters were zeroed (``main`` down to the measured call) are
    each listed with the whole dump, not a self cost; their keys are returned apart.
    """
    text = subprocess.run(
        ["callgrind_annotate", "--threshold=100", "--inclusive=no", dump],
        check=True, capture_output=True, text=True,
    ).stdout  # fmt: skip
    total = re.search(r"^\s*([\d,]+) \S*\s*PROGRAM TOTALS", text, re.M)
    if total is None:
        raise RuntimeError(f"no program total in {dump}")
    whole = int(total.group(1).replace(",", ""))
    costs: dict[tuple[str, str], int] = {}
    frames: set[tuple[str, str]] = set()
    for line in text.splitlines():
        found = LINE.match(line)
        if found and "PROGRAM TOTALS" not in line:
            count, function, obj = found.groups()
            cost = int(count.replace(",", ""))
            if cost == whole:
                frames.add((function, obj))
            costs[(function, obj)] = costs.get((function, obj), 0) + cost
    costs[("", "total")] = whole
    return costs, frames


def group(obj: str) -> str:
    """The group of a shared object's path."""
    return next((name for name, key in GROUPS if key in obj), "other")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("short")
    parser.add_argument("long")
    parser.add_argument("steps", type=float)
    parser.add_argument("--top", type=int, default=0)
    args = parser.parse_args(argv)
    (short, open_short), (long, open_long) = self_costs(args.short), self_costs(args.long)
    total = (long.pop(("", "total")) - short.pop(("", "total"))) / args.steps
    keys = (long.keys() | short.keys()) - open_short - open_long
    per_step = {k: (long.get(k, 0) - short.get(k, 0)) / args.steps for k in keys}
    libraries: collections.Counter[str] = collections.Counter()
    for (_, obj), cost in per_step.items():
        libraries[group(obj)] += cost
    print("| library | instructions per step |\n|---|---|")
    # The open frames' own work is the rest (their self cost cannot be read apart: among them
    # code callgrind names no object for, ???:0x...).
    libraries["unattributed (the frames open at the zeroing)"] = total - sum(libraries.values())
    for name, cost in libraries.most_common():
        print(f"| {name} | {cost / 1e3:,.1f}k |")
    print(f"| total | {total / 1e3:,.1f}k |")
    if args.top:
        print("\n| C function | library | per step |\n|---|---|---|")
        ranked = sorted(per_step.items(), key=lambda kv: -kv[1])[: args.top]
        for (function, obj), cost in ranked:
            name = function.split(":", 1)[-1][:70]
            print(f"| `{name}` | {group(obj)} | {cost / 1e3:,.2f}k |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
