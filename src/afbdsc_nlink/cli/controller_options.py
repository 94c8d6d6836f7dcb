"""The controller options: which controllers run, and the gains of those that take them.

:func:`add_controller_options` registers ``--controllers NAME,...|all``;
:func:`add_gain_options` the AFBDSC gains and settings of :func:`gain_flags`, the numeric
options of the other controllers' gains dataclasses (``--slotine-li-lam``: read by
:func:`controller_options_of`), ``--gains FILE``,
``--structure``, ``--robust`` and ``--anti-windup``. The readers: :func:`controllers_of` (the
names, checked against the registry) and :func:`gains_of` (``AfbdscGains`` and
``AfbdscSettings``). Building the options imports only :mod:`afbdsc_nlink.registry` (and
reads ``fields.json``).
"""

from __future__ import annotations

import argparse
import dataclasses
import logging
from typing import Any

from ..errors import InvalidInputError
from ..registry import CONTROLLER_ENTRIES, controller_entry
from .fields import controller_groups, fields, flag_of_field, help_of
from .logs import CLI_LOGGER

__all__ = [
    "add_controller_options",
    "add_gain_options",
    "build_once",
    "controller_options_of",
    "controllers_of",
    "gain_flags",
    "gains_of",
    "tuned_under_limit",
]

_log = logging.getLogger(CLI_LOGGER)


def gain_flags() -> dict[str, tuple[str, tuple[str, ...], dict[str, Any]]]:
    """The gain and settings flags: flag -> (group, the fields it sets, the field's description).

    One flag per numeric field of ``AfbdscGains`` and ``AfbdscSettings`` (:mod:`.fields`, read
    from their metadata); a pair ``x1``, ``x2`` (the paper's two networks' ``Γ`` and ``σ``)
    is one flag ``--x`` that sets both, as the paper gives them one value.
    """
    out: dict[str, tuple[str, tuple[str, ...], dict[str, Any]]] = {}
    for group in ("gains", "settings"):
        entries = {e["name"]: e for e in fields(group)}
        for name, e in entries.items():
            stem = name[:-1]
            pair = name.endswith(("1", "2")) and _twins(
                entries.get(f"{stem}1"), entries.get(f"{stem}2")
            )
            if pair and name.endswith("2"):
                continue  # set by the pair's flag
            if pair:
                out[flag_of_field(stem)] = (group, (name, f"{stem}2"), e)
            else:
                out[flag_of_field(name)] = (group, (name,), e)
    return out


def _twins(one: dict[str, Any] | None, two: dict[str, Any] | None) -> bool:
    """Two fields described alike but for their help (``gamma1``, ``gamma2``)."""
    keys = ("unit", "minimum", "strict", "default")
    return one is not None and two is not None and all(one[k] == two[k] for k in keys)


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
    """The AFBDSC's gains and settings (:func:`gain_flags`), ``--structure``, ``--robust``."""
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
    for flag, (kind, names, entry) in gain_flags().items():
        both = f"; sets {' = '.join(names)}" if len(names) > 1 else ""
        default = entry["default"]
        source = "the paper's " if kind == "gains" else "the library's "
        words = "none" if default is None else f"{source}{default:g}"
        shown = help_of({**entry, "help": entry["help"] + both}, words)
        group.add_argument(flag, type=float, default=None, metavar="X", help=shown)
    for name, entries in controller_groups().items():
        options = parser.add_argument_group(
            f"{name} gains", f"the options of the {name} runs (the other controllers ignore them)"
        )
        for entry in entries:
            options.add_argument(_option_flag(name, entry["name"]), type=float, default=None,
                                 metavar="X", dest=f"{name}.{entry['name']}",
                                 help=help_of(entry))  # fmt: skip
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
    changes: dict[str, dict[str, float]] = {"gains": {}, "settings": {}}
    given: list[str] = []
    for flag, (group, fields_set, _) in gain_flags().items():
        value = getattr(args, _dest(flag))
        if value is not None:  # checked by the dataclass, whose error names the field
            changes[group].update(dict.fromkeys(fields_set, value))
            given.append(flag)
    epsilon = changes["settings"].get("epsilon")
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
    if args.structure != _STRUCTURES[1] or args.robust != _ROBUST[1] or changes["settings"]:
        settings = settings or AfbdscSettings()
        if args.structure != _STRUCTURES[1] or base_settings is None:
            settings = dataclasses.replace(settings, structure=args.structure)
        if args.robust != _ROBUST[1] or base_settings is None:
            settings = dataclasses.replace(settings, robust=args.robust)
        settings = dataclasses.replace(settings, **changes["settings"])
    scheme = getattr(args, "anti_windup", None)
    if scheme is not None:  # without a torque limit the controller refuses it, naming it
        chosen: Any = {"none": None, "recommended": True}.get(scheme, scheme)
        settings = dataclasses.replace(settings or AfbdscSettings(), anti_windup=chosen)
    if base_gains is not None:
        return base_gains.replace(**changes["gains"]), settings
    return (AfbdscGains(**changes["gains"]) if changes["gains"] else None), settings


