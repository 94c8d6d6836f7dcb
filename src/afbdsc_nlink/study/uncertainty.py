"""What a robustness study varies: :class:`Uncertainty`, a distribution over plants.

Each field is a constant, a range ``(low, high)`` sampled uniformly, or an explicit array of
one value per run. Sampling is seeded per field (``default_rng([seed, field])``), so a study
is reproducible bit for bit and changing one field's range leaves the others' draws alone.
"""

from __future__ import annotations

import numbers
from collections.abc import Sequence
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from .._validate import integer
from ..errors import InvalidInputError
from ..sim.batch import DRAW_FIELDS, PlantDraw

__all__ = ["FIELDS", "Uncertainty"]

#: The fields, in table order: (name, default, lower bound or None, strict, unit), those of
#: the plant a run gets (:class:`~afbdsc_nlink.sim.batch.PlantDraw`).
FIELDS = DRAW_FIELDS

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
    """

    inertia_scale: Spec = 1.0
    payload: Spec = 0.0
    disturbance: Spec = 0.0
    viscous_friction: Spec = 0.0
    coulomb_friction: Spec = 0.0
    q0_error: Spec = 0.0
    #: Not a field: friction has two coefficients of different units (refused with a hint).
    friction: None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        if self.friction is not None:
            raise InvalidInputError(
                "Uncertainty has two friction fields, of different units: viscous_friction= "
                f"[N·m·s/rad] and coulomb_friction= [N·m]; got friction={self.friction!r}"
            )
        for name, _, low, strict, unit in FIELDS:
            value = getattr(self, name)
            if isinstance(value, tuple):
                if len(value) != 2:
                    raise InvalidInputError(
                        f"Uncertainty {name}: a tuple is a range (low, high), got {value!r}; "
                        "give explicit values as a list or an array"
                    )
                lo, hi = (_finite(name, v) for v in value)
                if hi < lo:
                    raise InvalidInputError(f"Uncertainty {name}: range {value!r} has high < low")
                values = np.array([lo, hi])
            elif _real(value):
                values = np.array([_finite(name, value)])
            else:  # explicit values: a list, an array, a pandas Series, ...
                values = _explicit(name, value)
                object.__setattr__(self, name, values.copy())
            if low is not None and np.any(values <= low if strict else values < low):
                bound = f"> {low:g}" if strict else f">= {low:g}"
                raise InvalidInputError(
                    f"Uncertainty {name} must be {bound} {unit}, got {value!r}".rstrip()
                )

    def kind(self, name: str) -> str:
        """``constant``, ``range`` or ``values``."""
        value = getattr(self, name)
        if isinstance(value, tuple):
            return "range"
        return "values" if isinstance(value, np.ndarray) else "constant"

    def varied(self) -> list[str]:
        """The fields that differ between runs (ranges with low < high, or explicit values)."""
        out = []
        for name, *_ in FIELDS:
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
        for index, (name, *_) in enumerate(FIELDS):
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
        """The sampled plants, one :class:`~afbdsc_nlink.sim.batch.PlantDraw` per run."""
        values = self.sample(runs, seed)
        return [PlantDraw(**{name: float(values[name][i]) for name in values}) for i in range(runs)]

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
        for name, default, *_ in FIELDS:
            value = getattr(self, name)
            if isinstance(value, np.ndarray):
                parts.append(f"{name}=<{value.size} values>")
            elif value != default:
                parts.append(f"{name}={value!r}")
        return f"Uncertainty({', '.join(parts)})"


def _real(value: Any) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool | np.bool_)


def _finite(name: str, value: Any) -> float:
    if not _real(value):
        raise InvalidInputError(
            f"Uncertainty {name} must be a number, a (low, high) range or a list of values, got "
            f"{value!r}"
        )
    out = float(value)
    if not np.isfinite(out):
        raise InvalidInputError(f"Uncertainty {name} must be a finite number, got {value!r}")
    return out


def _explicit(name: str, value: Any) -> np.ndarray:
    """One value per run: a 1-D sequence of finite numbers."""
    bad = InvalidInputError(
        f"Uncertainty {name} must be a number, a (low, high) tuple or one finite number per "
        f"run (a list or a 1-D array), got {value!r}"
    )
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
