"""Slotine–Li and sliding mode everywhere the others are: a study row is its track run, certify."""

import warnings

import numpy as np
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.sim.reference_input import default_reference
from afbdsc_nlink.sim.uncertainty import PlantDraw
from afbdsc_nlink.study import Uncertainty
from afbdsc_nlink.study.batches import simulate_draws

NEW = ("slotine_li", "sliding_mode")

DRAWS = [
    PlantDraw(),
    PlantDraw(inertia_scale=1.2, payload=2.0, disturbance=0.5),
    PlantDraw(0.9, 0.0, 0.7, viscous_friction=0.3, coulomb_friction=0.1, q0_error=0.02),
]


def _one(robot, ref, duration, draw, **kw):
    """``track`` of one draw: the same plant as the batch's row."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", A.TorqueLimitWarning)
        return A.track(robot, ref, duration, uncertainty=Uncertainty(**vars(draw)), **kw)


@pytest.mark.parametrize("limit", [None, 0.5])
@pytest.mark.parametrize("name", NEW)
def test_each_batched_run_is_track_to_the_last_bit(panda, name, limit):
    ref = default_reference(panda)
    torque_limit = None if limit is None else limit * np.asarray(panda.effort_limit)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", A.TorqueLimitWarning)
        ctrl = A.make_controller(name, panda, torque_limit=torque_limit)  # as a study builds it
        batch = simulate_draws(panda, ctrl, ref, 1.2, DRAWS, torque_limit=torque_limit)
    for i, draw in enumerate(DRAWS):
        one = _one(panda, ref, 1.2, draw, controller=name, torque_limit=torque_limit)
        for key, value in one.run_metrics.items():
            assert np.array_equal(np.asarray(value), batch.metrics[key][i], equal_nan=True), key


def test_slotine_li_reports_its_theta_norm_in_a_study(panda):
    ref = default_reference(panda)
    batch = simulate_draws(panda, A.make_controller("slotine_li", panda), ref, 1.1, DRAWS[:1])
    assert batch.metrics["theta_norm_final"][0] > 0


@pytest.mark.parametrize("name", NEW)
def test_certify_refuses_a_law_theorem_1_is_not_about(two_link, name):
    result = A.track(two_link, default_reference(two_link), 1.1, controller=name)
    with pytest.raises(A.InvalidInputError, match=f"this result is from '{name}'"):
        A.certify(result)


@pytest.mark.parametrize("name", NEW)
def test_track_records_the_gains_in_info(two_link, name):
    result = A.track(two_link, default_reference(two_link), 1.1, controller=name,
                     controller_options={"lam": 7.0})  # fmt: skip
    assert result.info["controller"] == name and result.info["lam"] == 7.0


@pytest.mark.parametrize("name", NEW)
def test_each_has_its_own_default_tune_space(name):
    from afbdsc_nlink.registry import controller_entry
    from afbdsc_nlink.tuning.space import DEFAULT_SPACE, default_space_of

    module = controller_entry(name).tune_space.partition(":")[0]
    assert default_space_of(name) == __import__(module, fromlist=["TUNE_SPACE"]).TUNE_SPACE
    assert default_space_of("afbdsc") == DEFAULT_SPACE
