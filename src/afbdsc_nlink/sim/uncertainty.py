"""What ``model_error`` and ``disturbance`` mean, parsed once for every plant.

``model_error`` is None, a number δ (``ΔM = δ M0``, ``Δh = δ h0``), a pair ``(δM, δh)`` or a
true :class:`~afbdsc_nlink.model.NominalModel`; ``disturbance`` is None, an amplitude (the
paper's ``a sin 2t`` on every joint) or a function ``t -> (n,)``; ``friction`` is None or a
:class:`Friction` of the plant's joints (which the nominal model lacks). Our RK4 plant and
the MuJoCo plant both read them here, so the options mean the same thing on either engine.
"""

from __future__ import annotations

import numbers
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._validate import number, vector
from ..errors import InvalidInputError
from ..model import NominalModel
from .disturbance import SineDisturbance

__all__ = [
    "DisturbanceSpec",
    "Friction",
    "ModelError",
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
