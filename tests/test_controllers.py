"""Controllers as discrete-time objects: the law, the E1 sign, validation, use outside our loop."""

import numpy as np
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.control import ReferenceSample

PAPER_REF = A.SineReference([0.3, 0.5], 1.0)


def paper_track(model, **kw):
    return A.track(model, PAPER_REF, kw.pop("duration", 6.0), q0=[0, 0], dq0=[0, 0],
                   model_error=0.2, disturbance=0.5, **kw)  # fmt: skip


def test_first_step_matches_eq25_by_hand(two_link):
    # k = 0: α = x̄2 so α̇ = 0, θ = 0 so φ̂ = 0, q̈ estimate 0.
    ctrl = A.AFBDSC(two_link)
    q, dq = np.array([0.1, -0.2]), np.array([0.3, 0.1])
    ref = PAPER_REF(0.5)
    tau = ctrl.step(0.5, q, dq, ref)
    e = q - ref.q
    xbar = -100 * e + ref.dq
    s = dq - xbar
    u = -5 * np.sign(s) - e - 25 * s
    np.testing.assert_allclose(tau, two_link.mass_matrix(q) @ u + two_link.nonlinear_effects(q, dq),
                               atol=1e-9)  # fmt: skip


def test_adaptation_moves_theta_along_plus_s_psi(two_link):
    # Corrected E1 sign: θ_i(1) = θ_i(0) + dt Γ⁻¹ s_i ψ.
    ctrl = A.AFBDSC(two_link)
    q, dq = np.array([0.1, -0.2]), np.array([0.3, 0.1])
    ctrl.step(0.0, q, dq, PAPER_REF(0.0))
    psi = ctrl.phi1.basis(q, dq)
    np.testing.assert_allclose(ctrl.theta1, np.outer(1e-3 / 0.01 * ctrl.s, psi), atol=1e-15)
    printed = A.AFBDSC(two_link, settings=A.AfbdscSettings(adaptation_sign="printed"))
    printed.step(0.0, q, dq, PAPER_REF(0.0))
    np.testing.assert_allclose(printed.theta1, -ctrl.theta1, atol=1e-15)


def test_printed_adaptation_sign_does_clearly_worse_on_printed_model():
    # Erratum E1 (docs/errata.md): with θ̇ = −Γ⁻¹ s ψ the weights grow and tracking is lost.
    model = A.PrintedTwoLink()
    good = paper_track(model, duration=20.0).metrics
    bad = paper_track(model, duration=20.0,
                      settings=A.AfbdscSettings(adaptation_sign="printed")).metrics  # fmt: skip
    assert max(bad["max_abs_error"]) > 100 * max(good["max_abs_error"])
    assert max(bad["max_abs_error"]) > 0.5  # rad: tracking is lost
    assert bad["theta_norm_final"] > 100 * good["theta_norm_final"]


def test_corrected_sign_keeps_lyapunov_surface_small_on_printed_model():
    res = paper_track(A.PrintedTwoLink())
    assert max(res.metrics["max_abs_error"]) < 5e-3


def test_bafc_uses_unfiltered_virtual_control(two_link):
    ctrl = A.BAFC(two_link)
    q, dq = np.array([0.1, -0.2]), np.array([0.3, 0.1])
    ref = PAPER_REF(0.5)
    ctrl.step(0.5, q, dq, ref)
    np.testing.assert_allclose(ctrl.alpha, ref.dq - 100 * (q - ref.q))


def test_boundary_layer_robust_term_is_smooth(two_link):
    ctrl = A.AFBDSC(two_link, settings=A.AfbdscSettings(robust="tanh", epsilon=0.1))
    ref = PAPER_REF(0.0)
    tau_a = ctrl.step(0.0, np.zeros(2), np.array([1e-6, 0]), ref)
    ctrl.reset()
    tau_b = ctrl.step(0.0, np.zeros(2), np.array([-1e-6, 0]), ref)
    assert np.max(np.abs(tau_a - tau_b)) < 1e-3  # sign() would jump by 2·5·M0


