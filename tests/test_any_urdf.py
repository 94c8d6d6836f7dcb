"""Any URDF loads and runs: continuous joints, arms cut out with chain, mimic joints, locking.

Also massless links, loading by name without example-robot-data's RobotWrapper, the flange, a
joint named like a link, cycles of links, a zero ``(cos, sin)`` pair or quaternion in
``locked_configuration``, the visuals of a chain that locks nothing, ``set_gravity`` on a
chain, a floating joint on the chain's path, the command line's mimic note, the exports.

The URDFs are ours, in ``tests/data/``.
"""

import pickle
import shutil
import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import afbdsc_nlink as A
from afbdsc_nlink import errors
from afbdsc_nlink.cli.main import main
from afbdsc_nlink.errors import MimicJointWarning
from afbdsc_nlink.model.catalog import RobotInfo
from afbdsc_nlink.model.tree import UrdfTree

DATA = Path(__file__).parent / "data"
CONTINUOUS = DATA / "continuous_arm.urdf"
FLOATING = DATA / "floating_torso.urdf"
MIMIC = DATA / "mimic_gripper.urdf"
MASSLESS = DATA / "massless_finger.urdf"
SHARED = DATA / "shared_name.urdf"
CYCLE = DATA / "detached_cycle.urdf"
TILTED = DATA / "tilted_mount.urdf"
ARM_CHAIN = ("torso", "hand")

#: Two Pinocchio evaluations of the same arm in two parameterisations: a few ulps of O(10).
TOL = 1e-11


@pytest.fixture(scope="module")
def continuous():
    return A.load_robot(CONTINUOUS)


@pytest.fixture(scope="module")
def revolute(tmp_path_factory):
    """The same arm with its continuous joints revolute (0..0 limits: no position limit)."""
    path = tmp_path_factory.mktemp("rev") / "revolute_arm.urdf"
    path.write_text(CONTINUOUS.read_text().replace('type="continuous"', 'type="revolute"'))
    return A.load_robot(path)


# --- continuous joints ------------------------------------------------------------------
def test_continuous_joints_are_one_angle_each(continuous):
    assert (continuous.n, continuous.nq) == (3, 5)
    assert continuous.continuous_joints == ["yaw", "roll"]
    np.testing.assert_array_equal(continuous.lower, [-np.inf, -2.5, -np.inf])
    np.testing.assert_array_equal(continuous.upper, [np.inf, 2.5, np.inf])


def test_continuous_dynamics_equal_the_revolute_arm_at_the_same_angles(continuous, revolute, rng):
    assert revolute.nq == revolute.n == 3
    for _ in range(20):
        q = rng.uniform(-7.0, 7.0, 3)  # beyond ±π: an unwrapped angle
        q[1] = rng.uniform(-2.5, 2.5)
        dq, tau = rng.uniform(-3, 3, 3), rng.uniform(-20, 20, 3)
        for method, args in (
            ("mass_matrix", (q,)),
            ("nonlinear_effects", (q, dq)),
            ("gravity_torque", (q,)),
            ("inverse_dynamics", (q, dq, tau)),
            ("forward_dynamics", (q, dq, tau)),
        ):
            got = getattr(continuous, method)(*args)
            want = getattr(revolute, method)(*args)
            np.testing.assert_allclose(got, want, rtol=0, atol=TOL, err_msg=method)


def test_configuration_maps_angles_to_cos_sin_for_any_batch(continuous, revolute, rng):
    q = rng.uniform(-4, 4, (2, 5, 3))
    c = continuous.configuration(q)
    assert c.shape == (2, 5, 5)
    np.testing.assert_allclose(c[..., 0], np.cos(q[..., 0]))
    np.testing.assert_allclose(c[..., 1], np.sin(q[..., 0]))
    np.testing.assert_allclose(c[..., 2], q[..., 1])
    np.testing.assert_allclose(c[..., 3:], np.stack([np.cos(q[..., 2]), np.sin(q[..., 2])], -1))
    assert np.array_equal(c[1, 2], continuous.configuration(q[1, 2]))
    # The inverse wraps to (-π, π]; pin.integrate from neutral agrees with the map.
    np.testing.assert_allclose(np.cos(continuous.angles(c) - q), 1.0, atol=1e-12)
    v = q[0, 0]
    np.testing.assert_allclose(
        pin.integrate(continuous.model, pin.neutral(continuous.model), v),
        continuous.configuration(v),
        atol=1e-12,
    )
    # nq == n: a copy of q, not q itself.
    same = revolute.configuration(q)
    assert np.array_equal(same, q) and same is not q
    with pytest.raises(A.InvalidInputError, match=r"shape \(\.\.\., 3\)"):
        continuous.configuration(np.zeros(5))


