"""The vocabulary of a plant: how the true arm differs from the nominal model.

:class:`Uncertainty` describes plants with the fields a study samples (each a constant, a
range or one value per run); one sampled plant is a :class:`PlantDraw`. With constants, an
``Uncertainty`` is one plant, the one ``track(..., uncertainty=...)`` runs: the same plant as
a row of ``sweep`` with the same fields, to the last bit.

The shorthands of ``track``:

``model_error`` is None, a number δ (``ΔM = δ M0``, ``Δh = δ h0``), a pair ``(δM, δh)`` or a
true :class:`~afbdsc_nlink.model.NominalModel`; ``disturbance`` is None, an amplitude (the
paper's ``a sin 2t`` on every joint) or a function ``t -> (n,)``; ``friction`` is None or a
:class:`Friction` of the plant's joints (which the nominal model lacks). Both engines read
them, with a draw, through :func:`~afbdsc_nlink.sim.plant_spec.plant_specs` (one
:class:`~afbdsc_nlink.sim.plant_spec.PlantSpec` per plant), so the options mean the same thing
on either engine and a shorthand beside its draw's field is refused in one place.
"""

from __future__ import annotations

import numbers
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from .._validate import integer, number, vector
from ..errors import InvalidInputError
from ..model import NominalModel
from .disturbance import SineDisturbance

__all__ = [
    "DRAW_FIELDS",
    "DisturbanceSpec",
    "Friction",
    "ModelError",
    "PlantDraw",
    "Uncertainty",
    "disturbance_function",
    "friction_parts",
    "model_error_parts",
]

ModelError = float | tuple[float, float] | NominalModel | None
DisturbanceSpec = float | Callable[[float], np.ndarray] | None


def _real(value: Any) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool | np.bool_)


def model_error_parts(model_error: Any) -> tuple[float, float] | NominalModel | None:
    """``None``, ``(δM, δh)`` (each > −1) or the true model, or a clear error."""
    if model_error is None or isinstance(model_error, NominalModel):
        return model_error
    if _real(model_error):
        delta = number("model_error", model_error, minimum=-1.0)
        return delta, delta
    if isinstance(model_error, tuple) and len(model_error) == 2:
        dm = number("model_error[0] (δM)", model_error[0], minimum=-1.0)
        dh = number("model_error[1] (δh)", model_error[1], minimum=-1.0)
        return dm, dh
    raise InvalidInputError(
        "model_error must be None, δ (ΔM = δ M0, Δh = δ h0), a pair (δM, δh) or a true model "
        f"(e.g. robot.perturbed(1.3)), got {model_error!r}"
    )


def disturbance_function(disturbance: Any, n: int) -> Callable[[float], np.ndarray] | None:
    """``d(t)``: None, the paper's sine of a given amplitude at 2 rad/s, or the user's function."""
    if disturbance is None or callable(disturbance):
        return disturbance
    if _real(disturbance):
        return SineDisturbance(number("disturbance", disturbance), 2.0, n=n)
    raise InvalidInputError(
        "disturbance must be None, an amplitude (a sine at 2 rad/s as in the paper) or a "
        f"callable t -> ({n},), got {disturbance!r}"
    )


