"""``track``: load a robot, give a reference, get the closed-loop result in one call.

The one-call facade over :mod:`afbdsc_nlink.runs`: ``track(scenario)``, or the flat form
``track(robot, q_d, duration, ...)`` that builds the scenario.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Any

from .control import CONTROLLERS, make_controller
from .model import NominalModel, Robot
from .results import TrackingResult
from .runs import ReferenceLimitWarning, run
from .scenario import NOT_GIVEN, Scenario, scenario_of
from .sim.reference_input import default_reference, reference_universes

__all__ = [
    "CONTROLLERS",
    "ReferenceLimitWarning",
    "default_reference",
    "make_controller",
    "reference_universes",
    "track",
]


def track(
    scenario: Scenario | Robot | NominalModel | str | os.PathLike[str],
    q_d: Any = NOT_GIVEN,
    duration: Any = NOT_GIVEN,
    *,
    progress: Callable[[int, int], None] | None = None,
    **shorthands: Any,
) -> TrackingResult:
    """Run a :class:`~afbdsc_nlink.scenario.Scenario` once; return the closed-loop result.

    ``track(scenario)``, or the flat form ``track(robot, q_d, duration, model_error=0.2,
    ...)`` which builds the scenario (:func:`~afbdsc_nlink.scenario.scenario_of`).

    Parameters
    ----------
    scenario : Scenario, or the robot of the flat form
        What is run (one controller; the uncertainty's fields constants: one plant). The
        robot: a loaded robot, or anything :func:`load_robot` accepts (``"two_link"``,
        ``"ur5"``, a URDF path).
    q_d : Reference, callable, (t, q) samples, constant (n,) or None
        Flat form: the reference (see :func:`as_reference`; None: the robot's default).
    duration : float
        Flat form: the horizon [s] (default 10 s).
    progress : callable(done, total), optional
        Called as the run advances: ``done`` of ``total`` control periods (the one shape of
        every verb's callback).
    **shorthands
        Flat form: any field of ``Scenario`` (``controller``, ``uncertainty``,
        ``model_error``, ``disturbance``, ``disturbance_level``, ``friction``, ``timing``,
        ``q0``, ``dq0``, ``torque_limit``, ``plant``, ``engine``, ``label``, ``info``,
        ``sensing``, ``actuation``, ``torque_rate_limit``, ``error_bound``, ``torque_bound``) and
        the shorthands of :data:`~afbdsc_nlink.scenario.ALIASES` (``gains``, ``settings``,
        ``controller_options``, ``dt``, ``plant_dt``, ``t_settle``, ``log_every``): the
        same words in ``sweep`` and ``tune``. ``track`` logs every sample unless
        ``log_every`` says otherwise. Its signals take their seeds as given (with the
        uncertainty's ``q_noise``, ``dq_noise`` and delays): row ``r`` of a ``sweep`` of the
        same scenario is ``track`` with ``sensing.for_run(r)`` and ``actuation.for_run(r)``, to
        the last bit.

    Returns
    -------
    TrackingResult
        With ``result.metrics`` (over every sample) and ``result.save(path)``.

    Raises
    ------
    InvalidInputError
        A refused value, with ``.field`` naming it (``"timing.dt"``, ``"gains.tau_f"``).
    DivergenceError
        With the partial result (``exc.result``).
    """
    return run(scenario_of(scenario, q_d, duration, **shorthands), progress=progress)
