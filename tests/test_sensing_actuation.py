"""Each sensing and actuation effect's defining property, on the bare state objects."""

import math
import pickle

import numpy as np
import pytest

from afbdsc_nlink.errors import InvalidInputError
from afbdsc_nlink.sim.actuation import Actuation, Actuators
from afbdsc_nlink.sim.sensing import Sensing, Sensors
from afbdsc_nlink.sim.signal_fields import lowpass_gain

DT = 1e-3
N = 3

#: Rounding of ``last + clip(x − last, ±ρ dt) − last`` [N·m]: a few ulps of torques of ~100 N·m.
RATE_ROUNDING = 1e-12


def _sense(sensing, q, dq):
    """What ``Sensors`` shows for every sample of ``q``, ``dq`` ``(K, B, n)``, one block."""
    s = Sensors(sensing, q.shape[2], DT)
    s.reset()
    s.block(q.shape[0])
    out = [s.measure(j, q[j], dq[j]) for j in range(q.shape[0])]
    return np.array([o[0] for o in out]), np.array([o[1] for o in out])


def _act(actuation, tau):
    a = Actuators(actuation, tau.shape[2], DT)
    a.reset()
    a.block(tau.shape[0])
    return np.array([a.apply(j, tau[j]) for j in range(tau.shape[0])])


def _signal(K=200, B=1, seed=0):
    rng = np.random.default_rng(seed)
    return np.cumsum(rng.normal(0, 1e-3, (K, B, N)), axis=0), rng.normal(0, 1, (K, B, N))


def test_a_sensing_delay_of_k_shifts_what_is_seen_by_exactly_k_samples():
    q, dq = _signal()
    seen_q, seen_dq = _sense((Sensing(delay=4),), q, dq)
    assert np.array_equal(seen_q[4:], q[:-4]) and np.array_equal(seen_dq[4:], dq[:-4])
    assert np.array_equal(seen_q[:4], np.repeat(q[:1], 4, axis=0))  # before: the first one


def test_quantised_positions_lie_on_the_grid():
    q, dq = _signal()
    r = 2 * math.pi / 2**19
    seen, _ = _sense((Sensing(resolution=r),), q, dq)
    # On the grid: an integer times r, so quantising again changes nothing.
    assert np.array_equal(seen, np.round(seen / r) * r) and np.max(np.abs(seen - q)) <= r / 2


def test_a_resolution_per_joint_quantises_each_joint_on_its_own_grid():
    q, dq = _signal()
    res = (1e-3, 0.0, 1e-2)
    seen, _ = _sense((Sensing(resolution=res),), q, dq)
    assert np.array_equal(seen[..., 1], q[..., 1])
    for i in (0, 2):
        assert np.array_equal(seen[..., i], np.round(seen[..., i] / res[i]) * res[i])


def test_a_differenced_velocity_is_the_backward_difference_of_the_measured_position():
    q, dq = _signal()
    seen_q, seen_dq = _sense((Sensing(velocity="difference", resolution=1e-4),), q, dq)
    assert np.array_equal(seen_dq[1:], (seen_q[1:] - seen_q[:-1]) / DT)
    assert np.array_equal(seen_dq[0], dq[0])  # k = 0: the true starting velocity


def test_the_noise_has_its_standard_deviation_and_the_bias_is_one_draw_per_run():
    K = 20000
    q, dq = np.zeros((K, 1, N)), np.zeros((K, 1, N))
    seen_q, seen_dq = _sense((Sensing(q_noise=1e-3, dq_noise=1e-2, q_bias=0.1, seed=4),), q, dq)
    bias = seen_q.mean(axis=0)
    # The sample std of K normal draws is within 4 std/sqrt(2K) of the true one (4 sigma).
    assert np.allclose(seen_q.std(axis=0), 1e-3, rtol=4 / math.sqrt(2 * K))
    assert np.allclose(seen_dq.std(axis=0), 1e-2, rtol=4 / math.sqrt(2 * K))
    assert np.all(np.abs(bias) > 1e-3 * 4 / math.sqrt(K))  # a bias, not the noise's mean


def test_a_lost_sample_shows_the_previous_one_again():
    q, dq = _signal(K=2000)
    seen_q, _ = _sense((Sensing(loss=0.3, seed=2),), q, dq)
    repeated = np.all(seen_q[1:] == seen_q[:-1], axis=(1, 2))
    fresh = np.all(seen_q == q, axis=(1, 2))
    assert np.all(repeated | fresh[1:])
    # 1999 Bernoulli(0.3) draws: the fraction within 5 standard deviations of 0.3.
    assert abs(repeated.mean() - 0.3) < 5 * math.sqrt(0.3 * 0.7 / 1999)


