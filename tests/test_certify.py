"""certify: Theorem 1's conditions along a run, on cases whose answer is known, and soundness."""

import warnings

import numpy as np
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.paper import CASE_BY_NAME, run_case
from afbdsc_nlink.paper.preset import PAPER_GAINS, PAPER_REFERENCE
from afbdsc_nlink.theorem import CONDITIONS

#: ‖e‖ <= sqrt(2C) and the bound at t0 is sqrt(2C(t0)): equal up to the rounding of a sum of
#: squares and a square root, a few ulp; 1e-12 relative leaves room and catches any real slack.
ROUNDING = 1e-12
#: The second-order difference of q̇_d against the exact q̈_d of the paper's reference at 1 ms:
#: a ω⁴ dt²/6 inside, a ω⁴ dt²/3 at the two one-sided ends, 1.7e-7 rad/s² (1.5e-7 measured);
#: in 1/τ − |A|²/2 it enters times |A| <= 60.
DIFFERENCE = 1e-4


@pytest.fixture(scope="module")
def paper_run():
    """Fig. 4's run on the physical model, 2 s: the transient and a second after it."""
    return run_case("physical", CASE_BY_NAME["fig4_afbdsc"], horizon=2.0)


@pytest.fixture(scope="module")
def paper_certificate(paper_run):
    return A.certify(paper_run, reference=PAPER_REFERENCE)


def at_rest_run(**kwargs):
    """The paper's plant and gains, started exactly on the reference (e = ė = 0, so s = y = 0)."""
    start = PAPER_REFERENCE(0.0)
    return A.track(
        "two_link", PAPER_REFERENCE, 1.0, model_error=0.2, q0=start.q, dq0=start.dq, **kwargs
    )


def test_gains_below_k1_of_one_are_never_certified():
    res = A.track("two_link", PAPER_REFERENCE, 1.0, gains=PAPER_GAINS.replace(k1=0.9))
    cert = A.certify(res)
    assert cert.holds_from is None and cert.r is None and cert.bound is None
    assert np.all(cert.margins["k1"] == pytest.approx(-0.1))
    assert not cert.holds.any()
    assert "NOT certified" in cert.report()


def test_a_run_that_starts_at_rest_on_the_reference_holds_from_the_start():
    cert = A.certify(at_rest_run(disturbance=0.5))
    assert cert.holds_from == 0.0
    assert cert.bound.c0 == 0.0
    assert cert.r == pytest.approx(cert.r_t.min())
    assert 24.0 < cert.r <= 24.5  # k2 − 1/2 bounds it; the filter margin barely moves


def test_the_paper_preset_fails_in_the_transient_and_holds_later(paper_certificate):
    cert = paper_certificate
    m = cert.margins
    assert m["filter"][0] < -1000.0  # k1 ė(0) = −100 q̇_d(0): |A|²/2 = 1700 > 1/τ = 25
    assert m["k1"][0] == 99.0 and m["k2"][0] == 24.5
    assert np.all(m["robust"] >= 0.0) and np.all(m["disturbance"] >= 0.0)
    assert 0.1 < cert.holds_from < 0.3
    last_failure = cert.t[np.flatnonzero(m["filter"] < 0.0)[-1]]
    assert cert.holds_from == pytest.approx(last_failure + 1e-3)  # the next sample
    assert 0.0 < cert.r < 24.5
    later = cert.bound_from(1.0)
    assert later.r > 20.0 and later.ultimate < cert.bound.ultimate


def test_the_bound_is_never_below_the_measured_error_after_holds_from():
    # Many plants (inertia, disturbance, friction, initial error) and gains, on the two-link
    # arm and a three-joint chain (no friction there: on its joint about the chain's own axis
    # 0.1 N·m of friction is tens of rad/s², more than the robust term can dominate, and no
    # certificate would be given): wherever a certificate is given, its bound holds.
    rng = np.random.default_rng(20220225)
    chain = A.load_chain(3, mass=2.0)
    certified = {"two_link": 0, "chain": 0}
    runs = [("two_link", PAPER_REFERENCE)] * 12 + [(chain, None)] * 3
    for robot, ref in runs:
        gains = PAPER_GAINS.replace(
            k1=float(rng.uniform(3.0, 100.0)),
            k2=float(rng.uniform(3.0, 40.0)),
            tau_f=float(rng.uniform(0.005, 0.05)),
        )
        plant = A.Uncertainty(
            inertia_scale=float(rng.uniform(0.6, 1.5)),
            disturbance=float(rng.uniform(0.0, 1.5 if ref is not None else 0.9)),
            viscous_friction=float(rng.uniform(0.0, 0.5)) if ref is not None else 0.0,
            q0_error=float(rng.uniform(-0.1, 0.1)),
        )
        q_d = ref if ref is not None else A.SineReference(0.2, 1.0, n=3)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", A.TorqueLimitWarning)
            res = A.track(robot, q_d, 1.0, gains=gains, uncertainty=plant)
        cert = A.certify(res)
        if cert.holds_from is None:
            continue
        certified["two_link" if ref is not None else "chain"] += 1
        after = cert.t >= cert.holds_from
        bound = cert.bound(cert.t[after])
        assert np.all(bound >= cert.e_norm[after] * (1.0 - ROUNDING)), res.info
    assert certified["two_link"] >= 6 and certified["chain"] >= 2  # the check is not vacuous


