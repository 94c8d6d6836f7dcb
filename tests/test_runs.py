"""Runs as data: run(spec) is track(), run_many on any executor, an injected plant."""

import concurrent.futures as cf
import warnings

import numpy as np
import pytest

import afbdsc_nlink as A
from plants import EulerPlant

REF2 = A.SineReference([0.3, 0.5], 1.0)


def test_track_is_run_of_a_spec(two_link):
    kw = dict(model_error=0.2, disturbance=0.5, q0=np.zeros(2), dq0=np.zeros(2))
    a = A.track(two_link, REF2, 1.5, **kw)
    b = A.run(A.RunSpec(two_link, REF2, 1.5, **kw))
    assert np.array_equal(a.q, b.q) and a.metrics == b.metrics


def test_run_many_gives_the_same_bits_on_an_executor(two_link):
    specs = [A.RunSpec(two_link, REF2, 1.2, model_error=d, disturbance=0.5) for d in (0.1, 0.3)]
    serial = A.run_many(specs)
    with cf.ThreadPoolExecutor(2) as pool:
        threaded = A.run_many(specs, pool)
    for a, b in zip(serial, threaded, strict=True):
        assert np.array_equal(a.q, b.q) and a.metrics == b.metrics


def test_run_many_keeps_a_diverging_run_as_its_partial_result(two_link):
    specs = [
        A.RunSpec(two_link, REF2, 1.2),
        # kp dt² = 10: the discrete loop is unstable and leaves the divergence bound.
        A.RunSpec(
            two_link,
            REF2,
            1.2,
            controller="computed_torque",
            controller_options={"kp": 1e7, "kd": 0.0},
        ),
    ]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", A.ReferenceLimitWarning)
        good, bad = A.run_many(specs)
    assert "diverged_at" not in good.info
    assert bad.info["diverged_at"] > 0 and bad.t.size >= 1
    with pytest.raises(A.DivergenceError):
        A.run_many(specs[1:], on_divergence="raise")


def test_track_drives_an_injected_plant(two_link):
    plant = EulerPlant(two_link, semi_implicit=True)
    assert isinstance(plant, A.Plant)
    res = A.track(two_link, REF2, 1.5, plant=plant, plant_dt=2.5e-4)
    assert plant.steps == 4 * 1500
    assert max(res.metrics["max_abs_error"]) < 2e-3  # the convergence bound
    rk4 = A.track(two_link, REF2, 1.5, plant_dt=2.5e-4)
    assert not np.array_equal(res.q, rk4.q)  # another integrator, the same arm


def test_an_injected_plant_excludes_model_error(two_link):
    with pytest.raises(A.InvalidInputError, match="either plant= or model_error"):
        A.track(
            two_link, REF2, 1.0, plant=EulerPlant(two_link, semi_implicit=True), model_error=0.2
        )


def test_the_registry_builds_every_controller(ur5):
    assert list(A.CONTROLLERS) == [
        "afbdsc",
        "bafc",
        "computed_torque",
        "pd_gravity",
        "slotine_li",
        "sliding_mode",
    ]
    for name in A.CONTROLLERS:
        ctrl = A.make_controller(name, ur5)
        assert isinstance(ctrl, A.Controller) and ctrl.name == name


def test_the_controller_base_is_abstract():
    with pytest.raises(TypeError):
        A.Controller()  # type: ignore[abstract]


def test_a_horizon_that_is_not_whole_periods_is_refused(two_link):
    with pytest.raises(A.InvalidInputError, match="whole number of control periods"):
        A.track(two_link, REF2, 0.6, dt=1.0, controller="computed_torque")
