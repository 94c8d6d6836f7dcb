"""Anti-windup of the adaptive law: each scheme's defining property, and the paper's law kept."""

import copy
import warnings

import numpy as np
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.control import windup
from afbdsc_nlink.control.gains import ANTI_WINDUP_SCHEMES, RECOMMENDED_ANTI_WINDUP
from afbdsc_nlink.control.law import advance, control
from afbdsc_nlink.control.spec import ControllerSpec
from afbdsc_nlink.study import Uncertainty, sweep

pytestmark = pytest.mark.filterwarnings("ignore::afbdsc_nlink.errors.TorqueLimitWarning")

#: Limits [N·m] the two-link arm's paper run exceeds (it asks up to 29 and 4.8 N·m).
TIGHT = (20.0, 3.0)
#: Limits nothing reaches: every scheme must then be the paper's law, bit for bit.
LOOSE = (1e9, 1e9)
#: M0⁻¹ by ABA against a dense solve of M0: a few ulps of the ~1e2 entries of M0⁻¹.
SOLVE_RTOL = 1e-10


def _controller(robot, scheme, limit=TIGHT, **settings):
    return A.AFBDSC(
        robot, settings=A.AfbdscSettings(anti_windup=scheme, **settings), torque_limit=limit
    )


#: Joint 0 alone saturates (the coupling pushes joint 1 past 3 N·m too, which this one allows).
JOINT0 = (20.0, 1e9)


def _sample(robot, offset, velocity=(0.0, 0.0)):
    """``(q, q̇, reference)`` at t = 0 with q = q_d + offset, q̇ = q̇_d + velocity.

    At the reference the paper's law asks (17.1, 2.4) N·m; q_0 5 cm below it, (292, 50) N·m
    with s = (−5, 0) rad/s: joint 0 is pushed past its upper limit.
    """
    ref = A.default_reference(robot)(0.0)
    ref = A.ReferenceSample(np.asarray(ref.q), np.asarray(ref.dq), np.asarray(ref.ddq))
    return ref.q + np.asarray(offset), ref.dq + np.asarray(velocity), ref


BELOW = (-0.05, 0.0005)  # saturates joint 0, moves joint 1's surface a little
NEAR = (0.001, 0.001)  # within the limits: s ≠ 0, the weights adapt


@pytest.mark.parametrize("scheme", ANTI_WINDUP_SCHEMES)
def test_without_saturation_every_scheme_is_the_papers_law(two_link, scheme):
    ref = A.default_reference(two_link)
    paper = A.track(two_link, ref, 0.6, torque_limit=LOOSE, model_error=0.4, t_settle=0.2)
    with_scheme = A.track(
        two_link, ref, 0.6, torque_limit=LOOSE, model_error=0.4, t_settle=0.2,
        settings=A.AfbdscSettings(anti_windup=scheme),
    )  # fmt: skip
    assert np.array_equal(paper.q, with_scheme.q)
    assert np.array_equal(paper.tau, with_scheme.tau)


def test_the_returned_torque_is_within_the_limits(two_link):
    q, dq, ref = _sample(two_link, BELOW)
    for scheme in (None, *ANTI_WINDUP_SCHEMES):
        ctrl = _controller(two_link, scheme)
        tau = ctrl.step(0.0, q, dq, ref)
        assert np.all(np.abs(tau) <= np.array(TIGHT)), scheme
        assert tau[0] == TIGHT[0]  # this sample saturates joint 0 at its upper limit


def test_conditional_integration_holds_the_weights_pushing_into_saturation(two_link):
    ctrl = _controller(two_link, "conditional", limit=JOINT0)
    paper = _controller(two_link, None, limit=JOINT0)
    for c in (ctrl, paper):  # one sample within the limits: weights that are not zero
        c.step(0.0, *_sample(two_link, NEAR))
    before = ctrl.state.theta.copy()
    assert np.array_equal(before, paper.state.theta)  # unsaturated: the same update
    assert np.any(before[:, 0] != 0.0)
    for c in (ctrl, paper):  # below and slower than the filter's α: s_0 < 0
        c.step(1e-3, *_sample(two_link, BELOW, velocity=(-1.0, 0.0)))
    assert ctrl.torque_limit is not None and ctrl.u[0] > 0
    s = ctrl.s
    assert s[0] < 0  # joint 0 lags: its update (−rate·s > 0 on τ_0) pushes further up
    assert np.array_equal(ctrl.state.theta[:, 0], before[:, 0])  # held
    assert not np.array_equal(paper.state.theta[:, 0], before[:, 0])  # the paper's winds up
    assert np.array_equal(ctrl.state.theta[:, 1], paper.state.theta[:, 1])  # joint 1 free


