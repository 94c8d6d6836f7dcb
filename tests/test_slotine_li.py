"""Slotine–Li adaptive control: convergence in its model class, projection, anti-windup, state."""

import dataclasses
import pickle

import numpy as np
import pinocchio as pin
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.control.batch import batched
from afbdsc_nlink.control.slotine_li import TUNE_SPACE, SlotineLi, SlotineLiGains
from afbdsc_nlink.model.batch import BatchDynamics
from afbdsc_nlink.model.regressor import PSEUDO_INERTIA_FLOOR, Regressor, pseudo_inertia

DT = 1e-3
#: The convergence runs record every EVERY-th sample.
EVERY = 10
#: Rounding of an eigenvalue rebuilt from V Λ Vᵀ: a few ulps of the matrix's norm.
ROUNDING = 64 * np.finfo(float).eps


def _exciting(t, n):
    """A persistently exciting reference: three sines per joint, ``(q, q̇, q̈)`` ``(n,)`` each."""
    i = np.arange(n)
    parts = [(0.5, 1.0, i), (0.3, 2.7, 2.0 * i), (0.2, 4.3, 0.5 + i)]
    q = sum(a * np.sin(w * t + p) for a, w, p in parts)
    dq = sum(a * w * np.cos(w * t + p) for a, w, p in parts)
    ddq = sum(-a * w * w * np.sin(w * t + p) for a, w, p in parts)
    return q, dq, ddq


def _rk4(model, data, q, dq, tau, dt):
    """One RK4 step of the true arm under a torque held over ``dt``."""

    def f(x, v):
        return v, pin.aba(model, data, x, v, tau)

    k1 = f(q, dq)
    k2 = f(q + 0.5 * dt * k1[0], dq + 0.5 * dt * k1[1])
    k3 = f(q + 0.5 * dt * k2[0], dq + 0.5 * dt * k2[1])
    k4 = f(q + dt * k3[0], dq + dt * k3[1])
    return (
        q + dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]),
        dq + dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1]),
    )


def _closed_loop(robot, plant, ctrl, duration):
    """Run ``ctrl`` on ``plant``; ``‖e‖`` and ``‖Y_r (θ̂ − θ_true)‖`` every ``EVERY`` samples."""
    regressor, truth = Regressor(robot), Regressor(plant).theta
    model, data = plant.model, plant.model.createData()
    q, dq, _ = _exciting(0.0, robot.n)
    ctrl.reset()
    errors, predictions = [], []
    lam = ctrl.gains.lam
    for k in range(round(duration / DT)):
        t = k * DT
        q_d, dq_d, ddq_d = _exciting(t, robot.n)
        e, de = q - q_d, dq - dq_d
        if k % EVERY == 0:
            y = regressor.reference(q, dq, dq_d - lam * e, ddq_d - lam * de)
            predictions.append(np.linalg.norm(y @ (ctrl.theta_hat[: truth.size] - truth)))
            errors.append(np.linalg.norm(e))
        tau = ctrl.step(t, q, dq, A.ReferenceSample(q_d, dq_d, ddq_d))
        q, dq = _rk4(model, data, q, dq, tau, DT)
    return np.array(errors), np.array(predictions)


def _rms(x, start, stop):
    step = EVERY * DT
    return float(np.sqrt(np.mean(x[round(start / step) : round(stop / step)] ** 2)))


def test_inside_its_model_class_the_error_and_the_prediction_error_go_to_zero(two_link):
    # Inertia × 1.3 and a 2 kg payload: θ_true is a parameter vector of the same regressor,
    # no disturbance, an exciting reference: both errors must fall by an order of magnitude.
    plant = two_link.perturbed(1.3, A.Payload(2.0))
    ctrl = SlotineLi(two_link, dt=DT)
    errors, predictions = _closed_loop(two_link, plant, ctrl, 15.0)  # 0.054 and 0.054 measured
    assert _rms(errors, 13.0, 15.0) < 0.1 * _rms(errors, 0.5, 2.5)
    assert _rms(predictions, 13.0, 15.0) < 0.1 * _rms(predictions, 0.5, 2.5)


def test_without_adaptation_the_same_plant_keeps_its_error(two_link):
    # The test above is about the adaptation: with Γ near 0 the error does not fall so.
    plant = two_link.perturbed(1.3, A.Payload(2.0))
    ctrl = SlotineLi(two_link, dt=DT, gamma=1e-9)
    errors, _ = _closed_loop(two_link, plant, ctrl, 5.0)
    assert _rms(errors, 3.0, 5.0) > 0.3 * _rms(errors, 0.5, 2.5)


