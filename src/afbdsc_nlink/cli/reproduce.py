"""``afbdsc-nlink reproduce``: regenerate the paper's Figs. 4, 5 and 6 with a report."""

from __future__ import annotations

import argparse
import logging
from typing import Any

from .figure_options import add_figure_options, dpi_of
from .logs import CLI_LOGGER
from .run_folder import add_out_options, open_run_folder

__all__ = ["add_parser", "run"]

_log = logging.getLogger(CLI_LOGGER)

#: The preset's horizon [s] and plant models (``paper.PAPER_HORIZON``, ``paper.MODELS``; a
#: test checks they agree), here so that building the parser imports nothing heavy.
PAPER_HORIZON = 20.0
MODELS = ("printed", "physical")

#: The animation ``reproduce`` writes into its folder.
HTML_NAME = "fig4_two_link.html"


def add_parser(sub: Any) -> None:
    """Register ``reproduce`` on the sub-parsers."""
    p = sub.add_parser(
        "reproduce",
        help="regenerate the paper's Figs. 4, 5 and 6 with metrics and an honest report",
        description=(
            "Run the paper preset (docs/protocol.md) on both plant models (printed, physical) for "
            "every case (fig4 AFBDSC, fig5 BAFC, fig6a 40 % model error, fig6b 40 % and "
            "k1 = 200, the printed adaptation sign of E1), a smooth boundary-layer variant and "
            "two reruns nudged by 1e-12 rad that measure the sensitivity to rounding; "
            "write the figures fig4, fig5, fig6a, fig6b, tracking_error (--format: png), "
            "smooth_variant, metrics.json, smooth_variant.json, sensitivity.json, report.md, "
            "runs/<model>/<case>.npz and fig4_two_link.html (if the viewer is installed) to --out. "
            "The folder is written aside and then replaces --out as a whole: an interrupted or "
            "failed run leaves the previous outputs as they were."
        ),
    )
    add_out_options(p, "reproduce")
    p.add_argument(
        "--horizon", type=float, default=PAPER_HORIZON,
        help=f"simulated time of every run [s] (default {PAPER_HORIZON:g})",
    )  # fmt: skip
    p.add_argument(
        "--models", default=",".join(MODELS),
        help=f"comma-separated plant models (default {','.join(MODELS)})",
    )  # fmt: skip
    p.add_argument(
        "--workers", type=int, default=None,
        help="worker processes for the runs (default 2, or 1 on one core)",
    )  # fmt: skip
    p.add_argument(
        "--no-smooth", action="store_true", help="skip the boundary-layer (tanh) variant"
    )
    p.add_argument(
        "--no-sensitivity", action="store_true",
        help="skip the reruns with q1(0) = 1e-12 rad that measure sensitivity to rounding",
    )  # fmt: skip
    p.add_argument(
        "--no-html", action="store_true", help="do not write the fig4_two_link.html animation"
    )
    add_figure_options(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``reproduce``; returns the exit status."""
    dpi_of(args)  # refused before anything is written; the library checks the rest
    folder = open_run_folder(args)

    from ..paper import reproduce

    models = [m.strip() for m in args.models.split(",") if m.strip()]
    with folder as out:
        report = reproduce(
            out, horizon=args.horizon, models=models, progress=not args.quiet,
            workers=args.workers, smooth=not args.no_smooth, sensitivity=not args.no_sensitivity,
            html=not args.no_html, figure_format=args.figure_format, dpi=dpi_of(args),
        )  # fmt: skip
        if report.html is None:  # a viewer that failed half-way may have left part of a page
            (out / HTML_NAME).unlink(missing_ok=True)
    # The report's words: a claim "holds" or "does not hold"; the printed sign of eq. 26 (E1)
    # is "clearly worse" or "not clearly worse" than the corrected one.
    words = {"claim": ("does not hold", "holds"), "E1": ("not clearly worse", "clearly worse")}
    print(f"{'claim':<8}" + "".join(f"{m:>20}" for m in report.models))
    for claim in ("C1", "C2", "C3", "C4", "E1"):
        word = words.get(claim, words["claim"])
        cells = [word[bool(report.verdict(claim, m).holds)] for m in report.models]
        print(f"{claim:<8}" + "".join(f"{c:>20}" for c in cells))
    for note in report.notes:
        _log.info("note: %s", note)
    _log.info("wrote %s/ (report.md, metrics.json, fig4/5/6a/6b.png, ...) in %.1f s",
              folder.out, report.run_time_s)  # fmt: skip
    return 0