def test_conditional_surface_zeroes_only_the_pushing_directions():
    s = np.array([-1.0, 1.0, -1.0, 1.0, 2.0])
    over = np.array([3.0, 3.0, -3.0, -3.0, 0.0])  # above, above, below, below, within
    rates = np.full(5, 1e-3)
    got = windup.conditional_surface(s, over, rates)
    assert np.array_equal(got, [0.0, 1.0, -1.0, 0.0, 2.0])
    # The printed sign of eq. 26 (rates < 0) reverses which directions push in.
    assert np.array_equal(windup.conditional_surface(s, over, -rates), [-1.0, 0.0, 0.0, 1.0, 2.0])


def test_the_augmented_error_integrates_the_acceleration_deficit(two_link):
    q, dq, ref = _sample(two_link, BELOW)
    ctrl = _controller(two_link, "augmented")
    tau_free = A.AFBDSC(two_link).step(0.0, q, dq, ref)
    tau = ctrl.step(0.0, q, dq, ref)
    # χ(0) = 0, so χ(dt) = dt Δu with Δu = M0(q)⁻¹ (τ_sat − τ): the deficit in acceleration.
    deficit = np.linalg.solve(two_link.mass_matrix(q), tau - tau_free)
    np.testing.assert_allclose(ctrl.state.chi, ctrl.dt * deficit, rtol=SOLVE_RTOL)
    assert np.all(ctrl.state.chi != 0.0)  # both joints saturate (joint 1 through M0⁻¹'s coupling)


def test_the_augmented_error_decays_at_k2_once_the_torque_is_free(two_link):
    chi = np.array([0.3, -0.2])
    k2 = np.array([25.0, 25.0])
    nxt = windup.deficit_filter(chi, np.zeros(2), k2, 1e-3)
    np.testing.assert_allclose(nxt, (1 - 1e-3 * 25.0) * chi, rtol=1e-15)


def test_the_augmented_law_adapts_on_s_minus_chi(two_link):
    ctrl = _controller(two_link, "augmented")
    ctrl.step(0.0, *_sample(two_link, BELOW))
    chi = ctrl.state.chi.copy()
    assert np.all(chi != 0.0)
    before = copy.deepcopy(ctrl.state)
    q1, dq1, ref = _sample(two_link, NEAR)
    ctrl.step(1e-3, q1, dq1, ref)
    # The same step by the paper's law with s replaced by s − χ: the same weights.
    paper = _controller(two_link, None)
    paper.state = before
    sample = control(paper.params, paper.state, q1, dq1, *ref)
    advance(paper.params, paper.state, sample, dq1, s_adapt=sample[3] - chi)
    assert np.array_equal(paper.state.theta, ctrl.state.theta)


def test_projection_keeps_each_weight_row_within_the_actuators_acceleration(two_link):
    ref = A.default_reference(two_link)
    ctrl = _controller(two_link, "projection", limit=TIGHT)
    A.track(two_link, ref, 1.0, controller=ctrl, model_error=0.8, disturbance=2.0)
    q0 = np.asarray(ref(0.0).q)
    bound = np.array(TIGHT) / (ctrl.params.networks * np.diag(two_link.mass_matrix(q0)))
    np.testing.assert_allclose(ctrl.state.theta_bound, bound, rtol=1e-15)
    norms = np.linalg.norm(ctrl.state.theta, axis=-1)  # (m, n)
    assert np.all(norms <= bound * (1 + 1e-12))
    free = A.AFBDSC(two_link, torque_limit=TIGHT)
    A.track(two_link, ref, 1.0, controller=free, model_error=0.8, disturbance=2.0)
    assert np.any(np.linalg.norm(free.state.theta, axis=-1) > bound)  # the bound does bind