def _drive(ctrl, n, samples, seed=0):
    """Step ``ctrl`` on random states; the torques ``(samples, n)``."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(samples):
        q, dq = rng.uniform(-1, 1, n), rng.normal(scale=3.0, size=n)
        ref = A.ReferenceSample(np.zeros(n), np.zeros(n), np.zeros(n))
        out.append(ctrl.step(k * ctrl.dt, q, dq, ref))
    return np.array(out)


def test_the_projection_keeps_every_pseudo_inertia_positive_definite(panda):
    # A large Γ on wild states drives θ̂ anywhere; with the projection every body stays
    # physically consistent, without it some do not (so the check can fail).
    fast = SlotineLi(panda, gamma=50.0)
    _drive(fast, panda.n, 200)
    J = pseudo_inertia(fast.theta_hat)
    smallest = np.linalg.eigvalsh(J)[:, 0]
    scale = np.linalg.norm(J, axis=(1, 2))
    assert np.all(smallest > 0) and np.all(smallest >= PSEUDO_INERTIA_FLOOR - ROUNDING * scale)
    free = SlotineLi(panda, gamma=50.0, projection=False)
    _drive(free, panda.n, 200)
    assert np.min(np.linalg.eigvalsh(pseudo_inertia(free.theta_hat))[:, 0]) < 0


def test_friction_columns_start_at_zero_and_stay_non_negative(two_link):
    ctrl = SlotineLi(two_link, friction=True, gamma=50.0)
    assert ctrl.parameters == 20 + 4 and np.all(ctrl.theta_hat[20:] == 0)
    assert ctrl.parameter_names()[-1] == "joint2.coulomb"
    _drive(ctrl, 2, 100)
    assert np.all(ctrl.theta_hat[20:] >= 0) and np.any(ctrl.theta_hat[20:] > 0)


def test_conditional_integration_holds_a_saturated_joint_that_would_wind_up(two_link):
    # One sample with joint 1 saturated above its limit and s_1 < 0 (the update would raise
    # τ_1 further): its s_1 is left out of the update; without anti-windup it is not.
    limit = np.array([1e-3, 1e3])
    q, dq = np.array([0.1, 0.2]), np.array([-2.0, 0.5])
    ref = A.ReferenceSample(np.zeros(2), np.zeros(2), np.zeros(2))
    # No projection: the two-link arm's point masses sit on the cone's boundary, so any
    # update moves them out and back, which is not what this test is about.
    held = SlotineLi(two_link, torque_limit=limit, projection=False)
    free = SlotineLi(two_link, torque_limit=limit, anti_windup=False, projection=False)
    tau = held.step(0.0, q, dq, ref)
    free.step(0.0, q, dq, ref)
    s = dq + held.gains.lam * q
    assert tau[0] == limit[0] and s[0] < 0
    assert not np.array_equal(held.theta_hat, free.theta_hat)
    regressor = Regressor(two_link)
    y = regressor.reference(q, dq, -held.gains.lam * q, -held.gains.lam * dq)
    kept = np.array([0.0, s[1]])
    np.testing.assert_array_equal(
        held.theta_hat, held.theta0 - DT * held.gains.gamma * (y.T @ kept)
    )


def test_without_saturation_anti_windup_changes_no_bit(two_link):
    a = SlotineLi(two_link, torque_limit=[1e6, 1e6])
    b = SlotineLi(two_link, torque_limit=[1e6, 1e6], anti_windup=False)
    assert np.array_equal(_drive(a, 2, 50), _drive(b, 2, 50))
    assert np.array_equal(a.theta_hat, b.theta_hat)


def test_the_torque_stays_within_the_limits(panda):
    ctrl = SlotineLi(panda, torque_limit="urdf")
    tau = _drive(ctrl, panda.n, 30)
    assert np.all(np.abs(tau) <= panda.effort_limit)


def test_a_batch_is_each_run_alone_to_the_last_bit(panda):
    limit = 0.3 * np.asarray(panda.effort_limit)  # some samples saturate
    ctrl = A.make_controller("slotine_li", panda, torque_limit=limit, friction=True)
    form = batched(ctrl, BatchDynamics(panda))
    rng = np.random.default_rng(3)
    states = rng.uniform(-1, 1, (20, 3, 2, 7))
    refs = rng.normal(size=(20, 3, 7))
    form.reset(3)
    batch = [
        form.torque(k * DT, s[:, 0], s[:, 1], *r)
        for k, (s, r) in enumerate(zip(states, refs, strict=True))
    ]
    for b in range(3):
        one = A.make_controller("slotine_li", panda, torque_limit=limit, friction=True)
        for k in range(20):
            tau = one.torque(k * DT, states[k, b, 0], states[k, b, 1], *refs[k])
            assert np.array_equal(tau, batch[k][b])
        assert form.theta_norm()[b] == one.theta_norm()


def test_mid_run_state_pickles(panda):
    ctrl = SlotineLi(panda)
    _drive(ctrl, panda.n, 10)
    copy = pickle.loads(pickle.dumps(ctrl))
    assert np.array_equal(_drive(copy, panda.n, 10, seed=1), _drive(ctrl, panda.n, 10, seed=1))


def test_theta_hat_starts_at_the_urdf_and_theta_norm_is_its_norm(panda):
    ctrl = SlotineLi(panda)
    assert np.array_equal(ctrl.theta_hat, Regressor(panda).theta)
    assert ctrl.theta_norm() == pytest.approx(np.linalg.norm(ctrl.theta_hat), rel=1e-15)


@pytest.mark.parametrize(
    ("changes", "words"),
    [
        ({"lam": 0.0}, r"SlotineLiGains.lam must be a finite number > 0 1/s, got 0.0"),
        ({"kd": -1.0}, r"SlotineLiGains.kd must be a finite number > 0"),
        ({"gamma": float("nan")}, r"SlotineLiGains.gamma must be a finite number > 0"),
        ({"friction": 1}, r"SlotineLiGains.friction must be True or False, got 1"),
    ],
)
def test_bad_gains_are_refused_by_name(changes, words):
    with pytest.raises(A.InvalidInputError, match=words):
        SlotineLiGains(**changes)


def test_every_gain_has_the_field_metadata_and_the_space_holds_the_defaults():
    defaults = SlotineLiGains()
    for f in dataclasses.fields(SlotineLiGains):
        assert {"unit", "help", "minimum", "strict"} <= set(f.metadata), f.name
    for name, entry in TUNE_SPACE.items():
        value = getattr(defaults, name)
        assert value in entry if isinstance(entry, list) else entry[0] <= value <= entry[1]


def test_a_closed_form_model_is_refused():
    with pytest.raises(A.InvalidInputError, match="slotine_li: model must be a Robot"):
        A.make_controller("slotine_li", A.PrintedTwoLink())


def test_gains_and_their_fields_together_are_refused(two_link):
    with pytest.raises(A.InvalidInputError, match="not both"):
        SlotineLi(two_link, gains=SlotineLiGains(), lam=3.0)


def test_leakage_pulls_theta_hat_back_to_the_urdf(two_link):
    # With s = 0 (q on the reference) the gradient is zero and only σ acts:
    # θ̂ − θ̂(0) shrinks by exactly (1 − dt σ) per sample (projection off: no other change).
    ctrl = SlotineLi(two_link, leakage=20.0, projection=False)
    zero = np.zeros(2)
    ctrl.step(0.0, zero, zero, A.ReferenceSample(zero, zero, zero))
    offset = np.linspace(0.1, 0.2, ctrl.parameters)
    ctrl.theta[0] = ctrl.theta0 + offset
    ctrl.step(DT, zero, zero, A.ReferenceSample(zero, zero, zero))
    np.testing.assert_allclose(ctrl.theta_hat - ctrl.theta0, (1 - DT * 20.0) * offset, rtol=1e-12)


def test_a_leakage_the_period_cannot_integrate_is_refused(two_link):
    with pytest.raises(A.InvalidInputError, match=r"leakage < 1/dt"):
        SlotineLi(two_link, leakage=2000.0)


@pytest.mark.parametrize(("field", "value"), [("lam", -1.0), ("gamma", 0.0), ("friction", 1)])
def test_a_refused_gain_names_its_field(field, value):
    with pytest.raises(A.InvalidInputError) as info:
        SlotineLiGains(**{field: value})
    assert (info.value.field, info.value.value) == (field, value)
