"""Sensing and actuation in a run and a study's batch: the truth in the log and the metrics."""

import numpy as np
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.control.spec import ControllerSpec
from afbdsc_nlink.results.metrics import compute_metrics
from afbdsc_nlink.sim.actuation import Actuation
from afbdsc_nlink.sim.plant import engine_plants
from afbdsc_nlink.sim.sensing import Sensing
from afbdsc_nlink.sim.simulate import simulate
from afbdsc_nlink.sim.uncertainty import PlantDraw
from afbdsc_nlink.study.batches import BatchTask, run_batch, signal_rows

pytestmark = pytest.mark.filterwarnings("ignore::afbdsc_nlink.errors.TorqueLimitWarning")

DT = 1e-3
DRAWS = (PlantDraw(1.0, 0.0, 0.5), PlantDraw(1.3, 0.5, 0.0, q0_error=0.01), PlantDraw(0.9))
NOISY = Sensing(resolution=1e-5, q_noise=1e-5, dq_noise=1e-3, q_bias=1e-4, delay=2, loss=0.05)
LIMITED = Actuation(delay=1, cutoff=100.0, rate_limit=1000.0, drop=0.05)


def _one(robot, draw, controller="afbdsc", duration=0.6, **kw):
    """``simulate`` of one plant, as a study's row builds it."""
    ref = A.default_reference(robot)
    plant = engine_plants("pinocchio")(robot, [draw])
    ctrl = ControllerSpec(controller).build(robot, DT, kw.pop("torque_limit", None))
    q0 = np.asarray(ref(0.0).q, dtype=float) + draw.q0_error
    return simulate(plant, ctrl, ref, duration, q0=q0, t_settle=0.2, **kw)


def test_perfect_sensing_and_actuation_give_the_bits_of_none(two_link):
    base = _one(two_link, DRAWS[1])
    same = _one(two_link, DRAWS[1], sensing=Sensing(seed=4), actuation=Actuation(seed=2))
    for name in ("q", "dq", "tau", "theta_norm"):
        assert np.array_equal(getattr(base, name), getattr(same, name))
    assert same.q_measured is None and same.tau_commanded is None


@pytest.mark.parametrize("controller", ["afbdsc", "computed_torque"])
def test_a_batch_row_is_its_single_run_to_the_last_bit_with_noise_on(two_link, controller):
    runs = (0, 1, 2)
    task = BatchTask(
        batch=0, robot=two_link, reference=A.default_reference(two_link),
        controller=ControllerSpec(controller), dt=DT, duration=0.6, t_settle=0.2, runs=runs,
        draws=DRAWS, sensing=NOISY, actuation=LIMITED,
    )  # fmt: skip
    sensing, actuation = signal_rows(NOISY, LIMITED, runs, DRAWS)
    assert sensing is not None and actuation is not None
    rows = run_batch(task)
    for i, draw in enumerate(DRAWS):
        one = _one(two_link, draw, controller, sensing=sensing[i], actuation=actuation[i])
        for key in ("max_abs_error", "rmse", "max_abs_tau", "max_tau_rate"):
            assert max(one.metrics[key]) == rows[key][i], (i, key)
    assert len({s.seed for s in sensing}) == 3  # each run its own noise


