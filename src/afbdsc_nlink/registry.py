"""The controllers and the physics engines by name, with what each can do.

This module imports nothing but the standard library and :mod:`afbdsc_nlink.errors`, so the
command line lists the names, and builds its ``--help``, without importing numpy. A
controller's class is imported only when it is built
(:func:`~afbdsc_nlink.control.make_controller`), from the entry's ``target``.

Everything that names controllers or engines reads them here: the controller factories of
:data:`~afbdsc_nlink.control.CONTROLLERS`, the ``engine`` choices of a run, ``track``'s and
``sweep``'s options, the paper's cases. What a caller needs to know about a controller is a
capability of its entry, never its name: ``controller_entry(name).takes_gains`` (it accepts
``gains=AfbdscGains``, ``settings=AfbdscSettings``), ``.options`` (its keyword options),
``.adaptive`` (``theta_norm`` is meaningful), ``.batched`` (it runs in a sweep), ``.proven``
(Theorem 1 is its proof: ``certify`` checks its runs).

Adding a controller is one new module plus one entry. Write the class, a
:class:`~afbdsc_nlink.control.Controller` whose ``name`` is the entry's name and whose
constructor takes ``(model, dt=..., **options)`` (plus ``gains=``, ``settings=`` if it
``takes_gains``), e.g. in ``src/afbdsc_nlink/control/sliding.py``; then add to
:data:`CONTROLLER_ENTRIES`::

    ControllerEntry(
        name="sliding",
        target="afbdsc_nlink.control.sliding:SlidingMode",
        summary="sliding-mode control on the nominal model",
        adaptive=False,
        takes_gains=False,
        options=("lam", "k"),
        batched=False,  # True if its class sets batch_axis (torque on (B, n) states)
    ),

``make_controller("sliding", robot, lam=5.0)``, ``track(..., controller="sliding")`` and
``afbdsc-nlink track --controllers sliding`` then work, and its unknown options are refused
by name. Adding an engine is likewise a module holding its plant (as
:mod:`afbdsc_nlink.sim.mujoco_plant` holds :class:`~afbdsc_nlink.sim.mujoco_plant.MujocoPlant`)
and the function that builds them (one per sampled plant, as
:func:`~afbdsc_nlink.sim.mujoco_engine.mujoco_plants` does), plus one :class:`EngineEntry` in
:data:`ENGINE_ENTRIES`::

    EngineEntry(
        name="bullet",
        summary="PyBullet stepping the same URDF",
        extra="bullet",
        target="afbdsc_nlink.sim.bullet_plant:bullet_plants",
    ),

``track(..., engine="bullet")`` and ``sweep(..., engine="bullet")`` then run on it.
"""

from __future__ import annotations

import difflib
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import TypeVar

from .errors import InvalidInputError

__all__ = [
    "CONTROLLER_ENTRIES",
    "ENGINE_ENTRIES",
    "ControllerEntry",
    "EngineEntry",
    "controller_entry",
    "controller_names",
    "engine_entry",
    "engine_names",
]

#: Keywords every controller factory takes itself; no entry lists them among its options.
_RESERVED = frozenset(("model", "dt", "gains", "settings"))


@dataclass(frozen=True)
class ControllerEntry:
    """One controller: its name, where its class lives, and what it can do.

    Parameters
    ----------
    name : str
        The name runs and the command line use (``"afbdsc"``); the class's ``name``.
    target : str
        ``"module:Class"``, e.g. ``"afbdsc_nlink.control.afbdsc:AFBDSC"``; imported on use.
    summary : str
        One line for ``--help`` and listings.
    adaptive : bool
        It has adaptive weights (its ``theta_norm`` is meaningful).
    takes_gains : bool
        It accepts ``gains=AfbdscGains`` and ``settings=AfbdscSettings``.
    options : tuple of str
        Its other keyword options (``("kp", "kd")``); any other is refused.
    batched : bool
        :func:`~afbdsc_nlink.control.batch.batched` has a form of it (it runs in a sweep).
    proven : bool
        The paper's Theorem 1 is its proof: :func:`~afbdsc_nlink.theorem.certify` checks
        its runs (the AFBDSC's; the default False for any other).
    gains : str or None
        ``"module:Class"`` of the frozen dataclass whose fields are its ``options`` (each
        with ``unit``, ``help``, ``minimum``, ``strict`` in its field metadata, read by the
        command line), or None (the AFBDSC's ``AfbdscGains`` go by ``takes_gains``).
    tune_space : str or None
        ``"module:NAME"`` of its default tune search space (a dict of the tuner's
        vocabulary, with the controller), or None (the tuner's own for the AFBDSC).
    """

    name: str
    target: str
    summary: str
    adaptive: bool
    takes_gains: bool
    options: tuple[str, ...]
    batched: bool
    proven: bool = False
    gains: str | None = None
    tune_space: str | None = None

    def __post_init__(self) -> None:
        if not (isinstance(self.name, str) and self.name.isidentifier()):
            raise InvalidInputError(
                f"a controller's name must be an identifier (e.g. 'afbdsc'), got {self.name!r}"
            )
        _check_target(self.name, self.target)
        if not isinstance(self.options, tuple) or not all(
            isinstance(o, str) and o.isidentifier() for o in self.options
        ):
            raise InvalidInputError(
                f"controller {self.name!r}: options must be a tuple of keyword names, got "
                f"{self.options!r}"
            )
        for label in ("gains", "tune_space"):
            value = getattr(self, label)
            if value is not None:
                _check_target(self.name, value, label)
        reserved = sorted(_RESERVED & set(self.options))
        if reserved:
            raise InvalidInputError(
                f"controller {self.name!r}: options {reserved} are not options (model and dt "
                "go to every controller, gains and settings to those that take_gains)"
            )

    @property
    def module(self) -> str:
        """The module of :attr:`target` (``"afbdsc_nlink.control.afbdsc"``)."""
        return self.target.partition(":")[0]

    @property
    def attribute(self) -> str:
        """The class's name in :attr:`module` (``"AFBDSC"``)."""
        return self.target.partition(":")[2]


