"""Input validation: a bad value, a bad run input or a wrong type is refused, naming the culprit.

Three tables, one row per mistake a user makes:

- bad values at every public entry point: each row asserts the error type (always also a
  ``ValueError``) and a piece of the message that names value and expectation;
- inputs of a run that are really bad inputs: refused as such, not reported as divergence;
- wrong types where numbers or functions are expected: strings, None, booleans and complex
  numbers are refused where a number is expected (``True`` is not a duration); numpy scalars
  are accepted. A user function of the wrong arity, or one that returns strings or complex
  values, is named as the culprit.
"""

import math
import warnings

import numpy as np
import pytest

import afbdsc_nlink as A

REF2 = A.SineReference([0.3, 0.5], 1.0)


# --- bad values at every public entry point -----------------------------------------------
def _urdf(tmp_path, body):
    path = tmp_path / "user.urdf"
    path.write_text(body)
    return path


JOINT = """<robot name="r"><link name="a"/><link name="b"/>
<joint name="j" type="{t}"><parent link="a"/><child link="b"/>{extra}</joint></robot>"""


BAD_VALUES = [
    # (id, error type, function of (tmp_path, two_link, ur5), message piece)
    ("unknown-name", A.RobotLoadError, lambda p, r, u: A.load_robot("ur6"), "did you mean"),
    (
        "source-type",
        A.InvalidInputError,
        lambda p, r, u: A.load_robot(42),
        "name or a URDF path, got int",
    ),
    (
        "missing-urdf",
        A.RobotLoadError,
        lambda p, r, u: A.load_robot(p / "no.urdf"),
        "no.urdf does not exist",
    ),
    (
        "malformed-urdf",
        A.RobotLoadError,
        lambda p, r, u: A.load_robot(_urdf(p, "<robot><link></robot>")),
        "not well-formed XML",
    ),
    (
        "floating-urdf",
        A.RobotLoadError,
        lambda p, r, u: A.load_robot(_urdf(p, JOINT.format(t="floating", extra=""))),
        "user.urdf: joint 'j' is floating",
    ),
    (
        "mimic-urdf",
        A.RobotLoadError,
        lambda p, r, u: A.load_robot(
            _urdf(
                p,
                JOINT.format(
                    t="revolute", extra='<limit effort="1" velocity="1"/><mimic joint="x"/>'
                ),
            )
        ),
        "has no joint left to control",  # its only joint, a mimic one, is locked
    ),
    (
        "pinocchio-refuses-urdf",
        A.RobotLoadError,
        lambda p, r, u: A.load_robot(
            _urdf(p, "<robot name='r'><joint name='j' type='revolute'/></robot>")
        ),
        "user.urdf",
    ),
    (
        "zero-k1",
        A.InvalidInputError,
        lambda p, r, u: A.AfbdscGains(k1=0.0),
        "k1 must be finite and > 0, got 0.0",
    ),
    (
        "negative-gamma",
        A.InvalidInputError,
        lambda p, r, u: A.AfbdscGains(gamma1=-0.01),
        "gamma1 must be finite and > 0",
    ),
    (
        "nan-tau-f",
        A.InvalidInputError,
        lambda p, r, u: A.AfbdscGains(tau_f=math.nan),
        "tau_f must be finite and > 0",
    ),
    (
        "tau-f-below-period",
        A.InvalidInputError,
        lambda p, r, u: A.AFBDSC(r, A.AfbdscGains(tau_f=5e-4)),
        "shorter than the control period",
    ),
    (
        "gains-dof",
        A.InvalidInputError,
        lambda p, r, u: A.AFBDSC(u, A.AfbdscGains(k2=(1.0, 2.0, 3.0))),
        "k2 has 3 per-joint values",
    ),
    (
        "coupled-too-large",
        A.InvalidInputError,
        lambda p, r, u: A.AFBDSC(u, settings=A.AfbdscSettings(structure="coupled")),
        "244,140,625 rules",
    ),
    (
        "bad-epsilon",
        A.InvalidInputError,
        lambda p, r, u: A.AfbdscSettings(epsilon=0.0),
        "epsilon must be a finite number > 0 rad/s",
    ),
    (
        "plant-step-ratio",
        A.InvalidInputError,
        lambda p, r, u: A.track(r, REF2, 0.05, plant_dt=3e-4),
        "must divide the control period",
    ),
    (
        "zero-dt",
        A.InvalidInputError,
        lambda p, r, u: A.track(r, REF2, 0.05, dt=0.0),
        "control period dt must be a finite number > 0 s, got 0.0",
    ),
    (
        "q0-shape",
        A.InvalidInputError,
        lambda p, r, u: A.track(r, REF2, 0.05, q0=[0, 0, 0]),
        r"q0 must have shape (2,), got (3,)",
    ),
    (
        "q0-nan",
        A.InvalidInputError,
        lambda p, r, u: A.track(r, REF2, 0.05, q0=[math.nan, 0]),
        "q0 must be finite",
    ),
    (
        "reference-dof",
        A.InvalidInputError,
        lambda p, r, u: A.track(u, REF2, 0.05),
        "reference has 2 joints, the robot has 6",
    ),
    (
        "reference-nan",
        A.InvalidInputError,
        lambda p, r, u: A.track(r, lambda t: [0.0, math.nan if t > 0.02 else 0.0], 0.05),
        "returned a non-finite value",
    ),
    (
        "sampled-nan",
        A.InvalidInputError,
        lambda p, r, u: A.SampledReference(np.arange(5.0), [[0, 0]] * 4 + [[0, math.nan]]),
        "first at sample 4, joint 1",
    ),
    (
        "unknown-controller",
        A.InvalidInputError,
        lambda p, r, u: A.track(r, REF2, 0.05, controller="lqr"),
        "Unknown controller 'lqr'",
    ),
    (
        "model-error-type",
        A.InvalidInputError,
        lambda p, r, u: A.track(r, REF2, 0.05, model_error="big"),
        "model_error must be None",
    ),
    (
        "disturbance-shape",
        A.InvalidInputError,
        lambda p, r, u: A.track(r, REF2, 0.05, disturbance=lambda t: np.zeros(3)),
        "disturbance(t) must return shape (2,) of real numbers, got (3,)",
    ),
    (
        "torque-limit-shape",
        A.InvalidInputError,
        lambda p, r, u: A.track(r, REF2, 0.05, torque_limit=[1.0, 2.0, 3.0]),
        "torque_limit must have shape (2,), got (3,)",
    ),
    (
        "torque-limit-name",
        A.InvalidInputError,
        lambda p, r, u: A.track(r, REF2, 0.05, torque_limit="effort"),
        "'urdf' or None",
    ),
    (
        "log-every",
        A.InvalidInputError,
        lambda p, r, u: A.track(r, REF2, 0.05, log_every=0),
        "log_every must be an integer >= 1, got 0",
    ),
    (
        "duration",
        A.InvalidInputError,
        lambda p, r, u: A.track(r, REF2, math.inf),
        "duration must be a finite number > 0 s, got inf",
    ),
    (
        "payload-mass",
        A.InvalidInputError,
        lambda p, r, u: A.Payload(-1.0),
        "Payload mass must be a finite number > 0 kg, got -1.0",
    ),
    (
        "payload-frame",
        A.InvalidInputError,
        lambda p, r, u: r.perturbed(payload=A.Payload(1.0, frame="flange")),
        "no frame 'flange'",
    ),
    (
        "dynamics-shape",
        A.InvalidInputError,
        lambda p, r, u: u.mass_matrix(np.zeros(3)),
        "q must be a float numpy array of shape (6,), got a ndarray of shape (3,)",
    ),
    (
        "dynamics-list",
        A.InvalidInputError,
        lambda p, r, u: u.inverse_dynamics(np.zeros(6), [0.0] * 6, np.zeros(6)),
        "dq must be a float numpy array of shape (6,), got a list",
    ),
    (
        "gravity",
        A.InvalidInputError,
        lambda p, r, u: A.load_robot("two_link", gravity="down"),
        "gravity must be a finite magnitude",
    ),
    (
        "universe-range",
        A.InvalidInputError,
        lambda p, r, u: A.Universe.from_ranges([1.0], [-1.0]),
        "upper > lower",
    ),
    (
        "load-missing-result",
        A.InvalidInputError,
        lambda p, r, u: A.TrackingResult.load(p / "none.npz"),
        "No result file",
    ),
    (
        "step-shape",
        A.InvalidInputError,
        lambda p, r, u: A.AFBDSC(r).step(0.0, np.zeros(2), np.zeros(3), REF2(0.0)),
        "dq must be 2 real numbers (shape (2,)), got shape (3,)",
    ),
]