def test_the_log_and_metrics_are_the_true_state_against_a_hand_made_delayed_run(two_link):
    delay = 3
    ref = A.default_reference(two_link)
    out = _one(two_link, DRAWS[0], controller="computed_torque", sensing=Sensing(delay=delay))
    # By hand: the same plant and controller, the controller shown the state of k − 3.
    plant = engine_plants("pinocchio")(two_link, [DRAWS[0]])
    ctrl = ControllerSpec("computed_torque").build(two_link, DT)
    ctrl.reset()
    plant.reset(*(np.asarray(v, dtype=float)[None] for v in (ref(0.0).q, ref(0.0).dq)))
    seen, q_true, taus = [], [], []
    for k in range(out.t.size):
        q, dq = plant.x[0, 0].copy(), plant.x[1, 0].copy()
        seen.append((q, dq))
        qs, dqs = seen[max(k - delay, 0)]
        r = ref(k * DT)
        tau = ctrl.torque(k * DT, qs, dqs, r.q, r.dq, r.ddq)
        q_true.append(q)
        taus.append(tau)
        plant.step(k * DT, tau[None], DT)
    q_true = np.array(q_true)
    assert np.array_equal(out.q, q_true) and np.array_equal(out.tau, np.array(taus))
    assert np.array_equal(out.q_measured[delay:], q_true[:-delay])
    hand = compute_metrics(out.t, q_true - out.q_d, np.array(taus), out.theta_norm, 0.2)
    assert out.metrics["max_abs_error"] == hand["max_abs_error"]
    # What the controller saw has a smaller error than the truth (the delay hides it).
    seen_error = np.max(np.abs(out.q_measured - out.q_d)[out.t >= 0.2])
    assert seen_error < max(out.metrics["max_abs_error"])


def test_the_rate_metrics_are_of_the_commanded_torque_and_the_applied_one_keeps_the_limit(
    two_link,
):
    out = _one(
        two_link, DRAWS[0], sensing=Sensing(dq_noise=1e-2),
        actuation=Actuation(rate_limit=1000.0), torque_rate_limit=[1000.0, 1000.0],
    )  # fmt: skip
    commanded = np.abs(np.diff(out.tau_commanded, axis=0)) / DT
    applied = np.abs(np.diff(out.tau, axis=0)) / DT
    assert out.metrics["max_tau_rate"] == np.max(commanded, axis=0).tolist()
    frac = np.mean(commanded > 1000.0, axis=0).tolist()
    assert out.metrics["rate_exceeded_fraction"] == frac and max(frac) > 0
    # A few ulps of |τ| ~ 100 N·m per 1 ms sample (RATE_ROUNDING of test_sensing_actuation).
    assert np.max(applied) <= 1000.0 + 1e-9


def test_the_franka_rate_limit_is_the_panda_default_and_unknown_elsewhere(panda, two_link):
    assert np.all(panda.torque_rate_limit == 1000.0)
    assert np.all(np.isnan(two_link.torque_rate_limit))
    out = _one(panda, PlantDraw(), duration=0.3, torque_limit=panda.effort_limit)
    assert out.info["torque_rate_limit"] == [1000.0] * 7
    assert "rate_exceeded_fraction" in out.metrics and 0 <= out.metrics["required_rate"] < 1
    assert "rate_exceeded_fraction" not in _one(two_link, PlantDraw(), duration=0.3).metrics


def test_a_run_beyond_its_error_bound_is_diverged_whatever_it_sees(two_link):
    # PD + gravity with a 40 ms delay: unstable, its error grows to rad, its state stays sane.
    kw = {"controller": "pd_gravity", "sensing": Sensing(delay=40), "duration": 2.0}
    assert max(_one(two_link, DRAWS[0], **kw).metrics["max_abs_error"]) > 1.0
    with pytest.raises(A.DivergenceError) as info:
        _one(two_link, DRAWS[0], error_bound=0.5, **kw)
    partial = info.value.result
    assert np.max(np.abs(partial.q - partial.q_d)[-1]) < 0.5  # stopped at the bound
    assert 0 < partial.info["diverged_at"] < 2.0


def test_a_run_beyond_its_torque_bound_is_diverged(two_link):
    with pytest.raises(A.DivergenceError):
        _one(two_link, DRAWS[1], torque_bound=1.0)


def test_what_was_seen_and_commanded_is_saved_and_loaded_bit_for_bit(two_link, tmp_path):
    out = _one(two_link, DRAWS[0], duration=0.3, sensing=NOISY, actuation=LIMITED)
    back = A.TrackingResult.load(out.save(tmp_path / "run.npz"))
    for name in ("q_measured", "dq_measured", "tau_commanded"):
        assert np.array_equal(getattr(out, name), getattr(back, name))
    assert back.info["sensing"]["delay"] == 2 and back.info["actuation"]["rate_limit"] == 1000.0