@dataclass(frozen=True)
class EngineEntry:
    """One physics engine a run can build its plant with.

    Parameters
    ----------
    name : str
        ``"pinocchio"``, ``"mujoco"``.
    summary : str
        One line for ``--help`` and listings.
    extra : str or None
        The optional dependency (``pip install "afbdsc-nlink[EXTRA]"``) it needs, or None.
    target : str
        ``"module:function"``: the function that builds its plants,
        ``plants(robot, draws, *, model_error, disturbance, disturbance_level, friction)``,
        one per :class:`~afbdsc_nlink.sim.uncertainty.PlantDraw`, as something the
        simulation loop steps (e.g. ``"afbdsc_nlink.sim.mujoco_engine:mujoco_plants"``); it
        reads its arguments with :func:`~afbdsc_nlink.sim.plant_spec.plant_specs` (one
        ``PlantSpec`` per plant, the shorthands checked there) and builds from those.
    friction : bool
        Whether its plant models our joint friction (``Friction``, the uncertainty's
        ``viscous_friction``/``coulomb_friction``); runs asking for it elsewhere are refused.
    """

    name: str
    summary: str
    extra: str | None
    target: str
    friction: bool = True

    @property
    def module(self) -> str:
        """The module of :attr:`target`."""
        return self.target.partition(":")[0]

    @property
    def attribute(self) -> str:
        """The function's name in :attr:`module`."""
        return self.target.partition(":")[2]

    def __post_init__(self) -> None:
        if not (isinstance(self.name, str) and self.name.isidentifier()):
            raise InvalidInputError(
                f"an engine's name must be an identifier (e.g. 'mujoco'), got {self.name!r}"
            )
        module, colon, attribute = (
            self.target.partition(":") if isinstance(self.target, str) else ("", "", "")
        )
        if not (colon and _is_dotted(module) and attribute.isidentifier()):
            raise InvalidInputError(
                f"engine {self.name!r}: target must be 'package.module:function', got "
                f"{self.target!r}"
            )


def _is_dotted(text: str) -> bool:
    return bool(text) and all(part.isidentifier() for part in text.split("."))


def _check_target(name: str, target: object, label: str = "target") -> None:
    module, colon, attribute = target.partition(":") if isinstance(target, str) else ("", "", "")
    if not (colon and _is_dotted(module) and attribute.isidentifier()):
        what = "Class" if label == "target" else "NAME"
        raise InvalidInputError(
            f"controller {name!r}: {label} must be 'package.module:{what}', got {target!r}"
        )


_Entry = TypeVar("_Entry", ControllerEntry, EngineEntry)


def _table(entries: tuple[_Entry, ...]) -> dict[str, _Entry]:
    table: dict[str, _Entry] = {}
    for entry in entries:
        if entry.name in table:
            raise InvalidInputError(f"two entries are named {entry.name!r}")
        table[entry.name] = entry
    return table


