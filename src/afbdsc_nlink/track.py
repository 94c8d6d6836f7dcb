"""``track``: load a robot, give a reference, get the closed-loop result in one call."""

from __future__ import annotations

import math
import os
import warnings
from collections.abc import Callable, Sequence
from typing import Any, Literal

import numpy as np

from .controllers import (
    AFBDSC,
    BAFC,
    AfbdscGains,
    AfbdscSettings,
    ComputedTorque,
    Controller,
    PDGravity,
)
from .errors import InvalidInputError
from .fuzzy import Universe
from .plant import SineDisturbance, UncertainPlant
from .reference import Reference, SineReference, as_reference
from .result import TrackingResult
from .robot import NominalModel, Robot, load_robot
from .simulate import simulate

__all__ = [
    "CONTROLLERS",
    "ReferenceLimitWarning",
    "default_reference",
    "make_controller",
    "reference_universes",
    "track",
]

#: Controller names accepted by :func:`track` and the command line.
CONTROLLERS = ("afbdsc", "bafc", "computed_torque", "pd_gravity")

#: Samples of the reference checked against the joint limits before a run.
_LIMIT_CHECK_SAMPLES = 501


class ReferenceLimitWarning(UserWarning):
    """The reference leaves a joint's position limits."""


def default_reference(
    robot: Robot, amplitude: float = 0.3, frequency: float = 1.0
) -> SineReference:
    """A sine per joint about the middle of its limits (0 where a limit is infinite).

    The amplitude is capped at a quarter of each joint's range so that the reference stays
    inside the limits; joint i is phase-shifted by i·π/4 so that joints do not move in lockstep.
    """
    lower, upper = robot.lower, robot.upper
    finite = np.isfinite(lower) & np.isfinite(upper) & (upper > lower)
    centre = np.where(finite, 0.5 * (lower + upper), 0.0)
    span = np.where(finite, upper - lower, np.inf)
    amp = np.minimum(amplitude, 0.25 * span)
    phase = np.arange(robot.n) * np.pi / 4
    return SineReference(amp, frequency, phase, centre, n=robot.n)


def reference_universes(
    reference: Reference, duration: float, margin: float = 0.2, samples: int = 2001
) -> tuple[Universe, Universe, Universe]:
    """Fuzzy sets spread over the range the reference visits, for ``AfbdscSettings(universe=...)``.

    Each input's five sets cover ``[min, max]`` of ``q_d``, ``q̇_d`` and ``q̈_d`` over
    ``[0, duration]``, widened by ``margin`` of the span on each side (and to at least
    ±0.05 about the centre, so that a joint that does not move still has distinct sets).

    Returns
    -------
    tuple of Universe
        ``(q, q̇, q̈)`` universes of ``reference.n`` inputs each.
    """
    if not (math.isfinite(duration) and duration > 0):
        raise InvalidInputError(f"duration must be a finite number > 0 s, got {duration}")
    ts = np.linspace(0.0, duration, samples)
    values = [np.array([reference(float(t))[k] for t in ts]) for k in range(3)]
    out = []
    for v in values:
        lo, hi = v.min(axis=0), v.max(axis=0)
        mid, half = 0.5 * (lo + hi), np.maximum(0.5 * (hi - lo) * (1 + 2 * margin), 0.05)
        out.append(Universe.from_ranges(mid - half, mid + half))
    return out[0], out[1], out[2]


def make_controller(
    name: str,
    model: NominalModel,
    *,
    gains: AfbdscGains | None = None,
    settings: AfbdscSettings | None = None,
    dt: float = 1e-3,
) -> Controller:
    """Build a controller by name (``afbdsc``, ``bafc``, ``computed_torque``, ``pd_gravity``)."""
    if name == "afbdsc":
        return AFBDSC(model, gains, settings, dt)
    if name == "bafc":
        return BAFC(model, gains, settings, dt)
    if gains is not None or settings is not None:
        raise InvalidInputError(f"gains and settings are AFBDSC/BAFC options, not {name!r}'s")
    if name == "computed_torque":
        return ComputedTorque(model, dt=dt)
    if name == "pd_gravity":
        return PDGravity(model, dt=dt)
    raise InvalidInputError(f"Unknown controller {name!r}; choose one of {list(CONTROLLERS)}")


