"""``simulate``: one closed-loop run, the case ``B = 1`` of :mod:`~afbdsc_nlink.sim.loop`.

At every control sample ``k`` (``t_k = k·dt``) the controller sees ``(q_k, q̇_k)`` and the
reference, and returns ``τ_k``; the torque is held over the period while the plant advances by
``substeps`` steps of ``dt/substeps`` (the paper preset: one RK4 step per period). The plant
is ours (:class:`~afbdsc_nlink.sim.plant.UncertainPlant`, a batch plant of one arm) or any
:class:`~afbdsc_nlink.sim.plant.Plant`; the controller object is stepped itself
(:class:`~afbdsc_nlink.control.batch.SingleController`), so it holds the run's final state.
This module checks the arguments, runs the loop and turns its arrays into a
:class:`~afbdsc_nlink.results.TrackingResult`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from .._describe import describe
from .._validate import integer, number, vector
from ..control import Controller
from ..control.batch import SingleController
from ..errors import DivergenceError, InvalidInputError
from ..results import TrackingResult
from .actuation import Actuation
from .batch_plant import BatchPlant
from .feasibility import effort_limits, effort_metrics, required_demands
from .loop import BLOCK, DIVERGENCE_BOUND, HUGE_ACCELERATION, LoopResult, closed_loop
from .plant import Plant, check_plant, rows_of
from .reference import Reference
from .sensing import Sensing

__all__ = ["BLOCK", "HUGE_ACCELERATION", "plant_substeps", "run_summary", "simulate"]

#: Relative tolerance when checking that the plant step divides the control period.
_RATIO_TOL = 1e-9


def plant_substeps(control_dt: float, plant_dt: float | None) -> int:
    """Number of plant steps per control period; refuses a ratio that is not whole."""
    if plant_dt is None:
        return 1
    plant_dt = number("plant_dt", plant_dt, minimum=0.0, unit="s")
    ratio = control_dt / plant_dt
    k = round(ratio)
    if k < 1 or abs(ratio - k) > _RATIO_TOL * ratio:
        raise InvalidInputError(
            f"The plant step {plant_dt} s must divide the control period {control_dt} s a whole "
            f"number of times (dt / plant_dt = {ratio:.6g})"
        )
    return int(k)


def initial_state(
    name: str, value: Sequence[float] | np.ndarray | None, default: np.ndarray, bound: float
) -> np.ndarray:
    """An initial ``q0`` or ``dq0``: given or the reference's, finite and inside ``bound``."""
    arr = (
        np.array(default, dtype=float)
        if value is None
        else vector(name, value, default.shape[0], broadcast=False)
    )
    if np.max(np.abs(arr), initial=0.0) >= bound:
        i = int(np.argmax(np.abs(arr)))
        raise InvalidInputError(
            f"{name}[{i}] = {arr[i]:g} is outside the divergence bound |{name}| < {bound:g}: "
            "the run would be reported as diverged at t = 0 (raise divergence_bound if meant)"
        )
    return arr


def run_summary(result: LoopResult, i: int, saturation: bool) -> dict[str, Any] | None:
    """Run ``i``'s metrics as a ``TrackingResult`` holds them: per-joint lists, None if empty."""
    if result.samples[i] == 0:
        return None
    out: dict[str, Any] = {}
    for key, value in result.metrics.items():
        out[key] = float(value[i]) if value.ndim == 1 else value[i].tolist()
    if not saturation:
        out.pop("saturated_fraction", None)
    return out


def rate_limit_of(
    value: Sequence[float] | np.ndarray | None, nominal: Any, n: int
) -> np.ndarray | None:
    """The torque-rate limit ``(n,)`` [N·m/s]: given, or the nominal robot's if it has one."""
    if value is not None:
        limit = vector("torque_rate_limit", value, n)
        if not np.all(limit > 0):
            raise InvalidInputError(
                f"torque_rate_limit must be {n} values > 0 N·m/s, got {np.asarray(value)}"
            )
        return limit
    known = getattr(nominal, "torque_rate_limit", None)
    if known is None or not np.all(np.isfinite(known)):
        return None
    return np.asarray(known, dtype=float)


def signal_settings(
    sensing: Sensing | None, actuation: Actuation | None
) -> tuple[tuple[Sensing, ...] | None, tuple[Actuation, ...] | None]:
    """One run's ``Sensing`` and ``Actuation`` as the loop takes them, or a clear error."""
    if sensing is not None and not isinstance(sensing, Sensing):
        raise InvalidInputError(f"sensing must be a Sensing(...) or None, got {sensing!r}")
    if actuation is not None and not isinstance(actuation, Actuation):
        raise InvalidInputError(f"actuation must be an Actuation(...) or None, got {actuation!r}")
    return (
        None if sensing is None else (sensing,),
        None if actuation is None else (actuation,),
    )