def jumping_log(jump: float) -> A.TrackingResult:
    """A hand-made log at rest on a constant reference whose q jumps by ``jump`` at the end.

    No arm moves so (q jumps, q̇ stays 0): what a run sampled too coarsely looks like to the
    continuous-time argument.
    """
    t = np.arange(201) * 1e-3
    q = np.zeros((t.size, 2))
    q[-1] = jump
    zeros = np.zeros_like(q)
    info = {"controller": "afbdsc", "gains": dict(vars(PAPER_GAINS)), "dt": 1e-3, "log_every": 1}
    return A.TrackingResult(t, q, zeros, zeros, zeros, zeros, np.zeros(t.size), info=info)


def test_the_sampled_run_witnesses_the_argument_on_the_paper_preset(paper_certificate):
    assert paper_certificate.witnessed is True
    assert "the sampled run agrees" in paper_certificate.report()


def test_a_log_that_departs_from_the_continuous_argument_is_flagged():
    cert = A.certify(jumping_log(0.01))  # C = (1 + k1²) 0.01² ≈ 1 at the end, C̄ ≈ 0.01
    assert cert.holds_from == 0.0  # every condition holds: e, ė, s stay small
    assert cert.witnessed is False
    assert "WARNING: the sampled run departs" in cert.report()
    assert A.certify(jumping_log(1e-4)).witnessed is True  # C = 1e-4: within C̄


def test_the_replayed_surface_and_filter_are_the_controllers(two_link):
    ctrl = A.AFBDSC(two_link, PAPER_GAINS)
    res = A.track(two_link, PAPER_REFERENCE, 0.3, controller=ctrl, model_error=0.2)
    rp = A.certify(res).replayed
    np.testing.assert_array_equal(rp.s[-1], ctrl.s)  # the last sample's s
    alpha, xbar, dt, tau_f = rp.alpha[-1], rp.xbar[-1], ctrl.dt, PAPER_GAINS.tau_f
    np.testing.assert_array_equal(alpha + dt * (xbar - alpha) / tau_f, ctrl.alpha)  # the next α


def test_the_difference_of_the_logged_velocity_gives_the_reference_acceleration(paper_run):
    exact = A.certify(paper_run, reference=PAPER_REFERENCE).margins["filter"]
    default = A.certify(paper_run).margins["filter"]
    np.testing.assert_allclose(default, exact, rtol=0, atol=DIFFERENCE)


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: A.track("two_link", [0.1, 0.2], 0.1, controller="bafc"), "'bafc'"),
        (lambda: A.track("two_link", [0.1, 0.2], 0.1, log_every=2), "log_every = 2"),
        (lambda: "not a result", "TrackingResult"),
        (
            lambda: A.track(
                "two_link",
                [0.1, 0.2],
                0.1,
                torque_limit=(20.0, 3.0),
                settings=A.AfbdscSettings(anti_windup="bypass"),
            ),
            "anti_windup='bypass'",
        ),  # fmt: skip
    ],
    ids=["another-controller", "thinned-log", "not-a-result", "filter-bypassed"],
)
def test_certify_refuses_what_it_cannot_certify(make, match):
    with pytest.raises(A.InvalidInputError, match=match):
        A.certify(make())


def test_a_reference_of_the_wrong_size_is_refused(paper_run):
    with pytest.raises(A.InvalidInputError, match=r"shape \(2001, 2\)"):
        A.certify(paper_run, reference=A.SineReference(0.3, 1.0, n=3))


