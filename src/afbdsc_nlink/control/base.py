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

import dataclasses
import math
from abc import ABC, abstractmethod
from typing import Any, ClassVar, NamedTuple

import numpy as np

from .._validate import number, vector
from ..errors import InvalidInputError
from ..model import NominalModel

__all__ = [
    "Controller", "ReferenceSample", "check_dt", "check_model", "gains_or_fields",
    "torque_limit_of",
]  # fmt: skip


class ReferenceSample(NamedTuple):
    """The reference at one instant: position, velocity, acceleration, each ``(n,)``."""

    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray


_LABELS = ("q", "dq", "q_d", "dq_d", "ddq_d")
_F64 = np.dtype(np.float64)


def check_model(name: str, model: Any) -> NominalModel:
    """``model`` if it is a :class:`~afbdsc_nlink.model.NominalModel`, else a clear error."""
    if not isinstance(model, NominalModel):
        raise InvalidInputError(
            f"{name}: model must be a NominalModel (e.g. load_robot(...)), got "
            f"{type(model).__name__}"
        )
    return model


def check_dt(dt: Any) -> float:
    """The control period as a float > 0 [s], or a clear error."""
    return number("control period dt", dt, minimum=0.0, unit="s")


def gains_or_fields(name: str, cls: type, gains: Any, fields: dict[str, Any]) -> Any:
    """A controller's gains: ``gains`` (an instance of ``cls``), or ``cls(**fields)``.

    The one reading of a controller that takes ``gains=`` or the gains' fields as its options
    (``slotine_li``, ``sliding_mode``): both given, an unknown field, or gains of another class
    are refused, naming the controller ``name`` and what it takes. A bad gain's error has
    ``.field`` ``"gains.<name>"`` (``"gains.kd"``), as the AFBDSC's gains checked at build.
    """
    if gains is not None and fields:
        raise InvalidInputError(
            f"{name}: give gains={cls.__name__}(...) or its fields {sorted(fields)}, not both",
            field="gains", value=gains,
        )  # fmt: skip
    if gains is None:
        try:
            gains = cls(**fields)
        except TypeError as exc:
            names = [f.name for f in dataclasses.fields(cls)]
            raise InvalidInputError(
                f"{name}: unknown option(s) {sorted(set(fields) - set(names))}; it takes {names}",
                field="gains", value=fields,
            ) from exc  # fmt: skip
        except InvalidInputError as exc:
            raise exc.within("gains") from None
    if not isinstance(gains, cls):
        raise InvalidInputError(
            f"{name}: gains must be {cls.__name__}, got {type(gains).__name__}",
            field="gains", value=gains,
        )  # fmt: skip
    return gains


def torque_limit_of(model: NominalModel, torque_limit: Any) -> np.ndarray | None:
    """The actuator limits ``(n,)`` [N·m] that ``torque_limit`` names, or None.

    ``None``: no saturation; ``"urdf"``: the model's effort limits (finite and > 0); values:
    one per joint (or one for all), each > 0. The returned array is read-only.
    """
    if torque_limit is None:
        return None
    n = model.n
    if isinstance(torque_limit, str):
        if torque_limit != "urdf":
            raise InvalidInputError(
                f"torque_limit must be limits, 'urdf' or None, got {torque_limit!r}"
            )
        limit = np.array(model.effort_limit, dtype=float)
        if not np.all((limit > 0) & np.isfinite(limit)):
            raise InvalidInputError(
                f"torque_limit='urdf' needs finite effort limits > 0 in the URDF, got {limit}"
            )
    else:
        limit = vector("torque_limit", torque_limit, n)
        if not np.all(limit > 0):
            raise InvalidInputError(
                f"torque_limit must be {n} values > 0 N·m, got {np.asarray(torque_limit)}"
            )
    limit.setflags(write=False)
    return limit


