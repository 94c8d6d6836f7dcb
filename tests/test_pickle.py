"""Everything a run is made of pickles: specs, controllers mid-run, plants, results."""

import pickle

import cloudpickle
import numpy as np
import pytest

import afbdsc_nlink as A

DUMPERS = [pytest.param(pickle, id="pickle"), pytest.param(cloudpickle, id="cloudpickle")]


def roundtrip(obj, dumper):
    return pickle.loads(dumper.dumps(obj))


def paper_spec():
    return A.RunSpec(
        robot="two_link", reference=A.SineReference([0.3, 0.5], 1.0), duration=1.2,
        model_error=0.2, disturbance=0.5, q0=np.zeros(2), dq0=np.zeros(2),
    )  # fmt: skip


@pytest.mark.parametrize("dumper", DUMPERS)
def test_a_spec_pickles_and_runs_to_the_same_bits(dumper):
    spec = paper_spec()
    a, b = A.run(spec), A.run(roundtrip(spec, dumper))
    assert np.array_equal(a.q, b.q) and np.array_equal(a.tau, b.tau)


def test_a_spec_with_a_plain_function_crosses_with_cloudpickle():
    spec = paper_spec().replace(reference=lambda t: [0.3 * np.sin(t), 0.5 * np.sin(t)])
    with pytest.raises((pickle.PicklingError, AttributeError, TypeError)):
        pickle.dumps(spec)
    back = roundtrip(spec, cloudpickle)
    assert np.array_equal(A.run(back).q, A.run(spec).q)


@pytest.mark.parametrize("dumper", DUMPERS)
@pytest.mark.parametrize("name", ["afbdsc", "bafc", "computed_torque", "pd_gravity"])
def test_a_controller_mid_run_pickles_and_goes_on_identically(name, dumper, ur5):
    ref = A.default_reference(ur5)
    ctrl = A.make_controller(name, ur5)
    rng = np.random.default_rng(3)
    states = [(ref(k * 1e-3).q + rng.normal(0, 1e-3, 6), rng.normal(0, 1e-2, 6)) for k in range(20)]
    for k in range(10):
        ctrl.step(k * 1e-3, *states[k], ref(k * 1e-3))
    clone = roundtrip(ctrl, dumper)
    for k in range(10, 20):
        a = ctrl.step(k * 1e-3, *states[k], ref(k * 1e-3))
        b = clone.step(k * 1e-3, *states[k], ref(k * 1e-3))
        assert np.array_equal(a, b)
    assert clone.theta_norm() == ctrl.theta_norm()


@pytest.mark.parametrize("dumper", DUMPERS)
@pytest.mark.parametrize("kind", ["nominal", "scaled", "pair", "true_model", "torque_level"])
def test_a_plant_pickles_and_steps_identically(kind, dumper, ur5):
    dist = A.SineDisturbance(0.5, 2.0, n=6)
    plant = {
        "nominal": lambda: A.UncertainPlant(ur5, disturbance=dist),
        "scaled": lambda: A.UncertainPlant(ur5, 0.3, 0.3, disturbance=dist),
        "pair": lambda: A.UncertainPlant(ur5, 0.3, 0.1, disturbance=dist),
        "true_model": lambda: A.UncertainPlant(ur5, true_model=ur5.perturbed(1.3, A.Payload(2.0)),
                                               disturbance=dist),
        "torque_level": lambda: A.UncertainPlant(ur5, 0.2, 0.2, disturbance=dist,
                                                 disturbance_level="torque"),
    }[kind]()  # fmt: skip
    plant.reset(np.full(6, 0.1), np.zeros(6))
    tau = np.linspace(-5, 5, 6)
    plant.step(0.0, tau, 1e-3)
    clone = roundtrip(plant, dumper)
    for k in range(1, 5):
        plant.step(k * 1e-3, tau, 1e-3)
        clone.step(k * 1e-3, tau, 1e-3)
    assert np.array_equal(plant.state, clone.state)


@pytest.mark.parametrize("dumper", DUMPERS)
def test_a_result_pickles_with_its_metrics(dumper):
    res = A.run(paper_spec())
    back = roundtrip(res, dumper)
    assert back.metrics == res.metrics and np.array_equal(back.q, res.q)


@pytest.mark.parametrize("dumper", DUMPERS)
def test_a_robot_pickles_with_its_dynamics(dumper, panda, rng):
    back = roundtrip(panda, dumper)
    q, dq = rng.normal(size=7), rng.normal(size=7)
    assert np.array_equal(back.mass_matrix(q), panda.mass_matrix(q))
    assert np.array_equal(back.nonlinear_effects(q, dq), panda.nonlinear_effects(q, dq))
    assert back.joint_names == panda.joint_names


def test_a_robot_pickles_without_its_meshes_and_loads_them_again():
    # A robot shown once (animate loads its meshes) is still light to ship to a worker: the
    # visual model is left out and loaded again from the URDF when asked for.
    robot = A.load_robot("ur5")
    before = len(pickle.dumps(robot))
    shown = robot.load_visual_model()
    data = pickle.dumps(robot)
    assert len(data) == before  # not the meshes' tens of megabytes
    back = pickle.loads(data)
    assert back.visual_model is None and robot.visual_model is shown  # the original keeps them
    again = back.load_visual_model()
    assert [o.name for o in again.geometryObjects] == [o.name for o in shown.geometryObjects]