def test_continuous_robot_refuses_a_wrong_shape_naming_it(continuous):
    with pytest.raises(A.InvalidInputError, match=r"mass_matrix: q must .*shape \(3,\)"):
        continuous.mass_matrix(np.zeros(5))


def test_continuous_robot_pickles_and_perturbs(continuous, rng):
    copy = pickle.loads(pickle.dumps(continuous))
    q = rng.uniform(-4, 4, 3)
    np.testing.assert_array_equal(copy.mass_matrix(q), continuous.mass_matrix(q))
    heavy = continuous.perturbed(1.3)
    np.testing.assert_allclose(heavy.mass_matrix(q), 1.3 * continuous.mass_matrix(q), atol=1e-12)


def test_a_run_across_pi_tracks_without_a_jump(continuous):
    # The two continuous joints swing about π: q_d crosses ±π twice a period.
    ref = A.SineReference([0.5, 0.3, 0.5], 2.0, [0.0, 0.5, 1.0], [np.pi, 0.2, -np.pi])
    res = A.track(continuous, ref, 3.0, model_error=0.3, disturbance=0.5)
    q = np.asarray(res.q)
    assert q[:, 0].max() > np.pi > q[:, 0].min() and q[:, 2].max() > -np.pi > q[:, 2].min()
    assert np.max(np.abs(np.diff(q, axis=0))) < 0.01  # rad per 1 ms sample: no 2π jump
    assert max(res.metrics["max_abs_error"]) < 1e-2


def test_the_plant_integrates_angles_unwrapped(continuous):
    # Free fall from a pose past π: the angle keeps growing beyond π instead of wrapping.
    plant = A.UncertainPlant(continuous)
    plant.reset(np.array([3.1, 0.5, 0.0]), np.array([2.0, 0.0, 0.0]))
    for k in range(200):
        plant.step(k * 1e-3, np.zeros(3), 1e-3)
    assert plant.state[0] > np.pi


# --- an arm cut out of a floating-base robot --------------------------------------------
LOCKED_AT = {"hip": 0.4, "waist": 0.3, "neck": 2.0, "finger": 0.02}


def full_configuration(full, chain_q=None, names=()):
    """The full model's configuration: the locked joints at LOCKED_AT, the chain at chain_q."""
    q = pin.neutral(full)
    values = dict(LOCKED_AT)
    if chain_q is not None:
        values.update(zip(names, chain_q, strict=True))
    for name, value in values.items():
        j = full.joints[full.getJointId(name)]
        if j.nq == 2:
            q[j.idx_q : j.idx_q + 2] = np.cos(value), np.sin(value)
        else:
            q[j.idx_q] = value
    q[3:7] = pin.Quaternion(pin.rpy.rpyToMatrix(0.2, -0.1, 0.3)).coeffs()  # a tilted base
    return q


@pytest.fixture(scope="module")
def cut():
    full = pin.buildModelFromUrdf(str(FLOATING))
    q_lock = full_configuration(full)
    robot = A.load_robot(FLOATING, chain=ARM_CHAIN, locked_configuration=q_lock)
    return robot, full


def test_floating_base_without_chain_is_refused_with_candidates():
    with pytest.raises(
        A.RobotLoadError, match=r"joint 'root' is floating.*chain=.*candidate root links.*'torso'"
    ):
        A.load_robot(FLOATING)


def test_chain_keeps_the_path_and_locks_the_rest(cut):
    robot, _ = cut
    assert robot.joint_names == ["shoulder", "upper_arm_roll", "elbow"]
    assert robot.continuous_joints == ["upper_arm_roll"]
    assert set(robot.locked_joints) == {"root", "hip", "waist", "neck", "finger"}
    assert robot.chain == ARM_CHAIN and robot.flange == "hand"
    assert robot.end_effector_frame() == "hand"


def test_chain_dynamics_equal_the_full_models_restricted_to_the_chain(cut, rng):
    robot, full = cut
    data = full.createData()
    idx = [full.joints[full.getJointId(j)].idx_v for j in robot.joint_names]
    for _ in range(10):
        q = rng.uniform(-1.5, 1.5, 3)
        q[2] = rng.uniform(-2.5, 0.1)
        dq = rng.uniform(-2, 2, 3)
        qf = full_configuration(full, q, robot.joint_names)
        vf = np.zeros(full.nv)
        vf[idx] = dq
        M = pin.crba(full, data, qf)
        M = np.triu(M) + np.triu(M, 1).T
        h = pin.rnea(full, data, qf, vf, np.zeros(full.nv))
        np.testing.assert_allclose(robot.mass_matrix(q), M[np.ix_(idx, idx)], atol=TOL)
        np.testing.assert_allclose(robot.nonlinear_effects(q, dq), h[idx], atol=TOL)


