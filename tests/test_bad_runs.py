"""Inputs that are really bad inputs are refused as such, not reported as divergence."""

import numpy as np
import pytest

import afbdsc_nlink as A

REF2 = A.SineReference([0.3, 0.5], 1.0)


def nan_after(t0, shape=2):
    def d(t):
        return np.full(shape, np.nan) if t > t0 else np.zeros(shape)

    return d


def inf_after(t0):
    def d(t):
        return np.array([np.inf, 0.0]) if t > t0 else np.zeros(2)

    return d


def wrong_shape_after(t0):
    def d(t):
        return np.zeros(3) if t > t0 else np.zeros(2)

    return d


def q_d_nan_between_checks(t):
    # NaN only on (0.0101, 0.0103): between the samples checked before the run, so it is
    # the block check of the loop that finds it.
    return [np.nan if 0.0101 < t < 0.0103 else 0.3 * np.sin(t), 0.0]


# (id, run, the culprit the message names)
CASES = [
    ("q0-outside-bound", lambda r: A.track(r, REF2, 0.1, q0=[2e4, 0.0]), "q0[0]"),
    ("dq0-outside-bound", lambda r: A.track(r, REF2, 0.1, dq0=[0.0, -1e5]), "dq0[1]"),
    ("q0-inf", lambda r: A.track(r, REF2, 0.1, q0=[np.inf, 0.0]), "q0 must be finite"),
    ("dq0-nan", lambda r: A.track(r, REF2, 0.1, dq0=[0.0, np.nan]), "dq0 must be finite"),
    ("q0-shape", lambda r: A.track(r, REF2, 0.1, q0=[0.0, 0.0, 0.0]), "q0 must have shape"),
    ("disturbance-nan-later", lambda r: A.track(r, REF2, 0.1, disturbance=nan_after(0.02)),
     "disturbance(t) returned a non-finite"),
    ("disturbance-inf-later", lambda r: A.track(r, REF2, 0.1, disturbance=inf_after(0.05)),
     "disturbance(t) returned a non-finite"),
    ("disturbance-shape-later",
     lambda r: A.track(r, REF2, 0.1, disturbance=wrong_shape_after(0.03)),
     "disturbance(t) must return shape (2,)"),
    ("disturbance-torque-level-nan",
     lambda r: A.track(r, REF2, 0.1, disturbance=nan_after(0.01),
                       disturbance_level="torque"),
     "disturbance(t) returned a non-finite"),
    ("reference-nan-between-checks",
     lambda r: A.track(r, q_d_nan_between_checks, 0.1, dq0=[0.3, 0.0]),
     "q_d(t) returned a non-finite value"),
    ("horizon-not-whole-periods", lambda r: A.track(r, REF2, 0.6, dt=1.0,
                                                    controller="computed_torque"),
     "not a whole number of control periods"),
    ("horizon-half-period", lambda r: A.track(r, REF2, 1.0005), "not a whole number"),
    ("plant-step-not-dividing", lambda r: A.track(r, REF2, 0.1, plant_dt=3e-4),
     "must divide the control period"),
    ("shorter-than-a-period", lambda r: A.track(r, REF2, 1e-4), "not a whole number"),
]  # fmt: skip


@pytest.mark.parametrize(("run", "culprit"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_a_bad_run_input_is_refused_as_bad_input(run, culprit, two_link):
    with pytest.raises(A.InvalidInputError) as info:
        run(two_link)
    assert not isinstance(info.value, A.DivergenceError)
    assert culprit in str(info.value), str(info.value)


def test_a_disturbance_nan_in_the_paper_preset_is_named_with_its_time(two_link):
    with pytest.raises(A.InvalidInputError, match=r"at t = 0\.02\d* s"):
        A.track(two_link, REF2, 0.1, disturbance=nan_after(0.02))


class _ShortReference(A.Reference):
    n = 2

    def __call__(self, t):
        return A.ReferenceSample(np.zeros(3), np.zeros(3), np.zeros(3))


class _BadStatePlant:
    n = 2
    state = np.zeros(3)

    def reset(self, q0, dq0):
        pass

    def step(self, t, tau, dt):
        pass


MORE = [
    ("inputs-of-mixed-lengths",
     lambda r: A.AFBDSC(r).step(0.0, [0.1, 0.2, 0.3], [0.0], (np.zeros(2),) * 3),
     "q must be 2 real numbers"),
    ("unknown-baseline-option", lambda r: A.make_controller("computed_torque", r, kq=1.0),
     "'kq'"),
    ("option-for-the-afbdsc", lambda r: A.make_controller("afbdsc", r, kp=1.0), "'kp'"),
    ("baseline-on-a-string", lambda r: A.ComputedTorque("two_link"), "model must be a"),
    ("leakage-beyond-1-over-dt",
     lambda r: A.AFBDSC(r, settings=A.AfbdscSettings(leakage=2000.0)), "leakage"),
    ("plant-state-of-the-wrong-size",
     lambda r: A.track(r, REF2, 0.1, plant=_BadStatePlant()), "_BadStatePlant.state"),
    ("t-settle-nan", lambda r: A.simulate(A.UncertainPlant(r), A.ComputedTorque(r), REF2, 0.1,
                                          t_settle=float("nan")), "t_settle"),
    ("reference-of-the-wrong-size", lambda r: A.track(r, _ShortReference(), 0.1),
     "_ShortReference"),
    ("locked-joints-as-a-string",
     lambda r: A.load_robot("panda", locked_joints="panda_finger_joint1"), "locked_joints"),
    ("locked-configuration-strings",
     lambda r: A.load_robot("two_link", locked_joints=["joint2"], locked_configuration="ab"),
     "locked_configuration"),
]  # fmt: skip


@pytest.mark.parametrize(("run", "culprit"), [c[1:] for c in MORE], ids=[c[0] for c in MORE])
def test_more_bad_inputs_found_in_review(run, culprit, two_link):
    with pytest.raises(A.InvalidInputError) as info:
        run(two_link)
    assert culprit in str(info.value), str(info.value)


def test_a_model_without_limits_gets_a_default_reference_without_warnings():
    res = A.run(A.RunSpec(A.PrintedTwoLink(), None, 1.2))
    assert np.all(np.isfinite(res.q))
