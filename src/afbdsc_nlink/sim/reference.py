"""Reference trajectories ``q_d(t)`` with their derivatives ``q̇_d``, ``q̈_d``.

Every reference is a callable ``ref(t) -> ReferenceSample(q, dq, ddq)`` with ``(n,)`` arrays.
Where the reference knows its derivatives (sines, minimum-jerk, splines) they are exact; a
plain user function ``q_d(t)`` gets central finite differences unless its derivatives are
given too.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._describe import function_name
from .._validate import call_of_time, integer, vector
from ..control import ReferenceSample
from ..errors import InvalidInputError

__all__ = [
    "CallableReference",
    "MinimumJerkReference",
    "Reference",
    "ReferenceSample",
    "SampledReference",
    "SineReference",
]


class Reference:
    """Base class: a reference for ``n`` joints, evaluated by calling it at ``t`` [s].

    :meth:`samples` evaluates it on many times at once; the simulator asks for a block of
    control samples at a time. Subclasses that can vectorise override it (the numbers are
    those of calling the reference at each time).
    """

    n: int

    def __call__(self, t: float) -> ReferenceSample:  # pragma: no cover - abstract
        """Return the reference at time ``t`` [s]."""
        raise NotImplementedError

    def samples(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(q_d, q̇_d, q̈_d)`` at ``times`` ``(K,)``, each ``(K, n)``."""
        out = np.empty((3, len(times), self.n))
        for k, t in enumerate(times):
            sample = self(float(t))
            try:
                out[:, k] = sample
            except (TypeError, ValueError) as exc:
                raise InvalidInputError(
                    f"{type(self).__name__}({float(t)}) must give (q_d, dq_d, ddq_d) of shape "
                    f"({self.n},) each, got {sample!r}"
                ) from exc
        return out[0], out[1], out[2]

    def describe(self) -> dict[str, Any]:
        """What this reference is, as plain data: ``{"kind": ..., "n": ..., parameters}``."""
        return {"kind": type(self).__name__, "n": int(self.n)}


