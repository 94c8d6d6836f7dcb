"""Bad input at every public entry point: a typed error whose message names value and expectation.

One table, one row per mistake a user makes; each row asserts the error type (always also a
``ValueError``) and a piece of the message.
"""

import math
import warnings

import numpy as np
import pytest

import afbdsc_nlink as A

REF2 = A.SineReference([0.3, 0.5], 1.0)


def _urdf(tmp_path, body):
    path = tmp_path / "user.urdf"
    path.write_text(body)
    return path


JOINT = """<robot name="r"><link name="a"/><link name="b"/>
<joint name="j" type="{t}"><parent link="a"/><child link="b"/>{extra}</joint></robot>"""


def _track(two_link, **kw):
    return lambda tmp_path: A.track(two_link, kw.pop("ref", REF2), kw.pop("duration", 0.05), **kw)


CASES = [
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
    ("kind", "call", "piece"), [c[1:] for c in CASES], ids=[c[0] for c in CASES]
)
def test_bad_input_is_refused_clearly(kind, call, piece, tmp_path, two_link, ur5):
    with pytest.raises(kind) as info:
        call(tmp_path, two_link, ur5)
    assert isinstance(info.value, ValueError) and isinstance(info.value, A.AfbdscError)
    assert piece in str(info.value), str(info.value)


def test_table_has_at_least_twenty_cases():
    assert len(CASES) >= 20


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
