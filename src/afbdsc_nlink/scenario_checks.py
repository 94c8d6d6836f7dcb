"""The checks of a scenario's fields, the folds of its shorthands, and the rules of its numbers.

Each rule a run's numbers obey is here once, and every verb calls it from here: the whole
number of control periods (:func:`whole_periods`) and the metrics window of a study
(:func:`settle_window`); the controllers' form (:func:`controllers`) and the torque limit's
(:func:`torque_limit_form`).
"""

from __future__ import annotations

import inspect
from collections.abc import Iterable, Mapping
from typing import Any

from ._validate import vector
from .control.base import Controller
from .control.gains import AfbdscGains, AfbdscSettings
from .control.spec import ControllerSpec, as_spec
from .errors import InvalidInputError
from .registry import CONTROLLER_ENTRIES, controller_entry

__all__ = [
    "check_progress",
    "controllers",
    "error",
    "fold_controller",
    "fold_reference",
    "settle_window",
    "torque_limit_form",
    "whole_periods",
]


def error(name: str, value: Any, message: str) -> InvalidInputError:
    """The error of field ``name``: the message, then the value (after a colon, or ``got``)."""
    tail = f" {_short(value)}" if message.endswith(":") else f", got {_short(value)}"
    return InvalidInputError(message + tail, field=name, value=value)


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 80 else f"{type(value).__name__} {text[:60]}..."


def controllers(value: Any) -> tuple[ControllerSpec, ...] | Controller:
    """One controller object, or the controllers as a tuple of specs (distinct keys)."""
    if isinstance(value, Controller):
        return value
    if isinstance(value, str) and value == "all":
        value = [e.name for e in CONTROLLER_ENTRIES.values() if e.batched]
    elif isinstance(value, str | ControllerSpec):
        value = [value]
    if not isinstance(value, Iterable):
        raise error(
            "controller", value,
            "controllers must be names or ControllerSpecs (or 'all', or one Controller object)",
        )  # fmt: skip
    items = list(value)
    if not items:
        raise error("controller", value, "controller is empty; name at least one")
    specs = []
    for item in items:
        if not isinstance(item, str | ControllerSpec):
            raise error(
                "controller", item, "controllers must be names or ControllerSpecs (a Controller "
                "object runs alone)",
            )  # fmt: skip
        try:
            specs.append(as_spec(item))
        except InvalidInputError as exc:
            raise exc.within("controller") from None
    keys = [spec.key for spec in specs]
    if len(set(keys)) != len(keys):
        twice = sorted({k for k in keys if keys.count(k) > 1})
        raise error(
            "controller", value,
            f"controllers names {twice} twice ({keys}); two specs of one controller need "
            "labels of their own: ControllerSpec(name, gains=..., label='...')",
        )  # fmt: skip
    return tuple(specs)


def torque_limit_form(value: Any) -> str | tuple[float, ...] | None:
    """None, ``"urdf"`` or finite values (a tuple); their sign and size: ``torque_limit_of``."""
    if value is None or (isinstance(value, str) and value == "urdf"):
        return value
    if isinstance(value, str):
        raise error("torque_limit", value, "torque_limit must be limits [N·m], 'urdf' or None")
    return tuple(float(v) for v in vector("torque_limit", value))  # > 0: torque_limit_of


def fold_reference(current: Any, given: dict[str, Any]) -> Any:
    """The reference ``q_d`` names (checked by the run, which knows the robot)."""
    return given["q_d"]