def _plant(
    model: NominalModel,
    model_error: float | tuple[float, float] | NominalModel | None,
    disturbance: float | Callable[[float], np.ndarray] | None,
    disturbance_level: Literal["acceleration", "torque"],
) -> UncertainPlant:
    n = model.n
    dist: Callable[[float], np.ndarray] | None
    if disturbance is None:
        dist = None
    elif callable(disturbance):
        dist = disturbance
    elif isinstance(disturbance, int | float):
        dist = SineDisturbance(float(disturbance), 2.0, n=n)
    else:
        raise InvalidInputError(
            "disturbance must be None, an amplitude (a sine at 2 rad/s as in the paper) or a "
            f"callable t -> ({n},), got {type(disturbance).__name__}"
        )
    if model_error is None:
        return UncertainPlant(model, disturbance=dist, disturbance_level=disturbance_level)
    if isinstance(model_error, int | float):
        return UncertainPlant(
            model, float(model_error), float(model_error), disturbance=dist,
            disturbance_level=disturbance_level,
        )  # fmt: skip
    if isinstance(model_error, tuple) and len(model_error) == 2:
        return UncertainPlant(
            model, float(model_error[0]), float(model_error[1]), disturbance=dist,
            disturbance_level=disturbance_level,
        )  # fmt: skip
    if isinstance(model_error, NominalModel):
        return UncertainPlant(
            model, true_model=model_error, disturbance=dist, disturbance_level=disturbance_level
        )
    raise InvalidInputError(
        "model_error must be None, δ (ΔM = δ M0, Δh = δ h0), a pair (δM, δh) or a true model "
        f"(e.g. robot.perturbed(1.3)), got {type(model_error).__name__}"
    )


def _check_reference(robot: NominalModel, ref: Reference, duration: float) -> None:
    """Refuse a reference that is not finite; warn where it leaves the joint limits."""
    lower = getattr(robot, "lower", None)
    upper = getattr(robot, "upper", None)
    names = getattr(robot, "joint_names", [f"joint{i + 1}" for i in range(robot.n)])
    warned = False
    for t in np.linspace(0.0, duration, _LIMIT_CHECK_SAMPLES):
        sample = ref(float(t))
        for label, value in zip(("q_d", "dq_d", "ddq_d"), sample, strict=True):
            arr = np.asarray(value, dtype=float)
            if arr.shape != (robot.n,):
                raise InvalidInputError(
                    f"The reference gives {label} of shape {arr.shape} at t = {t:.3f} s, "
                    f"expected ({robot.n},)"
                )
            if not np.all(np.isfinite(arr)):
                i = int(np.flatnonzero(~np.isfinite(arr))[0])
                raise InvalidInputError(
                    f"The reference is not finite at t = {t:.3f} s: {label} of joint "
                    f"{names[i]!r} is {arr[i]}"
                )
        if warned or lower is None or upper is None:
            continue
        q = np.asarray(sample.q)
        bad = np.flatnonzero((q < lower) | (q > upper))
        if bad.size:
            i = int(bad[0])
            warnings.warn(
                f"The reference leaves the limits of joint {names[i]!r} at t = {t:.3f} s: "
                f"q_d = {q[i]:.4f} outside [{lower[i]:.4f}, {upper[i]:.4f}]",
                ReferenceLimitWarning,
                stacklevel=3,
            )
            warned = True