def test_eq6_is_evaluated_against_the_plants_disturbance():
    cert = A.certify(at_rest_run(disturbance=1.5))  # |d| reaches 1.5 > d0 = 1
    assert cert.margins["disturbance"].min() == pytest.approx(1.0 - 1.5, abs=1e-5)
    assert cert.holds_from is None  # 1.5 |sin 2| = 1.36 > 1 at the end


def test_an_unknown_disturbance_is_not_evaluated_unless_given():
    def d(t):
        return np.array([0.2, 0.2]) * np.cos(t)

    res = at_rest_run(disturbance=d)
    cert = A.certify(res)
    assert "disturbance" not in cert.margins and "not known" in cert.report()
    given = A.certify(res, disturbance=d)
    assert given.margins["disturbance"].min() == pytest.approx(0.8, abs=1e-9)


def test_the_figure_is_a_matplotlib_figure_and_pyplot_is_left_alone(paper_certificate):
    import matplotlib.pyplot as plt
    from matplotlib.figure import Figure

    before = plt.get_fignums()
    fig = paper_certificate.plot()
    assert isinstance(fig, Figure) and len(fig.axes) == 3
    assert plt.get_fignums() == before


def test_the_table_has_each_condition_over_time_and_the_summary_where_it_fails(paper_certificate):
    cert = paper_certificate
    table = cert.table
    assert table.index.name == "t" and len(table) == cert.t.size
    assert {"robust", "k1", "k2", "filter", "disturbance", "r", "holds", "bound"} <= set(table)
    summary = cert.summary
    assert list(summary.index) == [c.name for c in CONDITIONS]
    assert not summary.loc["approximation", "evaluated"]  # eq. 14 needs θ*, never known
    assert summary.loc["filter", "last_failure"] == pytest.approx(cert.holds_from - 1e-3)


def test_the_report_says_what_is_not_guaranteed(paper_certificate):
    text = paper_certificate.report()
    assert "certified from t = " in text
    for gap in ("B must bound A", "1/(4C)", "½Σθ̃ᵀΓθ̃", "Eq. 14", "never e → 0"):
        assert gap in text, gap


def test_the_certificate_is_read_only(paper_certificate):
    with pytest.raises(ValueError, match="read-only"):
        paper_certificate.margins["filter"][0] = 0.0


def test_an_error_bound_needs_a_positive_rate():
    with pytest.raises(A.InvalidInputError, match="r must be"):
        A.ErrorBound(0.0, 0.0, 1.0)
    bound = A.ErrorBound(1.0, 2.0, 0.5)
    assert np.isnan(bound(0.5)) and bound(1.0) == pytest.approx(1.0)
    assert bound(1e3) == pytest.approx(bound.ultimate)


def test_track_certify_prints_the_report_and_writes_the_figure(run_track, tmp_path, capsys):
    rc, out = run_track(tmp_path, "--certify", "--model-error", "0.2")
    assert rc == 0
    printed = capsys.readouterr().out
    assert "Certificate of Theorem 1" in printed and "What this does not promise" in printed
    assert (out / "certificate_afbdsc.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    ("extra", "match"),
    [
        (("--log-every", "2"), "--log-every 1"),
        (("--controller", "pd_gravity"), "add afbdsc to --controller"),
    ],
    ids=["thinned-log", "no-afbdsc"],
)
def test_track_certify_refuses_a_run_it_cannot_certify(run_track, tmp_path, capsys, extra, match):
    rc, out = run_track(tmp_path, "--certify", *extra)
    assert rc == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert err.startswith("afbdsc-nlink track: error: ") and match in err
    assert not out.exists()


@pytest.mark.parametrize(
    ("shorthands", "field"),
    [
        ({"log_every": 2}, "timing.log_every"),
        ({"controller": "pd_gravity"}, "controller"),
        ({"settings": A.AfbdscSettings(anti_windup="bypass")}, "settings.anti_windup"),
    ],
    ids=["thinned-log", "no-proven-controller", "bypass"],
)
def test_a_scenario_certify_could_not_certify_is_refused_before_any_run(shorthands, field):
    from afbdsc_nlink.scenario import scenario_of
    from afbdsc_nlink.theorem.replay import check_certifiable

    check_certifiable(scenario_of("two_link", None, 1.0))  # the paper's run: certifiable
    with pytest.raises(A.InvalidInputError) as info:
        check_certifiable(scenario_of("two_link", None, 1.0, **shorthands))
    assert info.value.field == field
