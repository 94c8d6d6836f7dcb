"""Controllers by name: the registry that ``track``, ``sweep``, the command line and the paper use.

Adding a controller is adding an entry: ``CONTROLLERS[name]`` is a factory
``(model, dt, gains, settings, **options) -> Controller``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from types import MappingProxyType
from typing import Any

from ..errors import InvalidInputError
from ..model import NominalModel
from .afbdsc import AFBDSC, BAFC
from .base import Controller
from .baselines import ComputedTorque, PDGravity
from .gains import AfbdscGains, AfbdscSettings

__all__ = ["CONTROLLERS", "make_controller"]

Factory = Callable[..., Controller]


def _adaptive(cls: type[AFBDSC]) -> Factory:
    def build(
        model: NominalModel,
        dt: float,
        gains: AfbdscGains | None = None,
        settings: AfbdscSettings | None = None,
        **options: Any,
    ) -> Controller:
        if options:
            raise InvalidInputError(
                f"{cls.name} takes gains= and settings=, not options {sorted(options)}"
            )
        return cls(model, gains, settings, dt)

    build.__doc__ = f"{cls.__name__}(model, gains, settings, dt)"
    return build


def _baseline(cls: type[ComputedTorque] | type[PDGravity]) -> Factory:
    def build(
        model: NominalModel,
        dt: float,
        gains: AfbdscGains | None = None,
        settings: AfbdscSettings | None = None,
        **options: Any,
    ) -> Controller:
        if gains is not None or settings is not None:
            raise InvalidInputError(
                f"gains and settings are AFBDSC/BAFC options, not {cls.name!r}'s"
            )
        unknown = sorted(set(options) - {"kp", "kd"})
        if unknown:
            raise InvalidInputError(
                f"{cls.name} has no option(s) {unknown}; its options are ['kd', 'kp']"
            )
        return cls(model, dt=dt, **options)

    build.__doc__ = f"{cls.__name__}(model, dt=dt, **options)"
    return build


#: name -> factory; iterating gives the names in a stable order.
CONTROLLERS: Mapping[str, Factory] = MappingProxyType(
    {
        "afbdsc": _adaptive(AFBDSC),
        "bafc": _adaptive(BAFC),
        "computed_torque": _baseline(ComputedTorque),
        "pd_gravity": _baseline(PDGravity),
    }
)


def make_controller(
    name: str,
    model: NominalModel,
    *,
    gains: AfbdscGains | None = None,
    settings: AfbdscSettings | None = None,
    dt: float = 1e-3,
    **options: Any,
) -> Controller:
    """Build a controller by name (``afbdsc``, ``bafc``, ``computed_torque``, ``pd_gravity``).

    ``options`` go to the baselines (``kp``, ``kd``); ``gains`` and ``settings`` to the
    adaptive controllers.
    """
    factory = CONTROLLERS.get(name) if isinstance(name, str) else None
    if factory is None:
        raise InvalidInputError(f"Unknown controller {name!r}; choose one of {list(CONTROLLERS)}")
    return factory(model, dt, gains, settings, **options)