def test_projection_leaks_a_saturated_joints_weights_at_k2(two_link):
    ctrl = _controller(two_link, "projection", limit=JOINT0)
    ctrl.step(0.0, *_sample(two_link, NEAR))  # unsaturated: weights, no leak
    theta = ctrl.state.theta.copy()
    assert np.any(theta != 0.0)
    paper = _controller(two_link, None, limit=JOINT0)
    paper.state = copy.deepcopy(ctrl.state)
    q, dq, ref = _sample(two_link, BELOW)
    ctrl.step(1e-3, q, dq, ref)
    sample = control(paper.params, paper.state, q, dq, *ref)
    leak = np.array([1 - 1e-3 * 25.0, 1.0])  # joint 0 saturated, joint 1 not
    paper.state.theta = theta * leak[None, :, None]
    advance(paper.params, paper.state, sample, dq, bound=ctrl.state.theta_bound)
    assert np.array_equal(paper.state.theta, ctrl.state.theta)


@pytest.mark.parametrize("scheme", ANTI_WINDUP_SCHEMES)
def test_a_sweep_row_is_the_run_alone_with_each_scheme(two_link, scheme):
    ref = A.default_reference(two_link)
    settings = A.AfbdscSettings(anti_windup=scheme)
    u = Uncertainty(inertia_scale=(1.0, 1.8), payload=(0.0, 1.0), disturbance=(0.0, 1.0))
    study = sweep(two_link, ref, 0.5, runs=3, uncertainty=u, torque_limit=TIGHT, workers=1,
                  progress=False, t_settle=0.2,
                  controllers=[ControllerSpec("afbdsc", None, settings)])  # fmt: skip
    fields = ("inertia_scale", "payload", "disturbance")
    for _, row in study.table.iterrows():
        plant = Uncertainty(**{f: float(row[f]) for f in fields})
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            one = A.track(two_link, ref, 0.5, uncertainty=plant, torque_limit=TIGHT,
                          settings=settings, t_settle=0.2)  # fmt: skip
        for key in ("max_abs_error", "max_abs_tau", "rmse"):
            assert max(one.metrics[key]) == row[key], (scheme, key)


def test_true_selects_the_recommended_scheme_and_false_the_paper():
    assert A.AfbdscSettings(anti_windup=True).anti_windup == RECOMMENDED_ANTI_WINDUP
    assert A.AfbdscSettings(anti_windup=False).anti_windup is None


def test_an_unknown_scheme_is_refused_with_the_choices():
    with pytest.raises(A.InvalidInputError, match="conditional"):
        A.AfbdscSettings(anti_windup="clamp")


def test_anti_windup_without_limits_is_refused(two_link):
    with pytest.raises(A.InvalidInputError, match="give torque_limit"):
        A.AFBDSC(two_link, settings=A.AfbdscSettings(anti_windup=True))


def test_the_command_line_selects_a_scheme(run_track, tmp_path):
    rc, out = run_track(tmp_path, "--torque-limit", "20,3", "--anti-windup", "recommended")
    assert rc == 0
    info = A.TrackingResult.load(out / "result_afbdsc.npz").info
    assert info["settings"]["anti_windup"] == RECOMMENDED_ANTI_WINDUP
    assert info["torque_limit"] == [20.0, 3.0]


def test_the_command_line_asks_for_limits_beside_a_scheme(run_track, tmp_path, capsys):
    rc, _ = run_track(tmp_path, "--anti-windup", "conditional")
    assert rc == 2
    assert "give --torque-limit urdf" in capsys.readouterr().err


