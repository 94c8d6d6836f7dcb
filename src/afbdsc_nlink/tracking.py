"""``track``: load a robot, give a reference, get the closed-loop result in one call.

The one-call facade over :mod:`afbdsc_nlink.runs`: ``track(robot, q_d, duration, ...)`` is
``run(RunSpec(robot, q_d, duration, ...))``.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from typing import Any, Literal

import numpy as np

from .control import CONTROLLERS, AfbdscGains, AfbdscSettings, Controller, make_controller
from .control.spec import ControllerSpec
from .errors import InvalidInputError
from .model import NominalModel, Robot
from .results import TrackingResult
from .runs import ReferenceLimitWarning, RunSpec, run
from .sim import Plant, Reference
from .sim.reference_input import default_reference, reference_universes
from .sim.timing import Timing
from .sim.uncertainty import Friction, Uncertainty

__all__ = [
    "CONTROLLERS",
    "ReferenceLimitWarning",
    "default_reference",
    "make_controller",
    "reference_universes",
    "track",
]


def track(
    robot: Robot | NominalModel | str | os.PathLike[str],
    q_d: Reference | Callable[[float], Any] | tuple[np.ndarray, np.ndarray] | Sequence[float],
    duration: float,
    *,
    controller: str | ControllerSpec | Controller = "afbdsc",
    gains: AfbdscGains | None = None,
    settings: AfbdscSettings | None = None,
    uncertainty: Uncertainty | None = None,
    model_error: float | tuple[float, float] | NominalModel | None = None,
    disturbance: float | Callable[[float], np.ndarray] | None = None,
    disturbance_level: Literal["acceleration", "torque"] = "acceleration",
    friction: Friction | tuple[float, float] | None = None,
    timing: Timing | None = None,
    dt: float | None = None,
    plant_dt: float | None = None,
    q0: Sequence[float] | np.ndarray | None = None,
    dq0: Sequence[float] | np.ndarray | None = None,
    torque_limit: Sequence[float] | np.ndarray | Literal["urdf"] | None = None,
    log_every: int | None = None,
    progress: Callable[[float], None] | None = None,
    plant: Plant | None = None,
    engine: Literal["pinocchio", "mujoco"] = "pinocchio",
    controller_options: dict[str, Any] | None = None,
    t_settle: float | None = None,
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
    controller : str, ControllerSpec or Controller
        ``"afbdsc"`` (default), ``"bafc"``, ``"computed_torque"``, ``"pd_gravity"``; a
        ``ControllerSpec(name, gains=..., settings=..., options=...)``; or a controller
        object built on the nominal model.
    gains, settings : AfbdscGains, AfbdscSettings, optional
        Shorthands for a name's spec (``afbdsc`` and ``bafc``); default: the paper's gains,
        ``per_joint`` networks for n > 2 and ``coupled`` for n <= 2.
    uncertainty : Uncertainty, optional
        The plant, in the fields a study samples, each a constant:
        ``Uncertainty(inertia_scale=1.3, payload=2.0, disturbance=0.5, viscous_friction=0.1,
        coulomb_friction=0.05, q0_error=0.01)``; the same plant as a row of ``sweep`` with
        those values, to the last bit. The three below are shorthands beside it.
    model_error : float, (δM, δh) or NominalModel, optional
        Plant uncertainty: ``ΔM = δM M0``, ``Δh = δh h0``, or a true model such as
        ``robot.perturbed(inertia_scale=1.3, payload=Payload(2.0))``. Default: none.
    disturbance : float or callable, optional
        ``d(t)``; a number is the amplitude of the paper's ``sin 2t`` on every joint.
    disturbance_level : {"acceleration", "torque"}
        Whether ``d`` is an acceleration (``f = M0 d``, the paper) or a torque.
    friction : Friction or (viscous, coulomb), optional
        Joint friction of the plant ``−b q̇ − f_c sgn(q̇)`` [N·m·s/rad, N·m], unknown to the
        controllers' nominal model. Default: none.
    timing : Timing, optional
        ``Timing(dt=1e-3, plant_dt=None, t_settle=1.0, log_every=1)``: the control period,
        the plant step, the metrics window and the log; ``dt``, ``plant_dt``, ``t_settle`` and
        ``log_every`` below are its shorthands.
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

    plant : Plant, optional
        Drive this plant (another engine, a plant of your own) instead of building one from
        ``model_error`` and ``disturbance``.
    engine : {"pinocchio", "mujoco"}
        The physics engine of the plant built from ``model_error`` and ``disturbance``:
        ``pinocchio`` (our RK4, default) or ``mujoco`` (MuJoCo's RK4 on the same URDF; the
        ``mujoco`` extra, ``pip install "afbdsc-nlink[mujoco]"``).
    controller_options : dict, optional
        Options of a baseline controller by name (``kp``, ``kd``).
    t_settle : float
        Start of the metrics window [s] (default 1 s; the keys say ``after_1s``).

    Returns
    -------
    TrackingResult
        With ``result.metrics`` (over every sample) and ``result.save(path)``.

    Raises
    ------
    DivergenceError
        With the partial result (``exc.result``).
    """
    shorthands = {"dt": dt, "plant_dt": plant_dt, "t_settle": t_settle, "log_every": log_every}
    given = [k for k, v in shorthands.items() if v is not None]
    if timing is not None and given:
        raise InvalidInputError(
            f"Give either timing= or its shorthands {', '.join(given)}, not both"
        )
    return run(
        RunSpec(
            robot=robot, reference=q_d, duration=duration, controller=controller, gains=gains,
            settings=settings, uncertainty=uncertainty, model_error=model_error,
            disturbance=disturbance, disturbance_level=disturbance_level, friction=friction,
            plant=plant, dt=dt, plant_dt=plant_dt, q0=q0, dq0=dq0, torque_limit=torque_limit,
            log_every=1 if log_every is None else log_every, timing=timing, engine=engine,
            controller_options=controller_options or {},
            t_settle=1.0 if t_settle is None else t_settle,
        ),
        progress=progress,
    )  # fmt: skip
