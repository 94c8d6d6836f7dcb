"""Task-space paths: the geometry and timing, the joint reference, its refusals, its pickling."""

import math
import pickle
import warnings

import numpy as np
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.results.task_metrics import frame_errors
from afbdsc_nlink.sim.path_timing import RestToRest
from afbdsc_nlink.sim.task_reference import REACH_TOLERANCE, fitting_speed
from afbdsc_nlink.sim.uncertainty import PlantDraw
from afbdsc_nlink.study.batches import simulate_draws

#: Central-difference step [s]: truncation h²|q'''|/6 ≈ 2e-8 rad/s for these paths
#: (|q'''| ≲ 10 rad/s³), rounding 4·eps·|q|/h² ≈ 5e-7 rad/s² on q̈ (|q| ≲ 6 rad).
H = 1e-4
#: |q̇_d − (q_d(t+h) − q_d(t−h)) / 2h| [rad/s]: 50 times the ≤ 2e-8 measured.
DQ_TOL = 1e-6
#: |q̈_d − central second difference| [rad/s²]: 50 times the ≤ 2e-7 measured (rounding).
DDQ_TOL = 1e-5
#: |p(q_d(t)) − p_d(t)| [m] between knots: the spline's interpolation error at dt = 0.01 s
#: (measured ≤ 3e-9 m on UR5 and Panda), with a margin of 30.
FK_TOL = 1e-7
#: The same at the knots, where the IK converged (measured ≤ 1e-11 m).
KNOT_TOL = 1e-9


def _circle(robot, speed=0.1, **kw):
    return A.TaskPath.circle(A.frame_position(robot) - [0.1, 0.0, 0.0], 0.1, speed, **kw)


@pytest.fixture(scope="module")
def ur5_circle(ur5):
    return A.task_reference(ur5, _circle(ur5))


@pytest.fixture(scope="module")
def panda_line(panda):
    p0 = A.frame_position(panda)
    return A.task_reference(panda, A.TaskPath.line(p0, p0 + [0.0, 0.3, 0.0], 0.1))


def _midpoints(ref):
    return 0.5 * (ref.knots[1:] + ref.knots[:-1])


# --- the timing law and the geometry ------------------------------------------------------
@pytest.mark.parametrize("length", [0.3, 0.004])  # reaches the cruise speed; too short to
def test_the_timing_law_covers_the_length_at_rest_at_both_ends(length):
    law = RestToRest(length, 0.1, 0.5)
    s, ds, dds = law(np.array([0.0, law.duration, law.duration + 1.0]))
    np.testing.assert_allclose(s, [0.0, length, length], rtol=0, atol=1e-15)
    np.testing.assert_allclose(np.r_[ds, dds], 0.0, atol=1e-12)
    t = np.linspace(0.0, law.duration, 2001)
    assert law(t)[1].max() <= 0.1 * (1 + 1e-12) and np.abs(law(t)[2]).max() <= 0.5 * (1 + 1e-9)


def test_the_timing_law_velocity_and_acceleration_are_its_derivatives():
    # A central difference errs by h**2/6 times the next derivative: |s'''| = v |σ''| / T_r**2
    # <= 4.2 m/s**3 and |s''''| <= 60 v / T_r**3 = 114 m/s**4 (v = 0.1, T_r = 0.375): 7e-9, 2e-7.
    law = RestToRest(0.3, 0.1, 0.5)
    t = np.linspace(0.01, law.duration - 0.01, 997)
    s, ds, dds = law(t)
    (sp, dsp, _), (sm, dsm, _) = law(t + H), law(t - H)
    np.testing.assert_allclose((sp - sm) / (2 * H), ds, rtol=0, atol=1e-8)
    np.testing.assert_allclose((dsp - dsm) / (2 * H), dds, rtol=0, atol=1e-6)


def test_a_circle_stays_on_its_circle_in_its_plane():
    centre = np.array([0.4, 0.1, 0.3])
    path = A.TaskPath.circle(centre, 0.1, 0.1)
    p, dp = path.position(np.linspace(0.0, path.duration, 501))
    np.testing.assert_allclose(np.linalg.norm(p - centre, axis=1), 0.1, rtol=0, atol=1e-15)
    np.testing.assert_allclose(p[:, 2], 0.3, rtol=0, atol=1e-15)
    np.testing.assert_allclose(p[0], p[-1], atol=1e-14)  # one full turn
    assert np.linalg.norm(dp, axis=1).max() == pytest.approx(0.1, rel=1e-12)


