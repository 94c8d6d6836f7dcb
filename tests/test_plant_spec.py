"""One plant described once: each rule of the plant's two vocabularies is checked in one place.

``plant_specs`` reads a draw and ``track``'s shorthands for both engines, ``start_offsets`` the
initial error for ``track``, ``sweep`` and ``tune``, ``refuse_friction`` an engine without
joint friction, and ``DIVERGENCE_BOUND`` is the one divergence bound.
"""

import inspect
import pickle

import numpy as np
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.sim.loop import DIVERGENCE_BOUND, closed_loop
from afbdsc_nlink.sim.plant import engine_plants
from afbdsc_nlink.sim.plant_spec import PlantSpec, plant_specs, start_offsets
from afbdsc_nlink.sim.simulate import simulate
from afbdsc_nlink.sim.uncertainty import PlantDraw
from afbdsc_nlink.study.batches import BatchTask, simulate_draws


def _shape(t):
    return np.full(2, np.sin(t))


#: (draw, shorthand, its value, the message's start): a shorthand beside its draw's field.
BESIDE = [
    (PlantDraw(inertia_scale=1.3), "model_error", 0.2,
     "Give either model_error or the uncertainty's inertia_scale/payload, not both"),
    (PlantDraw(payload=0.5), "model_error", 0.2,
     "Give either model_error or the uncertainty's inertia_scale/payload, not both"),
    (PlantDraw(disturbance=0.5), "disturbance", 1.0,
     "Give either disturbance or the uncertainty's disturbance amplitude, not both"),
    (PlantDraw(viscous_friction=0.1), "friction", (0.5, 0.2),
     "Give either friction or the uncertainty's viscous/coulomb friction, not both"),
]  # fmt: skip

#: (shorthand, a bad value, the message's start).
BAD = [
    ("model_error", -2.0, "model_error must be"),
    ("model_error", "big", "model_error must be None"),
    ("disturbance", "big", "disturbance must be None"),
    ("friction", (-1.0, 0.0), "friction viscous must be finite and >= 0"),
]


def _refusal(call):
    with pytest.raises(A.InvalidInputError) as info:
        call()
    return str(info.value), info.value.field


@pytest.mark.parametrize(("draw", "name", "value", "message"), BESIDE)
def test_a_shorthand_beside_its_draws_field_is_refused_naming_both(
    two_link, draw, name, value, message
):
    text, field = _refusal(lambda: plant_specs(two_link, [draw], **{name: value}))
    assert text == message
    assert field == name


@pytest.mark.parametrize(("draw", "name", "value", "message"), BESIDE)
def test_both_engines_refuse_a_shorthand_beside_its_draw_with_one_message(
    two_link, draw, name, value, message
):
    pytest.importorskip("mujoco")
    said = {e: _refusal(lambda e=e: engine_plants(e)(two_link, [draw], **{name: value}))
            for e in ("pinocchio", "mujoco")}  # fmt: skip
    assert said["pinocchio"] == said["mujoco"] == (message, name)


@pytest.mark.parametrize(("name", "value", "message"), BAD)
def test_both_engines_refuse_a_bad_shorthand_with_one_message(two_link, name, value, message):
    pytest.importorskip("mujoco")
    said = {e: _refusal(lambda e=e: engine_plants(e)(two_link, None, **{name: value}))
            for e in ("pinocchio", "mujoco")}  # fmt: skip
    assert said["pinocchio"] == said["mujoco"]
    assert said["pinocchio"][0].startswith(message)


def test_track_refuses_a_shorthand_beside_the_uncertainty_on_either_engine():
    pytest.importorskip("mujoco")
    uncertainty = A.Uncertainty(inertia_scale=1.3)
    said = {
        e: _refusal(lambda e=e: A.track("two_link", None, 0.01, model_error=0.2, engine=e,
                                        uncertainty=uncertainty, t_settle=0.0))
        for e in ("pinocchio", "mujoco")
    }  # fmt: skip
    assert said["pinocchio"] == said["mujoco"]
    assert "model_error" in said["pinocchio"][0] and "inertia_scale" in said["pinocchio"][0]
    assert said["pinocchio"][1] == "model_error"


def test_many_draws_refuse_one_runs_shorthands_naming_it(two_link):
    draws = [PlantDraw(), PlantDraw(1.2)]
    for name, value in (("model_error", 0.1), ("friction", (0.1, 0.0)), ("disturbance", 0.5)):
        text, field = _refusal(lambda n=name, v=value: plant_specs(two_link, draws, **{n: v}))
        assert text.startswith("a batch of plants is described by its draws")
        assert field == name
    specs = plant_specs(two_link, draws, disturbance=_shape)  # a function: the batch's shape
    assert [s.draw for s in specs] == draws and all(s.shape is _shape for s in specs)


