"""The run options: the timing of a run, its plant, its uncertainty and its signals.

:func:`add_timing_options` registers ``--duration`` and a flag per ``Timing`` field;
:func:`add_plant_options` ``--engine`` and ``--torque-limit urdf|none|T1,...,Tn`` (read by
:func:`torque_limit_of`); :func:`add_uncertainty_options` a flag per plant field of the
uncertainty (read by :func:`uncertainty_of`); :func:`add_signal_options` a flag per field of
``Sensing`` and ``Actuation`` and their presets (read by :func:`signals_of`). Every field's flag
is generated from its metadata (:mod:`.fields`); the library checks the values, its errors name
the field and so the flag.
"""

from __future__ import annotations

import argparse
import difflib
import math
from typing import Any

from ..errors import InvalidInputError
from ..registry import ENGINE_ENTRIES, engine_names
from .fields import add_field_flags, fields, flag_of_field

__all__ = [
    "add_plant_options",
    "add_signal_options",
    "add_timing_options",
    "add_uncertainty_options",
    "signals_of",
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

#: The presets of ``--sensing`` and ``--actuation``: the classmethods of ``Sensing``/``Actuation``.
_PRESETS = {"sensing": ("franka",), "actuation": ("franka", "ur")}


def add_timing_options(
    parser: argparse.ArgumentParser, *, duration: float = 10.0, log_every: bool = False
) -> None:
    """``--duration`` and one flag per field of ``Timing`` (``log_every``: ``--log-every`` too)."""
    group = parser.add_argument_group("timing")
    group.add_argument(
        "--duration", type=float, default=duration, help=f"horizon [s] (default {duration:g})"
    )
    entries = [{**e, "default": 1} if e["name"] == "log_every" else e for e in fields("timing")
               if log_every or e["name"] != "log_every"]  # fmt: skip
    add_field_flags(group, [{**e, "given": e["default"], "words": _TIMING_DEFAULTS.get(e["name"])}
                            for e in entries])  # fmt: skip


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
        group.add_argument("--engine", choices=engine_names(), default=default,
                           help=f"the plant's physics engine: {described}")  # fmt: skip
    shown = "no limit" if torque_limit is None else torque_limit
    group.add_argument(
        "--torque-limit",
        default=torque_limit,
        metavar="urdf|none|T1,...,Tn",
        help="saturate the torque at the URDF's effort limits (urdf), at these values, one per "
        f"joint [N·m, N for a prismatic joint], or not (none) (default: {shown})",
    )


def add_uncertainty_options(
    parser: argparse.ArgumentParser, *, ranges: bool, default: str = "none", note: str = ""
) -> None:
    """One flag per plant field of the uncertainty (``--inertia-scale`` ...).

    ``ranges``: each takes ``LOW,HIGH`` (sampled uniformly per plant) or one value, as text read
    by :func:`uncertainty_of` (a study's); else one number (a run's). ``default``: the words of
    their default in ``--help``; ``note``: a sentence ending the group's description.
    """
    what = "each LOW,HIGH is sampled uniformly per plant; one value fixes it" if ranges else (
        "one value each")  # fmt: skip
    group = parser.add_argument_group("uncertainty", f"{what}; {_PLANT_WORDS}{note}")
    add_field_flags(group, [{**e, "words": default} for e in fields("uncertainty")], ranges=ranges)


def uncertainty_of(args: argparse.Namespace) -> dict[str, Any]:
    """The plant fields given: ``{field: LOW,HIGH pair or value}`` (the ``Uncertainty``'s).

    The values are checked by ``Uncertainty``, whose errors name the field (and so the flag).
    """
    given: dict[str, Any] = {}
    for name in (e["name"] for e in fields("uncertainty")):
        text = getattr(args, name)
        if text is None or not isinstance(text, str):
            given.update({} if text is None else {name: text})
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


def _signal_flag(group: str, name: str) -> str:
    """A signal field's flag: ``--q-noise``; ``--sensing-delay`` where both groups have it."""
    other = "actuation" if group == "sensing" else "sensing"
    shared = name in {e["name"] for e in fields(other)}
    return flag_of_field(f"{group}_{name}" if shared else name)


def add_signal_options(parser: argparse.ArgumentParser) -> None:
    """``--sensing PRESET``, ``--actuation PRESET`` and a flag per field of each."""
    for group, what in (("sensing", "what the controller measures"),
                        ("actuation", "what the actuators make of the command")):  # fmt: skip
        options = parser.add_argument_group(
            group, f"{what} (not in the paper; docs/realism.md); default: perfect"
        )
        presets = _PRESETS[group]
        options.add_argument(f"--{group}", choices=presets, default=None,
                             help=f"start from the {' or '.join(presets)} preset; the flags "
                             "below change its fields (default: none, perfect)")  # fmt: skip
        add_field_flags(options, [{**e, "flag": _signal_flag(group, e["name"]),
                                   "words": f"{e['default']:g}, or the preset's"}
                                  for e in fields(group)])  # fmt: skip


def signals_of(args: argparse.Namespace) -> dict[str, Any]:
    """``{"sensing": Sensing, "actuation": Actuation}`` of the flags given (the scenario's kwargs).

    A group without a flag given is left out (the run's perfect signals). Each is checked by its
    dataclass, whose error's ``.field`` (``"sensing.delay"``) names the flag.
    """
    from ..sim.actuation import Actuation
    from ..sim.sensing import Sensing

    out: dict[str, Any] = {}
    for group, cls in (("sensing", Sensing), ("actuation", Actuation)):
        given: dict[str, Any] = {}
        for name in (e["name"] for e in fields(group)):
            value = getattr(args, _signal_flag(group, name)[2:].replace("-", "_"), None)
            given.update({} if value is None else {name: value})
        preset = getattr(args, group, None)
        if given or preset:
            try:
                out[group] = getattr(cls, preset)(**given) if preset else cls(**given)
            except InvalidInputError as exc:
                exc.field = f"{group}.{exc.field}" if exc.field else None
                raise
    return out


def torque_limit_of(text: str | None) -> str | list[float] | None:
    """``--torque-limit``: None (``none``), ``"urdf"`` or the values [N·m] (counted by the run).

    Raises
    ------
    InvalidInputError
        For text that is neither ``urdf``, ``none`` nor comma-separated numbers (with the
        closest word, for a mistyped one).
    """
    if text is None or text.strip() in ("none", "urdf"):
        return None if text is None or text.strip() == "none" else "urdf"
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
