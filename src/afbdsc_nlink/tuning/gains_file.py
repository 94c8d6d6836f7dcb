"""The gains file: a controller's tuned ``AfbdscGains`` and ``AfbdscSettings`` as JSON.

The format (what ``afbdsc-nlink tune`` writes and ``track``/``sweep --gains FILE`` read)::

    {"controller": "afbdsc",
     "gains": {"k1": 100.0, "k2": 25.0, ..., "sigma2": 2.0},
     "settings": {"structure": "auto", "universe": "paper", "robust": "sign", ...},
     "tuned_under": {"torque_limit": "urdf", "dt": 0.001, "t_settle": 1.0}}

Every field of ``gains`` is an :class:`~afbdsc_nlink.control.AfbdscGains` field (a number or
one per joint); every field of ``settings`` an :class:`~afbdsc_nlink.control.AfbdscSettings`
field (a universe given by name only). A field that is missing keeps its default; an unknown
one is refused. ``tuned_under`` (optional; ``tune`` writes it) is what the gains were tuned
under: the torque limit (``"urdf"``, values [N·m] or null) and the timing [s]; a ``track``
or ``sweep --gains FILE`` without ``--torque-limit`` runs under the file's limit, so the
anti-windup scheme a tune chose has the actuators' limits it acts on. Plain Python and numpy
only: reading a file needs no extra.

A controller with its own gains class (``slotine_li``, ``sliding_mode``) has no ``settings``:
its ``gains`` are the fields of that class, every one written::

    {"controller": "slotine_li",
     "gains": {"lam": 10.0, "kd": 20.0, "gamma": 1.0, "friction": false, ...}}

and :func:`read_gains_file` gives ``("slotine_li", SlotineLiGains(...), None)``;
:func:`spec_of_gains` makes the :class:`~afbdsc_nlink.control.spec.ControllerSpec` that runs
either kind in ``track`` or ``sweep``; :func:`gains_shorthands` merges a file's values with the
fields you change, into the shorthands every verb takes.
"""

from __future__ import annotations

import dataclasses
import json
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from .._outputs import write_text_atomic
from .._validate import number
from ..control import AfbdscGains, AfbdscSettings
from ..control.spec import ControllerSpec
from ..errors import InvalidInputError
from ..registry import controller_entry
from .space import gains_class_of

__all__ = [
    "gains_document",
    "gains_shorthands",
    "read_gains_document",
    "read_gains_file",
    "read_tuned_under",
    "spec_of_gains",
    "write_gains_file",
]

_KEYS = ("controller", "gains", "settings", "tuned_under")

#: The entries of ``tuned_under``.
_TUNED_UNDER = ("torque_limit", "dt", "t_settle")


def _own_gains(controller: str) -> type | None:
    """The gains class of a controller that has one (``SlotineLiGains``), else None."""
    entry = controller_entry(controller)
    return None if entry.takes_gains or entry.gains is None else gains_class_of(controller)


