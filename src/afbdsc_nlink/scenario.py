"""What is run, as one object: :class:`Scenario`, and the one alias table of its shorthands.

A scenario is the robot, the reference, the horizon, the controller(s), the timing, the plant
(the :class:`~afbdsc_nlink.sim.uncertainty.Uncertainty` or one plant's shorthands), the
initial state, the torque limit and the engine. ``track``, ``sweep`` and ``tune`` take the
same object; beside it each takes only what is its own (how many runs, which seed, where to
run, where to store, how to report progress).

The flat calls (``track(robot, q_d, duration, model_error=0.2, dt=2e-3)``) build a scenario
through :func:`scenario_of` and the one alias table :data:`ALIASES` (in the spirit of
python-control's one table of keyword aliases): a shorthand means the same in every verb and
is refused, naming both, beside the field it shorthands.

Adding a field (``sensing``, ``actuation`` are such fields) is one field here
(with ``metadata={"kind": TheClass}``: checked by type, None allowed) and, for each of its
shorthands, one entry of ``ALIASES`` (``"noise": ("sensing", Sensing)``): the flat calls
of every verb then take it (``docs/architecture.md``).
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._validate import choice, meta, number, vector
from .control.base import Controller
from .control.spec import ControllerSpec
from .errors import InvalidInputError
from .model import NominalModel
from .registry import engine_entry, engine_names
from .scenario_checks import controllers, error, fold_controller, fold_reference, torque_limit_form
from .sim.actuation import Actuation
from .sim.plant import check_plant
from .sim.plant_spec import refuse_friction
from .sim.sensing import Sensing
from .sim.timing import Timing
from .sim.uncertainty import Friction, Uncertainty

__all__ = ["ALIASES", "NOT_GIVEN", "Scenario", "scenario_of"]


@dataclass(frozen=True, eq=False)
class Scenario:
    """Everything a closed-loop run (or a study's runs) is made of; frozen, checked when made.

    Parameters
    ----------
    robot : str, path or NominalModel
        What :func:`~afbdsc_nlink.model.load_robot` accepts (``"two_link"``, ``"ur5"``, a
        URDF path), or a model object (a :class:`~afbdsc_nlink.model.Robot` pickles).
    reference : Reference, callable, (t, q) samples, constant (n,) or None
        ``q_d``; None: :func:`~afbdsc_nlink.sim.reference_input.default_reference`.
    duration : float
        Horizon of every run [s], a whole number of control periods (default 10 s).
    controller : str, ControllerSpec, Controller, several names/specs, or "all"
        Stored as a tuple of :class:`~afbdsc_nlink.control.spec.ControllerSpec` (or the one
        controller object ``track`` may drive). ``track`` and ``tune`` run one; ``sweep``
        runs each (``"all"``: every batched one).
    timing : Timing
        Control period, plant step, metrics window and log (``dt``, ``plant_dt``,
        ``t_settle``, ``log_every`` are its shorthands).
    uncertainty : Uncertainty, optional
        The plant(s): constants for ``track`` (one plant), ranges or values for ``sweep`` and
        ``tune`` (default: the nominal plant).
    model_error, disturbance, friction : optional
        One plant's shorthands (``track``): see
        :func:`~afbdsc_nlink.sim.plant_spec.plant_specs`. In a study ``disturbance`` is a function,
        the shape each run's amplitude scales.
    disturbance_level : {"acceleration", "torque"}
        ``f = M0(q) d`` (the paper) or ``f = d``.
    plant : Plant, optional
        A plant of yours to drive (``track``), instead of one the engine builds.
    q0, dq0 : (n,), optional
        Initial state (default: on the reference).
    torque_limit : (n,), "urdf" or None
        Actuator saturation [N·m]; None (the default in every verb): no limit, and one
        :class:`~afbdsc_nlink.errors.TorqueLimitWarning` if a run asked more than the URDF's
        effort limits.
    engine : {"pinocchio", "mujoco"}
        The physics engine of the plant (a registry entry).
    label : str
        A name of the run (in ``result.info``).
    info : mapping
        Extra JSON-able entries for ``result.info``.
    sensing : Sensing, optional
        What the controller measures (:mod:`~afbdsc_nlink.sim.sensing`); None: the true state
        at once. In a study each run draws its own noise (``Sensing.for_run``).
    actuation : Actuation, optional
        What the actuators make of the command (:mod:`~afbdsc_nlink.sim.actuation`); None:
        the command reaches the joints as it is.
    torque_rate_limit : (n,) or None
        The robot's torque-rate limit [N·m/s] that ``rate_exceeded_fraction`` counts against
        (a metric, not applied: ``Actuation(rate_limit=...)`` applies one); None: the robot's
        own (``Robot.torque_rate_limit``, Panda's 1000), none if unknown.
    error_bound, torque_bound : float, optional
        A run whose true ``|q − q_d|`` [rad] reaches ``error_bound`` or whose commanded
        ``|τ|`` [N·m] exceeds ``torque_bound`` is diverged (``diverged_at``), whatever it saw.

    Raises
    ------
    InvalidInputError
        With ``.field`` the dotted field refused (``"timing.dt"``, ``"duration"``).
    """

    robot: str | os.PathLike[str] | NominalModel
    reference: Any = None
    duration: float = field(
        default=10.0, metadata=meta("horizon, a whole number of control periods", "s", 0.0)
    )
    controller: Any = "afbdsc"
    timing: Timing = field(default_factory=Timing, metadata={"kind": Timing})
    uncertainty: Uncertainty | None = field(default=None, metadata={"kind": Uncertainty})
    model_error: Any = None
    disturbance: Any = None
    disturbance_level: str = "acceleration"
    friction: Friction | tuple[float, float] | None = None
    plant: Any = None
    q0: Any = None
    dq0: Any = None
    torque_limit: Any = None
    engine: str = "pinocchio"
    label: str = ""
    info: Mapping[str, Any] = field(default_factory=dict)
    sensing: Sensing | None = field(default=None, metadata={"kind": Sensing})
    actuation: Actuation | None = field(default=None, metadata={"kind": Actuation})
    torque_rate_limit: Any = field(
        default=None, metadata=meta("torque-rate limit the rate metrics count", "N·m/s", 0.0)
    )
    error_bound: float | None = field(
        default=None, metadata=meta("true |q - q_d| at which a run is diverged", "rad", 0.0)
    )
    torque_bound: float | None = field(
        default=None, metadata=meta("commanded |tau| at which a run is diverged", "N·m", 0.0)
    )

    def __post_init__(self) -> None:
        if not isinstance(self.robot, str | os.PathLike | NominalModel):
            raise error(
                "robot", self.robot,
                "robot must be a name, a URDF path or a model (load_robot)",
            )  # fmt: skip
        number("duration", self.duration, minimum=0.0, unit="s")
        for f in dataclasses.fields(self):  # the fields of a kind: that class or None
            kind = f.metadata.get("kind")
            value = getattr(self, f.name)
            if kind is not None and value is not None and not isinstance(value, kind):
                article = "an" if kind.__name__[0] in "AEIOU" else "a"
                raise error(f.name, value, f"{f.name} must be {article} {kind.__name__}(...)")
        object.__setattr__(self, "controller", controllers(self.controller))
        object.__setattr__(self, "torque_limit", torque_limit_form(self.torque_limit))
        choice("disturbance_level", self.disturbance_level, ("acceleration", "torque"))
        choice("engine", self.engine, engine_names())
        for name in ("q0", "dq0"):
            if getattr(self, name) is not None:
                vector(name, getattr(self, name))
        if self.friction is not None and not engine_entry(self.engine).friction:
            refuse_friction(self.engine, "friction", self.friction)
        if self.plant is not None:
            check_plant(self.plant)
            given = [k for k in ("model_error", "disturbance", "friction", "uncertainty")
                     if getattr(self, k) is not None]  # fmt: skip
            if given:
                raise error(
                    "plant", self.plant,
                    f"Give either plant= or {'/'.join(given)} (which build the plant), not both",
                )  # fmt: skip
            if self.engine != "pinocchio":
                raise error(
                    "plant", self.plant,
                    f"Give either plant= or engine={self.engine!r} (which builds the plant), "
                    "not both",
                )  # fmt: skip
        if not isinstance(self.label, str):
            raise error("label", self.label, "label must be a string")
        info = {} if self.info is None else self.info
        if not isinstance(info, Mapping):
            raise error("info", info, f"info must be a mapping, got {type(info).__name__}:")
        object.__setattr__(self, "info", dict(info))
        if self.torque_rate_limit is not None:
            rate = vector("torque_rate_limit", self.torque_rate_limit)
            if not np.all(rate > 0):
                raise error(
                    "torque_rate_limit", self.torque_rate_limit,
                    "torque_rate_limit must be values > 0 N·m/s (one for all joints or one each)",
                )  # fmt: skip
            object.__setattr__(self, "torque_rate_limit", tuple(float(v) for v in rate))
        for name, unit in (("error_bound", "rad"), ("torque_bound", "N·m")):
            if getattr(self, name) is not None:
                object.__setattr__(
                    self, name, number(name, getattr(self, name), minimum=0.0, unit=unit)
                )

    @property
    def specs(self) -> tuple[ControllerSpec, ...]:
        """The controllers as specs (a controller object: refused, naming it)."""
        if isinstance(self.controller, Controller):
            raise error(
                "controller", self.controller,
                "a controller object runs in track only; give a name or a ControllerSpec",
            )  # fmt: skip
        return tuple(self.controller)

    def replace(self, **changes: Any) -> Scenario:
        """A new scenario with some fields (or their shorthands) changed, checked again."""
        return _replaced(self, changes)

    def describe(self) -> dict[str, Any]:
        """The fields as short JSON-able text (for a log or a report)."""
        from ._describe import describe

        return {f.name: describe(getattr(self, f.name)) for f in dataclasses.fields(self)}


#: A keyword's absence (``None`` is a value: the default reference).
NOT_GIVEN: Any = type("NotGiven", (), {"__repr__": lambda self: "NOT_GIVEN"})()


#: Every shorthand of the package's verbs: ``name -> (field, class)``. A shorthand of a field
#: of a dataclass kind builds that class from the shorthands given (``dt=2e-3`` is
#: ``timing=Timing(dt=2e-3)``); one with class None has its own fold (:data:`_FOLDS`).
ALIASES: dict[str, tuple[str, type | None]] = {
    "q_d": ("reference", None),
    "controllers": ("controller", None),
    "gains": ("controller", None),
    "settings": ("controller", None),
    "controller_options": ("controller", None),
    "dt": ("timing", Timing),
    "plant_dt": ("timing", Timing),
    "t_settle": ("timing", Timing),
    "log_every": ("timing", Timing),
}


#: The folds of the shorthands of class None: ``fold(current value, shorthands given)``.
_FOLDS: dict[str, Callable[[Any, dict[str, Any]], Any]] = {
    "reference": fold_reference,
    "controller": fold_controller,
}

#: The fields whose value beside their shorthands is allowed: a controller *name* with its
#: gains is the shorthand's own subject (a ControllerSpec beside them is refused by the fold).
_BESIDE_OK = {"controller"}


def scenario_of(
    scenario: Scenario | str | os.PathLike[str] | NominalModel,
    q_d: Any = NOT_GIVEN,
    duration: Any = NOT_GIVEN,
    /,
    **given: Any,
) -> Scenario:
    """The :class:`Scenario` of a verb's call: the object itself, or one its flat form builds.

    Parameters
    ----------
    scenario : Scenario, or the robot of a flat call
        A scenario is taken as it is: ``q_d``, ``duration``, fields and shorthands are refused
        beside it, naming both (``scenario.replace(...)`` makes the one you mean).
    q_d, duration : optional
        The flat call's reference (None: the robot's default) and horizon [s].
    **given
        Fields of :class:`Scenario` and shorthands of :data:`ALIASES`.

    Raises
    ------
    InvalidInputError
        For an unknown keyword (the fields and the shorthands listed), a shorthand beside the
        field it shorthands (both named), or a refused value (``.field`` names it).
    """
    flat = {k: v for k, v in (("q_d", q_d), ("duration", duration)) if v is not NOT_GIVEN}
    if isinstance(scenario, Scenario):
        extra = {**flat, **given}
        if extra:
            name = next(iter(extra))
            what = "shorthand" if name in ALIASES else "field"
            raise error(
                name, extra[name],
                f"Give either a Scenario or its {what} {name}=, not both; "
                f"scenario.replace({name}=...) makes the one you mean",
            )  # fmt: skip
        return scenario
    _unknown(given)
    if "reference" in given and "q_d" in flat:
        raise error("reference", given["reference"], "Give either q_d or reference=, not both")
    return _build({"robot": scenario}, {**given, **flat})


def _build(base: dict[str, Any], given: dict[str, Any]) -> Scenario:
    """A scenario of ``base``'s fields, with ``given``'s fields and shorthands folded in."""
    fields = {k: v for k, v in given.items() if k not in ALIASES}
    by_target: dict[str, dict[str, Any]] = {}
    for name, value in given.items():
        if name not in ALIASES:
            continue
        target = ALIASES[name][0]
        if value is None and name not in ("q_d", "controllers"):
            continue  # None: the default (as the flat verbs always took it)
        by_target.setdefault(target, {})[name] = value
    for target, part in by_target.items():
        if target in fields and target not in _BESIDE_OK:
            name = next(iter(part))
            raise error(
                name, part[name], f"Give either {target}= or its shorthand {name}=, not both"
            )
    values = {**base, **fields}
    for target, part in by_target.items():
        cls = ALIASES[next(iter(part))][1]
        current = values.get(target)
        if cls is None:
            if target == "controller" and "controller" in base and "controllers" not in part:
                if "controller" not in fields and isinstance(current, tuple):
                    raise error(
                        next(iter(part)), part[next(iter(part))],
                        "replace(gains=..., settings=..., controller_options=...) needs the "
                        "controller(s) they are for: replace(controller=name, gains=...)",
                    )  # fmt: skip
            if target == "controller" and "controller" in fields and "controllers" in part:
                raise error(
                    "controllers",
                    part["controllers"],
                    "Give either controller= or controllers=, not both",
                )
            values[target] = _FOLDS[target](_default(target) if current is None else current, part)
        else:
            try:
                values[target] = (
                    dataclasses.replace(current, **part) if current is not None else cls(**part)
                )
            except InvalidInputError as exc:
                raise exc.within(target) from None
    try:
        return Scenario(**values)
    except TypeError as exc:  # a missing robot, say
        raise InvalidInputError(f"Scenario: {exc}") from None


def _default(name: str) -> Any:
    f = next(f for f in dataclasses.fields(Scenario) if f.name == name)
    if f.default is dataclasses.MISSING and f.default_factory is not dataclasses.MISSING:
        return f.default_factory()
    return f.default


def _unknown(given: Mapping[str, Any]) -> None:
    names = {f.name for f in dataclasses.fields(Scenario)}
    bad = sorted(set(given) - names - set(ALIASES))
    if bad:
        raise InvalidInputError(
            f"Unknown keyword(s) {bad}: a scenario's fields are {sorted(names - {'robot'})} and "
            f"their shorthands {sorted(ALIASES)}",
            field=bad[0], value=given[bad[0]],
        )  # fmt: skip


def _replaced(scenario: Scenario, changes: dict[str, Any]) -> Scenario:
    """``scenario.replace(**changes)``: fields and shorthands folded in, checked again."""
    _unknown(changes)
    return _build({f.name: getattr(scenario, f.name) for f in dataclasses.fields(Scenario)},
                  changes)  # fmt: skip
