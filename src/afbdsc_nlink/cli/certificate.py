"""``track --certify``: Theorem 1 checked along each run whose proof it is (``docs/method.md``)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ..registry import controller_entry
from .figure_options import figure_file

__all__ = ["certify_runs"]


def certify_runs(
    args: argparse.Namespace,
    names: list[str],
    results: dict[str, Any],
    robot: Any,
    out: Path,
    reference: Any,
) -> dict[str, str]:
    """Certify each run whose proof is Theorem 1; write its figure ``certificate_<name>``.

    ``reference``: the runs' ``q_d`` (the sine, or the task path's IK of ``--path``).
    """
    from ..theorem import certify
    from ..views.save import save_figure

    reports: dict[str, str] = {}
    for name in (n for n in names if controller_entry(n).proven):
        result = results.get(name)
        if result is None:
            reports[name] = f"Theorem 1: {name} is not certified: its run diverged."
            continue
        cert = certify(result, reference=reference)
        save_figure(cert.plot(), figure_file(out, f"certificate_{name}", args), dpi=args.dpi)
        reports[name] = cert.report()
    return reports
