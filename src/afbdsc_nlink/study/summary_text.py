"""A study's summary as Markdown text: what ``afbdsc-nlink sweep`` prints and writes."""

from __future__ import annotations

import math
from typing import Any

__all__ = ["summary_markdown"]


def _percent(value: float) -> str:
    return "n/a" if math.isnan(value) else f"{100 * value:.1f} %"


def summary_markdown(study: Any, tolerance: float = 1e-2, summary: Any = None) -> str:
    """The study's summary as a Markdown report: what was run, then a row per controller.

    The median, 95th percentile and worst of the worst joint's max |e| after ``t_settle``
    [rad] (a diverged run counts as an infinite error), the share within ``tolerance`` [rad],
    the share of runs over the URDF's effort limits and the diverged count. ``summary``:
    ``study.summary(tolerance)`` if already computed (default: computed here).
    """
    summary = study.summary(tolerance) if summary is None else summary
    info = study.info
    limit = info.get("torque_limit")
    saturation = ("a sweep without a torque limit does not saturate" if limit is None else
                  "this sweep saturates each joint's torque at "
                  f"{', '.join(f'{v:g}' for v in limit)} N·m")  # fmt: skip
    head = (
        f"# Sweep: {info['robot']}, {info['runs']} plants, {info['duration']:g} s, "
        f"seed {info['seed']}\n\n"
        f"Uncertainty: {', '.join(f'{k} = {v}' for k, v in info['uncertainty'].items())}.\n\n"
        f"max |e| after {study.t_settle:g} s of the worst joint [rad]; a diverged run counts "
        f"as an infinite error; over effort: the runs that asked a joint more than its URDF "
        f"effort limit ({saturation}).\n\n"
        f"| controller | median | p95 | worst | within {tolerance:g} rad | over effort | "
        "diverged |\n|---|---|---|---|---|---|---|\n"
    )
    lines = [
        f"| {c} | {r['median']:.3g} | {r['p95']:.3g} | {r['worst']:.3g} | "
        f"{100 * r['within_tolerance']:.1f} % | {_percent(r['over_effort'])} | "
        f"{int(r['diverged'])} |"
        for c, r in summary.iterrows()
    ]
    return head + "\n".join(lines) + "\n"
