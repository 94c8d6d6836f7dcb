"""Any URDF (issue 11), the review's fixes: a joint named like a link, cycles, a zero
``(cos, sin)`` pair or quaternion in ``locked_configuration``, the visuals of a chain that locks
nothing, MuJoCo's 0..0 limits, ``set_gravity`` on a chain, a floating joint on the chain's
path, the CLI's mimic note, the exports and the catalog's order, the viewer without ``robot=``.

The URDFs are ours, in ``tests/data/``.
"""

import types
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import afbdsc_nlink as A
from afbdsc_nlink import errors
from afbdsc_nlink.cli.main import main
from afbdsc_nlink.model.catalog import RobotInfo
from afbdsc_nlink.model.tree import UrdfTree

DATA = Path(__file__).parent / "data"
SHARED = DATA / "shared_name.urdf"
CYCLE = DATA / "detached_cycle.urdf"
TILTED = DATA / "tilted_mount.urdf"
FLOATING = DATA / "floating_torso.urdf"
MIMIC = DATA / "mimic_gripper.urdf"
ARM_CHAIN = ("torso", "hand")


# --- a joint and a link of the same name ------------------------------------------------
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


# --- cycles ---------------------------------------------------------------------------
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


# --- locked_configuration (nq,) ---------------------------------------------------------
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


# --- visuals of a chain that locks nothing ----------------------------------------------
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


# --- MuJoCo: limits 0..0 ----------------------------------------------------------------
def test_mujoco_compiles_limits_0_0_without_its_warning(capfd):
    pytest.importorskip("mujoco")
    from afbdsc_nlink.sim.mujoco_plant import MujocoPlant, mujoco_urdf

    robot = A.load_robot("double_pendulum")
    capfd.readouterr()
    MujocoPlant(robot)
    out, err = capfd.readouterr()
    assert "equal lower and upper" not in out + err
    assert 'lower="0' not in mujoco_urdf(robot)


# --- gravity of a chain -----------------------------------------------------------------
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


# --- a floating joint on the chain's path -----------------------------------------------
def test_a_chain_through_the_floating_joint_names_it_and_a_root_below():
    with pytest.raises(
        A.RobotLoadError,
        match=r"path of chain=\('world', 'hand'\) contains floating joint 'root'.*"
        r"chain=\('pelvis', 'hand'\)",
    ):
        A.load_robot(FLOATING, chain=("world", "hand"))


# --- the CLI ------------------------------------------------------------------------------
def test_track_reports_a_mimic_joint_once_as_a_note(tmp_path, capsys):
    # pytest's filterwarnings=error: a MimicJointWarning escaping the CLI would fail the run.
    code = main(["track", "--robot", str(MIMIC), "--controller", "pd_gravity",
                 "--duration", "1.05", "--out", str(tmp_path / "out")])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 0
    assert err.count("mimic joint") == 1 and "MimicJointWarning" not in err
    assert "note: robot mimic_gripper: mimic joints ['finger_right'] are locked" in err


def test_the_payload_option_says_it_goes_to_the_flange(capsys):
    with pytest.raises(SystemExit):
        main(["track", "--help"])
    assert "point mass [kg] at the flange" in " ".join(capsys.readouterr().out.split())


# --- exports and the catalog --------------------------------------------------------------
def test_mimic_warning_and_robot_info_are_exported():
    assert A.MimicJointWarning is errors.MimicJointWarning
    assert A.RobotInfo is RobotInfo
    assert {"MimicJointWarning", "RobotInfo"} <= set(A.__all__)


def test_list_robots_is_in_order_of_n_and_lists_the_so_arms():
    ns = [info.n for info in A.list_robots()]
    assert ns == sorted(ns)
    names = {info.name: info for info in A.list_robots()}
    assert names["so100"].chain == ("base", "gripper")
    assert names["so101"].chain == ("base_link", "gripper_link")
    assert names["baxter"].locked_joints == ()  # the chain locks its grippers already


def test_pr2_with_mujoco_is_refused_for_an_off_chain_links_inertia(tmp_path, monkeypatch):
    pytest.importorskip("mujoco")
    from afbdsc_nlink.sim.mujoco_plant import MujocoPlant

    monkeypatch.chdir(tmp_path)  # MuJoCo writes MUJOCO_LOG.TXT where it runs

    robot = next(i for i in A.list_robots() if i.name == "pr2").load()
    with pytest.raises(A.RobotLoadError, match=r"(?s)A \+ B >= C.*sensor_mount_link"):
        MujocoPlant(robot)


# --- the viewer without robot= ----------------------------------------------------------
def test_animate_without_robot_on_a_run_of_another_n_asks_for_robot(tmp_path):
    pytest.importorskip("meshcat")
    t = np.linspace(0.0, 0.1, 11)
    q = np.zeros((t.size, 5))
    result = types.SimpleNamespace(t=t, q=q, q_d=q, info={"robot": "ur5"})
    with pytest.raises(
        A.InvalidInputError, match=r"result.q has 5 joints but load_robot\('ur5'\).*has 6.*robot="
    ):
        A.animate(result, html=tmp_path / "x.html")
    result.info = {"robot": "talos"}  # floating-base by name: refused, pass robot=
    with pytest.raises(A.InvalidInputError, match=r"could not load robot 'talos'.*pass robot="):
        A.animate(result, html=tmp_path / "x.html")
