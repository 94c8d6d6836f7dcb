"""One loop for one run or many: a run is a batch of one, with the same plant vocabulary."""

import warnings

import numpy as np
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.control.spec import ControllerSpec
from afbdsc_nlink.model.batch import BatchDynamics
from afbdsc_nlink.sim.timing import Timing
from afbdsc_nlink.study import Uncertainty, sweep
from plants import EulerPlant

pytestmark = pytest.mark.filterwarnings("ignore::afbdsc_nlink.errors.TorqueLimitWarning")

FIELDS = ("inertia_scale", "payload", "disturbance", "viscous_friction", "coulomb_friction",
          "q0_error")  # fmt: skip


def _rows_equal_track(study, robot, ref, duration, uncertainty, **kw):
    """Every row of the study is ``track`` of its plant, to the last bit of every metric."""
    for i, row in study.table.iterrows():
        plant = Uncertainty(**{f: float(row[f]) for f in FIELDS})
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", A.TorqueLimitWarning)
            one = A.track(robot, ref, duration, uncertainty=plant, **kw)
        for key in ("max_abs_error", "rmse", "max_abs_tau"):
            assert max(one.metrics[key]) == row[key], (i, key)


def test_a_batch_and_a_single_state_share_the_aba_bits(panda, rng):
    dyn = BatchDynamics(panda)
    q, dq, tau = (rng.uniform(-1, 1, (9, 7)) for _ in range(3))
    many = dyn.forward_dynamics(q, dq, tau)
    for i in range(9):
        one = dyn.forward_dynamics(q[i : i + 1].copy(), dq[i : i + 1].copy(), tau[i : i + 1].copy())
        assert np.array_equal(one[0], many[i])
        assert np.array_equal(panda.forward_dynamics(q[i], dq[i], tau[i]), many[i])


def test_sweep_on_mujoco_gives_the_rows_of_track_on_mujoco(ur5):
    ref = A.default_reference(ur5)
    u = Uncertainty(inertia_scale=[1.0, 1.3], payload=[0.0, 1.0], disturbance=[0.4, 0.0])
    study = sweep(ur5, ref, 0.4, runs=2, uncertainty=u, engine="mujoco", workers=1,
                  progress=False, t_settle=0.2, controllers=["computed_torque"])  # fmt: skip
    _rows_equal_track(study, ur5, ref, 0.4, u, engine="mujoco", controller="computed_torque",
                      t_settle=0.2)  # fmt: skip


def test_sweep_with_a_plant_step_gives_the_rows_of_track(two_link):
    ref = A.default_reference(two_link)
    u = Uncertainty(inertia_scale=(0.9, 1.4), disturbance=(0.0, 1.0))
    study = sweep(two_link, ref, 0.5, runs=3, uncertainty=u, plant_dt=2.5e-4, workers=1,
                  progress=False, t_settle=0.2)  # fmt: skip
    assert study.info["plant_dt"] == 2.5e-4
    _rows_equal_track(study, two_link, ref, 0.5, u, plant_dt=2.5e-4, t_settle=0.2)


def test_sweep_scales_a_disturbance_function_by_each_amplitude(two_link):
    ref = A.default_reference(two_link)

    def bump(t):
        return np.array([np.exp(-((t - 0.3) ** 2) / 0.01), 0.5])

    u = Uncertainty(disturbance=[1.0, 2.0])
    study = sweep(two_link, ref, 0.5, runs=2, uncertainty=u, disturbance=bump, workers=1,
                  progress=False, t_settle=0.2)  # fmt: skip
    one = A.track(two_link, ref, 0.5, disturbance=bump, t_settle=0.2)
    assert max(one.metrics["max_abs_error"]) == study.table["max_abs_error"][0]
    with pytest.raises(A.InvalidInputError, match="amplitude, which is 0 here"):
        sweep(two_link, ref, 0.5, runs=2, disturbance=bump, workers=1, progress=False)


def test_track_takes_only_constant_uncertainty(two_link):
    ref = A.default_reference(two_link)
    with pytest.raises(A.InvalidInputError, match="track runs one plant"):
        A.track(two_link, ref, 0.1, uncertainty=Uncertainty(inertia_scale=(1.0, 2.0)))
    with pytest.raises(A.InvalidInputError, match="either model_error or the uncertainty"):
        A.track(two_link, ref, 0.1, model_error=0.2, uncertainty=Uncertainty(inertia_scale=1.2))