def test_bypass_gives_every_joint_the_exact_derivative_after_a_saturated_sample(two_link):
    ctrl = _controller(two_link, "bypass", limit=JOINT0)
    ctrl.step(0.0, *_sample(two_link, BELOW))  # joint 0 saturates: the whole run is bypassed
    assert np.array_equal(ctrl.state.hold, windup.bypass_samples(ctrl.params.tau_f, ctrl.dt))
    q, dq, ref = _sample(two_link, NEAR, velocity=(0.2, -0.1))
    before = copy.deepcopy(ctrl.state)
    ctrl.step(1e-3, q, dq, ref)
    # The BAFC's α = x̄₂ and α̇ = q̈_d − k1 (q̇ − q̇_d) on both joints, joint 1 unsaturated too.
    k1 = ctrl.params.k1
    xbar = ref.dq - k1 * (q - ref.q)
    assert np.array_equal(ctrl.s, dq - xbar)
    exact = ref.ddq - k1 * (dq - ref.dq)
    paper = _controller(two_link, None, limit=JOINT0)
    paper.state = before
    sample = control(paper.params, paper.state, q, dq, *ref, exact=np.ones(2, dtype=bool))
    assert np.array_equal(sample[2], exact)
    assert np.array_equal(sample[0], ctrl.u)


def test_bypass_holds_five_filter_time_constants_then_the_filter_resumes():
    samples = windup.bypass_samples(np.array([0.04, 0.01]), 1e-3)
    assert np.array_equal(samples, [200.0, 50.0])  # 5 τ_f / dt
    hold = windup.bypass_hold(np.array([3.0, 0.0]), np.zeros(2), samples)
    assert np.array_equal(hold, samples)  # one saturated joint restarts every joint's count
    for _ in range(50):
        hold = windup.bypass_hold(np.zeros(2), hold, samples)
    assert np.array_equal(hold, [150.0, 0.0])  # joint 1's filter is back after 5 of its τ_f
    batch = windup.bypass_hold(np.array([[0.0, -1.0], [0.0, 0.0]]), np.zeros((2, 2)), samples)
    assert np.array_equal(batch, [samples, [0.0, 0.0]])  # each run of a batch on its own


def test_bypass_integrates_the_weights_conditionally(two_link):
    ctrl = _controller(two_link, "bypass", limit=JOINT0)
    cond = _controller(two_link, "conditional", limit=JOINT0)
    for c in (ctrl, cond):
        c.step(0.0, *_sample(two_link, NEAR))
        c.step(1e-3, *_sample(two_link, BELOW, velocity=(-1.0, 0.0)))
    # The first saturated sample is not bypassed yet (the count starts after it): the same
    # weights as conditional integration, joint 0's held.
    assert np.array_equal(ctrl.state.theta, cond.state.theta)


def test_bypass_holds_a_feasible_panda_plant_the_papers_law_lets_fall(panda):
    # Inertia ×1.86, 0.39 kg, d = 0.65: the torque along q_d needs 0.867 of Panda's limits, so
    # the plant is feasible; past t ≈ 6.5 s joint 2 saturates and the paper's law (with or
    # without conditional integration) loses the arm within 10 s. 0.1 rad: "lost" in the
    # study of docs/design.md; 1e-2 rad: its "held".
    plant = Uncertainty(inertia_scale=1.857404, payload=0.391514, disturbance=0.649969)
    key = "max_abs_error"
    runs = {
        scheme: A.track(panda, None, 10.0, uncertainty=plant, torque_limit="urdf",
                        settings=A.AfbdscSettings(anti_windup=scheme), t_settle=1.0)
        for scheme in (None, "bypass")
    }  # fmt: skip
    assert runs[None].metrics["required_effort"] <= 0.9
    assert max(runs[None].metrics[key]) > 0.1
    assert max(runs["bypass"].metrics[key]) < 1e-2


def test_bypass_on_bafc_is_conditional_integration(two_link):
    # BAFC has no DSC filter to bypass: its α̇ is the exact derivative already.
    runs = [
        A.track(two_link, None, 0.5, controller="bafc", torque_limit=TIGHT, model_error=0.4,
                settings=A.AfbdscSettings(anti_windup=scheme), t_settle=0.2)
        for scheme in ("bypass", "conditional")
    ]  # fmt: skip
    assert np.array_equal(runs[0].tau, runs[1].tau)
    assert np.array_equal(runs[0].q, runs[1].q)
