"""Descriptions of what a run was made of, as plain JSON data for ``result.info``.

:func:`describe` turns a value (a number, an array, a reference, a plant, a user's function)
into numbers, text, lists and dicts that say what it is: an object's own ``describe()``
where it has one, a function's module and qualified name, otherwise its ``repr`` without
the memory address Python puts in a default one (``<Plant object at 0x7f...>``), which would
differ between two runs of the same thing.
"""

from __future__ import annotations

import inspect
import re
from collections.abc import Mapping
from pathlib import PurePath
from typing import Any

import numpy as np

__all__ = ["describe", "function_name", "in_words"]

#: The address in a default repr: `` at 0x7f3a...``.
_ADDRESS = re.compile(r" at 0x[0-9a-fA-F]+")


def function_name(fn: Any) -> str:
    """``module.qualname`` of a function (a lambda is ``module.<lambda>``)."""
    module = getattr(fn, "__module__", None) or "?"
    name = getattr(fn, "__qualname__", None) or getattr(fn, "__name__", None)
    if name is None:  # a callable object
        return f"{type(fn).__module__}.{type(fn).__qualname__}"
    return f"{module}.{name}"


def describe(value: Any) -> Any:
    """A JSON-able description of ``value`` (never an object's address).

    ``None``, booleans, integers, floats and text as they are; numpy scalars
    and arrays as numbers and lists; paths as text; sequences and mappings element by
    element; an object with a ``describe()`` method its result; a function
    ``{"function": "module.qualname"}``; an object whose ``repr`` is Python's default
    ``{"type": "module.qualname"}``; anything else its ``repr`` without an address.
    """
    if value is None or isinstance(value, bool | int | str):
        return value
    if isinstance(value, float):
        return value
    if isinstance(value, np.generic):
        return describe(value.item())
    if isinstance(value, np.ndarray):
        return describe(value.tolist())
    if isinstance(value, PurePath):
        return str(value)
    if isinstance(value, list | tuple):
        return [describe(v) for v in value]
    if isinstance(value, Mapping):
        return {str(k): describe(v) for k, v in value.items()}
    own = getattr(value, "describe", None)
    if callable(own) and not inspect.isclass(value):
        try:
            described = own()
        except TypeError:  # a describe() that needs arguments: not a description
            described = None
        if isinstance(described, Mapping):
            return describe(dict(described))
    if inspect.isfunction(value) or inspect.ismethod(value) or inspect.isbuiltin(value):
        return {"function": function_name(value)}
    if type(value).__repr__ is object.__repr__:  # says only its type and address
        return {"type": f"{type(value).__module__}.{type(value).__qualname__}"}
    return _ADDRESS.sub("", repr(value))


def in_words(value: Any) -> str | None:
    """A description :func:`describe` made, in a few words; None for any other value.

    A function ``{"function": "mod.q_d"}`` is ``q_d(t)``, a model ``{"robot": name, ...}``
    its name, an object ``{"type": "mod.Kind"}`` its type's name (a title, a repr).
    """
    if not isinstance(value, Mapping):
        return None
    if "function" in value:
        return f"{str(value['function']).rsplit('.', 1)[-1]}(t)"
    if "robot" in value:
        return str(value["robot"])
    if "type" in value:
        return str(value["type"]).rsplit(".", 1)[-1]
    return None
