"""A study's options and scenario, shared by ``sweep`` and ``tune``."""

from __future__ import annotations

import argparse
from typing import Any

from .run_options import signals_of, torque_limit_of

__all__ = ["add_study_options", "study_scenario"]


def add_study_options(
    parser: argparse.ArgumentParser, *, runs: int, plants: str, seed: str
) -> None:
    """``--runs`` (``plants``), ``--seed``, ``--scheduler`` and ``--workers``: a study's own."""
    parser.add_argument("--runs", type=int, default=runs, help=f"{plants} (default {runs})")
    parser.add_argument("--seed", type=int, default=0, help=f"{seed} (default 0)")
    parser.add_argument(
        "--scheduler", default=None, metavar="ADDRESS",
        help="a Dask scheduler (tcp://HOST:8786): the batches run as tasks on its workers "
        "(default: none, local worker processes)",
    )  # fmt: skip
    parser.add_argument(
        "--workers", type=int, default=None, help="local worker processes (default: one per core)"
    )


def study_scenario(
    args: argparse.Namespace, robot: Any, uncertainty: Any, controllers: Any, **more: Any
) -> Any:
    """The ``Scenario`` of a study's options, shared by ``sweep`` and ``tune``.

    ``--duration``, the timing and the torque limit, on ``robot``'s default reference, with
    ``uncertainty`` and ``controllers`` (a name or names); ``more``: the command's own fields.
    """
    from ..scenario import scenario_of

    return scenario_of(
        robot, None, args.duration, uncertainty=uncertainty, controllers=controllers,
        torque_limit=torque_limit_of(args.torque_limit), dt=args.dt, plant_dt=args.plant_dt,
        t_settle=args.t_settle, **signals_of(args), **more,
    )  # fmt: skip
