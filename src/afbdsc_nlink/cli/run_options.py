"""The run options: the timing of a run, its plant (engine, torque limit) and its uncertainty.

:func:`add_timing_options` registers ``--duration`` and a flag per ``Timing`` field (checked by
:func:`check_timing`); :func:`add_plant_options` ``--engine`` and
``--torque-limit urdf|none|T1,...,Tn`` (read by :func:`torque_limit_of`);
:func:`add_uncertainty_options` a flag per plant field of the uncertainty (read by
:func:`uncertainty_of`). The timing and uncertainty flags are made from :mod:`.fields`.
"""

from __future__ import annotations

import argparse
import difflib
import math
from typing import Any

from ..errors import InvalidInputError
from ..registry import ENGINE_ENTRIES, engine_names
from .fields import fields, flag_of_field, help_of

__all__ = [
    "add_plant_options",
    "add_timing_options",
    "add_uncertainty_options",
    "check_timing",
    "torque_limit_of",
    "uncertainty_of",
]

#: What the plant fields are, beyond their name and unit (said once, above the flags).
_PLANT_WORDS = (
    "the payload is a point mass at the flange (the --chain tip, else the last joint's frame), "
    "the disturbance the amplitude a of the paper's d = a sin(2t) on every joint, q0_error the "
    "initial error on every joint"
)


#: The words of a timing default that is another option (the field's default is None).
_TIMING_DEFAULTS = {"plant_dt": "--dt", "log_every": "1"}


def add_timing_options(
    parser: argparse.ArgumentParser, *, duration: float = 10.0, log_every: bool = False
) -> None:
    """``--duration`` and one flag per field of ``Timing`` (:mod:`.fields`).

    ``log_every``: register ``--log-every`` too (a run that saves its samples).
    """
    group = parser.add_argument_group("timing")
    group.add_argument(
        "--duration", type=float, default=duration, help=f"horizon [s] (default {duration:g})"
    )
    for entry in fields("timing"):
        name = entry["name"]
        if name == "log_every" and not log_every:
            continue
        kind = int if name == "log_every" else float
        default = 1 if name == "log_every" else entry["default"]  # None: keep every sample
        group.add_argument(flag_of_field(name), type=kind, default=default, metavar="X",
                           help=help_of(entry, _TIMING_DEFAULTS.get(name)))  # fmt: skip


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


def add_uncertainty_options(
    parser: argparse.ArgumentParser, *, ranges: bool, default: str = "none", note: str = ""
) -> None:
    """One flag per plant field of the uncertainty (:mod:`.fields`: ``--inertia-scale`` ...).

    ``ranges``: each takes ``LOW,HIGH`` (sampled uniformly per plant) or one value, as text
    read by :func:`uncertainty_of` (a study's); else one number (a run's). ``default``: the
    words of their default in ``--help``; ``note``: a sentence ending the group's description.
    """
    what = (
        "each LOW,HIGH is sampled uniformly per plant; one value fixes it"
        if ranges
        else "one value each"
    )
    group = parser.add_argument_group("uncertainty", f"{what}; {_PLANT_WORDS}{note}")
    for entry in fields("uncertainty"):
        group.add_argument(
            flag_of_field(entry["name"]),
            type=str if ranges else float,
            default=None,
            metavar="LOW,HIGH" if ranges else "X",
            help=help_of(entry, default),
        )


def uncertainty_of(args: argparse.Namespace) -> dict[str, Any]:
    """The plant fields given: ``{field: LOW,HIGH pair or value}`` (the ``Uncertainty``'s).

    The values are checked by ``Uncertainty``, whose errors name the field (and so the flag).
    """
    given: dict[str, Any] = {}
    for entry in fields("uncertainty"):
        name = entry["name"]
        text = getattr(args, name)
        if text is None:
            continue
        if not isinstance(text, str):
            given[name] = text
            continue
        try:
            values = [float(s) for s in text.split(",") if s.strip()]
        except ValueError:
            values = []
        if len(values) not in (1, 2) or not all(math.isfinite(v) for v in values):
            raise InvalidInputError(
                f"{flag_of_field(name)} takes LOW,HIGH or one value, got {text!r}"
            )
        given[name] = values[0] if len(values) == 1 else (values[0], values[1])
    return given


def check_timing(args: argparse.Namespace) -> None:
    """Refuse a ``--duration``, ``--dt``, ``--plant-dt`` or ``--t-settle`` no run can use.

    Checked by the library's own rules (:class:`~afbdsc_nlink.sim.timing.Timing`, the
    scenario's duration), whose errors name the field; the command names its flag from it.
    """
    from .._validate import number
    from ..sim.timing import Timing

    number("duration", args.duration, minimum=0.0, unit="s")
    every = getattr(args, "log_every", None)
    Timing(dt=args.dt, plant_dt=args.plant_dt, t_settle=args.t_settle, log_every=every)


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
