"""The controller options: which controllers run, and the gains of those that take them.

:func:`add_controller_options` registers ``--controllers NAME,...|all``; :func:`add_gain_options`
the AFBDSC gains and settings of :func:`gain_flags`, each other controller's numeric options
(``--slotine-li-lam``), ``--gains FILE``, ``--structure``, ``--robust`` and ``--anti-windup``.
The readers: :func:`controllers_of`, :func:`tuned_under_limit` (reads ``--gains FILE`` once,
and takes its torque limit without ``--torque-limit``) and :func:`gains_of` (the scenario's
``gains``, ``settings`` and ``controller_options``, merged with the file by the library);
:func:`limit_of_gains` blames a file's limit that does not fit the robot on the file.
Building the options imports only :mod:`afbdsc_nlink.registry`.
"""

from __future__ import annotations

import argparse
import contextlib
import logging
from collections.abc import Iterator
from typing import Any

from ..errors import InvalidInputError
from ..registry import CONTROLLER_ENTRIES, controller_entry
from .fields import add_field_flags, controller_groups, fields, flag_of_field
from .logs import CLI_LOGGER

__all__ = [
    "add_controller_options",
    "add_gain_options",
    "build_once",
    "controllers_of",
    "gain_flags",
    "gains_of",
    "limit_of_gains",
    "tuned_under_limit",
]

_log = logging.getLogger(CLI_LOGGER)

#: ``--structure`` and ``--robust``: (choices, default); the defaults of ``AfbdscSettings``.
_STRUCTURES = (("auto", "coupled", "per_joint"), "auto")
_ROBUST = (("sign", "tanh", "sat"), "sign")
#: ``--anti-windup``: none (the paper's law), each scheme, or the recommended one.
_ANTI_WINDUP = ("none", "conditional", "augmented", "projection", "bypass", "recommended")


def gain_flags() -> dict[str, tuple[str, tuple[str, ...], dict[str, Any]]]:
    """The gain and settings flags: flag -> (group, the fields it sets, the field's description).

    One flag per numeric field of ``AfbdscGains`` and ``AfbdscSettings`` (:mod:`.fields`); a
    pair ``x1``, ``x2`` described alike (the two networks' ``Γ`` and ``σ``) is one flag ``--x``
    that sets both, as the paper gives them one value.
    """
    out: dict[str, tuple[str, tuple[str, ...], dict[str, Any]]] = {}
    same = ("unit", "minimum", "strict", "default")
    for group in ("gains", "settings"):
        entries = {e["name"]: e for e in fields(group)}
        for name, e in entries.items():
            twin = entries.get(name[:-1] + "2") if name.endswith("1") else None
            if twin is not None and all(e[k] == twin[k] for k in same):
                out[flag_of_field(name[:-1])] = (group, (name, twin["name"]), e)
            elif not (name.endswith("2") and flag_of_field(name[:-1]) in out):
                out[flag_of_field(name)] = (group, (name,), e)
    return out


def _takers() -> list[str]:
    """The controllers that take gains and settings (``["afbdsc", "bafc"]``)."""
    return [e.name for e in CONTROLLER_ENTRIES.values() if e.takes_gains]


def _and(names: list[str]) -> str:
    return " and ".join([", ".join(names[:-1]), names[-1]] if len(names) > 1 else names)


def add_controller_options(
    parser: argparse.ArgumentParser, *, default: str, batched_only: bool = False, one: bool = False
) -> None:
    """``--controllers NAME,...|all`` (into ``args.controllers``), ``--controller`` a hidden alias.

    ``batched_only``: the controllers with a batched form (a sweep's; ``all`` means those).
    ``one``: a single controller whose gains a tune searches (batched, with gains or a tune
    space: the library's tune refuses any other, naming the field and so the flag).
    """
    if one:
        entries = [
            e
            for e in CONTROLLER_ENTRIES.values()
            if (e.takes_gains or e.tune_space is not None) and e.batched
        ]
    else:
        entries = [e for e in CONTROLLER_ENTRIES.values() if e.batched or not batched_only]
    group = parser.add_argument_group(
        "controllers", "; ".join(f"{e.name}: {e.summary}" for e in entries)
    )
    names = ", ".join(e.name for e in entries)
    what = (f"the controller tuned, one of {names}" if one
            else f"one of {names}, comma-separated for a comparison, or 'all'")  # fmt: skip
    group.add_argument("--controllers", dest="controllers", default=default, help=f"{what} "
                       f"(default {default})", metavar="NAME" if one else "NAME,...")  # fmt: skip
    # The name of earlier versions, for the commands and scripts written with it.
    group.add_argument(
        "--controller", dest="controllers", default=argparse.SUPPRESS, help=argparse.SUPPRESS
    )  # fmt: skip