class SineReference(Reference):
    """``q_d,i(t) = offset_i + amplitude_i sin(ω_i t + phase_i)``, exact derivatives.

    The paper's reference is ``SineReference([0.3, 0.5], 1.0)``.

    Parameters
    ----------
    amplitude : float or (n,)
        Amplitude per joint [rad].
    frequency : float or (n,)
        Angular frequency ω per joint [rad/s].
    phase : float or (n,)
        Phase per joint [rad].
    offset : float or (n,)
        Centre of the motion per joint [rad].
    n : int, optional
        Number of joints, when every other argument is a scalar.
    """

    def __init__(
        self,
        amplitude: ArrayLike,
        frequency: ArrayLike = 1.0,
        phase: ArrayLike = 0.0,
        offset: ArrayLike = 0.0,
        n: int | None = None,
    ) -> None:
        if n is None:
            n = max(np.size(a) for a in (amplitude, frequency, phase, offset))
        self.n = integer("n", n, minimum=1)
        self.amplitude = vector("amplitude", amplitude, self.n)
        self.frequency = vector("frequency", frequency, self.n)
        self.phase = vector("phase", phase, self.n)
        self.offset = vector("offset", offset, self.n)
        # Read-only, and the constant factors of the derivatives computed once, in the order
        # the products a·ω·cos and −a·ω·ω·sin would evaluate them (the same numbers).
        for arr in (self.amplitude, self.frequency, self.phase, self.offset):
            arr.setflags(write=False)
        self._aw = self.amplitude * self.frequency
        self._minus_aww = -self.amplitude * self.frequency * self.frequency

    def __call__(self, t: float) -> ReferenceSample:
        """Return the reference at time ``t`` [s]."""
        arg = self.frequency * t + self.phase
        s = np.sin(arg)
        return ReferenceSample(self.offset + self.amplitude * s, self._aw * np.cos(arg),
                               self._minus_aww * s)  # fmt: skip

    def samples(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The reference at ``times`` ``(K,)``: ``(K, n)`` arrays, elementwise as ``__call__``."""
        arg = self.frequency * np.asarray(times, dtype=float)[:, None] + self.phase
        s = np.sin(arg)
        return self.offset + self.amplitude * s, self._aw * np.cos(arg), self._minus_aww * s

    def describe(self) -> dict[str, Any]:
        """``{"kind": "sine", "n", "amplitude", "frequency", "phase", "offset"}`` (lists)."""
        return {
            "kind": "sine", "n": self.n, "amplitude": self.amplitude.tolist(),
            "frequency": self.frequency.tolist(), "phase": self.phase.tolist(),
            "offset": self.offset.tolist(),
        }  # fmt: skip

    def __repr__(self) -> str:
        return (
            f"SineReference(amplitude={self.amplitude}, frequency={self.frequency}, "
            f"phase={self.phase}, offset={self.offset})"
        )


class MinimumJerkReference(Reference):
    """Minimum-jerk segments through waypoints, at rest at each waypoint.

    Parameters
    ----------
    waypoints : array (k, n)
        Joint positions to pass through [rad], ``k ≥ 2``.
    times : array (k,)
        Strictly increasing arrival times [s]; before the first and after the last the
        reference holds still.
    """

    def __init__(self, waypoints: ArrayLike, times: ArrayLike) -> None:
        w = np.asarray(waypoints, dtype=float)
        t = np.asarray(times, dtype=float)
        if w.ndim != 2 or w.shape[0] < 2:
            raise InvalidInputError(f"waypoints must have shape (k >= 2, n), got {w.shape}")
        if t.shape != (w.shape[0],):
            raise InvalidInputError(f"times must have shape ({w.shape[0]},), got {t.shape}")
        if not (np.all(np.isfinite(w)) and np.all(np.isfinite(t))):
            raise InvalidInputError("waypoints and times must be finite")
        if np.any(np.diff(t) <= 0):
            raise InvalidInputError(f"times must be strictly increasing, got {t}")
        self.waypoints = w
        self.times = t
        self.n = int(w.shape[1])

    def describe(self) -> dict[str, Any]:
        """``{"kind": "minimum_jerk", "n", "waypoints" (k, n), "times" (k,) [s]}``."""
        return {"kind": "minimum_jerk", "n": self.n, "waypoints": self.waypoints.tolist(),
                "times": self.times.tolist()}  # fmt: skip

    def __call__(self, t: float) -> ReferenceSample:
        """Return the reference at time ``t`` [s]."""
        times = self.times
        if t <= times[0]:
            return ReferenceSample(self.waypoints[0].copy(), np.zeros(self.n), np.zeros(self.n))
        if t >= times[-1]:
            return ReferenceSample(self.waypoints[-1].copy(), np.zeros(self.n), np.zeros(self.n))
        k = int(np.searchsorted(times, t, side="right")) - 1
        T = times[k + 1] - times[k]
        x = (t - times[k]) / T
        dq = self.waypoints[k + 1] - self.waypoints[k]
        # s(x) = 10x³ − 15x⁴ + 6x⁵ and its derivatives.
        s = x**3 * (10.0 - 15.0 * x + 6.0 * x * x)
        ds = 30.0 * x * x * (1.0 - x) ** 2 / T
        dds = 60.0 * x * (1.0 - x) * (1.0 - 2.0 * x) / (T * T)
        return ReferenceSample(self.waypoints[k] + s * dq, ds * dq, dds * dq)


class SampledReference(Reference):
    """A reference from samples: a cubic spline through ``(t_k, q_k)`` and its derivatives.

    Parameters
    ----------
    t : array (k,)
        Strictly increasing sample times [s], ``k ≥ 4``.
    q : array (k, n)
        Joint positions [rad].
    bc_type : str
        Spline end conditions (SciPy's ``CubicSpline``); ``"natural"`` by default.
    """

    def __init__(self, t: np.ndarray, q: np.ndarray, bc_type: str = "natural") -> None:
        tt = np.asarray(t, dtype=float)
        qq = np.asarray(q, dtype=float)
        if qq.ndim == 1:
            qq = qq[:, None]
        if tt.ndim != 1 or tt.shape[0] < 4:
            raise InvalidInputError(f"t must be 1-D with at least 4 samples, got shape {tt.shape}")
        if qq.shape[0] != tt.shape[0]:
            raise InvalidInputError(
                f"q must have one row per sample time: t has {tt.shape[0]}, q has shape {qq.shape}"
            )
        if not (np.all(np.isfinite(tt)) and np.all(np.isfinite(qq))):
            bad = np.argwhere(~np.isfinite(qq))
            where = f" (first at sample {bad[0][0]}, joint {bad[0][1]})" if bad.size else ""
            raise InvalidInputError(f"A sampled reference must be finite{where}")
        if np.any(np.diff(tt) <= 0):
            raise InvalidInputError("t must be strictly increasing")
        self.n = int(qq.shape[1])
        self.t0 = float(tt[0])
        self.t1 = float(tt[-1])
        from scipy.interpolate import CubicSpline  # scipy only when a spline is asked for

        self._spline = CubicSpline(tt, qq, axis=0, bc_type=bc_type)
        self._d1 = self._spline.derivative(1)
        self._d2 = self._spline.derivative(2)
        self._samples = int(tt.shape[0])

    def describe(self) -> dict[str, Any]:
        """``{"kind": "sampled", "n", "samples", "t0", "t1"}``: a spline through samples."""
        samples = getattr(self, "_samples", None)
        return {"kind": "sampled", "n": self.n, "samples": samples, "t0": self.t0,
                "t1": self.t1}  # fmt: skip

    def __call__(self, t: float) -> ReferenceSample:
        """Return the reference at time ``t`` [s] (held at the ends outside the samples)."""
        if t < self.t0 or t > self.t1:
            tc = min(max(t, self.t0), self.t1)
            return ReferenceSample(self._spline(tc), np.zeros(self.n), np.zeros(self.n))
        return ReferenceSample(self._spline(t), self._d1(t), self._d2(t))


class CallableReference(Reference):
    """A user function ``q_d(t) -> (n,)``, with optional exact derivative functions.

    Missing derivatives are taken by central differences with step ``h`` [s] (error
    ``O(h²)``; the default ``h = 1e-4`` s gives about 1e-8 relative error on smooth signals):
    ``q̇_d = (q_d(t + h) − q_d(t − h)) / 2h``,
    ``q̈_d = (q_d(t + h) − 2 q_d(t) + q_d(t − h)) / h²``.

    :meth:`samples` calls the function once on an array of times when it accepts one (as a
    function written with numpy does) and gives the same numbers as one call per time; a
    function that does not (``math.sin``, ``if t < 1``) is called once per time.
    """

    def __init__(
        self,
        q: Callable[[float], Sequence[float] | np.ndarray],
        dq: Callable[[float], Sequence[float] | np.ndarray] | None = None,
        ddq: Callable[[float], Sequence[float] | np.ndarray] | None = None,
        n: int | None = None,
        h: float = 1e-4,
    ) -> None:
        for label, fn in (("q_d", q), ("dq_d", dq), ("ddq_d", ddq)):
            if fn is not None and not callable(fn):
                raise InvalidInputError(f"{label} must be callable, got {type(fn).__name__}")
        if isinstance(h, bool) or not (isinstance(h, int | float) and h > 0):
            raise InvalidInputError(f"finite-difference step h must be a number > 0 s, got {h!r}")
        self._q, self._dq, self._ddq, self.h = q, dq, ddq, float(h)
        self._vectorised: bool | None = None  # decided at the first block of samples
        #: Whether q̈_d (and maybe q̇_d) come from central differences of the user's function.
        self.finite_difference = ddq is None
        first = self._eval(q, 0.0, "q_d", n)
        self.n = int(first.shape[0])

    def describe(self) -> dict[str, Any]:
        """``{"kind": "callable", "n", "q_d"}`` and how the derivatives are had.

        The functions by ``module.qualname``; ``"finite_difference_h"`` [s] for each
        derivative taken by central differences.
        """
        out: dict[str, Any] = {"kind": "callable", "n": self.n, "q_d": function_name(self._q)}
        for label, fn in (("dq_d", self._dq), ("ddq_d", self._ddq)):
            out[label] = function_name(fn) if fn is not None else "finite differences"
        if self._dq is None or self._ddq is None:
            out["finite_difference_h"] = self.h
        return out

    def _eval(self, fn: Callable, t: float, label: str, n: int | None = None) -> np.ndarray:
        raw = call_of_time(label, fn, t)
        value = np.atleast_1d(np.asarray(raw))
        expected = n if n is not None else getattr(self, "n", None)
        if value.dtype.kind not in "iuf":
            raise InvalidInputError(
                f"{label}(t) must return real numbers, got {raw!r} at t = {t} s"
            )
        value = value.astype(float, copy=False)
        if value.ndim != 1 or (expected is not None and value.shape != (expected,)):
            raise InvalidInputError(
                f"{label}(t) must return shape ({expected if expected else 'n'},), got "
                f"{value.shape} at t = {t} s"
            )
        if not np.all(np.isfinite(value)):
            raise InvalidInputError(f"{label}(t) returned a non-finite value {value} at t = {t} s")
        return value

    def __call__(self, t: float) -> ReferenceSample:
        """Return the reference at time ``t`` [s]."""
        h = self.h
        q = self._eval(self._q, t, "q_d")
        if self._dq is not None:
            dq = self._eval(self._dq, t, "dq_d")
        else:
            qp, qm = self._eval(self._q, t + h, "q_d"), self._eval(self._q, t - h, "q_d")
            dq = (qp - qm) / (2 * h)
        if self._ddq is not None:
            ddq = self._eval(self._ddq, t, "ddq_d")
        elif self._dq is not None:
            ddq = (self._eval(self._dq, t + h, "dq_d") - self._eval(self._dq, t - h, "dq_d")) / (
                2 * h
            )
        else:
            ddq = (qp - 2 * q + qm) / (h * h)
        return ReferenceSample(q, dq, ddq)

    def _block(self, fn: Callable, times: np.ndarray) -> np.ndarray | None:
        """``fn`` on an array of times as ``(K, n)``, or None if it does not vectorise.

        A function written for a scalar ``t`` that broadcasts a column of times
        (``0.2 * np.sin(t + np.arange(n))``) is called once on ``times[:, None]``; that form is
        kept only if its first and last rows are the bits of one call per time.
        """
        K, n = times.shape[0], self.n
        value = self._try(fn, times)
        if value is not None and value.shape == (n, K) and K != n:
            return np.ascontiguousarray(value.T, dtype=float)
        if value is not None and value.shape == (K, n) and K != n:
            return np.ascontiguousarray(value, dtype=float)
        value = self._try(fn, times[:, None])
        if value is None or value.shape != (K, n) or K == n:
            return None
        value = np.ascontiguousarray(value, dtype=float)
        for k in (0, K - 1):
            one = self._try(fn, float(times[k]))
            if one is None or not np.array_equal(np.asarray(one, dtype=float), value[k]):
                return None
        return value

    @staticmethod
    def _try(fn: Callable, times: Any) -> np.ndarray | None:
        """``fn(times)`` as a real array, or None if it fails or is not real."""
        try:
            with np.errstate(all="ignore"):
                value = np.asarray(fn(times))
        except Exception:  # noqa: BLE001 - any failure means "call it per time"
            return None
        return value if value.dtype.kind in "iuf" else None

    def samples(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The reference at ``times`` ``(K,)``: ``(K, n)`` arrays, as ``__call__`` at each time."""
        times = np.asarray(times, dtype=float)
        if self._vectorised is not False and times.size >= 2 and times.size != self.n:
            block = self._samples_vectorised(times)
            if block is not None:
                self._vectorised = True
                return block
            self._vectorised = False
        return super().samples(times)

    def _samples_vectorised(
        self, times: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        h = self.h
        q = self._block(self._q, times)
        if q is None:
            return None
        if self._dq is not None:
            dq = self._block(self._dq, times)
        else:
            qp, qm = self._block(self._q, times + h), self._block(self._q, times - h)
            dq = None if qp is None or qm is None else (qp - qm) / (2 * h)
        if dq is None:
            return None
        if self._ddq is not None:
            ddq = self._block(self._ddq, times)
        elif self._dq is not None:
            dp, dm = self._block(self._dq, times + h), self._block(self._dq, times - h)
            ddq = None if dp is None or dm is None else (dp - dm) / (2 * h)
        else:
            ddq = (qp - 2 * q + qm) / (h * h)
        if ddq is None:
            return None
        # The same numbers as one call per time, or the function is not what it seems.
        for k in {0, times.size - 1}:
            one = self(float(times[k]))
            if not all(np.array_equal(a[k], b) for a, b in zip((q, dq, ddq), one, strict=True)):
                return None
        for label, arr in (("q_d", q), ("dq_d", dq), ("ddq_d", ddq)):
            if not np.all(np.isfinite(arr)):
                k = int(np.flatnonzero(~np.all(np.isfinite(arr), axis=1))[0])
                raise InvalidInputError(
                    f"{label}(t) returned a non-finite value {arr[k]} at t = {times[k]} s"
                )
        return q, dq, ddq
