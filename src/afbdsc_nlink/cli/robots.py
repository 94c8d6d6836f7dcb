"""``afbdsc-nlink robots``: the robot names that load, with n and the chain they need."""

from __future__ import annotations

import argparse
import logging
import sys
import time
from typing import Any

from .logs import CLI_LOGGER

__all__ = ["add_parser", "run"]


def add_parser(sub: Any) -> None:
    """Register ``robots`` on the sub-parsers."""
    p = sub.add_parser(
        "robots",
        help="list the robot names that load, with their number of joints",
        description=(
            "List the robots that load by name (afbdsc_nlink.list_robots()): the built-in "
            "Table 1 arm and example-robot-data's arms, n, and the chain (root_link, tip_link) "
            "that a floating-base robot or a tree of several arms needs; pass it to track, sweep "
            "or tune as --chain ROOT,TIP."
        ),
    )
    p.add_argument(
        "--check",
        action="store_true",
        help="load every robot listed as track would, and report each (a few seconds)",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Print the catalog; with ``--check`` load each entry and report it. Returns the exit status.

    ``--check`` adds a column: ``loads (n = N, T s)`` or what went wrong, loading each entry
    as ``track`` would (its chain and locked joints); any failure makes the status 1.
    """
    from ..model import list_robots

    rows = []
    for info in list_robots():
        chain = f"--chain {info.chain[0]},{info.chain[1]}" if info.chain is not None else ""
        extra = f" ({info.continuous} continuous)" if info.continuous else ""
        row = [info.name, f"{info.n}{extra}", "yes" if info.needs_chain else "no", chain]
        rows.append(row + [_checked(info)] if args.check else row)
    failed = sum(row[-1].startswith("FAILED") for row in rows) if args.check else 0
    header = ["robot", "n", "chain", "track with"] + (["check"] if args.check else [])
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header) - 1)]
    for row in [header, *rows]:
        cells = [f"{c:<{w}}" for c, w in zip(row, widths, strict=False)] + row[len(widths) :]
        print("  ".join(cells).rstrip())
    if failed:
        print(
            f"afbdsc-nlink robots: error: {failed} of {len(rows)} robots did not load",
            file=sys.stderr,
        )
        return 1
    if args.check:
        logging.getLogger(CLI_LOGGER).info("all %d robots load", len(rows))
    return 0


def _checked(info: Any) -> str:
    """``loads (n = N, T s)``, or ``FAILED: ...``: the entry loaded as ``track`` would."""
    from ..errors import AfbdscError

    started = time.perf_counter()
    try:
        robot = info.load()
    except (AfbdscError, OSError) as exc:
        return f"FAILED: {type(exc).__name__}: {str(exc).splitlines()[0]}"
    if robot.n != info.n:
        return f"FAILED: loads with n = {robot.n}, listed {info.n}"
    return f"loads (n = {robot.n}, {time.perf_counter() - started:.1f} s)"