def add_gain_options(parser: argparse.ArgumentParser) -> None:
    """The AFBDSC's gains and settings (:func:`gain_flags`), the other controllers' options."""
    group = parser.add_argument_group(
        f"{'/'.join(n.upper() for n in _takers())} gains",
        f"the gains and settings of the {_and(_takers())} runs (the other controllers ignore "
        "them); each defaults to the paper's value. The paper's Fig. 6(b) is --k1 200 with the "
        "others at their defaults (and 40 % model error, --model-error 0.4)",
    )
    group.add_argument(
        "--gains",
        default=None,
        metavar="FILE",
        help="a gains file (the gains.json that afbdsc-nlink tune writes): its gains and "
        "settings go to the run's controllers that take gains, as the flags do (the file's "
        "controller must be one of the run's); a gain flag, --structure, --robust or "
        "--anti-windup given beside it overrides the file's value (default: none, the "
        "paper's gains)",
    )
    paper = {"gains": "the paper's", "settings": "the library's"}
    add_field_flags(group, [
        {**e, "flag": flag, "help": e["help"] + (f"; sets {' = '.join(set_)}" if len(set_) > 1
         else ""), "words": "none" if e["default"] is None else f"{paper[kind]} {e['default']:g}"}
        for flag, (kind, set_, e) in gain_flags().items()
    ])  # fmt: skip
    for name, entries in controller_groups().items():
        options = parser.add_argument_group(
            f"{name} gains", f"the options of the {name} runs (the other controllers ignore them)"
        )
        add_field_flags(options, [{**e, "flag": flag_of_field(f"{name}_{e['name']}"),
                                   "dest": f"{name}.{e['name']}"} for e in entries])  # fmt: skip
    group.add_argument(  # None: the gains file's, else AfbdscSettings' own default
        "--structure",
        choices=_STRUCTURES[0],
        default=None,
        help="fuzzy networks: coupled (the paper's, 5^(2n) rules), per_joint (25 rules per joint) "
        f"or auto (coupled for n <= 2, per_joint beyond) (default: the gains file's, else "
        f"{_STRUCTURES[1]})",
    )
    group.add_argument(
        "--robust",
        choices=_ROBUST[0],
        default=None,
        help="robust term of eq. 25: sign (the paper's sgn(s); chatters at the sampling rate) or "
        f"a boundary layer tanh(s/epsilon) / sat(s/epsilon) (default: the gains file's, else "
        f"{_ROBUST[1]})",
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


def controllers_of(
    text: str, *, flag: str = "--controllers", batched_only: bool = False
) -> list[str]:
    """The controller names of ``--controllers`` (``all``: every one, or every batched one).

    Raises
    ------
    InvalidInputError
        For an unknown name (with the closest), none at all, or (``batched_only``) a
        controller without a batched form.
    """
    entries = [e.name for e in CONTROLLER_ENTRIES.values() if e.batched or not batched_only]
    if text.strip() == "all":
        return entries
    names = [c.strip() for c in text.split(",") if c.strip()]
    if not names:
        raise InvalidInputError(f"{flag} {text!r} names no controller; choose from {entries} "
                                "or all")  # fmt: skip
    for name in names:
        if not controller_entry(name).batched and batched_only:  # unknown: the closest named
            raise InvalidInputError(f"{flag}: {name} has no batched form, so it cannot run in a "
                                    f"sweep; choose from {entries}")  # fmt: skip
    return names


def gains_of(
    args: argparse.Namespace, names: list[str], program: str, read: Any = None
) -> dict[str, Any]:
    """The scenario's ``gains``, ``settings`` and ``controller_options`` of ``--gains`` and flags.

    What the flags set, as ``{field: value}``, merged over the file's values by the library
    (``tuning.gains_file.gains_shorthands``), which checks them: its errors name the field (and
    so the flag). ``--structure``, ``--robust`` and ``--anti-windup`` count whenever given
    (a value equal to the default too). Flags given to a run where no controller takes them
    are noted (INFO) and dropped. ``read``: what ``--gains`` holds, read by
    :func:`tuned_under_limit` (not read again); None reads it here.
    """
    from ..tuning.gains_file import gains_shorthands, read_gains_document

    changes: dict[str, dict[str, Any]] = {"gains": {}, "settings": {}}
    given = []
    for flag, (group, fields_set, _) in gain_flags().items():
        value = getattr(args, flag[2:].replace("-", "_"))
        if value is not None:
            changes[group].update(dict.fromkeys(fields_set, value))
            given.append(flag)
    for name in ("structure", "robust"):  # None: the file's, else the library's default
        if getattr(args, name, None) is not None:
            changes["settings"][name] = getattr(args, name)
            given.append(f"--{name}")
    scheme = getattr(args, "anti_windup", None)
    if scheme is not None:  # without a torque limit the controller refuses it, naming it
        changes["settings"]["anti_windup"] = {"none": None, "recommended": True}.get(scheme, scheme)
        given.append("--anti-windup")
    epsilon = "epsilon" in changes["settings"]
    if given and not set(names) & set(_takers()):
        _log.info("afbdsc-nlink %s: note: %s only apply to the %s controllers, which this run "
                  "does not include", program, ", ".join(given), _and(_takers()))  # fmt: skip
        changes = {"gains": {}, "settings": {}}
    options: dict[str, dict[str, Any]] = {}
    unused: list[str] = []
    for name, entries in controller_groups().items():
        for entry in entries:
            value = getattr(args, f"{name}.{entry['name']}", None)
            if value is not None and name in names:
                options.setdefault(name, {})[entry["name"]] = value
            elif value is not None:
                unused.append(flag_of_field(f"{name}_{entry['name']}"))
    if unused:
        _log.info("afbdsc-nlink %s: note: %s only apply to controllers this run does not "
                  "include", program, ", ".join(unused))  # fmt: skip
    path = getattr(args, "gains", None)
    if path is not None and read is None:
        read = read_gains_document(path)[0]
    own = gains_shorthands(path, names, **changes, options=options, read=read)
    settings = own.get("settings")  # the merged settings: the file's, the flags', the default's
    if epsilon and (_ROBUST[1] if settings is None else settings.robust) == "sign":
        _log.info("afbdsc-nlink %s: note: --epsilon is unused with --robust sign (the paper's "
                  "sgn(s)); it sets the boundary layer of --robust tanh or sat",
                  program)  # fmt: skip
    return own


def build_once(scenario: Any) -> None:
    """Build each controller of ``scenario`` once on its robot (a model), before any run.

    The controllers' own checks on this robot (``tau_f >= dt``, an anti-windup needs a torque
    limit, an option's bound) then refuse before the first run; an option's error names
    ``controller.option`` (its flag).
    """
    for spec in scenario.specs:
        try:
            spec.build(scenario.robot, scenario.timing.dt, scenario.torque_limit)
        except InvalidInputError as exc:
            field = (exc.field or "").removeprefix("gains.")  # the controller's gains' field
            if field in spec.options:
                exc.field = f"{spec.name}.{field}"
            raise


def tuned_under_limit(args: argparse.Namespace, program: str) -> tuple[Any, bool]:
    """Read ``--gains FILE`` (once); without ``--torque-limit``, take the tune's torque limit.

    Sets ``args.torque_limit`` to the file's ``tuned_under.torque_limit`` in the flag's own
    spelling (``urdf``, ``none``, ``T1,...,Tn``); a file without one changes nothing. Returns
    ``(read, taken)``: what the file holds (``(controller, gains, settings)``, for
    :func:`gains_of`; None without ``--gains``) and whether the limit is the file's (for
    :func:`limit_of_gains`).
    """
    if getattr(args, "gains", None) is None:
        return None, False
    from ..tuning.gains_file import read_gains_document

    read, under = read_gains_document(args.gains)  # its errors: the file's, --gains
    if args.torque_limit is None and under is not None and "torque_limit" in under:
        limit = under["torque_limit"]
        args.torque_limit = "none" if limit is None else ",".join(map(str, limit)) if isinstance(
            limit, list) else limit  # fmt: skip
        _log.info("afbdsc-nlink %s: --torque-limit %s (what --gains %s was tuned under)",
                  program, args.torque_limit, args.gains)  # fmt: skip
        return read, True
    return read, False


@contextlib.contextmanager
def limit_of_gains(args: argparse.Namespace, taken: bool) -> Iterator[None]:
    """Refuse a torque limit taken from ``--gains FILE`` as the file's, not ``--torque-limit``'s.

    Inside, an error on the field ``torque_limit`` (a limit of another length than the
    robot's joints) of a limit :func:`tuned_under_limit` took from the file (``taken``) is
    raised again
    naming the file and its ``tuned_under.torque_limit`` (``.field`` ``"gains"``).
    """
    try:
        yield
    except InvalidInputError as exc:
        field = (exc.field or "").rsplit(".", 1)[-1]
        if field != "torque_limit" or not taken:
            raise
        raise InvalidInputError(
            f"gains file {args.gains}: its tuned_under.torque_limit {args.torque_limit} does not "
            f"fit this run: {exc} (give --torque-limit to run under another)",
            field="gains", value=args.gains,
        ) from exc  # fmt: skip
