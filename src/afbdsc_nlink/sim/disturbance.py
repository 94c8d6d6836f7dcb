"""External disturbances ``d(t)``: the paper's sine, and a cache for RK4's repeated times."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from .._validate import call_of_time, number, vector
from ..errors import InvalidInputError

__all__ = ["CheckedDisturbance", "Disturbance", "RememberLast", "SineDisturbance"]

Disturbance = Callable[[float], np.ndarray]


class SineDisturbance:
    """``d_i(t) = amplitude_i sin(ω t + phase_i)``; the paper's: ``SineDisturbance(0.5, 2.0, n=2)``.

    Parameters
    ----------
    amplitude : float or (n,)
        Amplitude per joint [rad/s² at the acceleration level, N·m at the torque level].
    frequency : float
        Angular frequency ω [rad/s].
    phase : float or (n,)
        Phase per joint [rad].
    n : int
        Number of joints.
    """

    def __init__(
        self,
        amplitude: float | Sequence[float],
        frequency: float = 2.0,
        phase: float | Sequence[float] = 0.0,
        n: int | None = None,
    ) -> None:
        amp = vector("disturbance amplitude", amplitude)
        ph = vector("disturbance phase", phase)
        frequency = number("disturbance frequency", frequency, unit="rad/s")
        size = n if n is not None else max(amp.size, ph.size)
        if amp.size not in (1, size) or ph.size not in (1, size):
            raise InvalidInputError(
                f"disturbance amplitude and phase must have 1 or {size} values, got "
                f"{amp.size} and {ph.size}"
            )
        if not (np.all(np.isfinite(amp)) and np.all(np.isfinite(ph)) and math.isfinite(frequency)):
            raise InvalidInputError("disturbance amplitude, phase and frequency must be finite")
        self.n = int(size)
        self.amplitude = np.broadcast_to(amp, (size,)).copy()
        self.phase = np.broadcast_to(ph, (size,)).copy()
        self.frequency = float(frequency)

    def __call__(self, t: float) -> np.ndarray:
        """Return ``d(t)``, ``(n,)``."""
        return self.amplitude * np.sin(self.frequency * t + self.phase)

    def __repr__(self) -> str:
        return f"SineDisturbance(amplitude={self.amplitude}, frequency={self.frequency})"


class RememberLast:
    """``fn(t)``, evaluated once per distinct ``t`` in a row (for a pure function of time).

    RK4 asks for ``d`` twice at ``t + h/2``, and at ``t + h`` where the next step starts; for
    :class:`SineDisturbance` the repeat calls are skipped. The array returned is shared
    between those calls and must not be modified.
    """

    def __init__(self, fn: Disturbance) -> None:
        self.fn = fn
        self._t = math.nan
        self._d: np.ndarray | None = None

    def __call__(self, t: float) -> np.ndarray:
        """``fn(t)``, from the last call if ``t`` is the same."""
        if t != self._t or self._d is None:
            self._d = self.fn(t)
            self._t = t
        return self._d

    def __repr__(self) -> str:
        return repr(self.fn)


class CheckedDisturbance:
    """A user's ``d(t)``, checked at every call: ``(n,)`` real and finite, or a clear error.

    A disturbance that returns NaN is bad input, not a diverging closed loop: the error
    names the disturbance and the time instead of reporting divergence one step later.
    """

    def __init__(self, fn: Disturbance, n: int) -> None:
        self.fn = fn
        self.n = n

    def __call__(self, t: float) -> np.ndarray:
        """``fn(t)`` as a float ``(n,)`` array."""
        raw = call_of_time("disturbance", self.fn, t)
        d = np.asarray(raw)
        if d.dtype.kind not in "iuf" or d.shape != (self.n,):
            raise InvalidInputError(
                f"disturbance(t) must return shape ({self.n},) of real numbers, got "
                f"{d.shape} ({d.dtype}) at t = {t} s: {raw!r}"
            )
        if d.dtype.kind != "f" or d.dtype != np.float64:
            d = d.astype(np.float64)
        if not math.isfinite(d.dot(d)) and not np.all(np.isfinite(d)):  # (d·d may overflow)
            raise InvalidInputError(f"disturbance(t) returned a non-finite value {d} at t = {t} s")
        return d

    def __repr__(self) -> str:
        return repr(self.fn)