def test_a_path_velocity_is_the_derivative_of_its_position():
    path = A.TaskPath.waypoints([[0, 0, 0], [0.1, 0, 0], [0.1, 0.2, 0.1]], speed=0.1)
    t = np.linspace(0.01, path.duration - 0.01, 401)
    _, dp = path.position(t)
    diff = (path.position(t + H)[0] - path.position(t - H)[0]) / (2 * H)
    np.testing.assert_allclose(diff, dp, rtol=0, atol=1e-8)  # as the timing law's: 7e-9


def test_timed_waypoints_arrive_at_their_times_at_rest():
    points = [[0, 0, 0], [0.1, 0, 0], [0.1, 0.1, 0]]
    path = A.TaskPath.waypoints(points, times=[0.0, 1.0, 3.0])
    p, dp = path.position(np.array([0.0, 1.0, 3.0]))
    np.testing.assert_allclose(p, points, rtol=0, atol=1e-15)
    np.testing.assert_allclose(dp, 0.0, atol=1e-15)
    # minimum jerk: peak speed 1.875 L / T at mid-segment
    assert np.linalg.norm(path.position(np.array([2.0]))[1]) == pytest.approx(1.875 * 0.1 / 2)


def test_a_timed_path_too_fast_is_told_how_much_slower_to_go(ur5):
    p0 = A.frame_position(ur5)
    path = A.TaskPath.waypoints([p0, p0 + [0.0, 0.3, 0.0]], times=[0.0, 0.1])
    with pytest.raises(A.PathInfeasibleError, match=r"slow the path down by a factor of at least"):
        A.task_reference(ur5, path)


def test_waypoints_with_orientations_slerp_between_them():
    half = [0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4)]  # 90° about z
    path = A.TaskPath.waypoints([[0, 0, 0], [0.2, 0, 0]], speed=0.1,
                                orientations=[[0, 0, 0, 1], half])  # fmt: skip
    R = path.rotation(np.array([0.0, path.duration / 2, path.duration]))
    angles = [math.degrees(math.atan2(r[1, 0], r[0, 0])) for r in R]
    np.testing.assert_allclose(angles, [0.0, 45.0, 90.0], atol=1e-9)


# --- the joint reference ------------------------------------------------------------------
@pytest.mark.parametrize("which", ["ur5_circle", "panda_line"])
def test_the_reference_derivatives_are_those_of_its_positions(which, request):
    ref = request.getfixturevalue(which)
    t = _midpoints(ref)  # inside the spline's pieces
    (q, dq, ddq), (qp, _, _), (qm, _, _) = ref.samples(t), ref.samples(t + H), ref.samples(t - H)
    np.testing.assert_allclose((qp - qm) / (2 * H), dq, rtol=0, atol=DQ_TOL)
    np.testing.assert_allclose((qp - 2 * q + qm) / H**2, ddq, rtol=0, atol=DDQ_TOL)


@pytest.mark.parametrize("which,robot", [("ur5_circle", "ur5"), ("panda_line", "panda")])
def test_forward_kinematics_of_the_reference_is_the_path(which, robot, request):
    ref, arm = request.getfixturevalue(which), request.getfixturevalue(robot)
    for times, tol in ((ref.knots, KNOT_TOL), (_midpoints(ref), FK_TOL)):
        position, orientation = frame_errors(arm, times, ref.samples(times)[0], ref)
        assert position.max() <= tol and orientation.max() <= tol, (position.max(), tol)


def test_the_reference_starts_and_ends_at_rest(ur5_circle):
    _, dq, ddq = ur5_circle.samples(np.array([-1.0, 0.0, ur5_circle.t1, ur5_circle.t1 + 1.0]))
    np.testing.assert_allclose(dq, 0.0, atol=1e-15)
    np.testing.assert_allclose(ddq[[0, 3]], 0.0, atol=0)


def test_a_call_is_the_row_of_its_samples(ur5_circle):
    t = np.array([0.0, 0.123, 3.3337, ur5_circle.t1])
    block = ur5_circle.samples(t)
    for k, tk in enumerate(t):
        one = ur5_circle(float(tk))
        assert all(np.array_equal(a[k], b) for a, b in zip(block, one, strict=True))


