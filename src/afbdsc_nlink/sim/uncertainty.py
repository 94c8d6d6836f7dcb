"""What ``model_error`` and ``disturbance`` mean, parsed once for every plant.

``model_error`` is None, a number δ (``ΔM = δ M0``, ``Δh = δ h0``), a pair ``(δM, δh)`` or a
true :class:`~afbdsc_nlink.model.NominalModel`; ``disturbance`` is None, an amplitude (the
paper's ``a sin 2t`` on every joint) or a function ``t -> (n,)``. Our RK4 plant and the MuJoCo
plant both read them here, so the options mean the same thing on either engine.
"""

from __future__ import annotations

import numbers
from collections.abc import Callable
from typing import Any

import numpy as np

from .._validate import number
from ..errors import InvalidInputError
from ..model import NominalModel
from .disturbance import SineDisturbance

__all__ = ["DisturbanceSpec", "ModelError", "disturbance_function", "model_error_parts"]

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