def test_chain_gravity_is_the_worlds_in_the_root_link_frame(cut):
    robot, full = cut
    data = full.createData()
    pin.framesForwardKinematics(full, data, full_configuration(full))
    rotation = data.oMf[full.getFrameId("torso", pin.FrameType.BODY)].rotation
    np.testing.assert_allclose(robot.gravity, rotation.T @ [0, 0, -9.81], atol=1e-12)
    assert abs(robot.gravity[2]) < 9.7  # the base is tilted: not the world's -z


def test_chain_payload_goes_to_the_flange_and_perturbed_keeps_the_chain(cut):
    robot, _ = cut
    q = np.array([0.3, 0.2, -0.5])
    loaded = robot.perturbed(1.0, A.Payload(1.0))
    at_hand = robot.perturbed(1.0, A.Payload(1.0, frame="hand"))
    np.testing.assert_allclose(loaded.gravity_torque(q), at_hand.gravity_torque(q), atol=1e-12)
    assert not np.allclose(loaded.gravity_torque(q), robot.gravity_torque(q))
    assert loaded.chain == robot.chain and loaded.flange == "hand"
    copy = pickle.loads(pickle.dumps(robot))
    np.testing.assert_array_equal(copy.nonlinear_effects(q, q), robot.nonlinear_effects(q, q))


def test_chain_tracks(cut):
    robot, _ = cut
    res = A.track(robot, A.default_reference(robot), 3.0, model_error=0.3, disturbance=0.5)
    assert max(res.metrics["max_abs_error"]) < 2e-2


def test_chain_with_root_below_tip_is_refused_naming_both():
    with pytest.raises(A.InvalidInputError, match=r"'hand' is not an ancestor of 'torso'"):
        A.load_robot(FLOATING, chain=("hand", "torso"))
    with pytest.raises(A.InvalidInputError, match=r"tip_link 'hadn'.*close matches.*'hand'"):
        A.load_robot(FLOATING, chain=("torso", "hadn"))


def test_floating_base_by_name_loads_with_chain():
    robot = A.load_robot("talos", chain=("torso_2_link", "arm_left_7_link"))
    assert robot.n == 7 and robot.joint_names[0] == "arm_left_1_joint"


def test_flange_can_be_named():
    robot = A.load_robot("two_link", flange="tool")
    assert robot.flange == "tool" == robot.end_effector_frame()
    q = np.zeros(2)
    np.testing.assert_allclose(
        robot.perturbed(payload=A.Payload(1.0)).gravity_torque(q),
        robot.perturbed(payload=A.Payload(1.0, frame="tool")).gravity_torque(q),
    )
    with pytest.raises(A.InvalidInputError, match=r"no frame 'toool'"):
        A.load_robot("two_link", flange="toool")


# --- mimic joints and massless links ----------------------------------------------------
def test_mimic_joints_are_locked_with_one_warning_naming_them():
    with pytest.warns(MimicJointWarning) as record:
        robot = A.load_robot(MIMIC)
    assert len(record) == 1
    assert "['finger_right']" in str(record[0].message) and "pad_joint" not in str(
        record[0].message
    )
    assert robot.joint_names == ["j1", "j2", "finger_left"]
    assert any("mimic" in note for note in robot.notes)


def test_listing_the_mimic_joint_silences_the_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        robot = A.load_robot(MIMIC, locked_joints=["finger_right"])
    assert robot.n == 3


def test_massless_link_behind_a_moving_joint_is_named_at_load():
    with pytest.raises(
        A.RobotLoadError,
        match=r"joint 'finger_joint' moves no mass \(the link 'finger_link' it carries is "
        r"massless.*locked_joints=\['finger_joint'\].*chain=\('base_link', 'l2'\)",
    ):
        A.load_robot(MASSLESS)
    assert A.load_robot(MASSLESS, locked_joints=["finger_joint"]).n == 2
    assert A.load_robot(MASSLESS, chain=("base_link", "l2")).n == 2


# --- sources -----------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["ARM.URDF", "arm_without_extension"])
def test_a_urdf_path_with_any_extension_loads(tmp_path, monkeypatch, name):
    shutil.copy(A.builtin_urdf_path("two_link"), tmp_path / name)
    assert A.load_robot(tmp_path / name).n == 2
    monkeypatch.chdir(tmp_path)
    assert A.load_robot(name).n == 2  # a bare file name too