def track(
    robot: Robot | NominalModel | str | os.PathLike[str],
    q_d: Reference | Callable[[float], Any] | tuple[np.ndarray, np.ndarray] | Sequence[float],
    duration: float,
    *,
    controller: str | Controller = "afbdsc",
    gains: AfbdscGains | None = None,
    settings: AfbdscSettings | None = None,
    model_error: float | tuple[float, float] | NominalModel | None = None,
    disturbance: float | Callable[[float], np.ndarray] | None = None,
    disturbance_level: Literal["acceleration", "torque"] = "acceleration",
    dt: float | None = None,
    plant_dt: float | None = None,
    q0: Sequence[float] | np.ndarray | None = None,
    dq0: Sequence[float] | np.ndarray | None = None,
    torque_limit: Sequence[float] | np.ndarray | Literal["urdf"] | None = None,
    log_every: int = 1,
    progress: Callable[[float], None] | None = None,
) -> TrackingResult:
    """Track ``q_d`` with a controller on a (possibly uncertain) plant; return the result.

    Parameters
    ----------
    robot : Robot, NominalModel, str or path
        A loaded robot, or anything :func:`load_robot` accepts (``"two_link"``, ``"ur5"``,
        a URDF path).
    q_d : Reference, callable, (t, q) samples or constant (n,)
        The reference; see :func:`as_reference`.
    duration : float
        Horizon [s].
    controller : str or Controller
        ``"afbdsc"`` (default), ``"bafc"``, ``"computed_torque"``, ``"pd_gravity"``, or a
        controller object built on the nominal model.
    gains, settings : AfbdscGains, AfbdscSettings, optional
        For ``afbdsc`` and ``bafc``; default: the paper's gains, ``per_joint`` networks for
        n > 2 and ``coupled`` for n <= 2.
    model_error : float, (δM, δh) or NominalModel, optional
        Plant uncertainty: ``ΔM = δM M0``, ``Δh = δh h0``, or a true model such as
        ``robot.perturbed(inertia_scale=1.3, payload=Payload(2.0))``. Default: none.
    disturbance : float or callable, optional
        ``d(t)``; a number is the amplitude of the paper's ``sin 2t`` on every joint.
    disturbance_level : {"acceleration", "torque"}
        Whether ``d`` is an acceleration (``f = M0 d``, the paper) or a torque.
    dt : float, optional
        Control period [s] (default 1 ms, or the controller object's own ``dt``).
    plant_dt : float, optional
        Plant RK4 step [s], a whole fraction of ``dt`` (default ``dt``).
    q0, dq0 : (n,), optional
        Initial state (default: on the reference, ``q_d(0)``, ``q̇_d(0)``).
    torque_limit : (n,), "urdf" or None
        Actuator saturation: given limits [N·m], the URDF effort limits, or none.
    log_every : int
        Keep every ``log_every``-th sample.
    progress : callable(fraction), optional
        Progress callback.

    Returns
    -------
    TrackingResult
        With ``result.metrics`` and ``result.save(path)``.
    """
    model = robot if isinstance(robot, NominalModel) else load_robot(robot)
    n = model.n
    if not (isinstance(duration, int | float) and math.isfinite(duration) and duration > 0):
        raise InvalidInputError(f"duration must be a finite number > 0 s, got {duration!r}")
    ref = as_reference(q_d, n)
    _check_reference(model, ref, float(duration))
    if isinstance(controller, Controller):
        ctrl = controller
        if gains is not None or settings is not None:
            raise InvalidInputError("Pass gains and settings to the controller object itself")
        if dt is not None and not math.isclose(ctrl.dt, dt):
            raise InvalidInputError(f"controller.dt = {ctrl.dt} s differs from dt = {dt} s")
    elif isinstance(controller, str):
        ctrl = make_controller(
            controller, model, gains=gains, settings=settings, dt=1e-3 if dt is None else dt
        )
    else:
        raise InvalidInputError(
            f"controller must be a name {list(CONTROLLERS)} or a Controller, got "
            f"{type(controller).__name__}"
        )
    plant = _plant(model, model_error, disturbance, disturbance_level)
    limit: Any = torque_limit
    if isinstance(torque_limit, str):
        if torque_limit != "urdf":
            raise InvalidInputError(
                f"torque_limit must be limits, 'urdf' or None, got {torque_limit!r}"
            )
        effort = getattr(model, "effort_limit", None)
        if effort is None or not np.all(np.asarray(effort) > 0):
            raise InvalidInputError(
                f"torque_limit='urdf' needs effort limits > 0 in the URDF, got {effort}"
            )
        limit = effort
    info: dict[str, Any] = {
        "robot": getattr(model, "name", type(model).__name__),
        "joint_names": list(getattr(model, "joint_names", [])),
        "n": n,
        "reference": repr(ref),
        "model_error": repr(model_error),
        "disturbance": repr(plant.disturbance),
        "disturbance_level": disturbance_level,
    }
    if isinstance(ctrl, AFBDSC):
        info["gains"] = {k: v for k, v in vars(ctrl.gains).items()}
        info["settings"] = {
            k: (v if isinstance(v, str | float | int | type(None)) else repr(v))
            for k, v in vars(ctrl.settings).items()
        }
        info["structure"] = ctrl.phi1.structure
        info["rules"] = ctrl.phi1.rules
    return simulate(
        plant,
        ctrl,
        ref,
        float(duration),
        q0=q0,
        dq0=dq0,
        plant_dt=plant_dt,
        torque_limit=limit,
        log_every=log_every,
        progress=progress,
        info=info,
    )