def test_the_reference_pickles_to_the_same_bits(ur5_circle):
    t = np.linspace(0.0, ur5_circle.t1, 333)
    back = pickle.loads(pickle.dumps(ur5_circle))
    pairs = zip(back.samples(t), ur5_circle.samples(t), strict=True)
    assert all(np.array_equal(a, b) for a, b in pairs)
    assert back.describe() == ur5_circle.describe()


def test_a_batch_row_with_a_task_path_is_its_track_run_to_the_last_bit(ur5):
    p0 = A.frame_position(ur5)
    ref = A.task_reference(ur5, A.TaskPath.line(p0, p0 + [0.0, 0.05, 0.0], 0.1))
    draws = [PlantDraw(1.2, 1.0, 0.0), PlantDraw(0.9, 0.5, 0.3, q0_error=0.01)]
    batch = simulate_draws(ur5, A.make_controller("afbdsc", ur5), ref, 0.6, draws)
    for i, draw in enumerate(draws):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", A.TorqueLimitWarning)
            one = A.track(ur5, ref, 0.6, uncertainty=A.Uncertainty(**vars(draw)))
        for key, value in one.run_metrics.items():
            assert np.array_equal(np.asarray(value), batch.metrics[key][i], equal_nan=True), key


def test_a_sweep_row_with_a_task_path_is_its_track_run_to_the_last_bit(ur5):
    pytest.importorskip("pandas")
    p0 = A.frame_position(ur5)
    ref = A.task_reference(ur5, A.TaskPath.line(p0, p0 + [0.0, 0.05, 0.0], 0.1))
    uncertainty = A.Uncertainty(inertia_scale=(1.0, 1.3), payload=(0.0, 1.0))
    study = A.sweep(ur5, ref, 0.3, runs=2, seed=1, uncertainty=uncertainty, workers=2,
                    progress=False, t_settle=0.1)  # fmt: skip  # two processes: it pickles
    for _, row in study.table.iterrows():
        draw = A.Uncertainty(inertia_scale=row["inertia_scale"], payload=row["payload"])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", A.TorqueLimitWarning)
            one = A.track(ur5, ref, 0.3, uncertainty=draw, t_settle=0.1)
        for key in ("rmse", "max_abs_error", "max_abs_tau"):  # the worst joint's, in the table
            assert row[key] == np.max(one.run_metrics[key]), key


# --- refusals -----------------------------------------------------------------------------
def test_a_pose_out_of_reach_is_refused_naming_the_distance(ur5):
    # UR5 reaches about 0.95 m from its shoulder: a line 2 m out stays over 1 m beyond.
    start = A.frame_position(ur5) + [2.0, 0.0, 0.0]
    words = r"out of reach from t = 0 s .* up to 1\.\d+ m"
    with pytest.raises(A.PathInfeasibleError, match=words) as e:
        A.task_reference(ur5, A.TaskPath.line(start, start + [0.0, 0.1, 0.0], 0.1))
    assert e.value.cause == "reach" and e.value.time == 0.0


def test_a_singularity_is_refused_naming_its_time(two_link):
    q0 = np.array([0.0, 1.0])  # the planar arm stretched out (q2 = 0) is singular
    p0 = A.frame_position(two_link, q0)
    end = 1.5 * p0 / np.linalg.norm(p0)  # its full reach: 1.5 m from the shoulder
    with pytest.raises(A.PathInfeasibleError, match=r"near a singularity at t = \d") as e:
        A.task_reference(two_link, A.TaskPath.line(p0, end, 0.2), q_start=q0, orientation=False)
    assert e.value.cause == "singularity"


def test_a_joint_limit_is_refused_naming_the_joint_and_time(two_link):
    # The planar arm's positions have one solution per elbow branch: along this chord the
    # shoulder turns from 3.0 to about 3.3 rad, past its limit of π.
    q0 = np.array([3.0, 0.5])
    p0 = A.frame_position(two_link, q0)
    end = A.frame_position(two_link, np.array([3.3, 0.5]))
    words = r"joint 'joint1' to 3\.14\d* at t = .* limits"
    with pytest.raises(A.PathInfeasibleError, match=words) as e:
        A.task_reference(two_link, A.TaskPath.line(p0, end, 0.05), q_start=q0, orientation=False)
    assert e.value.cause == "position_limit" and e.value.joint == "joint1"