def _option_flag(controller: str, field: str) -> str:
    """``--slotine-li-lam``: a controller's option as a flag."""
    return flag_of_field(f"{controller}_{field}")


def controller_options_of(
    args: argparse.Namespace, names: list[str], program: str
) -> dict[str, dict[str, float]]:
    """``{controller: {option: value}}`` of the option flags given, for the run's controllers.

    The library's ``controller_options``; each value is checked by the controller's gains
    dataclass (its error names ``controller.option``, the flag). Options of a controller this
    run does not include are noted on stderr and dropped.
    """
    out: dict[str, dict[str, Any]] = {}
    own = _own_gains_file(args)  # a Slotine–Li or sliding-mode gains file: its options
    if own is not None and own[0] in names:
        out[own[0]] = dict(own[1])
    unused: list[str] = []
    for name, entries in controller_groups().items():
        for entry in entries:
            value = getattr(args, f"{name}.{entry['name']}", None)
            if value is None:
                continue
            if name in names:
                out.setdefault(name, {})[entry["name"]] = value
            else:
                unused.append(_option_flag(name, entry["name"]))
    if unused:
        _log.info("afbdsc-nlink %s: note: %s only apply to controllers this run does not "
                  "include", program, ", ".join(unused))  # fmt: skip
    return out


def build_once(
    robot: Any,
    names: list[str],
    gains: Any,
    settings: Any,
    options: dict[str, dict[str, float]],
    dt: float,
    torque_limit: Any,
) -> None:
    """Build each controller given gains, settings or options once, before any run.

    The controllers' own checks on this robot (``tau_f >= dt``, an anti-windup needs a
    torque limit, an option's bound) then refuse before the first run, not after the others
    ran; an option's error names ``controller.option`` (its flag).
    """
    from ..control.spec import ControllerSpec

    for name in names:
        takes = controller_entry(name).takes_gains
        if not (takes or name in options):
            continue
        spec = ControllerSpec(name, gains, settings) if takes else None
        try:
            spec = spec or ControllerSpec(name, options=options[name])
            spec.build(robot, dt, torque_limit)
        except InvalidInputError as exc:
            if not takes:
                exc.field = _refused_option(name, options[name], exc.field)
            raise


def _refused_option(name: str, given: dict[str, float], field: str | None) -> str | None:
    """``controller.option`` of the option its gains dataclass refuses, one at a time."""
    import importlib

    if field in given:
        return f"{name}.{field}"
    target = controller_entry(name).gains
    if target is None:
        return field
    module, attribute = target.split(":")
    cls = getattr(importlib.import_module(module), attribute)
    for option, value in given.items():
        try:
            cls(**{option: value})
        except InvalidInputError:
            return f"{name}.{option}"
    return field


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
    if not controller_entry(controller).takes_gains:  # its own gains class: its options
        return None, None
    return gains, settings


def _own_gains_file(args: argparse.Namespace) -> tuple[str, dict[str, Any]] | None:
    """``(controller, options)`` of a ``--gains FILE`` of a controller with its own gains class.

    Such a file (``slotine_li``, ``sliding_mode``) holds that class's fields, which the run
    takes as the controller's options (:func:`controller_options_of`; flags given beside it
    override them). None without a file, or for an AFBDSC/BAFC file.
    """
    path = getattr(args, "gains", None)
    if path is None:
        return None
    from ..tuning.gains_file import read_gains_file

    controller, gains, _ = read_gains_file(path)  # already checked by _gains_file
    if controller_entry(controller).takes_gains:
        return None
    return controller, dataclasses.asdict(gains)