@dataclass(frozen=True)
class Friction:
    """Joint friction of the true arm: ``τ_f = −b q̇ − f_c sgn(q̇)`` (not in the paper).

    The plant's joints feel it; the nominal model the controllers use does not know it, so it
    is one more unmodelled term (``sgn(0) = 0``: no stiction model).

    Parameters
    ----------
    viscous : float or (n,)
        ``b`` [N·m·s/rad or N·s/m], >= 0.
    coulomb : float or (n,)
        ``f_c`` [N·m or N], >= 0.
    """

    viscous: float | tuple[float, ...] = 0.0
    coulomb: float | tuple[float, ...] = 0.0

    def __post_init__(self) -> None:
        for label in ("viscous", "coulomb"):
            raw = getattr(self, label)
            values = vector(f"friction {label}", raw)
            if not (np.all(np.isfinite(values)) and np.all(values >= 0.0)):
                raise InvalidInputError(
                    f"friction {label} must be finite and >= 0 (N·m·s/rad, N·m), got {raw!r}"
                )
            value: float | tuple[float, ...] = (
                float(values[0]) if values.size == 1 else tuple(float(v) for v in values)
            )
            object.__setattr__(self, label, value)

    def coefficients(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """``(b, f_c)`` as ``(n,)`` arrays; a clear error if a per-joint value has another size."""
        out = []
        for label in ("viscous", "coulomb"):
            values = np.atleast_1d(np.asarray(getattr(self, label), dtype=float))
            if values.size not in (1, n):
                raise InvalidInputError(
                    f"friction {label} has {values.size} values; the robot has n = {n} joints"
                )
            out.append(np.broadcast_to(values, (n,)).copy())
        return out[0], out[1]

    @property
    def zero(self) -> bool:
        """Whether both coefficients are 0 everywhere."""
        return not (np.any(np.asarray(self.viscous)) or np.any(np.asarray(self.coulomb)))


def friction_parts(friction: Any, n: int) -> tuple[np.ndarray, np.ndarray] | None:
    """``None`` (no friction) or ``(b, f_c)`` ``(n,)`` from a :class:`Friction` or a pair."""
    if friction is None:
        return None
    if isinstance(friction, tuple | list) and len(friction) == 2:
        friction = Friction(*friction)
    if not isinstance(friction, Friction):
        raise InvalidInputError(
            "friction must be None, Friction(viscous, coulomb) or a pair (viscous [N·m·s/rad], "
            f"coulomb [N·m]), got {friction!r}"
        )
    if friction.zero:
        return None
    return friction.coefficients(n)


#: The fields of a :class:`PlantDraw`, in table order: (name, default, lower bound or None,
#: whether the bound is strict, unit).
DRAW_FIELDS: tuple[tuple[str, float, float | None, bool, str], ...] = (
    ("inertia_scale", 1.0, 0.0, True, "×"),
    ("payload", 0.0, 0.0, False, "kg"),
    ("disturbance", 0.0, None, False, "rad/s²"),
    ("viscous_friction", 0.0, 0.0, False, "N·m·s/rad"),
    ("coulomb_friction", 0.0, 0.0, False, "N·m"),
    ("q0_error", 0.0, None, False, "rad"),
    # The signals: added to the study's Sensing and Actuation (study.batches.signal_rows).
    ("q_noise", 0.0, 0.0, False, "rad"),
    ("dq_noise", 0.0, 0.0, False, "rad/s"),
    ("sensing_delay", 0.0, 0.0, False, "samples"),
    ("actuation_delay", 0.0, 0.0, False, "samples"),
)


@dataclass(frozen=True)
class PlantDraw:
    """One sampled plant: how it differs from the nominal robot.

    Attributes
    ----------
    inertia_scale : float
        Every link's mass and rotational inertia × this (> 0).
    payload : float
        Point mass at the flange [kg] (>= 0).
    disturbance : float
        Amplitude of the paper's ``d = a sin 2t`` on every joint [rad/s²].
    viscous_friction, coulomb_friction : float
        ``b`` [N·m·s/rad] and ``f_c`` [N·m] of every joint (>= 0).
    q0_error : float
        Initial error on every joint [rad]: ``q(0) = q_d(0) + q0_error``.
    q_noise, dq_noise : float
        Added to the ``Sensing``'s noise std on ``q`` [rad] and ``q̇`` [rad/s] (>= 0).
    sensing_delay, actuation_delay : float
        Added, rounded to whole samples, to the ``Sensing``'s and ``Actuation``'s delay.
    """

    inertia_scale: float = 1.0
    payload: float = 0.0
    disturbance: float = 0.0
    viscous_friction: float = 0.0
    coulomb_friction: float = 0.0
    q0_error: float = 0.0
    q_noise: float = 0.0
    dq_noise: float = 0.0
    sensing_delay: float = 0.0
    actuation_delay: float = 0.0

    def __post_init__(self) -> None:
        for name, _, low, strict, unit in DRAW_FIELDS:
            number(name, getattr(self, name), minimum=low, strict=strict, unit=unit)


Spec = float | tuple[float, float] | Sequence[float] | np.ndarray


@dataclass(frozen=True, eq=False)
class Uncertainty:
    """A distribution over true plants of one robot (the nominal model is the controllers').

    Every field is a number (the same for every run), a tuple ``(low, high)`` (uniform), or
    a list/array with one value per run.

    Parameters
    ----------
    inertia_scale : default 1
        Every link's mass and rotational inertia × this (> 0); ``M = c M0``, ``h = c h0``.
    payload : default 0
        Point mass at the flange [kg], >= 0.
    disturbance : default 0
        Amplitude ``a`` of the paper's ``d = a sin 2t`` on every joint [rad/s², acceleration
        level].
    viscous_friction, coulomb_friction : default 0
        Joint friction of the plant, ``−b q̇ − f_c sgn(q̇)`` [N·m·s/rad, N·m], >= 0; the
        nominal model has none.
    q0_error : default 0
        Initial error on every joint [rad]: ``q(0) = q_d(0) + q0_error``.
    q_noise, dq_noise : default 0
        Added to the run's ``Sensing`` noise std on ``q`` [rad] and ``q̇`` [rad/s], >= 0, so a
        study asks up to what noise a controller holds.
    sensing_delay, actuation_delay : default 0
        Added to the run's ``Sensing`` and ``Actuation`` delay [samples], >= 0; a drawn value
        is rounded to whole samples.
    """

    inertia_scale: Spec = 1.0
    payload: Spec = 0.0
    disturbance: Spec = 0.0
    viscous_friction: Spec = 0.0
    coulomb_friction: Spec = 0.0
    q0_error: Spec = 0.0
    q_noise: Spec = 0.0
    dq_noise: Spec = 0.0
    sensing_delay: Spec = 0.0
    actuation_delay: Spec = 0.0
    #: Not a field: friction has two coefficients of different units (refused with a hint).
    friction: None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        if self.friction is not None:
            raise InvalidInputError(
                "Uncertainty has two friction fields, of different units: viscous_friction= "
                f"[N·m·s/rad] and coulomb_friction= [N·m]; got friction={self.friction!r}"
            )
        for name, _, low, strict, unit in DRAW_FIELDS:
            value = getattr(self, name)
            if isinstance(value, tuple):
                if len(value) != 2:
                    raise InvalidInputError(
                        f"Uncertainty {name}: a tuple is a range (low, high), got {value!r}; "
                        "give explicit values as a list or an array",
                        field=name, value=value,
                    )  # fmt: skip
                lo, hi = (_finite(name, v) for v in value)
                if hi < lo:
                    raise InvalidInputError(
                        f"Uncertainty {name}: range {value!r} has high < low",
                        field=name, value=value,
                    )  # fmt: skip
                values = np.array([lo, hi])
            elif _real(value):
                values = np.array([_finite(name, value)])
            else:  # explicit values: a list, an array, a pandas Series, ...
                values = _explicit(name, value)
                object.__setattr__(self, name, values.copy())
            if low is not None and np.any(values <= low if strict else values < low):
                bound = f"> {low:g}" if strict else f">= {low:g}"
                raise InvalidInputError(
                    f"Uncertainty {name} must be {bound} {unit}, got {value!r}".rstrip(),
                    field=name, value=value,
                )  # fmt: skip

    def kind(self, name: str) -> str:
        """``constant``, ``range`` or ``values``."""
        value = getattr(self, name)
        if isinstance(value, tuple):
            return "range"
        return "values" if isinstance(value, np.ndarray) else "constant"

    def varied(self) -> list[str]:
        """The fields that differ between runs (ranges with low < high, or explicit values)."""
        out = []
        for name, *_ in DRAW_FIELDS:
            value = getattr(self, name)
            if (isinstance(value, tuple) and value[1] > value[0]) or (
                isinstance(value, np.ndarray) and np.ptp(value) > 0
            ):
                out.append(name)
        return out

    def sample(self, runs: int, seed: int) -> dict[str, np.ndarray]:
        """Every field's value for each of ``runs`` runs, ``(runs,)`` arrays, seeded."""
        runs = integer("runs", runs, minimum=1)
        seed = integer("seed", seed, minimum=0)
        out: dict[str, np.ndarray] = {}
        for index, (name, *_) in enumerate(DRAW_FIELDS):
            value = getattr(self, name)
            if isinstance(value, tuple):
                rng = np.random.default_rng([seed, index])
                out[name] = rng.uniform(float(value[0]), float(value[1]), size=runs)
            elif isinstance(value, np.ndarray):
                if value.size != runs:
                    raise InvalidInputError(
                        f"Uncertainty {name} has {value.size} explicit values; the study has "
                        f"runs = {runs}"
                    )
                out[name] = value.astype(float)
            else:
                out[name] = np.full(runs, float(value))
        return out

    def draws(self, runs: int, seed: int) -> list[PlantDraw]:
        """The sampled plants, one :class:`PlantDraw` per run."""
        values = self.sample(runs, seed)
        return [PlantDraw(**{name: float(values[name][i]) for name in values}) for i in range(runs)]

    def draw(self) -> PlantDraw:
        """The one plant of constant fields (what ``track`` runs); ranges are refused."""
        sampled = [name for name, *_ in DRAW_FIELDS if self.kind(name) != "constant"]
        if sampled:
            raise InvalidInputError(
                f"track runs one plant: Uncertainty {', '.join(sampled)} must be a number, not "
                f"a range or values ({self!r}); sweep samples ranges",
                field=sampled[0], value=getattr(self, sampled[0]),
            )  # fmt: skip
        return PlantDraw(**{name: float(getattr(self, name)) for name, *_ in DRAW_FIELDS})

    def describe(self) -> dict[str, Any]:
        """JSON-able: each field's kind and value(s)."""
        out: dict[str, Any] = {}
        for f in fields(self):
            if f.name == "friction":
                continue
            value = getattr(self, f.name)
            out[f.name] = (
                value.tolist()
                if isinstance(value, np.ndarray)
                else list(value)
                if isinstance(value, tuple)
                else value
            )
        return out

    def __repr__(self) -> str:
        parts = []
        for name, default, *_ in DRAW_FIELDS:
            value = getattr(self, name)
            if isinstance(value, np.ndarray):
                parts.append(f"{name}=<{value.size} values>")
            elif value != default:
                parts.append(f"{name}={value!r}")
        return f"Uncertainty({', '.join(parts)})"


def _finite(name: str, value: Any) -> float:
    if not _real(value):
        raise InvalidInputError(
            f"Uncertainty {name} must be a number, a (low, high) range or a list of values, got "
            f"{value!r}",
            field=name, value=value,
        )  # fmt: skip
    out = float(value)
    if not np.isfinite(out):
        raise InvalidInputError(
            f"Uncertainty {name} must be a finite number, got {value!r}", field=name, value=value
        )
    return out


def _explicit(name: str, value: Any) -> np.ndarray:
    """One value per run: a 1-D sequence of finite numbers."""
    bad = InvalidInputError(
        f"Uncertainty {name} must be a number, a (low, high) tuple or one finite number per "
        f"run (a list or a 1-D array), got {value!r}",
        field=name, value=value,
    )  # fmt: skip
    if isinstance(value, str | bytes):
        raise bad
    try:
        values = np.asarray(value)
    except (TypeError, ValueError):
        raise bad from None
    if values.ndim != 1 or values.size == 0 or values.dtype.kind not in "iuf":
        raise bad
    values = values.astype(float)
    if not np.all(np.isfinite(values)):
        raise bad
    return values