def test_a_velocity_limit_is_refused_with_the_speed_that_fits(ur5):
    path = _circle(ur5, speed=2.0, acceleration=20.0)
    words = r"over its velocity limit .* fits at a speed of"
    with pytest.raises(A.PathInfeasibleError, match=words) as e:
        A.task_reference(ur5, path)
    assert e.value.cause == "velocity_limit" and e.value.joint is not None
    fits = float(str(e.value).split("fits at a speed of ")[1].split(" m/s")[0])
    assert 0.1 < fits < 2.0
    ref = A.task_reference(ur5, path.scaled_speed(fits))  # the speed said is one that fits
    assert np.all(np.abs(ref.samples(ref.knots)[1]) <= ur5.velocity_limit)


def test_the_speed_that_fits_scales_the_joint_speeds_to_their_limit(ur5):
    path = _circle(ur5, acceleration=50.0)  # short ramps: the cruise speed is reached
    slow = A.task_reference(ur5, path)
    dq = slow.samples(slow.knots)[1]
    has = np.ones(ur5.n, dtype=bool)
    v = fitting_speed(path, slow.knots, dq, ur5.velocity_limit, has)
    ref = A.task_reference(ur5, path.scaled_speed(v * (1 - 1e-3)))
    peak = np.max(np.abs(ref.samples(ref.knots)[1]) / ur5.velocity_limit)
    assert 0.95 < peak <= 1.0  # the limit is nearly reached, not exceeded


def test_an_acceleration_limit_is_checked_when_given(ur5):
    with pytest.raises(A.PathInfeasibleError, match="over its acceleration limit") as e:
        A.task_reference(ur5, _circle(ur5), acceleration_limit=0.1)
    assert e.value.cause == "acceleration_limit"


def test_a_jerk_limit_is_checked_on_each_piece_when_given(ur5, ur5_circle):
    peak = float(np.abs(ur5_circle.jerk(_midpoints(ur5_circle))).max())
    with pytest.raises(A.PathInfeasibleError, match=r"jerk of .* over its limit") as e:
        A.task_reference(ur5, ur5_circle.path, jerk_limit=0.5 * peak)
    assert e.value.cause == "jerk_limit"
    A.task_reference(ur5, ur5_circle.path, jerk_limit=1.01 * peak)  # just above: accepted


def test_the_jerk_is_the_derivative_of_the_acceleration(ur5_circle):
    t = _midpoints(ur5_circle)
    ddq_p, ddq_m = ur5_circle.samples(t + 1e-4)[2], ur5_circle.samples(t - 1e-4)[2]
    # q̈ of a cubic piece is linear: its central difference is exact up to rounding
    np.testing.assert_allclose((ddq_p - ddq_m) / 2e-4, ur5_circle.jerk(t), rtol=0, atol=1e-8)


def test_the_reach_tolerance_is_far_above_a_converged_solve(ur5_circle, ur5):
    position, _ = frame_errors(ur5, ur5_circle.knots, ur5_circle.q_knots, ur5_circle)
    assert position.max() < 1e-3 * REACH_TOLERANCE


@pytest.mark.parametrize(
    "build, words",
    [
        (lambda: A.TaskPath.line([0, 0, 0], [0, 0, 0], 0.1), "same position"),
        (lambda: A.TaskPath.circle([0, 0, 0], -0.1, 0.1), "radius must be"),
        (lambda: A.TaskPath.line([0, 0, 0], [1, 0, 0], 0.0), "speed must be"),
        (lambda: A.TaskPath.samples([0, 1, 1, 2], np.zeros((4, 3))), "strictly increasing"),
        (lambda: A.TaskPath.waypoints([[0, 0, 0], [1, 0, 0]]), "exactly one of speed"),
        (lambda: A.TaskPath.waypoints([[0, 0, 0], [1, 0, 0]], times=[0, 0]), "increase strictly"),
        (lambda: A.TaskPath.waypoints([[0, 0, 0], [1, 0, 0]], speed=0.1,
                                      orientations=[[0, 0, 0, 2], [0, 0, 0, 1]]), "row 0"),
    ],
)  # fmt: skip
def test_a_bad_path_is_refused_by_name(build, words):
    with pytest.raises(A.InvalidInputError, match=words):
        build()


def test_an_unknown_frame_is_refused_with_close_matches(ur5):
    path = A.TaskPath.line([0.4, 0.1, 0.4], [0.4, 0.2, 0.4], 0.1, frame="tool1")
    with pytest.raises(A.InvalidInputError, match="close matches"):
        A.task_reference(ur5, path)