class Controller(ABC):
    """Base class of the discrete-time controllers (``reset`` then ``step`` every ``dt``).

    Subclasses set ``name``, ``n``, ``dt`` and ``model`` and implement :meth:`reset` and
    :meth:`torque`, the law on checked inputs; :meth:`step` checks the inputs and calls it (the
    simulator, which checks its own state and reference in bulk, calls ``torque`` directly).
    Everything a controller holds pickles, mid-run included.
    """

    name: ClassVar[str] = "controller"
    #: Whether ``torque`` also takes ``(B, n)`` states with the model a batched one (B runs
    #: at once, each the numbers of its run alone); its per-run state then lives in the
    #: attributes ``batch_state`` names. Such a class runs in a sweep with no more code.
    batch_axis: ClassVar[bool] = False
    batch_state: ClassVar[tuple[str, ...]] = ()
    n: int
    dt: float
    model: NominalModel
    #: The actuators' symmetric limits ``(n,)`` [N·m] (None: none); ``torque`` stays within.
    torque_limit: np.ndarray | None = None
    _shape1: tuple[int] | None = None  # (n,), set by the first (slow) check

    @abstractmethod
    def reset(self) -> None:
        """Forget all internal state; the next ``step`` is sample k = 0."""

    def step(
        self, t: float, q: np.ndarray, dq: np.ndarray, reference: ReferenceSample
    ) -> np.ndarray:
        """Return the torque ``(n,)`` [N·m] to hold over the next control period.

        ``q``, ``dq`` and the three parts of ``reference`` must be ``(n,)`` real and finite;
        otherwise :class:`~afbdsc_nlink.errors.InvalidInputError` names the culprit and the
        controller's state is left as it was. The check is one concatenation and one dot
        product (``x·x`` is inf or NaN iff some ``x_i`` is).
        """
        x: np.ndarray | None = None
        q_d: Any
        dq_d: Any
        ddq_d: Any
        try:
            q_d, dq_d, ddq_d = reference
        except (TypeError, ValueError):
            q_d = dq_d = ddq_d = None
        s1, f8, nd = self._shape1, _F64, np.ndarray
        if (  # the fast path: five float64 (n,) arrays (anything else takes the slow one)
            type(q) is nd
            and type(dq) is nd
            and type(q_d) is nd
            and type(dq_d) is nd
            and type(ddq_d) is nd
            and q.shape == s1
            and dq.shape == s1
            and q_d.shape == s1
            and dq_d.shape == s1
            and ddq_d.shape == s1
            and q.dtype is f8
            and dq.dtype is f8
            and q_d.dtype is f8
            and dq_d.dtype is f8
            and ddq_d.dtype is f8
        ):
            x = np.concatenate((q, dq, q_d, dq_d, ddq_d))
            if not math.isfinite(x.dot(x)):  # inf or NaN iff an x_i is (no FP warning)
                x = None
        if x is None:
            x = self._checked(q, dq, reference)
        n = self.n
        return self.torque(t, x[:n], x[n : 2 * n], x[2 * n : 3 * n], x[3 * n : 4 * n], x[4 * n :])

    @abstractmethod
    def torque(
        self,
        t: float,
        q: np.ndarray,
        dq: np.ndarray,
        q_d: np.ndarray,
        dq_d: np.ndarray,
        ddq_d: np.ndarray,
    ) -> np.ndarray:
        """The law on checked float ``(n,)`` arrays: the torque ``(n,)`` [N·m] (state advances)."""

    def theta_norm(self) -> float:
        """Norm of all adaptive weights (0 for controllers that do not adapt)."""
        return 0.0

    def adaptive_parameters(self) -> np.ndarray | None:
        """The adapted parameters of every run now, ``(B, p)`` (a copy), or None if it has none.

        A controller that returns an array here also gives :meth:`parameter_names`; a run
        then logs them as ``TrackingResult.theta_hat`` ``(K, p)``. The default: none.
        """
        return None

    def parameter_names(self) -> list[str]:
        """The ``p`` labels of :meth:`adaptive_parameters` (none by default)."""
        return []

    def describe(self) -> dict[str, Any]:
        """What the controller is, JSON-able (stored in ``TrackingResult.info``)."""
        return {"controller": self.name}

    def _checked(self, q: Any, dq: Any, reference: Any) -> np.ndarray:
        """The slow path of :meth:`step`: ``[q, q̇, q_d, q̇_d, q̈_d]`` as floats, or a clear error."""
        n = self.n
        self._shape1 = (n,)
        try:
            parts = [np.asarray(v) for v in (q, dq, *reference)]
        except (TypeError, ValueError):
            parts = []
        if len(parts) != 5 or any(
            p.shape != (n,) or p.dtype.kind not in "fiu" or not np.all(np.isfinite(p))
            for p in parts
        ):
            self._refuse(q, dq, reference)
        return np.concatenate(parts).astype(np.float64, copy=False)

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