def test_each_run_of_a_bank_sees_what_it_sees_alone():
    q, dq = _signal(B=3, K=300)
    runs = (Sensing(q_noise=1e-3, delay=2, seed=1), Sensing(), Sensing.franka(loss=0.1, seed=3))
    seen_q, seen_dq = _sense(runs, q, dq)
    for r, s in enumerate(runs):
        one_q, one_dq = _sense((s,), q[:, r : r + 1], dq[:, r : r + 1])
        assert np.array_equal(one_q[:, 0], seen_q[:, r])
        assert np.array_equal(one_dq[:, 0], seen_dq[:, r])


def test_an_actuation_delay_of_k_shifts_the_torque_by_exactly_k_samples():
    _, tau = _signal()
    out = _act((Actuation(delay=3),), tau)
    assert np.array_equal(out[3:], tau[:-3]) and np.array_equal(out[:3], np.repeat(tau[:1], 3, 0))


def test_the_rate_limit_is_never_exceeded():
    _, tau = _signal(K=500)
    tau = 50 * tau  # jumps of ~50 N·m per sample: far above 1 N·m per ms
    out = _act((Actuation(rate_limit=1000.0),), tau)
    rate = np.abs(np.diff(out, axis=0)) / DT
    assert np.max(rate) <= 1000.0 + RATE_ROUNDING / DT
    assert np.max(rate) > 999.0  # and it does act


def test_the_low_pass_has_its_cutoff():
    f_c = 2.0  # Hz, f_c dt = 2e-3: the discrete gain at f_c is 1/√2 up to O(2π f_c dt)
    t = np.arange(20000) * DT
    x = np.sin(2 * math.pi * f_c * t)[:, None, None] * np.ones((1, 1, N))
    y = _act((Actuation(cutoff=f_c),), x)
    gain = np.max(np.abs(y[10000:, 0, 0]))
    a = lowpass_gain(f_c, DT)
    w = 2 * math.pi * f_c * DT
    exact = a / abs(1 - (1 - a) * np.exp(-1j * w))  # the filter's own response at f_c
    assert gain == pytest.approx(exact, rel=1e-4)  # sampled peak: within (w/2)² of it
    assert exact == pytest.approx(1 / math.sqrt(2), abs=2 * math.pi * f_c * DT)


def test_a_dropped_command_holds_the_last_torque():
    _, tau = _signal(K=2000)
    out = _act((Actuation(drop=0.2, seed=5),), tau)
    held = np.all(out[1:] == out[:-1], axis=(1, 2))
    fresh = np.all(out == tau, axis=(1, 2))
    assert np.all(held | fresh[1:]) and 0.1 < held.mean() < 0.3


def test_the_franka_preset_is_libfrankas_numbers():
    a = Actuation.franka()
    assert (a.cutoff, a.rate_limit, a.delay, a.drop) == (100.0, 1000.0, 0, 0.0)
    assert Actuation.ur().delay == 1 and Sensing.franka().velocity == "difference"


def test_perfect_settings_say_so_whatever_their_seed():
    assert Sensing(seed=3).perfect and Actuation(seed=2).perfect
    assert not Sensing(delay=1).perfect and not Actuation(rate_limit=1.0).perfect


@pytest.mark.parametrize(
    ("make", "field"),
    [
        (lambda: Sensing(q_noise=-1.0), "q_noise"),
        (lambda: Sensing(delay=1.5), "delay"),
        (lambda: Sensing(velocity="spline"), "velocity"),
        (lambda: Sensing(loss=1.0), "loss"),
        (lambda: Actuation(rate_limit=float("nan")), "rate_limit"),
        (lambda: Actuation(drop=1.0), "drop"),
    ],
)
def test_bad_settings_are_refused_naming_the_field(make, field):
    with pytest.raises(InvalidInputError, match=field):
        make()


def test_every_numeric_field_carries_its_metadata():
    from dataclasses import fields

    for cls in (Sensing, Actuation):
        for f in fields(cls):
            if f.name != "velocity":
                assert {"unit", "help", "minimum", "strict"} <= set(f.metadata), f.name


def test_settings_pickle_and_a_runs_seed_is_its_own():
    s = Sensing.franka(q_noise=1e-4)
    assert pickle.loads(pickle.dumps(s)) == s
    assert s.for_run(1).seed != s.for_run(2).seed and s.for_run(1) == s.for_run(1)
