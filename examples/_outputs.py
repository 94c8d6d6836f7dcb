"""Where the examples write: ``afbdsc-out/examples/NAME/`` (or ``--out DIR``), never the docs.

The figures that ``README.md`` and ``docs/`` show are tracked in ``docs/figures/``; an example
that draws one writes it there only when asked, with ``--refresh-docs`` (its tables and data
still go to ``--out``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

#: The tracked figures of the README and docs/.
DOCS_FIGURES = Path(__file__).resolve().parents[1] / "docs" / "figures"


def example_parser(name: str, description: str, refresh_docs: bool = False):
    """The example's parser with ``--out`` (default ``afbdsc-out/examples/<name>``).

    With ``refresh_docs`` the example draws figures the docs show, and ``--refresh-docs``
    writes those into ``docs/figures/`` instead of ``--out``.
    """
    parser = argparse.ArgumentParser(description=description)
    default = Path("afbdsc-out") / "examples" / name
    parser.add_argument(
        "--out", type=Path, default=default,
        help=f"output folder, created if missing (default {default})",
    )  # fmt: skip
    if refresh_docs:
        parser.add_argument(
            "--refresh-docs", action="store_true",
            help=f"write the figures the docs show into {DOCS_FIGURES} (tracked in git) instead "
            "of --out; the data still go to --out (default: off)",
        )  # fmt: skip
    return parser


def figures_dir(args: argparse.Namespace) -> Path:
    """Where this run's figures go: ``docs/figures/`` with ``--refresh-docs``, else ``--out``."""
    folder = DOCS_FIGURES if getattr(args, "refresh_docs", False) else args.out
    folder.mkdir(parents=True, exist_ok=True)
    return folder