@pytest.mark.parametrize(
    ("kind", "call", "piece"), [c[1:] for c in BAD_VALUES], ids=[c[0] for c in BAD_VALUES]
)
def test_bad_input_is_refused_clearly(kind, call, piece, tmp_path, two_link, ur5):
    with pytest.raises(kind) as info:
        call(tmp_path, two_link, ur5)
    assert isinstance(info.value, ValueError) and isinstance(info.value, A.AfbdscError)
    assert piece in str(info.value), str(info.value)


def test_table_has_at_least_twenty_cases():
    assert len(BAD_VALUES) >= 20


def test_reference_outside_limits_warns_with_joint_and_time(two_link):
    ref = A.SineReference([4.0, 0.1], 1.0)  # joint1 leaves ±π at t = asin(π/4) ≈ 0.903 s
    with pytest.warns(A.ReferenceLimitWarning, match=r"joint 'joint1' at t = 0\.9\d\d s"):
        A.track(two_link, ref, 1.0, q0=[0, 0], dq0=[0.0, 0.0], controller="computed_torque")


def test_reference_inside_limits_does_not_warn(two_link):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        A.track(two_link, REF2, 0.01)


def test_gain_given_as_text_is_refused():
    with pytest.raises(A.InvalidInputError, match="k1 must be a number or a 1-D sequence"):
        A.AfbdscGains(k1="fast")


