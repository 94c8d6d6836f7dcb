"""What every controller is: ``reset`` then ``step(t, q, q̇, reference)`` once per period.

A controller works outside our simulator, on another simulator or a real arm::

    ctrl.reset()
    for each control period k:
        tau = ctrl.step(t_k, q_k, dq_k, reference_k)   # reference_k = (q_d, dq_d, ddq_d)

``step`` returns the torque ``(n,)`` [N·m] to hold over the next period ``dt``. Every call
checks its inputs (shapes and finiteness, in one pass over the stacked vectors) before any
internal state changes, so a bad sample raises :class:`~afbdsc_nlink.errors.InvalidInputError`
and the next good one continues as if it had not happened.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from typing import Any, ClassVar, NamedTuple

import numpy as np

from .._validate import number
from ..errors import InvalidInputError
from ..model import NominalModel

__all__ = ["Controller", "ReferenceSample", "check_dt"]


class ReferenceSample(NamedTuple):
    """The reference at one instant: position, velocity, acceleration, each ``(n,)``."""

    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray


_LABELS = ("q", "dq", "q_d", "dq_d", "ddq_d")


def check_dt(dt: Any) -> float:
    """The control period as a float > 0 [s], or a clear error."""
    return number("control period dt", dt, minimum=0.0, unit="s")


class Controller(ABC):
    """Base class of the discrete-time controllers (``reset`` then ``step`` every ``dt``).

    Subclasses set ``name``, ``n``, ``dt`` and ``model`` and implement :meth:`reset` and
    :meth:`step`. Everything a controller holds pickles, mid-run included.
    """

    name: ClassVar[str] = "controller"
    n: int
    dt: float
    model: NominalModel

    @abstractmethod
    def reset(self) -> None:
        """Forget all internal state; the next ``step`` is sample k = 0."""

    @abstractmethod
    def step(
        self, t: float, q: np.ndarray, dq: np.ndarray, reference: ReferenceSample
    ) -> np.ndarray:
        """Return the torque ``(n,)`` [N·m] to hold over the next control period."""

    def theta_norm(self) -> float:
        """Norm of all adaptive weights (0 for controllers that do not adapt)."""
        return 0.0

    def describe(self) -> dict[str, Any]:
        """What the controller is, JSON-able (stored in ``TrackingResult.info``)."""
        return {"controller": self.name}

    def _inputs(
        self, q: Any, dq: Any, reference: Any
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(q, q̇, q_d, q̇_d, q̈_d)`` as float arrays, checked in one pass (every step).

        One concatenation and one dot product with zeros (NaN iff something is not finite)
        on the good path; the slow path only runs to name what is wrong.
        """
        n = self.n
        try:
            q_d, dq_d, ddq_d = reference
            x = np.concatenate((q, dq, q_d, dq_d, ddq_d))
            good = x.shape == (5 * n,) and x.dtype.kind in "fiu"
            if good:
                good = not math.isnan(x.dot(self._zeros5))
        except (TypeError, ValueError):
            good = False
        if not good:
            self._refuse(q, dq, reference)
        return (
            np.asarray(q, dtype=float),
            np.asarray(dq, dtype=float),
            np.asarray(q_d, dtype=float),
            np.asarray(dq_d, dtype=float),
            np.asarray(ddq_d, dtype=float),
        )

    @property
    def _zeros5(self) -> np.ndarray:
        z = self.__dict__.get("_zeros5_cache")
        if z is None or z.shape != (5 * self.n,):
            z = np.zeros(5 * self.n)
            self.__dict__["_zeros5_cache"] = z
        return z

    def _refuse(self, q: Any, dq: Any, reference: Any) -> None:
        n = self.n
        try:
            parts = tuple(reference)
        except TypeError:
            parts = ()
        if len(parts) != 3:
            raise InvalidInputError(
                f"{self.name}.step: reference must be (q_d, dq_d, ddq_d) of shape ({n},) each, "
                f"got {type(reference).__name__}"
            )
        for label, value in zip(_LABELS, (q, dq, *parts), strict=True):
            try:
                arr = np.asarray(value)
            except (TypeError, ValueError):
                arr = np.asarray(None)
            if arr.dtype.kind not in "iuf" or arr.shape != (n,):
                what = f"dtype {arr.dtype}" if arr.dtype.kind not in "iuf" else f"shape {arr.shape}"
                raise InvalidInputError(
                    f"{self.name}.step: {label} must be {n} real numbers (shape ({n},)), got "
                    f"{what}: {value!r}"
                )
            bad = np.flatnonzero(~np.isfinite(arr.astype(float)))
            if bad.size:
                i = int(bad[0])
                raise InvalidInputError(
                    f"{self.name}.step: {label}[{i}] = {arr[i]} is not finite (joint "
                    f"{self.model.joint_names[i]!r}); the controller state is unchanged"
                )
        raise InvalidInputError(f"{self.name}.step: the inputs are not usable")  # pragma: no cover