def test_controller_drives_an_external_loop(two_link):
    # The controller knows nothing of our simulator: a semi-implicit Euler loop of the user's.
    ctrl = A.AFBDSC(two_link)
    ctrl.reset()
    q, dq, dt = np.zeros(2), np.zeros(2), 1e-3
    for k in range(3000):
        ref = PAPER_REF(k * dt)
        tau = ctrl.step(k * dt, q, dq, ref)
        dq = dq + dt * two_link.forward_dynamics(q, dq, tau)
        q = q + dt * dq
    assert np.max(np.abs(q - PAPER_REF(3.0).q)) < 2e-3


def test_reset_restores_initial_state(two_link):
    ctrl = A.AFBDSC(two_link)
    ctrl.step(0.0, np.ones(2) * 0.1, np.zeros(2), PAPER_REF(0.0))
    assert ctrl.theta_norm() > 0
    ctrl.reset()
    assert ctrl.theta_norm() == 0 and ctrl.k == 0


def test_step_rejects_wrong_shape(two_link):
    ctrl = A.AFBDSC(two_link)
    with pytest.raises(A.InvalidInputError, match=r"q must be 2 real numbers \(shape \(2,\)\)"):
        ctrl.step(0.0, np.zeros(3), np.zeros(2), PAPER_REF(0.0))


def test_step_rejects_nan(two_link):
    ctrl = A.ComputedTorque(two_link)
    ref = ReferenceSample(np.array([np.nan, 0]), np.zeros(2), np.zeros(2))
    with pytest.raises(A.InvalidInputError, match=r"q_d\[0\] = nan is not finite"):
        ctrl.step(0.0, np.zeros(2), np.zeros(2), ref)


def test_per_joint_gains_must_match_dof(ur5):
    with pytest.raises(A.InvalidInputError, match="k1 has 2 per-joint values.*n = 6"):
        A.AFBDSC(ur5, A.AfbdscGains(k1=(100.0, 100.0)))


def test_nonpositive_gain_refused():
    with pytest.raises(A.InvalidInputError, match=r"k2 must be finite and > 0, got -1"):
        A.AfbdscGains(k2=-1)


def test_tau_f_shorter_than_period_refused(two_link):
    with pytest.raises(A.InvalidInputError, match="tau_f = 0.0005 s is shorter than"):
        A.AFBDSC(two_link, A.AfbdscGains(tau_f=5e-4), dt=1e-3)


def test_unknown_setting_value_refused():
    with pytest.raises(
        A.InvalidInputError, match=r"robust must be one of \['sign', 'tanh', 'sat'\]"
    ):
        A.AfbdscSettings(robust="smooth")


def test_auto_structure_is_per_joint_beyond_two_joints(ur5, two_link):
    assert A.AFBDSC(ur5).phi1.structure == "per_joint"
    assert A.AFBDSC(two_link).phi1.structure == "coupled"


def test_pd_gravity_holds_still_at_reference(ur5):
    ctrl = A.PDGravity(ur5)
    q = np.array([0.1, -1.0, 1.0, 0.2, 0.3, 0.0])
    tau = ctrl.step(0.0, q, np.zeros(6), ReferenceSample(q, np.zeros(6), np.zeros(6)))
    np.testing.assert_allclose(tau, ur5.gravity_torque(q), atol=1e-9)


def test_step_accepts_lists(two_link):
    ctrl = A.AFBDSC(two_link)
    ref = A.SineReference([0.3, 0.5], 1.0)(0.0)
    tau = ctrl.step(0.0, [0.0, 0.0], [0.3, 0.5], (list(ref.q), list(ref.dq), list(ref.ddq)))
    assert tau.shape == (2,) and np.all(np.isfinite(tau))
