"""The controller options: which controllers run, and the gains of those that take them.

:func:`add_controller_options` registers ``--controllers NAME,...|all``;
:func:`add_gain_options` the AFBDSC gains of :data:`GAIN_FLAGS`, ``--gains FILE``,
``--structure``, ``--robust`` and ``--anti-windup``. The readers: :func:`controllers_of` (the
names, checked against the registry) and :func:`gains_of` (``AfbdscGains`` and
``AfbdscSettings``). Building the options imports only :mod:`afbdsc_nlink.registry`.
"""

from __future__ import annotations

import argparse
import dataclasses
import logging
from typing import Any

from ..errors import InvalidInputError
from ..registry import CONTROLLER_ENTRIES, controller_entry
from .logs import CLI_LOGGER

__all__ = [
    "GAIN_FLAGS",
    "add_controller_options",
    "add_gain_options",
    "controllers_of",
    "gains_of",
    "tuned_under_limit",
]

_log = logging.getLogger(CLI_LOGGER)

#: The gain options: flag -> (fields set, the paper's default, help with the unit). The defaults
#: are those of ``control.AfbdscGains``/``AfbdscSettings`` (a test checks they agree), here
#: so that building the parser imports nothing heavy.
GAIN_FLAGS: dict[str, tuple[tuple[str, ...], float, str]] = {
    "--k1": (("k1",), 100.0, "virtual-control gain k1 of eq. 20 [1/s], > 0"),
    "--k2": (("k2",), 25.0, "surface gain k2 of eq. 25 [1/s], > 0"),
    "--tau-f": (("tau_f",), 0.04, "DSC filter time constant of eq. 21 [s], >= --dt"),
    "--gamma": (
        ("gamma1", "gamma2"),
        0.01,
        "adaptation gains gamma1 = gamma2 of eq. 26 (the law uses their inverse; no unit "
        "of their own), > 0",
    ),
    "--d0": (("d0",), 1.0, "disturbance bound d0 of eq. 6 [rad/s²], >= 0"),
    "--sigma": (
        ("sigma1", "sigma2"),
        2.0,
        "approximation-error bounds sigma1 = sigma2 of eq. 14 [rad/s²], >= 0",
    ),
    "--epsilon": (
        ("epsilon",),
        0.01,
        "boundary-layer width of --robust tanh or sat [rad/s], > 0; unused with sign (the "
        "paper's sgn(s), which has none)",
    ),
}

#: ``--structure`` and ``--robust``: (choices, default); the defaults of ``AfbdscSettings``.
_STRUCTURES = (("auto", "coupled", "per_joint"), "auto")
_ROBUST = (("sign", "tanh", "sat"), "sign")
#: ``--anti-windup``: none (the paper's law), each scheme, or the recommended one.
_ANTI_WINDUP = ("none", "conditional", "augmented", "projection", "bypass", "recommended")


def _takers() -> list[str]:
    """The controllers that take gains and settings (``["afbdsc", "bafc"]``)."""
    return [e.name for e in CONTROLLER_ENTRIES.values() if e.takes_gains]


def _and(names: list[str]) -> str:
    return " and ".join([", ".join(names[:-1]), names[-1]] if len(names) > 1 else names)


def _dest(flag: str) -> str:
    return flag[2:].replace("-", "_")


# --- the options ----------------------------------------------------------------------------


def add_controller_options(
    parser: argparse.ArgumentParser,
    *,
    default: str,
    batched_only: bool = False,
    one: bool = False,
) -> None:
    """``--controllers NAME,...|all``, with ``--controller`` kept as a hidden alias.

    ``batched_only``: the controllers that have a batched form (a sweep's; ``all`` means
    those). ``one``: a single controller among those that take gains (a tune's).
    The names land in ``args.controllers``.
    """
    if one:
        entries = [e for e in CONTROLLER_ENTRIES.values() if e.takes_gains]
    else:
        entries = [e for e in CONTROLLER_ENTRIES.values() if e.batched or not batched_only]
    group = parser.add_argument_group(
        "controllers",
        "; ".join(f"{e.name}: {e.summary}" for e in entries),
    )
    names = ", ".join(e.name for e in entries)
    if one:
        what, metavar = f"the controller tuned, one of {names}", "NAME"
    else:
        what = f"one of {names}, comma-separated for a comparison, or 'all'"
        metavar = "NAME,..."
    group.add_argument(
        "--controllers",
        dest="controllers",
        default=default,
        metavar=metavar,
        help=f"{what} (default {default})",
    )
    # The name of earlier versions, for the commands and scripts written with it.
    group.add_argument(
        "--controller", dest="controllers", default=argparse.SUPPRESS, help=argparse.SUPPRESS
    )