def test_the_shorthands_are_read_into_the_draw_both_engines_build(two_link):
    (number,) = plant_specs(two_link, None, disturbance=0.5, model_error=0.2)
    assert number == PlantSpec(PlantDraw(disturbance=0.5), model_error=0.2)
    (function,) = plant_specs(two_link, None, disturbance=_shape)  # the disturbance itself
    assert function.draw.disturbance == 1.0 and function.shape is _shape
    (scaled,) = plant_specs(two_link, [PlantDraw(disturbance=0.3)], disturbance=_shape)
    assert scaled.draw.disturbance == 0.3 and scaled.shape is _shape  # its shape, scaled
    (rubbing,) = plant_specs(two_link, None, friction=(0.5, 0.2))
    assert rubbing.friction == ((0.5, 0.5), (0.2, 0.2))  # per joint
    assert rubbing.has_friction and not number.has_friction


def test_a_plant_spec_is_plain_data_that_pickles(two_link):
    (spec,) = plant_specs(two_link, [PlantDraw(1.2, 0.5)], friction=(0.5, 0.2), disturbance=_shape)
    again = pickle.loads(pickle.dumps(spec))
    assert again == spec and again.shape is _shape


def test_a_true_model_of_another_arm_is_refused_naming_model_error(two_link, ur5):
    text, field = _refusal(lambda: plant_specs(two_link, None, model_error=ur5))
    assert text == "true_model has n = 6 joints, the nominal model has 2"
    assert field == "model_error"


def test_q0_beside_a_q0_error_is_refused_naming_q0():
    text, field = _refusal(
        lambda: A.track("two_link", None, 0.01, q0=[0.1, 0.1], t_settle=0.0,
                        uncertainty=A.Uncertainty(q0_error=0.01))
    )  # fmt: skip
    assert text == "Give either q0 or the uncertainty's q0_error, not both"
    assert field == "q0"


def test_a_q0_error_outside_the_divergence_bound_is_refused_alike_by_every_verb():
    pytest.importorskip("optuna")
    far = A.Uncertainty(q0_error=2 * DIVERGENCE_BOUND)
    common = {"uncertainty": far, "t_settle": 0.0}
    said = [
        _refusal(lambda: A.track("two_link", None, 0.01, **common)),
        _refusal(lambda: A.sweep("two_link", None, 0.01, runs=2, progress=False, **common)),
        _refusal(lambda: A.tune("two_link", None, 0.01, trials=1, runs=2, progress=False,
                                **common)),
    ]  # fmt: skip
    assert said[1] == said[2]  # a study's: the run named
    assert said[1][0] == f"run 0: {said[0][0]}"  # a single run's: no run to name
    text, field = said[0]
    assert text == (f"q0_error = 20000 rad puts q(0) outside the divergence bound |q| < "
                    f"{DIVERGENCE_BOUND:g} (raise divergence_bound if meant)")  # fmt: skip
    assert field == "uncertainty.q0_error"


def test_start_offsets_are_each_draws_q0_error(two_link):
    draws = [PlantDraw(q0_error=0.01), PlantDraw(), PlantDraw(q0_error=-0.02)]
    np.testing.assert_array_equal(start_offsets(np.zeros(2), draws), [0.01, 0.0, -0.02])
    assert start_offsets(np.zeros(2), [PlantDraw()], q0=[0.1, 0.1]).tolist() == [0.0]


def test_an_engine_without_friction_refuses_it_with_one_message():
    pytest.importorskip("mujoco")
    robot = A.load_robot("two_link")
    said = [
        _refusal(lambda: A.Scenario("two_link", 0.01, engine="mujoco", friction=(0.1, 0.0))),
        _refusal(lambda: A.sweep("two_link", None, 0.01, runs=2, engine="mujoco", progress=False,
                                 t_settle=0.0, uncertainty=A.Uncertainty(viscous_friction=0.1))),
        _refusal(lambda: engine_plants("mujoco")(robot, [PlantDraw(viscous_friction=0.1)])),
        _refusal(lambda: engine_plants("mujoco")(robot, None, friction=(0.1, 0.0))),
    ]  # fmt: skip
    lead = "friction is modelled by the pinocchio engine's plant only, not by 'mujoco'"
    assert all(text.startswith(lead) for text, _ in said)
    assert [field for _, field in said] == [
        "friction", "uncertainty.viscous_friction", "uncertainty.viscous_friction", "friction"
    ]  # fmt: skip


def test_every_default_divergence_bound_is_the_one_constant():
    defaults = [
        inspect.signature(f).parameters["divergence_bound"].default
        for f in (simulate, closed_loop, simulate_draws, BatchTask)
    ]
    assert all(d is DIVERGENCE_BOUND for d in defaults)
