"""The run options: the timing of a run and its plant (engine, torque limit).

:func:`add_timing_options` registers ``--duration``, ``--dt``, ``--plant-dt`` and
``--t-settle`` (checked by :func:`check_timing`); :func:`add_plant_options` ``--engine`` and
``--torque-limit urdf|none|T1,...,Tn`` (read by :func:`torque_limit_of`).
"""

from __future__ import annotations

import argparse
import difflib

from ..errors import InvalidInputError
from ..registry import ENGINE_ENTRIES, engine_names

__all__ = ["add_plant_options", "add_timing_options", "check_timing", "torque_limit_of"]


def add_timing_options(parser: argparse.ArgumentParser, *, duration: float = 10.0) -> None:
    """``--duration``, ``--dt``, ``--plant-dt``, ``--t-settle``."""
    group = parser.add_argument_group("timing")
    group.add_argument(
        "--duration", type=float, default=duration, help=f"horizon [s] (default {duration:g})"
    )
    group.add_argument("--dt", type=float, default=1e-3, help="control period [s] (default 1e-3)")
    group.add_argument(
        "--plant-dt",
        type=float,
        default=None,
        metavar="DT",
        help="the plant's integration step [s], --dt divided by a whole number (default: --dt)",
    )
    group.add_argument(
        "--t-settle",
        type=float,
        default=1.0,
        metavar="T",
        help="start of the metrics window [s]: the errors are measured over t >= T (default 1)",
    )


def add_plant_options(
    parser: argparse.ArgumentParser, *, torque_limit: str | None = None, engine: bool = True
) -> None:
    """``--engine`` (the registry's engines) and ``--torque-limit urdf|none|T1,...,Tn``.

    ``torque_limit``: the default (None: no limit); ``engine``: register ``--engine``.
    """
    group = parser.add_argument_group("plant")
    if engine:
        default = engine_names()[0]
        described = "; ".join(
            f"{e.name}{' (default)' if e.name == default else ''}: {e.summary}"
            + (f', needs pip install "afbdsc-nlink[{e.extra}]"' if e.extra else "")
            for e in ENGINE_ENTRIES.values()
        )
        group.add_argument(
            "--engine",
            choices=engine_names(),
            default=default,
            help=f"the plant's physics engine: {described}",
        )
    shown = "no limit" if torque_limit is None else torque_limit
    group.add_argument(
        "--torque-limit",
        default=torque_limit,
        metavar="urdf|none|T1,...,Tn",
        help="saturate the torque at the URDF's effort limits (urdf), at these values, one per "
        "joint [N·m, N for a prismatic joint], or not (none) "
        f"(default: {shown})",
    )


def check_timing(args: argparse.Namespace) -> None:
    """Refuse a ``--duration``, ``--dt``, ``--plant-dt`` or ``--t-settle`` no run can use.

    Checked by the library's own rules (:class:`~afbdsc_nlink.sim.timing.Timing`, the
    scenario's duration), whose errors name the field; the command names its flag from it.
    """
    from .._validate import number
    from ..sim.timing import Timing

    number("duration", args.duration, minimum=0.0, unit="s")
    Timing(dt=args.dt, plant_dt=args.plant_dt, t_settle=args.t_settle)


def torque_limit_of(text: str | None) -> str | list[float] | None:
    """``--torque-limit``: None (``none``), ``"urdf"`` or the values [N·m].

    The count of the values is the run's check (one per joint).

    Raises
    ------
    InvalidInputError
        For text that is neither ``urdf``, ``none`` nor comma-separated numbers (with the
        closest word, for a mistyped one).
    """
    if text is None or text.strip() == "none":
        return None
    if text.strip() == "urdf":
        return "urdf"
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        values = []
    if not values:
        close = difflib.get_close_matches(text.strip(), ["urdf", "none"], n=1, cutoff=0.5)
        hint = f"; did you mean {close[0]}?" if close else ""
        raise InvalidInputError(
            f"--torque-limit takes urdf, none or n comma-separated values [N·m], got {text!r}{hint}"
        )
    return values