def add_gain_options(parser: argparse.ArgumentParser) -> None:
    """The AFBDSC's gains (:data:`GAIN_FLAGS`), ``--structure`` and ``--robust``."""
    takers = _and(_takers())
    group = parser.add_argument_group(
        f"{'/'.join(n.upper() for n in _takers())} gains",
        f"the gains and settings of the {takers} runs (the other controllers ignore them); "
        "each defaults to the paper's value. The paper's Fig. 6(b) is --k1 200 with the "
        "others at their defaults (and 40 % model error, --model-error 0.4)",
    )
    group.add_argument(
        "--gains",
        default=None,
        metavar="FILE",
        help="a gains file (the gains.json that afbdsc-nlink tune writes): its gains and "
        "settings go to the run's controllers that take gains, as the flags do (the file's "
        "controller must be one of the run's); a gain flag given beside it overrides the "
        "file's value, and so do --structure and --robust when given a value other than "
        "their default (default: none, the paper's gains)",
    )
    for flag, (_, default, what) in GAIN_FLAGS.items():
        source = "the library's " if flag == "--epsilon" else "the paper's "
        group.add_argument(
            flag,
            type=float,
            default=None,
            metavar="X",
            help=f"{what} (default: {source}{default:g})",
        )
    group.add_argument(
        "--structure",
        choices=_STRUCTURES[0],
        default=_STRUCTURES[1],
        help="fuzzy networks: coupled (the paper's, 5^(2n) rules), per_joint (25 rules per joint) "
        "or auto (coupled for n <= 2, per_joint beyond; default)",
    )
    group.add_argument(
        "--robust",
        choices=_ROBUST[0],
        default=_ROBUST[1],
        help="robust term of eq. 25: sign (the paper's sgn(s); chatters at the sampling rate) or "
        "a boundary layer tanh(s/epsilon) / sat(s/epsilon) (default sign)",
    )
    group.add_argument(
        "--anti-windup",
        choices=_ANTI_WINDUP,
        default=None,
        help="what the adaptive law does while the torque saturates (needs --torque-limit; "
        "not in the paper): none (the paper's law), conditional, augmented, projection, "
        "bypass, or recommended (bypass; docs/design.md compares them) (default: the gains "
        "file's, else none)",
    )


# --- the readers ----------------------------------------------------------------------------


def controllers_of(
    text: str, *, flag: str = "--controllers", batched_only: bool = False
) -> list[str]:
    """The controller names of ``--controllers``.

    ``all`` is every controller of the registry, or with ``batched_only`` every one that
    has a batched form.

    Raises
    ------
    InvalidInputError
        For an unknown name (with the choices and the closest), none at all, or (with
        ``batched_only``) a controller without a batched form.
    """
    entries = [e for e in CONTROLLER_ENTRIES.values() if e.batched or not batched_only]
    if text.strip() == "all":
        return [e.name for e in entries]
    names = [c.strip() for c in text.split(",") if c.strip()]
    if not names:
        raise InvalidInputError(
            f"{flag} {text!r} names no controller; choose from {[e.name for e in entries]} or all"
        )
    for name in names:
        entry = controller_entry(name)  # an unknown name: the choices and the closest
        if batched_only and not entry.batched:
            raise InvalidInputError(
                f"{flag}: {name} has no batched form, so it cannot run in a sweep; choose "
                f"from {[e.name for e in entries]}"
            )
    return names