def test_a_batch_refuses_sensing_that_is_not_a_sensing(two_link):
    with pytest.raises(A.InvalidInputError, match=r"must be a Sensing\(...\) or None"):
        BatchTask(
            batch=0, robot=two_link, reference=A.default_reference(two_link),
            controller=ControllerSpec("afbdsc"), dt=DT, duration=0.6, t_settle=0.2,
            runs=(0, 1), draws=DRAWS[:2], sensing=(NOISY,),
        )  # fmt: skip


def test_an_uncertainty_range_of_noise_and_delay_reaches_each_run(two_link):
    u = A.Uncertainty(q_noise=(0.0, 1e-3), sensing_delay=[0, 2, 4], actuation_delay=[1, 0, 0])
    draws = u.draws(3, seed=7)
    sensing, actuation = signal_rows(Sensing(dq_noise=1e-3), None, (0, 1, 2), draws)
    assert [s.delay for s in sensing] == [0, 2, 4] and [a.delay for a in actuation] == [1, 0, 0]
    assert [s.q_noise for s in sensing] == [d.q_noise for d in draws]
    assert all(s.dq_noise == 1e-3 for s in sensing) and len(set(u.sample(3, 7)["q_noise"])) == 3
    # Without a Sensing, a study's range of noise still reaches its runs (the sweep's path).
    task = BatchTask(
        batch=0, robot=two_link, reference=A.default_reference(two_link),
        controller=ControllerSpec("computed_torque"), dt=DT, duration=0.6, t_settle=0.2,
        runs=(0, 1, 2), draws=tuple(draws),
    )  # fmt: skip
    rows = run_batch(task)
    alone, _ = signal_rows(None, None, (0, 1, 2), draws)
    for i, draw in enumerate(draws):
        one = _one(two_link, draw, "computed_torque", sensing=alone[i], actuation=actuation[i])
        assert max(one.metrics["max_abs_error"]) == rows["max_abs_error"][i]
    assert np.array_equal(rows["sensing_delay"], [0.0, 2.0, 4.0])


def test_the_existing_plant_draws_do_not_move_when_signal_fields_are_added():
    u = A.Uncertainty(inertia_scale=(0.8, 1.3), payload=(0, 1), q_noise=(0, 1e-3))
    plain = A.Uncertainty(inertia_scale=(0.8, 1.3), payload=(0, 1))
    a, b = u.sample(5, 3), plain.sample(5, 3)
    assert np.array_equal(a["inertia_scale"], b["inertia_scale"])
    assert np.array_equal(a["payload"], b["payload"])


def test_a_differenced_velocity_in_a_run_is_the_difference_of_what_was_seen(two_link):
    out = _one(two_link, DRAWS[1], duration=0.3, sensing=Sensing(velocity="difference"))
    assert np.array_equal(out.q_measured, out.q)  # no delay, no noise: the true q
    assert np.array_equal(out.dq_measured[1:], np.diff(out.q_measured, axis=0) / DT)
    assert np.max(np.abs(out.dq_measured[1:] - out.dq[1:])) > 0


def test_a_task_with_signals_pickles_and_gives_the_same_rows(two_link):
    import pickle

    task = BatchTask(
        batch=0, robot=two_link, reference=A.default_reference(two_link),
        controller=ControllerSpec("afbdsc"), dt=DT, duration=0.3, t_settle=0.1, runs=(0, 1),
        draws=DRAWS[:2], sensing=NOISY, actuation=LIMITED,
    )  # fmt: skip
    again = pickle.loads(pickle.dumps(task))
    a, b = run_batch(task), run_batch(again)
    for key in ("max_abs_error", "max_tau_rate", "rmse"):
        assert np.array_equal(a[key], b[key])