def test_the_model_error_shorthand_is_the_inertia_scale(panda):
    ref = A.default_reference(panda)
    a = A.track(panda, ref, 0.3, model_error=0.3, disturbance=0.5)
    b = A.track(panda, ref, 0.3, uncertainty=Uncertainty(inertia_scale=1.3, disturbance=0.5))
    assert np.array_equal(a.q, b.q) and np.array_equal(a.tau, b.tau)


def test_a_subclass_of_the_plant_is_stepped_itself(two_link):
    steps = []

    class Counting(A.UncertainPlant):
        def step(self, t, tau, dt):
            steps.append(t)
            super().step(t, tau, dt)

    A.track(two_link, A.default_reference(two_link), 0.05, plant=Counting(two_link))
    assert len(steps) == 50


def test_a_plant_of_ones_own_enters_the_same_loop(two_link):
    ref = A.default_reference(two_link)
    res = A.track(two_link, ref, 0.5, plant=EulerPlant(two_link), controller="computed_torque")
    assert np.max(np.abs(res.e)) < 1e-2  # Euler at 1 kHz: tracks, slightly off RK4
    assert res.info["plant"]["type"].endswith(".EulerPlant")  # its type, not its address


def test_timing_and_its_shorthands_give_the_same_run(two_link):
    ref = A.default_reference(two_link)
    spec = ControllerSpec("afbdsc", gains=A.AfbdscGains(k1=50.0))
    a = A.track(two_link, ref, 0.6, controller=spec,
                timing=Timing(plant_dt=5e-4, t_settle=0.5, log_every=2))  # fmt: skip
    b = A.track(two_link, ref, 0.6, gains=A.AfbdscGains(k1=50.0), plant_dt=5e-4, t_settle=0.5,
                log_every=2)  # fmt: skip
    assert np.array_equal(a.q, b.q) and a.metrics == b.metrics and a.t.size == 301
    with pytest.raises(A.InvalidInputError, match="either timing= or its shorthand dt="):
        A.track(two_link, ref, 0.6, timing=Timing(), dt=1e-3)
    with pytest.raises(A.InvalidInputError, match="carries its own gains"):
        A.track(two_link, ref, 0.6, controller=spec, gains=A.AfbdscGains())


@pytest.mark.parametrize(
    ("kwargs", "words"),
    [
        ({"dt": 0.0}, "control period dt must be"),
        ({"plant_dt": 3e-4}, "must divide the control period"),
        ({"t_settle": -1.0}, "t_settle must be"),
        ({"log_every": 0}, "log_every must be"),
    ],
)
def test_bad_timing_is_refused_by_name(kwargs, words):
    with pytest.raises(A.InvalidInputError, match=words):
        Timing(**kwargs)


def test_a_scalar_function_reference_is_evaluated_a_block_at_a_time():
    n = 7
    calls = []

    def q_d(t):
        calls.append(np.shape(t))
        return 0.2 * np.sin(t + np.arange(n))

    ref = A.CallableReference(q_d)
    times = np.arange(200) * 1e-3
    block = ref.samples(times)
    assert ref._vectorised and len(calls) < 20  # a few block calls, not 3 per sample
    for k in (0, 57, 199):
        one = ref(float(times[k]))
        assert all(np.array_equal(block[i][k], one[i]) for i in range(3))


def test_the_sweep_command_takes_the_engine_and_the_plant_step(tmp_path):
    from afbdsc_nlink.cli.main import main
    from afbdsc_nlink.study import Study

    out = tmp_path / "out"
    rc = main(["sweep", "--robot", "ur5", "--runs", "2", "--duration", "0.1",
               "--t-settle", "0.05", "--controllers", "computed_torque", "--engine", "mujoco",
               "--plant-dt", "5e-4", "--inertia-scale", "1.0,1.3", "--workers", "1", "--quiet",
               "--out", str(out)])  # fmt: skip
    assert rc == 0
    study = Study.load(out / "study.parquet")
    assert study.info["engine"] == "mujoco" and study.info["plant_dt"] == 5e-4


@pytest.mark.parametrize("name", ["afbdsc", "bafc", "computed_torque", "pd_gravity"])
def test_a_batch_whose_every_run_diverges_is_rows_of_diverged_runs(name):
    # batch_size 2 of 3 runs: a full batch and a last batch of one, every run diverging
    study = sweep("two_link", None, 0.5, runs=3, batch_size=2, controllers=[name],
                  workers=1, uncertainty=Uncertainty(disturbance=1e12), progress=False,
                  t_settle=0.1)  # fmt: skip
    table = study.table
    assert table["diverged"].all() and (table["diverged_at_s"] < 0.5).all()
    assert np.isfinite(table["max_abs_tau"]).all()  # the samples before, kept
