"""The timing law of a path: rest to rest along a length at a cruise speed, smooth ramps.

A rest-to-rest motion of length ``L`` at cruise speed ``v`` with peak acceleration ``a``:
the speed rises as ``ṡ = v σ(t / T_r)``, ``σ(x) = 10x³ − 15x⁴ + 6x⁵`` (continuous
acceleration, zero at both ends of the ramp), over ``T_r = 1.875 v / a`` (the peak of ``σ'``
is 1.875); cruises; falls symmetrically. A segment too short to reach ``v`` peaks at
``v' = sqrt(L a / 1.875)``. ``s``, ``ṡ``, ``s̈`` are closed forms. A segment given its
duration instead of a speed moves by the minimum-jerk profile (:class:`TimedRestToRest`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .._validate import number

__all__ = ["DEFAULT_ACCELERATION", "RestToRest", "TimedRestToRest"]

#: Peak acceleration along the path [m/s²] of a line, circle or waypoints' speed ramps when
#: none is given: 0.5 m/s² reaches 0.1 m/s in 0.375 s, gently for a payload of kilograms.
DEFAULT_ACCELERATION = 0.5

#: The peak of σ'(x) = 30x²(1 − x)², at x = 1/2: a ramp of duration T_r to speed v peaks at
#: acceleration 1.875 v / T_r.
_RAMP_PEAK = 1.875


@dataclass(frozen=True)
class RestToRest:
    """A rest-to-rest timing law ``s(t)`` along a length, with closed-form derivatives.

    Attributes
    ----------
    length : float
        Distance covered [m], > 0.
    speed : float
        The cruise speed asked [m/s], > 0 (the peak is lower if the length is too short).
    acceleration : float
        Peak acceleration along the path [m/s²], > 0.
    """

    length: float = field(metadata={"unit": "m", "help": "distance covered", "minimum": 0.0,
                                    "strict": True})  # fmt: skip
    speed: float = field(metadata={"unit": "m/s", "help": "cruise speed along the path",
                                   "minimum": 0.0, "strict": True})  # fmt: skip
    acceleration: float = field(
        default=DEFAULT_ACCELERATION,
        metadata={"unit": "m/s²", "help": "peak acceleration along the path", "minimum": 0.0,
                  "strict": True},
    )  # fmt: skip

    def __post_init__(self) -> None:
        for name in ("length", "speed", "acceleration"):
            unit = {"length": "m", "speed": "m/s", "acceleration": "m/s²"}[name]
            object.__setattr__(self, name, number(name, getattr(self, name), minimum=0.0,
                                                  unit=unit))  # fmt: skip

    @property
    def peak_speed(self) -> float:
        """The speed reached [m/s]: ``speed``, or less on a segment too short for it."""
        v = self.speed
        if self.length < v * _RAMP_PEAK * v / self.acceleration:  # the two ramps cover v T_r
            v = math.sqrt(self.length * self.acceleration / _RAMP_PEAK)
        return v

    @property
    def ramp(self) -> float:
        """Duration of each speed ramp ``T_r`` [s]."""
        return _RAMP_PEAK * self.peak_speed / self.acceleration

    @property
    def duration(self) -> float:
        """Total time [s]: two ramps and the cruise between them."""
        v, tr = self.peak_speed, self.ramp
        return 2.0 * tr + max(self.length - v * tr, 0.0) / v

    def __call__(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(s, ṡ, s̈)`` at times ``t`` ``(K,)`` [s] (held at 0 before, at ``length`` after)."""
        t = np.clip(np.asarray(t, dtype=float), 0.0, self.duration)
        v, tr, total = self.peak_speed, self.ramp, self.duration
        s, ds, dds = np.empty_like(t), np.empty_like(t), np.empty_like(t)
        up, down = t <= tr, t >= total - tr
        cruise = ~(up | down)
        for mask, sign in ((up, 1.0), (down, -1.0)):
            tau = t[mask] if sign > 0 else total - t[mask]
            x = tau / tr
            ramp_s = v * tr * x**4 * (2.5 - 3.0 * x + x * x)  # ∫ v σ
            s[mask] = ramp_s if sign > 0 else self.length - ramp_s
            ds[mask] = v * x**3 * (10.0 - 15.0 * x + 6.0 * x * x)  # v σ(x)
            dds[mask] = sign * v * 30.0 * x * x * (1.0 - x) ** 2 / tr  # v σ'(x) / T_r
        s[cruise] = 0.5 * v * tr + v * (t[cruise] - tr)
        ds[cruise], dds[cruise] = v, 0.0
        return s, ds, dds


@dataclass(frozen=True)
class TimedRestToRest:
    """Rest to rest along a length in a given time: ``s = L (10x³ − 15x⁴ + 6x⁵)``, ``x = t/T``.

    The minimum-jerk profile (as :class:`~afbdsc_nlink.sim.reference.MinimumJerkReference`
    moves a joint): at rest with zero acceleration at both ends, peak speed ``1.875 L / T``
    and peak acceleration ``5.77 L / T²``.

    Attributes
    ----------
    length : float
        Distance covered [m], > 0.
    duration : float
        Time it takes [s], > 0.
    """

    length: float = field(metadata={"unit": "m", "help": "distance covered", "minimum": 0.0,
                                    "strict": True})  # fmt: skip
    duration: float = field(metadata={"unit": "s", "help": "time the segment takes",
                                      "minimum": 0.0, "strict": True})  # fmt: skip

    def __post_init__(self) -> None:
        object.__setattr__(self, "length", number("length", self.length, minimum=0.0, unit="m"))
        object.__setattr__(
            self, "duration", number("duration", self.duration, minimum=0.0, unit="s")
        )

    def __call__(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(s, ṡ, s̈)`` at times ``t`` ``(K,)`` [s] (held at 0 before, at ``length`` after)."""
        T, L = self.duration, self.length
        x = np.clip(np.asarray(t, dtype=float), 0.0, T) / T
        s = L * x**3 * (10.0 - 15.0 * x + 6.0 * x * x)
        ds = L * 30.0 * x * x * (1.0 - x) ** 2 / T
        dds = L * 60.0 * x * (1.0 - x) * (1.0 - 2.0 * x) / (T * T)
        return s, ds, dds
