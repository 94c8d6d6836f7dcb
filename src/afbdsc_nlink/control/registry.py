"""Controllers by name: the factories that ``track``, ``sweep``, the command line and the paper use.

The names and what each controller can do are the entries of
:data:`afbdsc_nlink.registry.CONTROLLER_ENTRIES`; adding a controller is adding its module and
its entry there (see :mod:`afbdsc_nlink.registry`). ``CONTROLLERS[name]`` is a factory
``(model, dt, gains, settings, **options) -> Controller`` built from the entry: it imports the
class from the entry's ``target`` on first use and refuses ``gains``/``settings`` for a
controller that does not ``takes_gains`` and any option not in the entry's ``options``.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from types import MappingProxyType
from typing import Any

from ..errors import InvalidInputError
from ..model import NominalModel
from ..registry import CONTROLLER_ENTRIES, ControllerEntry, controller_entry
from .base import Controller
from .gains import AfbdscGains, AfbdscSettings

__all__ = ["CONTROLLERS", "controller_class", "make_controller"]

Factory = Callable[..., Controller]


def controller_class(name: str) -> type[Controller]:
    """The class of the controller ``name``, imported from its entry's ``target``.

    Raises
    ------
    InvalidInputError
        For an unknown name (with the choices), or an entry whose target is not a
        :class:`~afbdsc_nlink.control.Controller` named ``name``.
    """
    entry = controller_entry(name)
    module = importlib.import_module(entry.module)
    cls = getattr(module, entry.attribute, None)
    if not (isinstance(cls, type) and issubclass(cls, Controller)):
        raise InvalidInputError(
            f"controller {name!r}: its target {entry.target!r} is not a Controller class"
        )
    if cls.name != entry.name:
        raise InvalidInputError(
            f"controller {name!r}: its class {entry.target!r} is named {cls.name!r}"
        )
    return cls


def _takers() -> str:
    """The controllers that take gains and settings, for messages (``afbdsc and bafc``)."""
    names = [e.name for e in CONTROLLER_ENTRIES.values() if e.takes_gains]
    return " and ".join([", ".join(names[:-1]), names[-1]] if len(names) > 1 else names)


def _factory(entry: ControllerEntry) -> Factory:
    def build(
        model: NominalModel,
        dt: float,
        gains: AfbdscGains | None = None,
        settings: AfbdscSettings | None = None,
        *,
        torque_limit: Any = None,
        **options: Any,
    ) -> Controller:
        if not entry.takes_gains and (gains is not None or settings is not None):
            raise InvalidInputError(
                f"gains and settings are options of {_takers()}, not of {entry.name!r}"
                + (f"; its options are {sorted(entry.options)}" if entry.options else "")
            )
        unknown = sorted(set(options) - set(entry.options))
        if unknown:
            takes = f"options {sorted(entry.options)}" if entry.options else "no options"
            if entry.takes_gains:
                takes = "gains= and settings=" + (
                    f" and {takes}" if entry.options else ", no other options"
                )
            raise InvalidInputError(f"{entry.name} has no option(s) {unknown}; it takes {takes}")
        kwargs: dict[str, Any] = dict(options)
        if torque_limit is not None:  # every controller knows its actuators
            kwargs["torque_limit"] = torque_limit
        if entry.takes_gains:
            kwargs.update(gains=gains, settings=settings)
        cls: Callable[..., Controller] = controller_class(entry.name)  # its own signature
        return cls(model, dt=dt, **kwargs)

    build.__name__ = f"make_{entry.name}"
    build.__doc__ = (
        f"{entry.target.replace(':', '.')}(model, dt=dt"
        + (", gains=gains, settings=settings" if entry.takes_gains else "")
        + ", torque_limit=torque_limit"
        + (", **options" if entry.options else "")
        + f"): {entry.summary}"
    )
    return build


#: name -> factory; iterating gives the names in the registry's order.
CONTROLLERS: Mapping[str, Factory] = MappingProxyType(
    {name: _factory(entry) for name, entry in CONTROLLER_ENTRIES.items()}
)


def make_controller(
    name: str,
    model: NominalModel,
    *,
    gains: AfbdscGains | None = None,
    settings: AfbdscSettings | None = None,
    dt: float = 1e-3,
    torque_limit: Any = None,
    **options: Any,
) -> Controller:
    """Build a controller by name (``afbdsc``, ``bafc``, ``computed_torque``, ``pd_gravity``).

    Parameters
    ----------
    name : str
        A name of :data:`CONTROLLERS` (:func:`afbdsc_nlink.registry.controller_names`).
    model : NominalModel
        The controller's nominal model.
    gains, settings : AfbdscGains, AfbdscSettings, optional
        For a controller whose entry ``takes_gains`` (the AFBDSC and BAFC).
    dt : float
        Control period [s].
    torque_limit : None, "urdf" or (n,)
        The actuators' symmetric limits [N·m]: the controller's torque stays within them (and
        the AFBDSC's anti-windup, if set, acts on them). None: no limits.
    **options
        The entry's ``options`` (``kp``, ``kd`` of the baselines).

    Raises
    ------
    InvalidInputError
        An unknown name (with the choices and the closest), gains or settings for a
        controller that takes none, or an option it does not have.
    """
    controller_entry(name)  # an unknown name is refused with the choices
    return CONTROLLERS[name](model, dt, gains, settings, torque_limit=torque_limit, **options)
