"""``afbdsc-nlink robots``: the robot names that load, with n and the chain they need."""

from __future__ import annotations

import argparse
from typing import Any

__all__ = ["add_parser", "run"]


def add_parser(sub: Any) -> None:
    """Register ``robots`` on the sub-parsers."""
    p = sub.add_parser(
        "robots",
        help="list the robot names that load, with their number of joints",
        description=(
            "List the robots that load by name (afbdsc_nlink.list_robots()): the built-in "
            "Table 1 arm and example-robot-data's arms, n, and the chain (root_link, tip_link) "
            "that a floating-base robot or a tree of several arms needs; pass it to track as "
            "--chain ROOT,TIP."
        ),
    )
    p.add_argument(
        "--check",
        action="store_true",
        help="load every robot listed and check its n (about a second)",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Print the catalog; with ``--check`` load each entry first. Returns the exit status."""
    from ..model import list_robots

    rows = []
    failed = []
    for info in list_robots():
        if args.check:
            robot = info.load()
            if robot.n != info.n:
                failed.append(f"{info.name}: n = {robot.n}, listed {info.n}")
        chain = f"--chain {info.chain[0]},{info.chain[1]}" if info.chain is not None else ""
        extra = f" ({info.continuous} continuous)" if info.continuous else ""
        rows.append((info.name, f"{info.n}{extra}", "yes" if info.needs_chain else "no", chain))
    widths = [max(len(r[i]) for r in [("robot", "n", "chain", ""), *rows]) for i in range(3)]
    print(f"{'robot':<{widths[0]}}  {'n':<{widths[1]}}  {'chain':<{widths[2]}}  track with")
    for name, n, needs, chain in rows:
        print(f"{name:<{widths[0]}}  {n:<{widths[1]}}  {needs:<{widths[2]}}  {chain}".rstrip())
    if failed:
        print("afbdsc-nlink robots: error: " + "; ".join(failed))
        return 1
    return 0
