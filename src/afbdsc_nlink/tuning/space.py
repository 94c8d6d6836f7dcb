"""The search space of a tune: what each trial may change of the AFBDSC, and how it is drawn.

A space maps a parameter's name to how it is drawn: a pair ``(low, high)`` (log-uniform, for
the gains, which span decades), a triple ``(low, high, "linear")`` (uniform), a list of
choices (categorical), or one value (fixed, not searched). The names are the gains of
:class:`~afbdsc_nlink.control.AfbdscGains` (``gamma`` sets ``gamma1 = gamma2``, ``sigma``
sets ``sigma1 = sigma2``) and the settings ``robust``, ``epsilon``, ``universe`` and, when the
installed controller has it, ``anti_windup``. A parameter that is not in the space keeps its
paper value.

A controller with its own gains dataclass in the registry (``slotine_li``'s
:class:`~afbdsc_nlink.control.SlotineLiGains`, ``sliding_mode``'s
:class:`~afbdsc_nlink.control.SlidingModeGains`) is searched in the fields of that class: its
default space is the ``TUNE_SPACE`` of its module (:func:`default_space_of`), a field not in
the space keeps its documented default, and the first trial is those defaults (as it is the
paper's gains for the AFBDSC). Optuna is imported by the caller; this module is plain Python.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

from ..control import AfbdscGains, AfbdscSettings
from ..control.spec import ControllerSpec
from ..errors import InvalidInputError
from ..registry import controller_entry
from .gains_space import (
    checked_range,
    gains_at,
    gains_class_of,
    is_number,
    range_shaped,
    resolve_fields,
    tune_space_of,
)  # fmt: skip

__all__ = [
    "DEFAULT_SPACE",
    "GAIN_PARAMETERS",
    "SETTING_PARAMETERS",
    "controller_of",
    "default_space_of",
    "gains_class_of",
    "gains_of",
    "has_anti_windup",
    "paper_point",
    "resolve_space",
    "spec_of",
    "suggest",
]

#: Gain parameter -> the ``AfbdscGains`` fields it sets.
GAIN_PARAMETERS: dict[str, tuple[str, ...]] = {
    "k1": ("k1",),
    "k2": ("k2",),
    "tau_f": ("tau_f",),
    "gamma": ("gamma1", "gamma2"),
    "d0": ("d0",),
    "sigma": ("sigma1", "sigma2"),
}

#: Setting parameters (fields of ``AfbdscSettings``).
SETTING_PARAMETERS = ("robust", "epsilon", "universe", "anti_windup")

#: The anti-windup choices a space may hold, as Optuna choices (strings: ``"none"`` is
#: ``None``, the paper's law; ``"true"`` is ``True``, the controller's recommended scheme).
ANTI_WINDUP_CHOICES = ("none", "true", "conditional", "augmented", "projection", "bypass")

#: The default space. Every range holds the paper's value (trial 0 is the paper's gains):
#: k1 100, k2 25, τ_f 0.04 s, Γ 0.01, d0 1, σ 2, sgn(s), the paper's universe.
DEFAULT_SPACE: dict[str, Any] = {
    "k1": (5.0, 500.0),  # [1/s]
    "k2": (1.0, 200.0),  # [1/s]
    "tau_f": (0.002, 0.1),  # [s], >= 2 dt at the default 1 ms
    "gamma": (1e-4, 1.0),
    "d0": (0.01, 20.0),  # [rad/s²]
    "sigma": (0.01, 20.0),  # [rad/s²]
    "robust": ["sign", "tanh", "sat"],
    "epsilon": (1e-3, 1.0),  # [rad/s], boundary layer (unused with sign)
    "universe": ["paper", "limits"],
    "anti_windup": ["none", "conditional", "augmented", "projection", "bypass"],
}

#: The paper's point in the space's vocabulary (what trial 0 evaluates).
_PAPER = {
    "k1": 100.0, "k2": 25.0, "tau_f": 0.04, "gamma": 0.01, "d0": 1.0, "sigma": 2.0,
    "robust": "sign", "epsilon": 0.01, "universe": "paper", "anti_windup": "none",
}  # fmt: skip


def has_anti_windup() -> bool:
    """Whether the installed ``AfbdscSettings`` has an ``anti_windup`` field."""
    return "anti_windup" in {f.name for f in dataclasses.fields(AfbdscSettings)}


def resolve_space(
    space: Mapping[str, Any] | None,
    dt: float,
    *,
    clipped: bool = True,
    controller: str = "afbdsc",
) -> dict[str, Any]:
    """The default space of ``controller`` updated by ``space``, each entry checked.

    For a controller with its own gains class (:func:`gains_class_of`), the names are that
    class's fields and the default is :func:`default_space_of`; what follows is the AFBDSC's.
    ``anti_windup`` is left out when the controller has no such setting, or when the torque
    is not clipped (``clipped=False``: an anti-windup scheme acts on the actuators' limits);
    a ``tau_f`` range starting below the control period ``dt`` [s] is refused.

    Raises
    ------
    InvalidInputError
        For an unknown name, a malformed entry, or a range outside what the gain accepts.
    """
    cls = gains_class_of(controller)
    if cls is not None:
        return resolve_fields(cls, controller, space)
    out = dict(DEFAULT_SPACE)
    windup = has_anti_windup() and clipped
    if not windup:
        out.pop("anti_windup")
    if dt * 2 > DEFAULT_SPACE["tau_f"][0]:
        out["tau_f"] = (2 * dt, max(0.1, 4 * dt))
    if space is not None:
        if not isinstance(space, Mapping):
            raise InvalidInputError(
                f"space must map parameter names to ranges, choices or values, got "
                f"{type(space).__name__}"
            )
        known = set(GAIN_PARAMETERS) | set(SETTING_PARAMETERS)
        if not windup:
            known.discard("anti_windup")
            if "anti_windup" in space and has_anti_windup():
                raise InvalidInputError(
                    "space['anti_windup'] needs a torque limit (torque_limit='urdf' or one per "
                    "joint): an anti-windup scheme acts on the actuators' limits, and this tune "
                    "runs without one"
                )
        names = [k for k in space if not isinstance(k, str)]
        if names:
            raise InvalidInputError(
                f"space must map parameter names (text) to entries, got the key(s) {names!r}"
            )
        unknown = sorted(set(space) - known)
        if unknown:
            raise InvalidInputError(
                f"space names unknown parameter(s) {unknown}; the parameters are {sorted(known)}"
            )
        out.update(space)
    for name, entry in out.items():
        out[name] = _checked(name, entry, dt)
    return out


def _checked(name: str, entry: Any, dt: float) -> Any:
    """One entry: a range tuple ``(low, high[, "log"|"linear"])``, a list, or a value."""
    if isinstance(entry, tuple):
        if name in SETTING_PARAMETERS and name != "epsilon" and range_shaped(entry):
            raise InvalidInputError(f"space[{name!r}] is a choice: give a list, got {entry!r}")
        low, high, scale = checked_range(name, entry)
        if name == "tau_f" and low < dt:
            raise InvalidInputError(
                f"space['tau_f'] starts at {low:g} s, below the control period {dt:g} s "
                "(the DSC filter needs tau_f >= dt)"
            )
        return (low, high, scale)
    if isinstance(entry, list):
        if not entry:
            raise InvalidInputError(f"space[{name!r}] is an empty list of choices")
        if name == "anti_windup":
            bad = [c for c in entry if c not in ANTI_WINDUP_CHOICES]
            if bad:
                raise InvalidInputError(
                    f"space['anti_windup'] choices {bad} are unknown; choose from "
                    f"{list(ANTI_WINDUP_CHOICES)}"
                )
        for choice in entry:
            if name in GAIN_PARAMETERS or name == "epsilon":
                _checked(name, choice, dt)  # a number, tau_f >= dt
            _point({name: choice})  # each choice is a value the controller takes
        return list(entry)
    if name in GAIN_PARAMETERS or name == "epsilon":
        if not is_number(entry):
            raise InvalidInputError(
                f"space[{name!r}] must be a number, a range (low, high[, 'log'|'linear']) or a "
                f"list of choices, got {type(entry).__name__} {entry!r}"
            )
        if name == "tau_f" and float(entry) < dt:
            raise InvalidInputError(
                f"space['tau_f'] = {float(entry):g} s is below the control period {dt:g} s "
                "(the DSC filter needs tau_f >= dt)"
            )
    _point({name: entry})
    return entry


def _anti_windup(value: Any) -> Any:
    return {"none": None, "true": True}.get(value, value) if isinstance(value, str) else value


def controller_of(point: Mapping[str, Any]) -> tuple[AfbdscGains, AfbdscSettings]:
    """The gains and settings of a point of the space (missing names: the paper's)."""
    return _point(point)


def _point(point: Mapping[str, Any]) -> tuple[AfbdscGains, AfbdscSettings]:
    gains: dict[str, Any] = {}
    for name, fields in GAIN_PARAMETERS.items():
        if name in point:
            value = point[name]
            if not is_number(value):
                raise InvalidInputError(
                    f"space: {name} must be a number, got {type(value).__name__} {value!r}"
                )
            gains.update(dict.fromkeys(fields, float(value)))
    settings: dict[str, Any] = {}
    for name in SETTING_PARAMETERS:
        if name in point:
            value = point[name]
            settings[name] = _anti_windup(value) if name == "anti_windup" else value
    try:
        return AfbdscGains(**gains), AfbdscSettings(**settings)
    except (InvalidInputError, TypeError, ValueError) as exc:
        raise InvalidInputError(f"space: the point {dict(point)!r} is refused: {exc}") from exc


def gains_of(controller: str, point: Mapping[str, Any]) -> tuple[Any, AfbdscSettings | None]:
    """``(gains, settings)`` of ``controller`` at a point of its space (missing: defaults).

    The AFBDSC and BAFC: ``(AfbdscGains, AfbdscSettings)`` (:func:`controller_of`); a
    controller with its own gains class: ``(SlotineLiGains(...), None)`` and the like.
    """
    cls = gains_class_of(controller)
    if cls is None:
        return _point(point)
    return gains_at(cls, controller, point), None


def spec_of(controller: str, point: Mapping[str, Any]) -> ControllerSpec:
    """The :class:`~afbdsc_nlink.control.spec.ControllerSpec` a trial at ``point`` runs.

    Its gains and settings for the AFBDSC and BAFC; every field of its gains class as its
    options for the others (the values checked and made floats by the class).
    """
    gains, settings = gains_of(controller, point)
    if settings is not None:
        return ControllerSpec(controller, gains, settings)
    return ControllerSpec(controller, options=dataclasses.asdict(gains))


def _defaults(controller: str) -> dict[str, Any]:
    """The first trial's values: the paper's, or the defaults of the controller's gains."""
    cls = gains_class_of(controller)
    if cls is None:
        return _PAPER
    return {f.name: f.default for f in dataclasses.fields(cls)}


def paper_point(space: Mapping[str, Any], controller: str = "afbdsc") -> dict[str, Any] | None:
    """The paper's values of the searched parameters (enqueued as trial 0), or None.

    For a controller with its own gains class, its documented defaults (what
    :class:`~afbdsc_nlink.control.SlotineLiGains` () holds). None when a searched range or
    list of choices does not hold that value (a narrowed ``space=``): the first trial is
    then sampled like the others.
    """
    defaults = _defaults(controller)
    point = {}
    for name, entry in space.items():
        paper = defaults[name]
        if isinstance(entry, tuple):
            if not entry[0] <= paper <= entry[1]:
                return None
        elif isinstance(entry, list):
            if paper not in entry:
                return None
        else:
            continue
        point[name] = paper
    return point


def suggest(trial: Any, space: Mapping[str, Any]) -> dict[str, Any]:
    """A point of ``space`` drawn by an Optuna trial (fixed entries as they are)."""
    point: dict[str, Any] = {}
    for name, entry in space.items():
        if isinstance(entry, tuple):
            low, high, scale = entry
            point[name] = trial.suggest_float(name, low, high, log=scale == "log")
        elif isinstance(entry, list):
            point[name] = trial.suggest_categorical(name, entry)
        else:
            point[name] = entry
    return point


def default_space_of(controller: str) -> dict[str, Any]:
    """The default search space of ``controller``: its registry entry's ``tune_space``.

    A controller without one (the AFBDSC and BAFC) has :data:`DEFAULT_SPACE`. The others keep
    theirs with their class (``afbdsc_nlink.control.slotine_li:TUNE_SPACE``), in this module's
    vocabulary; a copy is returned.

    Raises
    ------
    InvalidInputError
        For an unknown controller (with the choices).
    """
    entry = controller_entry(controller)
    if entry.tune_space is None:
        return dict(DEFAULT_SPACE)
    return tune_space_of(controller)