def test_sdf_robot_is_a_load_error_not_an_import_error():
    with pytest.raises(A.RobotLoadError, match=r"'cassie' is described in SDF"):
        A.load_robot("cassie")


def test_loading_by_name_builds_no_robot_wrapper(monkeypatch):
    from pinocchio.robot_wrapper import RobotWrapper

    def refuse(*args, **kwargs):
        raise AssertionError("RobotWrapper built")

    monkeypatch.setattr(RobotWrapper, "BuildFromURDF", refuse)
    assert A.load_robot("z1").n == 7
    with pytest.raises(A.RobotLoadError, match="floating-base"):
        A.load_robot("b1_z1")


def test_limits_0_0_are_no_limits_with_one_note():
    robot = A.load_robot("double_pendulum")
    np.testing.assert_array_equal(robot.lower, [-np.inf, -np.inf])
    assert len(robot.notes) == 1 and "no position limit" in robot.notes[0]
    ref = A.default_reference(robot)
    np.testing.assert_allclose(ref(0.0).q, 0.3 * np.sin(np.arange(2) * np.pi / 4))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        A.track(robot, ref, 0.05, settings=A.AfbdscSettings(universe="limits"))


def test_mujoco_plant_takes_continuous_joints_and_chains(cut, continuous):
    pytest.importorskip("mujoco")
    from afbdsc_nlink.sim.mujoco_plant import MujocoPlant

    MujocoPlant(continuous, 0.3)  # checks M and h against Pinocchio at construction
    MujocoPlant(A.load_robot(FLOATING, chain=ARM_CHAIN), 0.3)
    with pytest.raises(A.RobotLoadError, match=r"'root'.*neutral pose"):
        MujocoPlant(cut[0])


# --- a joint and a link of the same name --------------------------------------------------
def test_locking_a_joint_named_like_a_link_equals_the_renamed_joint(tmp_path):
    renamed = tmp_path / "renamed.urdf"
    renamed.write_text(SHARED.read_text().replace('joint name="tool"', 'joint name="tool_j"'))
    robot = A.load_robot(SHARED, locked_joints=["tool"], locked_configuration=[0.0, 0.7])
    want = A.load_robot(renamed, locked_joints=["tool_j"], locked_configuration=[0.0, 0.7])
    assert robot.joint_names == ["j1"] and robot.locked_positions == {"tool": 0.7}
    q = np.array([0.4])
    np.testing.assert_array_equal(robot.mass_matrix(q), want.mass_matrix(q))
    np.testing.assert_array_equal(robot.gravity_torque(q), want.gravity_torque(q))
    tool = robot.model.frames[robot.frame_id("tool")]  # the link, not the locked joint
    assert tool.type == pin.FrameType.BODY and {f.name for f in robot.model.frames} >= {
        "tool",
        "jaw",
    }


def test_so100_cut_at_its_gripper_link_locks_the_gripper_joint_of_the_same_name():
    robot = A.load_robot("so100", chain=("base", "gripper"))
    assert robot.n == 5 and robot.locked_joints == ("gripper",)
    assert robot.flange == "gripper" and len(robot.load_visual_model().geometryObjects) > 0


# --- cycles -------------------------------------------------------------------------------
def test_a_cycle_apart_from_the_root_is_refused_with_or_without_chain():
    for chain in (None, ("a", "b"), ("base", "a")):
        with pytest.raises(A.RobotLoadError, match=r"joints \[.*\] form a cycle of links a <- b"):
            A.load_robot(CYCLE, chain=chain)


def test_the_tree_path_refuses_a_cycle_instead_of_looping():
    import xml.etree.ElementTree as ET

    tree = UrdfTree.from_root(ET.parse(CYCLE).getroot())
    with pytest.raises(A.RobotLoadError, match=r"cycle of links"):
        tree.path("base", "a", CYCLE)


def test_the_tree_candidates_refuse_a_cycle_of_fixed_joints_instead_of_looping():
    joints = {
        "ab": ("fixed", "a", "b"),
        "ba": ("fixed", "b", "a"),
        "ac": ("fixed", "a", "c"),
    }
    tree = UrdfTree(joints, ("a", "b", "c"))
    with pytest.raises(A.RobotLoadError, match=r"form a cycle of links"):
        tree.candidates()


# --- locked_configuration (nq,) -----------------------------------------------------------
def test_a_zero_quaternion_in_locked_configuration_is_refused_naming_the_joint():
    full = pin.buildModelFromUrdf(str(FLOATING))
    with pytest.raises(
        A.InvalidInputError, match=r"joint 'root' .*quaternion.*\[0\.0, 0\.0, 0\.0, 0\.0\].*norm 0"
    ):
        A.load_robot(FLOATING, chain=ARM_CHAIN, locked_configuration=np.zeros(full.nq))