# --- bad run inputs, not divergence -------------------------------------------------------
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
BAD_RUNS = [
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


@pytest.mark.parametrize(
    ("run", "culprit"), [c[1:] for c in BAD_RUNS], ids=[c[0] for c in BAD_RUNS]
)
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


MORE_BAD_INPUTS = [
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


@pytest.mark.parametrize(
    ("run", "culprit"), [c[1:] for c in MORE_BAD_INPUTS], ids=[c[0] for c in MORE_BAD_INPUTS]
)
def test_more_bad_inputs_are_refused_naming_the_culprit(run, culprit, two_link):
    with pytest.raises(A.InvalidInputError) as info:
        run(two_link)
    assert culprit in str(info.value), str(info.value)


def test_a_model_without_limits_gets_a_default_reference_without_warnings():
    res = A.run(A.RunSpec(A.PrintedTwoLink(), None, 1.2))
    assert np.all(np.isfinite(res.q))


# --- wrong types --------------------------------------------------------------------------
def track(r, **kw):
    return A.track(r, kw.pop("ref", REF2), kw.pop("duration", 0.05), **kw)


# (id, function of the two-link robot, the parameter the message must name)
WRONG_TYPES = [
    ("duration-str", lambda r: track(r, duration="1.0"), "duration"),
    ("duration-bool", lambda r: track(r, duration=True), "duration"),
    ("duration-none", lambda r: track(r, duration=None), "duration"),
    ("duration-complex", lambda r: track(r, duration=1 + 0j), "duration"),
    ("dt-str", lambda r: track(r, dt="0.001"), "control period dt"),
    ("dt-bool", lambda r: track(r, dt=True), "control period dt"),
    ("plant-dt-str", lambda r: track(r, plant_dt="1e-4"), "plant_dt"),
    ("plant-dt-bool", lambda r: track(r, plant_dt=True), "plant_dt"),
    ("model-error-str", lambda r: track(r, model_error="0.2"), "model_error"),
    ("model-error-bool", lambda r: track(r, model_error=True), "model_error"),
    ("model-error-complex", lambda r: track(r, model_error=0.2j), "model_error"),
    ("model-error-pair-str", lambda r: track(r, model_error=(0.2, "x")), "model_error[1]"),
    ("disturbance-str", lambda r: track(r, disturbance="0.5"), "disturbance"),
    ("disturbance-bool", lambda r: track(r, disturbance=True), "disturbance"),
    ("disturbance-complex", lambda r: track(r, disturbance=0.5j), "disturbance"),
    ("log-every-float", lambda r: track(r, log_every=2.0), "log_every"),
    ("log-every-bool", lambda r: track(r, log_every=True), "log_every"),
    ("q0-str", lambda r: track(r, q0="0,0"), "q0"),
    ("q0-complex", lambda r: track(r, q0=[0j, 0j]), "q0"),
    ("q0-none-entries", lambda r: track(r, q0=[None, 0.0]), "q0"),
    ("dq0-bool", lambda r: track(r, dq0=True), "dq0"),
    ("torque-limit-str", lambda r: track(r, torque_limit="50"), "torque_limit"),
    ("torque-limit-bool", lambda r: track(r, torque_limit=True), "torque_limit"),
    ("gain-str", lambda r: A.AfbdscGains(k1="100"), "k1"),
    ("gain-bool", lambda r: A.AfbdscGains(k2=True), "k2"),
    ("gain-none", lambda r: A.AfbdscGains(tau_f=None), "tau_f"),
    ("gain-complex", lambda r: A.AfbdscGains(gamma1=0.01j), "gamma1"),
    ("epsilon-str", lambda r: A.AfbdscSettings(epsilon="0.1"), "epsilon"),
    ("epsilon-bool", lambda r: A.AfbdscSettings(epsilon=True), "epsilon"),
    ("leakage-none", lambda r: A.AfbdscSettings(leakage=None), "leakage"),
    ("theta-max-str", lambda r: A.AfbdscSettings(theta_max="5"), "theta_max"),
    ("structure-int", lambda r: A.AfbdscSettings(structure=2), "structure"),
    ("robust-none", lambda r: A.AfbdscSettings(robust=None), "robust"),
    ("sine-amplitude-str", lambda r: A.SineReference("0.3"), "amplitude"),
    ("sine-frequency-bool", lambda r: A.SineReference(0.3, True, n=2), "frequency"),
    ("payload-mass-str", lambda r: A.Payload("2"), "Payload mass"),
    ("payload-mass-bool", lambda r: A.Payload(True), "Payload mass"),
    ("inertia-scale-str", lambda r: r.perturbed("1.3"), "inertia_scale"),
    ("inertia-scale-bool", lambda r: r.perturbed(True), "inertia_scale"),
    ("gravity-str", lambda r: A.load_robot("two_link", gravity="9.81"), "gravity"),
    ("gravity-bool", lambda r: A.load_robot("two_link", gravity=True), "gravity"),
    ("disturbance-amp-str", lambda r: A.SineDisturbance("0.5", n=2), "disturbance amplitude"),
    ("disturbance-freq-str", lambda r: A.SineDisturbance(0.5, "2", n=2), "frequency"),
    ("ct-kp-str", lambda r: A.ComputedTorque(r, kp="100"), "kp"),
    ("ct-dt-bool", lambda r: A.ComputedTorque(r, dt=True), "control period dt"),
    ("afbdsc-dt-str", lambda r: A.AFBDSC(r, dt="0.001"), "control period dt"),
    ("controller-int", lambda r: track(r, controller=3), "controller"),
    ("universe-ranges-str", lambda r: A.Universe.from_ranges("a", "b"), "lower"),
    # user functions
    ("q-d-arity", lambda r: track(r, ref=lambda: [0.0, 0.0]), "q_d"),
    ("q-d-strings", lambda r: track(r, ref=lambda t: ["0", "0"]), "q_d"),
    ("q-d-complex", lambda r: track(r, ref=lambda t: [0j, 0j]), "q_d"),
    ("disturbance-arity", lambda r: track(r, disturbance=lambda: [0.0, 0.0]), "disturbance"),
    ("disturbance-strings", lambda r: track(r, disturbance=lambda t: ["a", "b"]), "disturbance"),
    ("disturbance-complex", lambda r: track(r, disturbance=lambda t: [0j, 0j]), "disturbance"),
    ("progress-arity", lambda r: track(r, progress=lambda: None), "progress"),
    ("progress-not-callable", lambda r: track(r, progress=3), "progress"),
]


@pytest.mark.parametrize(
    ("call", "culprit"), [c[1:] for c in WRONG_TYPES], ids=[c[0] for c in WRONG_TYPES]
)
def test_a_wrong_type_is_refused_naming_the_parameter(call, culprit, two_link):
    with pytest.raises(A.InvalidInputError) as info:
        call(two_link)
    assert isinstance(info.value, ValueError)
    assert culprit in str(info.value), str(info.value)


NUMPY_SCALARS = [
    ("duration", dict(duration=np.float32(0.05))),
    ("dt", dict(dt=np.float64(1e-3))),
    ("model_error", dict(model_error=np.float32(0.2))),
    ("disturbance", dict(disturbance=np.float64(0.5))),
    ("log_every", dict(log_every=np.int64(2))),
    ("plant_dt", dict(plant_dt=np.float64(5e-4))),
]


@pytest.mark.parametrize(("name", "kw"), NUMPY_SCALARS, ids=[c[0] for c in NUMPY_SCALARS])
def test_numpy_scalars_are_accepted(name, kw, two_link):
    assert track(two_link, **kw).t.size > 1


def test_numpy_scalar_gains_are_accepted(two_link):
    gains = A.AfbdscGains(k1=np.float32(100), k2=np.int64(25))
    assert gains.k1 == 100.0 and gains.k2 == 25.0
