"""A controller as data: :class:`ControllerSpec`, a name with its gains, settings and options.

``track`` and ``sweep`` take controllers in one vocabulary: a name of the registry, a
``ControllerSpec`` (the name with its parameters), or (``track`` only) a controller object.
A spec is frozen, validated when made, pickles, and builds the same controller anywhere:
``spec.build(model, dt)``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

from ..errors import InvalidInputError
from ..model import NominalModel
from ..registry import controller_entry
from .base import Controller
from .gains import AfbdscGains, AfbdscSettings
from .registry import CONTROLLERS, make_controller

__all__ = ["ControllerSpec", "as_spec"]


@dataclass(frozen=True, eq=False)
class ControllerSpec:
    """A controller by name, with its parameters.

    Parameters
    ----------
    name : str
        A name of :data:`~afbdsc_nlink.control.CONTROLLERS` (``afbdsc``, ``bafc``,
        ``computed_torque``, ``pd_gravity``).
    gains, settings : AfbdscGains, AfbdscSettings, optional
        For the controllers that take them (the AFBDSC and BAFC); default the paper's.
    options : mapping
        Keyword options of the others (``kp``, ``kd``).
    label : str, optional
        What a study calls this controller (its ``controller`` column, its figures' legends);
        default the name. Two specs of one controller in one ``sweep`` (the paper's gains
        against others) need labels of their own.
    """

    name: str
    gains: AfbdscGains | None = None
    settings: AfbdscSettings | None = None
    options: Mapping[str, Any] = field(default_factory=dict)
    label: str | None = None

    def __post_init__(self) -> None:
        entry = controller_entry(self.name)  # an unknown name: the choices, a near match
        if self.label is not None and (
            not isinstance(self.label, str) or not self.label.strip() or "\n" in self.label
        ):
            raise InvalidInputError(
                f"label must be a non-empty one-line string (a study's name for the "
                f"controller), got {self.label!r}"
            )
        if (self.gains is not None or self.settings is not None) and not entry.takes_gains:
            raise InvalidInputError(
                f"{self.name} takes no gains or settings (the AfbdscGains/AfbdscSettings of the "
                f"controllers that take them); its options are {sorted(entry.options)}"
            )
        if self.gains is not None and not isinstance(self.gains, AfbdscGains):
            raise InvalidInputError(
                f"gains must be AfbdscGains(...), got {type(self.gains).__name__}"
            )
        if self.settings is not None and not isinstance(self.settings, AfbdscSettings):
            raise InvalidInputError(
                f"settings must be AfbdscSettings(...), got {type(self.settings).__name__}"
            )
        if not isinstance(self.options, Mapping):
            raise InvalidInputError(
                f"options must be a mapping (kp=..., kd=...), got {type(self.options).__name__}"
            )
        unknown = sorted(set(self.options) - set(entry.options))
        if unknown:
            raise InvalidInputError(
                f"{self.name} has no option(s) {unknown}; it takes options {sorted(entry.options)}"
            )
        object.__setattr__(self, "options", dict(self.options))

    @property
    def key(self) -> str:
        """What a study calls it: the label, else the name."""
        return self.name if self.label is None else self.label

    def build(self, model: NominalModel, dt: float = 1e-3, torque_limit: Any = None) -> Controller:
        """The controller on ``model`` with period ``dt`` [s] and the actuators' limits."""
        return make_controller(
            self.name, model, gains=self.gains, settings=self.settings, dt=dt,
            torque_limit=torque_limit, **self.options,
        )  # fmt: skip

    def replace(self, **changes: Any) -> ControllerSpec:
        """A copy with some fields changed."""
        return replace(self, **changes)

    def describe(self) -> dict[str, Any]:
        """JSON-able: the name, the label if given, the parameters given (None: the defaults)."""
        out = {
            "controller": self.name,
            "gains": None if self.gains is None else dict(vars(self.gains)),
            "settings": None
            if self.settings is None
            else {k: repr(v) for k, v in vars(self.settings).items()},
            "options": {k: repr(v) for k, v in self.options.items()},
        }
        if self.label is not None:  # only when given: an unlabelled spec describes as before
            out["label"] = self.label
        return out

    def __repr__(self) -> str:
        parts = [repr(self.name)]
        for label in ("gains", "settings"):
            if getattr(self, label) is not None:
                parts.append(f"{label}={getattr(self, label)!r}")
        if self.options:
            parts.append(f"options={self.options!r}")
        if self.label is not None:
            parts.append(f"label={self.label!r}")
        return f"ControllerSpec({', '.join(parts)})"


def as_spec(
    controller: str | ControllerSpec,
    gains: AfbdscGains | None = None,
    settings: AfbdscSettings | None = None,
    options: Mapping[str, Any] | None = None,
) -> ControllerSpec:
    """A spec from a name (with the shorthands ``gains``, ``settings``, ``options``) or a spec.

    A spec carries its own parameters: giving the shorthands beside one is refused.
    """
    if isinstance(controller, ControllerSpec):
        if gains is not None or settings is not None or options:
            raise InvalidInputError(
                f"{controller!r} carries its own gains, settings and options; give them to "
                "the ControllerSpec, not beside it"
            )
        return controller
    if not isinstance(controller, str):
        raise InvalidInputError(
            f"controller must be a name {list(CONTROLLERS)}, a ControllerSpec or a Controller, "
            f"got {type(controller).__name__}"
        )
    return ControllerSpec(controller, gains, settings, dict(options or {}))