def fold_controller(current: Any, given: dict[str, Any]) -> Any:
    """The specs of a name (or names) with the shorthands of the controllers that take them.

    ``controller_options`` is one controller's options, or a mapping per controller name.
    """
    names = given.get("controllers", current)
    extra = [k for k in given if k != "controllers"]
    if isinstance(names, Controller) and extra:
        raise error(
            extra[0],
            given[extra[0]],
            "Pass gains, settings and options to the controller object itself",
        )
    if isinstance(names, ControllerSpec) and extra:  # the spec's own rule, said by it
        try:
            as_spec(
                names, given.get("gains"), given.get("settings"), given.get("controller_options")
            )
        except InvalidInputError as exc:
            exc.field, exc.value = extra[0], given[extra[0]]
            raise
    if isinstance(names, Controller):
        return names
    if not isinstance(names, str | ControllerSpec) and isinstance(names, Iterable):
        names = list(names)  # a generator is read once
    gains, settings = given.get("gains"), given.get("settings")
    for key, cls in (("gains", AfbdscGains), ("settings", AfbdscSettings)):
        if given.get(key) is not None and not isinstance(given[key], cls):
            raise error(key, given[key], f"{key} must be {cls.__name__}(...)")
    specs = controllers(names)
    assert not isinstance(specs, Controller)
    plain = [s.name for s in specs]
    options = given.get("controller_options") or {}
    if not isinstance(options, Mapping):
        raise error(
            "controller_options", options,
            f"controller_options must be a mapping, got {type(options).__name__}:",
        )  # fmt: skip
    if options and any(isinstance(v, Mapping) or k in CONTROLLER_ENTRIES
                       for k, v in options.items()):  # fmt: skip
        for k, v in options.items():  # per controller name
            if not isinstance(v, Mapping):
                raise error(
                    "controller_options", options,
                    f"controller_options[{k!r}] must be a mapping of options (kp=..., kd=...)",
                )  # fmt: skip
        per_name = {k: dict(v) for k, v in options.items()}
    else:  # one controller's options
        per_name = {plain[0]: dict(options)} if options else {}
    for name in per_name:
        if name not in plain:
            raise error(
                "controller_options", options,
                f"controller_options names {name!r}, which is not among the controllers "
                f"{plain}; give one controller's options, or a mapping per controller name",
            )  # fmt: skip
    takers = [s.name for s in specs if controller_entry(s.name).takes_gains]
    if (gains is not None or settings is not None) and not takers:
        raise error(
            "gains" if gains is not None else "settings", gains or settings,
            f"gains and settings are for the controllers that take them; the controllers are "
            f"{plain}",
        )  # fmt: skip
    out = []
    for spec, item in zip(specs, _as_list(names), strict=True):
        if isinstance(item, ControllerSpec):  # a spec carries its own parameters
            if spec.name in per_name:
                raise error(
                    "controller_options",
                    options,
                    f"{item!r} carries its own options; give them to the ControllerSpec",
                )
            out.append(spec)
            continue
        takes = spec.name in takers
        try:
            out.append(as_spec(spec.name, gains if takes else None, settings if takes else None,
                               per_name.get(spec.name)))  # fmt: skip
        except InvalidInputError as exc:
            raise (exc if exc.field else exc.within("controller_options")) from None
    return tuple(out)


def _as_list(names: Any) -> list[Any]:
    if isinstance(names, str) and names == "all":
        return [e.name for e in CONTROLLER_ENTRIES.values() if e.batched]
    return [names] if isinstance(names, str | ControllerSpec) else list(names)


def check_progress(progress: Any, *, bar: bool) -> None:
    """The one shape of a verb's progress callback: ``progress(done, total)``.

    ``done`` of ``total`` control periods (``track``), runs (``sweep``) or trials (``tune``).
    None: no report; with ``bar`` (``sweep``, ``tune``) also True or False (a bar, or the log
    lines, or nothing). Raises :class:`InvalidInputError` with ``.field`` ``"progress"``.
    """
    if progress is None or (bar and isinstance(progress, bool)):
        return
    kinds = "True, False or a callable(done, total)" if bar else "None or a callable(done, total)"
    if not callable(progress):
        raise InvalidInputError(
            f"progress must be {kinds}, got {progress!r}", field="progress", value=progress
        )
    try:
        signature = inspect.signature(progress)
    except (TypeError, ValueError):  # a builtin without a signature: trusted
        return
    try:
        signature.bind(0, 0)
    except TypeError:
        raise InvalidInputError(
            f"progress must be a callable(done, total), got "
            f"{getattr(progress, '__qualname__', progress)!r} with signature {signature}",
            field="progress",
            value=progress,
        ) from None


def whole_periods(duration: float, dt: float) -> int:
    """The control periods of ``duration`` [s] at ``dt`` [s]; refused unless a whole number >= 1.

    At most 2^53 of them: past that a float no longer tells two whole numbers apart.

    The tolerance, 1e-6 of a period per period: far below any horizon a user means (0.6 s at
    dt = 1 s is 0.6 periods), above float32 rounding of the duration (``np.float32(0.05)`` is
    0.05 + 7e-10).
    """
    periods = duration / dt
    if periods > 2.0**53:  # past a float's whole numbers: no run can count its periods
        raise InvalidInputError(
            f"duration {duration:g} s at dt = {dt:g} s is {periods:.3g} control periods, more "
            "than 2^53 (past the whole numbers a float counts)",
            field="duration", value=duration,
        )  # fmt: skip
    if periods < 1 or abs(periods - round(periods)) > 1e-6 * max(1.0, periods):
        raise InvalidInputError(
            f"duration {duration} s is not a whole number of control periods dt = {dt} s "
            f"({periods:.6g} periods)",
            field="duration", value=duration,
        )  # fmt: skip
    return round(periods)


def settle_window(t_settle: float, duration: float) -> None:
    """A study's metrics window must start before its runs end (else every error is empty)."""
    if t_settle >= duration:
        raise InvalidInputError(
            f"t_settle = {t_settle:g} s is not before the end of the runs ({duration:g} s): "
            "every error metric would be empty; give a longer duration or a smaller t_settle",
            field="timing.t_settle", value=t_settle,
        )  # fmt: skip