def gains_of(args: argparse.Namespace, names: list[str], program: str) -> tuple[Any, Any]:
    """``(AfbdscGains or None, AfbdscSettings or None)`` of the gain options given.

    ``None``: the defaults (no gain given; ``--structure``, ``--robust`` and ``--epsilon`` at
    theirs). Each value is checked by ``AfbdscGains``/``AfbdscSettings``; a refused one is
    reported with the option's name. Gains given to a run of ``names`` where no controller
    takes them are noted on stderr (and returned: the caller drops them).
    """
    from ..control import AfbdscGains, AfbdscSettings

    base_gains, base_settings = _gains_file(args, names, program)
    changes: dict[str, float] = {}
    epsilon: float | None = None
    for flag, (fields, _, _) in GAIN_FLAGS.items():
        value = getattr(args, _dest(flag))
        if value is None:
            continue
        try:
            if fields == ("epsilon",):
                AfbdscSettings(epsilon=value)
                epsilon = value
            else:
                AfbdscGains(**dict.fromkeys(fields, value))
                changes.update(dict.fromkeys(fields, value))
        except InvalidInputError as exc:
            raise InvalidInputError(f"{flag} {value:g} is refused: {exc}") from exc
        if flag == "--tau-f" and value < args.dt:
            raise InvalidInputError(
                f"--tau-f {value:g} s is shorter than the control period --dt {args.dt:g} s; "
                "the forward-Euler DSC filter needs tau_f >= dt"
            )
    given = [flag for flag in GAIN_FLAGS if getattr(args, _dest(flag)) is not None]
    takers = _takers()
    if given and not set(names) & set(takers):
        _log.info(
            "afbdsc-nlink %s: note: %s only apply to the %s controllers, which this run does "
            "not include",
            program,
            ", ".join(given),
            _and(takers),
        )
    if epsilon is not None and args.robust == "sign":
        _log.info(
            "afbdsc-nlink %s: note: --epsilon is unused with --robust sign (the paper's "
            "sgn(s)); it sets the boundary layer of --robust tanh or sat",
            program,
        )
    settings = base_settings
    if args.structure != _STRUCTURES[1] or args.robust != _ROBUST[1] or epsilon is not None:
        settings = settings or AfbdscSettings()
        if args.structure != _STRUCTURES[1] or base_settings is None:
            settings = dataclasses.replace(settings, structure=args.structure)
        if args.robust != _ROBUST[1] or base_settings is None:
            settings = dataclasses.replace(settings, robust=args.robust)
        if epsilon is not None:
            settings = dataclasses.replace(settings, epsilon=epsilon)
    scheme = getattr(args, "anti_windup", None)
    if scheme is not None:
        if getattr(args, "torque_limit", None) is None and scheme != "none":
            raise InvalidInputError(
                f"--anti-windup {scheme} acts on the actuators' limits: give --torque-limit "
                "urdf (or values)"
            )
        chosen: Any = {"none": None, "recommended": True}.get(scheme, scheme)
        settings = dataclasses.replace(settings or AfbdscSettings(), anti_windup=chosen)
    if base_gains is not None:
        return base_gains.replace(**changes), settings
    return (AfbdscGains(**changes) if changes else None), settings


def tuned_under_limit(args: argparse.Namespace, program: str) -> None:
    """Without ``--torque-limit``, a ``--gains FILE`` run takes the torque limit of the tune.

    Sets ``args.torque_limit`` to the file's ``tuned_under.torque_limit`` in the flag's own
    spelling (``urdf``, ``none``, ``T1,...,Tn``); a file without one changes nothing.
    """
    if getattr(args, "gains", None) is None or args.torque_limit is not None:
        return
    from ..tuning.gains_file import read_tuned_under

    try:
        under = read_tuned_under(args.gains)
    except InvalidInputError as exc:
        raise InvalidInputError(f"--gains: {exc}") from exc
    if under is None or "torque_limit" not in under:
        return
    limit = under["torque_limit"]
    text = "none" if limit is None else limit if limit == "urdf" else ",".join(map(str, limit))
    args.torque_limit = text
    _log.info("afbdsc-nlink %s: --torque-limit %s (what --gains %s was tuned under)", program,
              text, args.gains)  # fmt: skip


def _gains_file(args: argparse.Namespace, names: list[str], program: str) -> tuple[Any, Any]:
    """``(AfbdscGains, AfbdscSettings)`` of ``--gains FILE``, or ``(None, None)`` without it.

    Raises
    ------
    InvalidInputError
        For a file that is not a gains file, has an unknown field, or is for a controller
        that this run does not include.
    """
    path = getattr(args, "gains", None)
    if path is None:
        return None, None
    from ..tuning.gains_file import read_gains_file

    try:
        controller, gains, settings = read_gains_file(path)
    except InvalidInputError as exc:
        raise InvalidInputError(f"--gains: {exc}") from exc
    if controller not in names:
        raise InvalidInputError(
            f"--gains {path} holds the gains of {controller}, which this {program} does not run "
            f"(its controllers are {', '.join(names)}); add {controller} to --controllers"
        )
    if args.tau_f is None and _smallest(gains.tau_f) < args.dt:
        raise InvalidInputError(
            f"--gains {path}: tau_f {gains.tau_f} s is shorter than the control period --dt "
            f"{args.dt:g} s; the forward-Euler DSC filter needs tau_f >= dt"
        )
    return gains, settings


def _smallest(value: float | tuple[float, ...]) -> float:
    """The smallest of a gain's values."""
    return min(value) if isinstance(value, tuple) else float(value)
