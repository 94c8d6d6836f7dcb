"""The figure options every command that writes figures shares: ``--format`` and ``--dpi``.

:func:`add_figure_options` registers them; :func:`figure_file` names a figure of the run
(``tracking_afbdsc`` → ``tracking_afbdsc.pdf``) and :func:`dpi_of` reads the resolution.
The format is the file's suffix, which :func:`~afbdsc_nlink.views.save.save_figure` reads.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from ..errors import InvalidInputError

__all__ = ["FORMATS", "add_figure_options", "dpi_of", "figure_file"]

#: The figure formats the command line writes (matplotlib's vector and raster ones).
FORMATS = ("png", "pdf", "svg")
#: The default resolution [dots per inch]: the view layer's own.
DEFAULT_DPI = 150.0


def add_figure_options(parser: argparse.ArgumentParser) -> None:
    """``--format png|pdf|svg`` and ``--dpi``."""
    group = parser.add_argument_group("figures")
    group.add_argument(
        "--format",
        choices=FORMATS,
        default="png",
        dest="figure_format",
        help="the figures' file format (default png)",
    )
    group.add_argument(
        "--dpi",
        type=float,
        default=DEFAULT_DPI,
        help=f"the figures' resolution [dots per inch] (default {DEFAULT_DPI:g})",
    )


def dpi_of(args: argparse.Namespace) -> float:
    """``--dpi``, checked: a finite number of dots per inch in [10, 2400]."""
    dpi = float(args.dpi)
    if not (math.isfinite(dpi) and 10.0 <= dpi <= 2400.0):
        raise InvalidInputError(f"--dpi {args.dpi!r}: expected dots per inch in [10, 2400]")
    return dpi


def figure_file(out: Path, stem: str, args: argparse.Namespace) -> Path:
    """``out / stem.<--format>``."""
    return out / f"{stem}.{args.figure_format}"