def gains_document(
    gains: Any,
    settings: AfbdscSettings | None,
    controller: str = "afbdsc",
    tuned_under: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """The JSON-able document of a controller's gains and settings (every field written).

    ``gains``: ``AfbdscGains`` with ``settings`` an ``AfbdscSettings`` (the AFBDSC and BAFC),
    or the controller's own gains class with ``settings=None`` (``SlotineLiGains`` for
    ``slotine_li``). ``tuned_under``: what they were tuned under (``torque_limit``, ``dt``,
    ``t_settle``), or None to write no such entry.
    """
    own = _own_gains(controller)
    if own is not None:
        if not isinstance(gains, own) or settings is not None:
            raise InvalidInputError(
                f"a gains file of {controller} holds {own.__name__} and no settings, got "
                f"{type(gains).__name__} and settings={settings!r}"
            )
        values = {f.name: getattr(gains, f.name) for f in dataclasses.fields(own)}
        doc: dict[str, Any] = {"controller": controller, "gains": values}
        if tuned_under is not None:
            doc["tuned_under"] = _checked_tuned_under(tuned_under, "tuned_under")
        return doc
    if not controller_entry(controller).takes_gains:
        raise InvalidInputError(
            f"controller {controller!r} has no gains a file holds; a gains file is for afbdsc, "
            "bafc, or a controller with its own gains class (slotine_li, sliding_mode)"
        )
    if not isinstance(gains, AfbdscGains) or not isinstance(settings, AfbdscSettings):
        raise InvalidInputError(
            f"a gains file of {controller} holds AfbdscGains and AfbdscSettings, got "
            f"{type(gains).__name__} and {type(settings).__name__}"
        )
    values = {}
    for f in dataclasses.fields(settings):
        value = getattr(settings, f.name)
        if f.name == "universe" and not isinstance(value, str):
            raise InvalidInputError(
                "a gains file holds a universe by name ('paper' or 'limits'), got explicit "
                "Universe objects"
            )
        values[f.name] = value
    doc = {
        "controller": controller,
        "gains": {f.name: _plain(getattr(gains, f.name)) for f in dataclasses.fields(gains)},
        "settings": values,
    }
    if tuned_under is not None:
        doc["tuned_under"] = _checked_tuned_under(tuned_under, "tuned_under")
    return doc


def _checked_tuned_under(value: Any, where: str) -> dict[str, Any]:
    """``{"torque_limit": None | "urdf" | [values > 0], "dt": s, "t_settle": s}`` (a subset)."""
    if not isinstance(value, dict) or not set(value) <= set(_TUNED_UNDER):
        raise InvalidInputError(
            f"{where} must be an object with some of {list(_TUNED_UNDER)}, got {value!r}",
            field="tuned_under", value=value,
        )  # fmt: skip
    limit = value.get("torque_limit")
    ok = limit is None or limit == "urdf" or (
        isinstance(limit, list | tuple) and limit
        and all(isinstance(v, int | float) and not isinstance(v, bool) and v > 0 for v in limit)
    )  # fmt: skip
    if not ok:
        raise InvalidInputError(
            f"{where}: torque_limit must be null, \"urdf\" or values > 0 N·m, got {limit!r}",
            field="tuned_under.torque_limit", value=limit,
        )  # fmt: skip
    out = {"torque_limit": list(limit) if isinstance(limit, tuple) else limit}
    for key in ("dt", "t_settle"):
        if key in value:
            number(f"{where}: {key}", value[key], minimum=0.0, strict=key == "dt", unit="s",
                   field=f"tuned_under.{key}")  # fmt: skip
            out[key] = float(value[key])
    return out


def _plain(value: Any) -> Any:
    return list(value) if isinstance(value, tuple) else value


def write_gains_file(
    path: str | os.PathLike[str],
    gains: Any,
    settings: AfbdscSettings | None,
    controller: str = "afbdsc",
    tuned_under: dict[str, Any] | None = None,
) -> Path:
    """Write the gains file atomically (a temporary file, then ``os.replace``)."""
    p = Path(path)
    doc = gains_document(gains, settings, controller, tuned_under)
    write_text_atomic(p, json.dumps(doc, indent=2) + "\n")
    return p


def read_tuned_under(path: str | os.PathLike[str]) -> dict[str, Any] | None:
    """What the gains of a gains file were tuned under (``torque_limit``, ``dt``, ``t_settle``).

    None for a file without it (one written by hand, or before tunes wrote it).
    """
    p = Path(path)
    return _tuned_under_of(p, _document(p))


def _document(p: Path) -> dict[str, Any]:
    if not p.is_file():
        raise InvalidInputError(f"No gains file {p}")
    try:
        doc = json.loads(p.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InvalidInputError(f"gains file {p} is not JSON: {exc}") from exc
    if not isinstance(doc, dict) or "controller" not in doc:
        raise InvalidInputError(
            f"gains file {p} must be an object with 'controller', 'gains' and 'settings'"
        )
    return doc


def read_gains_document(
    path: str | os.PathLike[str],
) -> tuple[tuple[str, Any, AfbdscSettings | None], dict[str, Any] | None]:
    """A gains file read once: ``(read_gains_file(path), read_tuned_under(path))``.

    Raises
    ------
    InvalidInputError
        As :func:`read_gains_file`, with ``.field`` ``"gains"`` (the shorthand a path stands
        for) and ``.value`` the path.
    """
    try:
        p = Path(path)
        doc = _document(p)
        return _read_document(p, doc), _tuned_under_of(p, doc)
    except InvalidInputError as exc:
        exc.field, exc.value = "gains", path
        raise


def _tuned_under_of(p: Path, doc: dict[str, Any]) -> dict[str, Any] | None:
    if "tuned_under" not in doc:
        return None
    return _checked_tuned_under(doc["tuned_under"], f"gains file {p}: tuned_under")


def read_gains_file(path: str | os.PathLike[str]) -> tuple[str, Any, AfbdscSettings | None]:
    """``(controller, gains, settings)`` of a gains file.

    ``gains`` is ``AfbdscGains`` and ``settings`` ``AfbdscSettings`` for the AFBDSC and BAFC;
    for a controller with its own gains class, ``gains`` is of that class
    (``SlotineLiGains``) and ``settings`` None.

    Raises
    ------
    InvalidInputError
        If the file is missing, not JSON, has an unknown key or field, or a refused value.
    """
    p = Path(path)
    return _read_document(p, _document(p))


def _read_document(p: Path, doc: dict[str, Any]) -> tuple[str, Any, AfbdscSettings | None]:
    """:func:`read_gains_file` of the document ``doc`` of the file ``p``."""
    _tuned_under_of(p, doc)
    unknown = sorted(set(doc) - set(_KEYS))
    if unknown:
        raise InvalidInputError(f"gains file {p} has unknown key(s) {unknown}; expected {_KEYS}")
    controller = doc["controller"]
    if not isinstance(controller, str):
        raise InvalidInputError(f"gains file {p}: controller must be a name, got {controller!r}")
    own = _own_gains(controller)
    if own is not None:
        return controller, _read_own(p, doc, controller, own), None
    if not controller_entry(controller).takes_gains:
        raise InvalidInputError(
            f"gains file {p} is for controller {controller!r}, which takes no AfbdscGains and "
            "has no gains class of its own"
        )
    parts: list[AfbdscGains | AfbdscSettings] = []
    for key, cls in (("gains", AfbdscGains), ("settings", AfbdscSettings)):
        parts.append(_file_part(p, key, doc.get(key, {}), cls, tuples=key == "gains"))
    gains, settings = parts
    assert isinstance(gains, AfbdscGains) and isinstance(settings, AfbdscSettings)
    return controller, gains, settings


def _read_own(p: Path, doc: dict[str, Any], controller: str, cls: type) -> Any:
    """The ``cls`` instance of the ``gains`` of a file for a controller with its own class."""
    if doc.get("settings") not in (None, {}):
        raise InvalidInputError(
            f"gains file {p}: {controller} has no settings (its gains are {cls.__name__}), got "
            f"settings {doc['settings']!r}"
        )
    return _file_part(p, "gains", doc.get("gains", {}), cls)


def _file_part(p: Path, key: str, values: Any, cls: type, *, tuples: bool = False) -> Any:
    """The ``cls`` instance of a gains file's object ``key``, or an error naming the file.

    ``tuples``: JSON lists become tuples (the AFBDSC gains' per-network pairs).
    """
    if not isinstance(values, dict):
        raise InvalidInputError(f"gains file {p}: {key!r} must be an object, got {values!r}")
    names = {f.name for f in dataclasses.fields(cls)}
    bad = sorted(set(values) - names)
    if bad:
        raise InvalidInputError(
            f"gains file {p}: unknown {key} field(s) {bad}; the fields of {cls.__name__} "
            f"are {sorted(names)}"
        )
    if tuples:
        values = {k: tuple(v) if isinstance(v, list) else v for k, v in values.items()}
    try:
        return cls(**values)
    except InvalidInputError as exc:
        raise InvalidInputError(f"gains file {p}: {exc}") from exc


def spec_of_gains(
    controller: str, gains: Any, settings: AfbdscSettings | None, label: str | None = None
) -> ControllerSpec:
    """The :class:`~afbdsc_nlink.control.spec.ControllerSpec` of what a gains file holds.

    ``spec_of_gains(*read_gains_file(path))`` runs a file's gains in ``track`` or ``sweep``:
    ``AfbdscGains`` and settings for the AFBDSC and BAFC, the fields of its own gains class
    as options for the others.
    """
    if _own_gains(controller) is not None:
        if settings is not None:
            raise InvalidInputError(f"{controller} takes no settings, got {settings!r}")
        return ControllerSpec(controller, options=dataclasses.asdict(gains), label=label)
    return ControllerSpec(controller, gains, settings, label=label)


def gains_shorthands(
    path: str | os.PathLike[str] | None,
    controllers: Sequence[str],
    *,
    gains: Mapping[str, Any] | None = None,
    settings: Mapping[str, Any] | None = None,
    options: Mapping[str, Mapping[str, Any]] | None = None,
    read: tuple[str, Any, AfbdscSettings | None] | None = None,
) -> dict[str, Any]:
    """The shorthands ``gains``, ``settings``, ``controller_options`` of a gains file and changes.

    ``track(robot, q_d, T, controller=names, **gains_shorthands("gains.json", names,
    gains={"k1": 200.0}))`` runs the file's gains with ``k1`` changed: each field of ``gains``
    and ``settings`` (``{field: value}``) overrides the file's value (without a file, the
    default); ``options`` (``{controller: {field: value}}``) the fields of a file of a
    controller with its own gains class (``slotine_li``). Only the shorthands set are
    returned (none: the defaults).

    Parameters
    ----------
    path : path or None
        A gains file (:func:`read_gains_file`), or None for the changes alone.
    controllers : sequence of str
        The run's controller names; the file's controller must be one of them.
    read : (controller, gains, settings), optional
        What the file ``path`` holds, already read (:func:`read_gains_document`): the file is
        not read again.

    Raises
    ------
    InvalidInputError
        A file that cannot be read or is for another controller (``.field`` ``"gains"``,
        the shorthand the path stands for), an unknown field (``.field`` ``"gains.k9"``,
        ``"settings.epsilonx"``), or a refused value (``"gains.tau_f"``,
        ``"settings.epsilon"``).
    """
    _known("gains", gains, AfbdscGains)
    _known("settings", settings, AfbdscSettings)
    if path is not None:
        if read is None:
            read = read_gains_document(path)[0]
        if read[0] not in controllers:
            raise InvalidInputError(
                f"gains file {path} holds the gains of {read[0]}, which is not one of this "
                f"run's controllers ({', '.join(controllers)}); add {read[0]} to the controllers",
                field="gains", value=path,
            )  # fmt: skip
    per_name = {name: dict(values) for name, values in (options or {}).items()}
    base_gains = base_settings = None
    if read is not None and read[2] is None:  # a controller with its own gains class
        per_name[read[0]] = {**dataclasses.asdict(read[1]), **per_name.get(read[0], {})}
    elif read is not None:
        base_gains, base_settings = read[1], read[2]
    out: dict[str, Any] = {}
    try:
        if base_gains is not None:
            out["gains"] = base_gains.replace(**(gains or {}))
        elif gains:
            out["gains"] = AfbdscGains(**gains)
    except InvalidInputError as exc:
        raise (exc if (exc.field or "").startswith("gains") else exc.within("gains")) from None
    try:
        if base_settings is not None or settings:
            out["settings"] = dataclasses.replace(
                base_settings or AfbdscSettings(), **settings or {}
            )
    except InvalidInputError as exc:
        raise exc.within("settings") from None
    if per_name:
        out["controller_options"] = per_name
    return out


def _known(shorthand: str, values: Mapping[str, Any] | None, cls: type) -> None:
    """Refuse a field of ``values`` that ``cls`` does not have, naming ``shorthand.field``."""
    names = sorted(f.name for f in dataclasses.fields(cls))
    for name, value in (values or {}).items():
        if name not in names:
            raise InvalidInputError(
                f"{shorthand}: {cls.__name__} has no field {name!r}; its fields are "
                f"{', '.join(names)}",
                field=f"{shorthand}.{name}", value=value,
            )  # fmt: skip