def test_a_zero_cos_sin_pair_in_locked_configuration_is_refused_naming_the_joint():
    full = pin.buildModelFromUrdf(str(FLOATING))
    q = pin.neutral(full)
    neck = full.joints[full.getJointId("neck")].idx_q
    q[neck : neck + 2] = 0.0
    with pytest.raises(
        A.InvalidInputError, match=r"joint 'neck' .*\(cos θ, sin θ\) pair \[0\.0, 0"
    ):
        A.load_robot(FLOATING, chain=ARM_CHAIN, locked_configuration=q)
    q[neck : neck + 2] = np.cos(0.5), np.sin(0.5)  # a unit pair loads
    assert A.load_robot(FLOATING, chain=ARM_CHAIN, locked_configuration=q).n == 3


# --- visuals of a chain that locks nothing ------------------------------------------------
def test_visuals_of_a_chain_that_locks_nothing_are_base_inverse_times_full():
    robot = A.load_robot(TILTED, chain=("base", "l2"))
    assert robot.locked_joints == ()
    full = pin.buildModelFromUrdf(str(TILTED))
    full_geom = pin.buildGeomFromUrdf(full, str(TILTED), pin.GeometryType.VISUAL)
    geom = robot.load_visual_model()
    q = np.array([0.7, -0.4])
    full_data, full_gdata = full.createData(), pin.GeometryData(full_geom)
    pin.updateGeometryPlacements(full, full_data, full_geom, full_gdata, q)
    data, gdata = robot.model.createData(), pin.GeometryData(geom)
    pin.updateGeometryPlacements(robot.model, data, geom, gdata, q)
    pin.framesForwardKinematics(full, full_data, q)
    base = full_data.oMf[full.getFrameId("base", pin.FrameType.BODY)]
    assert len(geom.geometryObjects) == 3
    for i, obj in enumerate(geom.geometryObjects):
        want = base.inverse() * full_gdata.oMg[full_geom.getGeometryId(obj.name)]
        np.testing.assert_allclose(gdata.oMg[i].homogeneous, want.homogeneous, atol=1e-12)


# --- gravity of a chain -------------------------------------------------------------------
def test_set_gravity_on_a_chain_takes_the_urdf_world_as_load_robot_does():
    full = pin.buildModelFromUrdf(str(FLOATING))
    q = pin.neutral(full)
    q[3:7] = pin.Quaternion(pin.rpy.rpyToMatrix(0.2, -0.1, 0.3)).coeffs()  # a tilted base
    g = [1.0, 2.0, -9.0]
    loaded = A.load_robot(FLOATING, chain=ARM_CHAIN, locked_configuration=q, gravity=g)
    robot = A.load_robot(FLOATING, chain=ARM_CHAIN, locked_configuration=q)
    robot.set_gravity(g)
    np.testing.assert_allclose(robot.gravity, loaded.gravity, rtol=0, atol=1e-14)
    assert not np.allclose(robot.gravity, g)  # the root link's frame, not the world's
    qa = np.array([0.3, 0.2, -0.5])
    np.testing.assert_allclose(robot.gravity_torque(qa), loaded.gravity_torque(qa), atol=1e-13)


# --- a floating joint on the chain's path -------------------------------------------------
def test_a_chain_through_the_floating_joint_names_it_and_a_root_below():
    with pytest.raises(
        A.RobotLoadError,
        match=r"path of chain=\('world', 'hand'\) contains floating joint 'root'.*"
        r"chain=\('pelvis', 'hand'\)",
    ):
        A.load_robot(FLOATING, chain=("world", "hand"))


# --- the command line's mimic note --------------------------------------------------------
def test_track_reports_a_mimic_joint_once_as_a_note(tmp_path, capsys):
    # pytest's filterwarnings=error: a MimicJointWarning escaping the CLI would fail the run.
    code = main(["track", "--robot", str(MIMIC), "--controller", "pd_gravity",
                 "--duration", "1.05", "--out", str(tmp_path / "out")])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 0
    assert err.count("mimic joint") == 1 and "MimicJointWarning" not in err
    assert "note: robot mimic_gripper: mimic joints ['finger_right'] are locked" in err


# --- exports ------------------------------------------------------------------------------
def test_mimic_warning_and_robot_info_are_exported():
    assert A.MimicJointWarning is errors.MimicJointWarning
    assert A.RobotInfo is RobotInfo
    assert {"MimicJointWarning", "RobotInfo"} <= set(A.__all__)