_CONTROLLERS = (
    ControllerEntry(
        name="afbdsc",
        target="afbdsc_nlink.control.afbdsc:AFBDSC",
        summary="the paper's adaptive fuzzy backstepping dynamic-surface control (eqs. 16–26)",
        adaptive=True,
        takes_gains=True,
        options=(),
        batched=True,
        proven=True,  # Theorem 1 (eqs. 27–37) is its proof: certify checks its runs
    ),
    ControllerEntry(
        name="bafc",
        target="afbdsc_nlink.control.afbdsc:BAFC",
        summary="the paper's comparison: backstepping adaptive fuzzy control, no DSC filter",
        adaptive=True,
        takes_gains=True,
        options=(),
        batched=True,
    ),
    ControllerEntry(
        name="computed_torque",
        target="afbdsc_nlink.control.baselines:ComputedTorque",
        summary="computed torque M0 (q̈_d − kd ė − kp e) + h0 on the nominal model",
        adaptive=False,
        takes_gains=False,
        options=("kp", "kd"),
        batched=True,
    ),
    ControllerEntry(
        name="pd_gravity",
        target="afbdsc_nlink.control.baselines:PDGravity",
        summary="PD plus gravity compensation −kp e − kd ė + G0(q)",
        adaptive=False,
        takes_gains=False,
        options=("kp", "kd"),
        batched=True,
    ),
    ControllerEntry(
        name="slotine_li",
        target="afbdsc_nlink.control.slotine_li:SlotineLi",
        summary="Slotine–Li adaptive control Y_r θ̂ − K_D s on the URDF's inertial parameters",
        adaptive=True,
        takes_gains=False,
        options=("lam", "kd", "gamma", "friction", "projection", "anti_windup", "leakage"),
        batched=True,
        gains="afbdsc_nlink.control.slotine_li:SlotineLiGains",
        tune_space="afbdsc_nlink.control.slotine_li:TUNE_SPACE",
    ),
    ControllerEntry(
        name="sliding_mode",
        target="afbdsc_nlink.control.sliding_mode:SlidingMode",
        summary="sliding mode M0 q̈_r + C0 q̇_r + g0 − K sat(s/φ) on the nominal model",
        adaptive=False,
        takes_gains=False,
        options=("lam", "k", "phi"),
        batched=True,
        gains="afbdsc_nlink.control.sliding_mode:SlidingModeGains",
        tune_space="afbdsc_nlink.control.sliding_mode:TUNE_SPACE",
    ),
)

_ENGINES = (
    EngineEntry(
        name="pinocchio",
        summary="our RK4 on Pinocchio's dynamics, UncertainPlant",
        extra=None,
        target="afbdsc_nlink.sim.plant:pinocchio_plants",
    ),
    EngineEntry(
        name="mujoco",
        summary="MuJoCo compiled from the same URDF, MujocoPlant",
        extra="mujoco",
        target="afbdsc_nlink.sim.mujoco_engine:mujoco_plants",
        friction=False,
    ),
)

#: name -> :class:`ControllerEntry`, read-only; iterating gives the names in a stable order.
CONTROLLER_ENTRIES: Mapping[str, ControllerEntry] = MappingProxyType(_table(_CONTROLLERS))
#: name -> :class:`EngineEntry`, read-only; the first is the default engine.
ENGINE_ENTRIES: Mapping[str, EngineEntry] = MappingProxyType(_table(_ENGINES))


def controller_names() -> tuple[str, ...]:
    """The controllers' names, in the registry's order (``("afbdsc", "bafc", ...)``)."""
    return tuple(CONTROLLER_ENTRIES)


def engine_names() -> tuple[str, ...]:
    """The engines' names, the default first (``("pinocchio", "mujoco")``)."""
    return tuple(ENGINE_ENTRIES)


def _lookup(kind: str, name: object, table: Mapping[str, _Entry]) -> _Entry:
    entry = table.get(name) if isinstance(name, str) else None
    if entry is not None:
        return entry
    if not isinstance(name, str):
        raise InvalidInputError(
            f"the {kind} must be a name (str), one of {list(table)}; got "
            f"{type(name).__name__} {name!r}"
        )
    close = difflib.get_close_matches(name, list(table), n=1, cutoff=0.6)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    raise InvalidInputError(f"Unknown {kind} {name!r}; choose one of {list(table)}{hint}")


def controller_entry(name: str) -> ControllerEntry:
    """The entry of the controller ``name``.

    Raises
    ------
    InvalidInputError
        For a name that is not a controller's: the message lists the choices and, for a
        near miss (``"afbsdc"``), suggests the closest.
    """
    return _lookup("controller", name, CONTROLLER_ENTRIES)


def engine_entry(name: str) -> EngineEntry:
    """The entry of the engine ``name``.

    Raises
    ------
    InvalidInputError
        For a name that is not an engine's (the choices, and the closest one if near).
    """
    return _lookup("engine", name, ENGINE_ENTRIES)
