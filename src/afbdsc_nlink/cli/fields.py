"""The numeric fields the command line makes flags of, described without importing numpy.

``fields.json`` (beside this module) holds, for each group, every user-facing numeric field of
the library's dataclasses: ``name``, ``unit``, ``help``, ``minimum``, ``strict`` and
``default``, read from their ``dataclasses.field(metadata=...)`` (:func:`describe`):

- ``gains``: ``control.AfbdscGains`` (the AFBDSC and BAFC gains);
- ``settings``: the numeric fields of ``control.AfbdscSettings``;
- ``timing``: ``sim.timing.Timing``;
- ``controller.NAME``: the numeric fields of the gains dataclass that a registered
  controller names (``ControllerEntry.gains``, ``"module:Class"``: Slotine–Li's, the sliding
  mode's), its keyword options;
- ``uncertainty``: the plant fields of ``sim.uncertainty.DRAW_FIELDS`` (each a range in a
  study, one value in a run), without the signal ones (what the controller measures and
  what the actuator does, the fields of ``Sensing``/``Actuation``);
- ``sensing``, ``actuation``: the numeric fields of ``sim.sensing.Sensing`` and
  ``sim.actuation.Actuation`` (what the controller measures, what the actuator does).

The parser reads the file (:func:`fields`): building it stays instant. The file is written by
``python -m afbdsc_nlink.cli.fields`` from the dataclasses themselves, and a test checks it is
what they say now, so it cannot drift from them.
"""

from __future__ import annotations

import functools
import json
import os
from pathlib import Path
from typing import Any

__all__ = [
    "FIELDS_FILE",
    "add_field_flags",
    "SIGNAL_FIELDS",
    "controller_groups",
    "describe",
    "fields",
    "flag_of_field",
    "help_of",
    "write",
]

#: The generated description.
FIELDS_FILE = Path(__file__).with_name("fields.json")

#: The ``DRAW_FIELDS`` that are signals (a ``Sensing``/``Actuation`` draw), not the plant's.
SIGNAL_FIELDS = ("q_noise", "dq_noise", "sensing_delay", "actuation_delay")


@functools.cache
def _table() -> dict[str, list[dict[str, Any]]]:
    loaded: dict[str, list[dict[str, Any]]] = json.loads(FIELDS_FILE.read_text(encoding="utf-8"))
    return loaded


def fields(group: str) -> list[dict[str, Any]]:
    """The fields of ``group`` (``gains``, ``timing``, ``uncertainty``, ``sensing``...)."""
    return _table()[group]


def flag_of_field(name: str) -> str:
    """The flag of a field: ``tau_f`` is ``--tau-f``."""
    return "--" + name.replace("_", "-")


def help_of(entry: dict[str, Any], default: str | None = None) -> str:
    """One field's help line: what it is, its unit, its bound and its default.

    ``default``: the words of the default (None: the field's own, ``none`` if it has none);
    a help that says its default itself (``(default dt)``) is left to say it.
    """
    unit = f" [{entry['unit']}]" if entry["unit"] else ""
    minimum = entry["minimum"]
    bound = "" if minimum is None else f", {'>' if entry['strict'] else '>='} {minimum:g}"
    if default is None:
        value = entry["default"]
        default = "none" if value is None else f"{value:g}"
    said = "" if "(default" in entry["help"] else f" (default {default})"
    return f"{entry['help']}{unit}{bound}{said}"


def add_field_flags(group: Any, entries: list[dict[str, Any]], *, ranges: bool = False) -> None:
    """One flag per field of ``entries`` on the argument group ``group`` (help: :func:`help_of`).

    An entry may say its ``flag`` and ``dest`` (default ``--tau-f``, argparse's), the ``words``
    of its default (default: the field's own) and its parsed ``given`` default (default None:
    not given, the library's). A field whose default is an integer takes an integer;
    ``ranges``: each takes text, ``LOW,HIGH`` or one value (a study's).
    """
    for e in entries:
        integer = isinstance(e["default"], int) and not isinstance(e["default"], bool)
        dest = {"dest": e["dest"]} if "dest" in e else {}
        group.add_argument(e.get("flag", flag_of_field(e["name"])), default=e.get("given"),
                           type=str if ranges else int if integer else float,
                           metavar="LOW,HIGH" if ranges else "X",
                           help=help_of(e, e.get("words")), **dest)  # fmt: skip


def describe() -> dict[str, list[dict[str, Any]]]:
    """The description of every group, read from the dataclasses (imports the library)."""
    import importlib

    from .._validate import field_info
    from ..control import AfbdscGains, AfbdscSettings
    from ..registry import CONTROLLER_ENTRIES
    from ..sim.actuation import Actuation
    from ..sim.sensing import Sensing
    from ..sim.timing import Timing
    from ..sim.uncertainty import DRAW_FIELDS

    def group(cls: Any) -> list[dict[str, Any]]:
        return [
            {"name": f.name, "unit": f.unit, "help": f.help, "minimum": f.minimum,
             "strict": f.strict, "default": f.default}
            for f in field_info(cls)
        ]  # fmt: skip

    plant = [
        {"name": name, "unit": unit, "help": f"the plant's {name.replace('_', ' ')}",
         "minimum": minimum, "strict": strict, "default": default}
        for name, default, minimum, strict, unit in DRAW_FIELDS
        if name not in SIGNAL_FIELDS
    ]  # fmt: skip
    out = {
        "gains": group(AfbdscGains),
        "settings": group(AfbdscSettings),
        "timing": group(Timing),
        "uncertainty": plant,
        "sensing": group(Sensing),
        "actuation": group(Actuation),
    }
    for entry in CONTROLLER_ENTRIES.values():
        if entry.gains is not None:  # its numbers (a switch is no number: not a flag)
            module, attribute = entry.gains.split(":")
            cls = getattr(importlib.import_module(module), attribute)
            numbers = [f for f in group(cls) if not isinstance(f["default"], bool)]
            out[f"controller.{entry.name}"] = numbers
    return out


def controller_groups() -> dict[str, list[dict[str, Any]]]:
    """``{controller name: its numeric option fields}`` of the registered gains dataclasses."""
    return {k.split(".", 1)[1]: v for k, v in _table().items() if k.startswith("controller.")}


def write(path: str | os.PathLike[str] = FIELDS_FILE) -> Path:
    """Write :func:`describe` to ``path`` (atomically); returns the path."""
    from ..tuning.gains_file import write_text_atomic

    target = Path(path)
    write_text_atomic(target, json.dumps(describe(), indent=1, ensure_ascii=False) + "\n")
    return target


if __name__ == "__main__":  # pragma: no cover
    print(write())
