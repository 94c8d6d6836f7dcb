"""The nominal model: Pinocchio on the Table 1 URDF against the closed forms, and identities."""

import numpy as np
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.model.two_link import TABLE1, physical_h0, printed_h0, printed_m0

#: Closed form vs Pinocchio: both are a handful of float operations on O(1) numbers.
TOL_CLOSED_FORM = 1e-12
#: Algorithm identities (ABA vs CRBA/RNEA) on arms with up to 7 joints: a few ulps of |τ| ~ 100.
TOL_IDENTITY = 1e-9
SAMPLES = 50


def test_two_link_mass_matrix_equals_printed_closed_form(two_link, rng):
    for _ in range(SAMPLES):
        q = rng.uniform(-np.pi, np.pi, 2)
        np.testing.assert_allclose(
            two_link.mass_matrix(q), printed_m0(q), rtol=0, atol=TOL_CLOSED_FORM
        )


def test_two_link_h_equals_physical_closed_form(two_link, rng):
    for _ in range(SAMPLES):
        q = rng.uniform(-np.pi, np.pi, 2)
        dq = rng.uniform(-3, 3, 2)
        np.testing.assert_allclose(
            two_link.nonlinear_effects(q, dq), physical_h0(q, dq), rtol=0, atol=TOL_CLOSED_FORM
        )


def test_printed_h0_gravity_differs_from_physics(two_link):
    # At rest only gravity remains: printed puts (m1+m2) g cos q2 on joint 1, nothing on joint 2.
    q = np.array([0.3, 0.5])
    g_pin = two_link.nonlinear_effects(q, np.zeros(2))
    g_printed = printed_h0(q, np.zeros(2))
    p = TABLE1
    assert g_printed[0] == pytest.approx((p.m1 + p.m2) * p.g * np.cos(q[1]), abs=1e-12)
    assert g_printed[1] == 0.0
    assert g_pin[1] == pytest.approx(p.m2 * p.g * p.l2 * np.cos(q[0] + q[1]), abs=1e-12)
    assert abs(g_pin[0] - g_printed[0]) > 1.0  # N·m: not a rounding difference


def test_printed_h0_coriolis_differs_from_physics(two_link):
    # Horizontal arm, gravity off: the velocity terms alone. Printed q̇2(q̇1+q̇2) vs q̇2(2q̇1+q̇2).
    robot = A.load_robot("two_link", gravity=0.0)
    q = np.array([0.0, 0.7])
    dq = np.array([1.0, 0.5])
    p = TABLE1
    h_pin = robot.nonlinear_effects(q, dq)
    coeff = -p.m2 * p.l1 * p.l2 * np.sin(q[1])
    assert h_pin[0] == pytest.approx(coeff * dq[1] * (2 * dq[0] + dq[1]), abs=1e-12)
    printed_coriolis = printed_h0(q, dq)[0] - printed_h0(q, np.zeros(2))[0]
    assert printed_coriolis == pytest.approx(coeff * dq[1] * (dq[0] + dq[1]), abs=1e-12)
    assert abs(h_pin[0] - printed_coriolis) > 0.05
    np.testing.assert_allclose(h_pin[1], printed_h0(q, dq)[1], atol=TOL_CLOSED_FORM)


@pytest.mark.parametrize("name", ["two_link", "ur5", "panda"])
def test_mass_matrix_symmetric_positive_definite(name, rng):
    robot = A.load_robot(name)
    for _ in range(20):
        q = rng.uniform(np.maximum(robot.lower, -np.pi), np.minimum(robot.upper, np.pi))
        M = robot.mass_matrix(q)
        np.testing.assert_array_equal(M, M.T)
        assert np.linalg.eigvalsh(M).min() > 0


@pytest.mark.parametrize("name", ["two_link", "ur5", "panda"])
def test_forward_dynamics_inverts_inverse_dynamics(name, rng):
    robot = A.load_robot(name)
    for _ in range(20):
        q = rng.uniform(np.maximum(robot.lower, -np.pi), np.minimum(robot.upper, np.pi))
        dq = rng.uniform(-2, 2, robot.n)
        tau = rng.uniform(-20, 20, robot.n)
        ddq = robot.forward_dynamics(q, dq, tau)
        lhs = robot.mass_matrix(q) @ ddq + robot.nonlinear_effects(q, dq)
        np.testing.assert_allclose(lhs, tau, rtol=0, atol=TOL_IDENTITY)
        np.testing.assert_allclose(robot.inverse_dynamics(q, dq, ddq), tau, atol=TOL_IDENTITY)


def test_h_at_zero_velocity_is_gravity(ur5, rng):
    q = rng.uniform(-np.pi, np.pi, 6)
    np.testing.assert_allclose(
        ur5.nonlinear_effects(q, np.zeros(6)), ur5.gravity_torque(q), atol=TOL_IDENTITY
    )


def test_panda_loads_with_fingers_locked(panda):
    assert panda.n == 7
    assert panda.locked_joints == ("panda_finger_joint1", "panda_finger_joint2")
    assert all("finger" not in j for j in panda.joint_names)


def test_gravity_is_settable():
    robot = A.load_robot("two_link", gravity=0.0)
    np.testing.assert_array_equal(robot.nonlinear_effects(np.zeros(2), np.zeros(2)), [0, 0])
    robot.set_gravity([0.0, 0.0, -1.0])
    np.testing.assert_allclose(robot.gravity, [0, 0, -1.0])


def test_builtin_gravity_is_table1_value(two_link):
    np.testing.assert_allclose(two_link.gravity, [0, 0, -9.8])


def test_exposes_names_and_limits(ur5):
    assert ur5.n == 6
    assert ur5.joint_names[0] == "shoulder_pan_joint"
    assert ur5.lower.shape == ur5.upper.shape == ur5.effort_limit.shape == (6,)
    assert np.all(ur5.upper > ur5.lower)


def test_user_urdf_path_loads(tmp_path):
    urdf = A.builtin_urdf_path("two_link")
    copy = tmp_path / "my_arm.urdf"
    copy.write_text(urdf.read_text())
    robot = A.load_robot(copy)
    assert robot.name == "my_arm" and robot.n == 2


def test_perturbed_inertia_scale_scales_dynamics(ur5, rng):
    heavy = ur5.perturbed(inertia_scale=1.3)
    q = rng.uniform(-np.pi, np.pi, 6)
    dq = rng.uniform(-1, 1, 6)
    np.testing.assert_allclose(heavy.mass_matrix(q), 1.3 * ur5.mass_matrix(q), atol=1e-12)
    np.testing.assert_allclose(
        heavy.nonlinear_effects(q, dq), 1.3 * ur5.nonlinear_effects(q, dq), atol=1e-9
    )


def test_payload_adds_its_gravity_torque(two_link):
    # 1 kg at the tip of the horizontal arm adds m g (l1 + l2) on joint 1, m g l2 on joint 2.
    loaded = two_link.perturbed(payload=A.Payload(1.0, frame="tool"))
    extra = loaded.gravity_torque(np.zeros(2)) - two_link.gravity_torque(np.zeros(2))
    np.testing.assert_allclose(extra, [9.8 * 1.5, 9.8 * 0.5], atol=1e-12)