def optional_bound(name: str, value: float | None, unit: str) -> float | None:
    """An ``error_bound`` or ``torque_bound``: None, or a number > 0."""
    return None if value is None else number(name, value, minimum=0.0, unit=unit)


def simulate(
    plant: Plant,
    controller: Controller,
    reference: Reference,
    duration: float,
    *,
    q0: Sequence[float] | np.ndarray | None = None,
    dq0: Sequence[float] | np.ndarray | None = None,
    plant_dt: float | None = None,
    torque_limit: Sequence[float] | np.ndarray | None = None,
    log_every: int = 1,
    divergence_bound: float = DIVERGENCE_BOUND,
    progress: Callable[[float], None] | None = None,
    info: dict[str, Any] | None = None,
    t_settle: float = 1.0,
    sensing: Sensing | None = None,
    actuation: Actuation | None = None,
    torque_rate_limit: Sequence[float] | np.ndarray | None = None,
    error_bound: float | None = None,
    torque_bound: float | None = None,
) -> TrackingResult:
    """Run the closed loop for ``duration`` seconds; return the log and the metrics.

    Parameters
    ----------
    plant : Plant or BatchPlant
        The true arm: ours (:class:`~afbdsc_nlink.sim.plant.UncertainPlant`, or a
        :class:`~afbdsc_nlink.sim.batch_plant.BatchPlant` of one arm) or another engine's.
    controller : Controller
        Stepped once per ``controller.dt``; reset first.
    reference : Reference
        ``q_d(t)`` with derivatives.
    duration : float
        Horizon [s]; samples ``k = 0 .. round(duration/dt)`` are computed.
    q0, dq0 : (n,), optional
        Initial state; default ``q_d(0)`` and ``q̇_d(0)``.
    plant_dt : float, optional
        Plant step [s]; must divide ``dt``. Default: one step per control period.
    torque_limit : (n,), optional
        Symmetric actuator limits [N·m]; the torque is clipped and the clipping logged.
        The metric ``required_effort`` (:mod:`~afbdsc_nlink.sim.feasibility`) is measured
        against them, or without them against the effort limits of the plant's ``nominal``
        model (the URDF's), NaN if it has none.
    log_every : int
        Keep every ``log_every``-th sample in the log (the last is always kept); the
        metrics use every sample regardless.
    divergence_bound : float
        Largest ``|q|`` [rad] or ``|q̇|`` [rad/s] considered sane.
    progress : callable(fraction), optional
        Called about 50 times with the fraction done.
    info : dict, optional
        Merged into ``result.info``.
    t_settle : float
        Start of the metrics window [s] (default 1 s, the protocol's).
    sensing : Sensing, optional
        What the controller measures (:mod:`~afbdsc_nlink.sim.sensing`); default the true
        state. ``result.q`` stays the true state; what was seen is ``result.q_measured``.
    actuation : Actuation, optional
        What the actuators make of the command (:mod:`~afbdsc_nlink.sim.actuation`); default
        the command itself. ``result.tau`` is what reached the joints; the command is
        ``result.tau_commanded``.
    torque_rate_limit : (n,), optional
        The limit [N·m/s] the metric ``rate_exceeded_fraction`` counts against; default the
        plant's nominal robot's (``Robot.torque_rate_limit``, the Panda's 1000), none if
        unknown.
    error_bound : float, optional
        A run whose true ``|q − q_d|`` reaches it [rad] is diverged (default: not judged).
    torque_bound : float, optional
        A run whose commanded ``|τ|`` exceeds it [N·m] is diverged (default: only a
        non-finite torque).

    Returns
    -------
    TrackingResult
        With ``theta_hat`` ``(K, p)`` when the controller adapts parameters of its own
        (:meth:`~afbdsc_nlink.control.Controller.adaptive_parameters`, as Slotine–Li), their
        names in ``info["parameter_names"]`` and their start ``θ̂(0)`` in
        ``info["theta_hat_initial"]``.

    Raises
    ------
    DivergenceError
        The state became non-finite or left ``divergence_bound``; ``.result`` holds the
        samples up to the last sane one, and their metrics.
    """
    check_plant(plant)
    n = plant.n
    dt = controller.dt
    if controller.n != n:
        raise InvalidInputError(f"controller has n = {controller.n} joints, the plant has {n}")
    if reference.n != n:
        raise InvalidInputError(f"reference has n = {reference.n} joints, the plant has {n}")
    duration = number("duration", duration, minimum=0.0, unit="s")
    log_every = integer("log_every", log_every, minimum=1)
    bound = number("divergence_bound", divergence_bound, minimum=0.0)
    sub = plant_substeps(dt, plant_dt)
    limit = None
    if torque_limit is not None:
        limit = vector("torque_limit", torque_limit, n)
        if not np.all(limit > 0):
            raise InvalidInputError(
                f"torque_limit must be {n} values > 0 N·m, got {np.asarray(torque_limit)}"
            )
    steps = int(round(duration / dt))
    if steps < 1:
        raise InvalidInputError(f"duration {duration} s is shorter than one period dt = {dt} s")
    if progress is not None:
        if not callable(progress):
            raise InvalidInputError(
                f"progress must be a callable f(fraction), got {type(progress).__name__}"
            )
        try:
            progress(0.0)
        except TypeError as exc:
            raise InvalidInputError(
                f"progress must be a function of one argument, the fraction done: {exc}"
            ) from exc
    t_settle = number("t_settle", t_settle, minimum=0.0, strict=False, unit="s")
    sensed, actuated = signal_settings(sensing, actuation)
    rate_limit = rate_limit_of(torque_rate_limit, getattr(plant, "nominal", None), n)
    e_bound = optional_bound("error_bound", error_bound, "rad")
    t_bound = optional_bound("torque_bound", torque_bound, "N·m")
    r0 = reference(0.0)
    q = initial_state("q0", q0, np.asarray(r0.q, dtype=float), bound)
    dq = initial_state("dq0", dq0, np.asarray(r0.dq, dtype=float), bound)
    meta: dict[str, Any] = {
        "controller": controller.name,
        "dt": dt,
        "plant_dt": dt / sub,
        "duration": steps * dt,
        "log_every": log_every,
        "t_settle": t_settle,
        "plant": describe(plant),
        "torque_limit": None if limit is None else limit.tolist(),
    }
    if rate_limit is not None:
        meta["torque_rate_limit"] = rate_limit.tolist()
    if sensing is not None and not sensing.perfect:
        meta["sensing"] = sensing.describe()
    if actuation is not None and not actuation.perfect:
        meta["actuation"] = actuation.describe()
    if info:
        meta.update(info)
    parameters = None
    if type(controller).adaptive_parameters is not Controller.adaptive_parameters:
        controller.reset()  # as the loop does: θ̂(0), what the run starts from
        start = controller.adaptive_parameters()
        if start is not None:
            parameters = controller.adaptive_parameters
            meta["parameter_names"] = list(controller.parameter_names())
            meta["theta_hat_initial"] = np.asarray(start, dtype=float)[0].tolist()
    rows = rows_of(plant)
    if isinstance(rows, BatchPlant):
        rows.restore()  # a plant that diverged in an earlier run has its arm back
    # τ* along q_d, before the loop steps (and, on divergence, drops) the plant.
    effort, rate = required_demands(
        rows, reference, np.arange(steps + 1) * dt,
        effort_limits(limit, getattr(plant, "nominal", None)), rate_limit,
    )  # fmt: skip
    out = closed_loop(
        rows, SingleController(controller), reference, steps, q[None], dq[None],
        substeps=sub, torque_limit=limit, log_every=log_every, full_log=True,
        divergence_bound=bound, t_settle=t_settle, progress=progress, sensing=sensed,
        actuation=actuated, torque_rate_limit=rate_limit, error_bound=e_bound,
        torque_bound=t_bound, parameters=parameters,
    )  # fmt: skip
    out.metrics.update(effort_metrics(effort, rate))
    meta["wall_time_s"] = out.wall_time_s
    log = out.log
    assert log is not None and log.dq is not None and log.theta_norm is not None
    sat = None if log.saturated is None else log.saturated[:, 0]
    result = TrackingResult(
        log.t, log.q[:, 0], log.dq[:, 0], log.q_d, log.dq_d, log.tau[:, 0],  # type: ignore[arg-type]
        log.theta_norm[:, 0], sat, meta, run_metrics=run_summary(out, 0, limit is not None),
        q_measured=None if log.q_measured is None else log.q_measured[:, 0],
        dq_measured=None if log.dq_measured is None else log.dq_measured[:, 0],
        tau_commanded=None if log.tau_commanded is None else log.tau_commanded[:, 0],
        theta_hat=None if log.theta_hat is None else log.theta_hat[:, 0],
    )  # fmt: skip
    if np.isfinite(out.diverged_at[0]):
        t = float(out.diverged_at[0])
        row = int(log.rows[0])
        meta["diverged_at"] = t
        raise DivergenceError(
            f"The closed loop diverged at t = {t:.4f} s ({controller.name}): the true |q| or "
            f"|dq| exceeded {bound:g} or became non-finite{_bounds(e_bound, t_bound)}; the "
            f"partial result holds {row} samples "
            f"up to t = {log.t[row - 1] if row else 0.0:.4f} s",
            result.truncated(row, result.run_metrics),
            t,
        )
    return result


def _bounds(error_bound: float | None, torque_bound: float | None) -> str:
    """The optional bounds of a divergence message."""
    parts = []
    if error_bound is not None:
        parts.append(f"|q − q_d| reached {error_bound:g} rad")
    if torque_bound is not None:
        parts.append(f"|τ| exceeded {torque_bound:g} N·m")
    return "".join(f", or {p}" for p in parts)
