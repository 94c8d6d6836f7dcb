"""A run records how its robot was loaded, so that the robot is loaded again without robot=."""

import json
import warnings
from pathlib import Path

import numpy as np
import pytest

import afbdsc_nlink as A
from plants import EulerPlant

DATA = Path(__file__).parent / "data"
TILTED = DATA / "tilted_mount.urdf"
TALOS_ARM = ("torso_2_link", "arm_left_7_link")


@pytest.fixture(scope="module")
def talos_arm():
    return A.load_robot("talos", chain=TALOS_ARM)


@pytest.fixture(scope="module")
def talos_run(talos_arm):
    return A.track(talos_arm, A.default_reference(talos_arm), 0.05, controller="pd_gravity",
                   torque_limit="urdf")  # fmt: skip


def test_a_chain_robot_records_its_name_and_chain(talos_run):
    source = talos_run.info["robot_source"]
    assert source["kind"] == "name" and source["source"] == "talos"
    assert source["chain"] == list(TALOS_ARM) and source["locked_joints"] is None
    assert json.loads(json.dumps(talos_run.info)) == talos_run.info  # plain data


def test_a_loaded_result_rebuilds_the_chain_robot_and_reruns_to_the_same_bits(
    talos_arm, talos_run, tmp_path
):
    back = A.TrackingResult.load(talos_run.save(tmp_path / "talos.npz"))
    robot = back.load_robot()
    assert robot.name == "talos" and robot.n == 7 and robot.joint_names == talos_arm.joint_names
    q = np.linspace(-0.5, 0.5, 7)
    np.testing.assert_array_equal(robot.mass_matrix(q), talos_arm.mass_matrix(q))
    again = A.track(robot, A.default_reference(robot), 0.05, controller="pd_gravity",
                    torque_limit="urdf")  # fmt: skip
    assert np.array_equal(again.q, talos_run.q) and np.array_equal(again.tau, talos_run.tau)


def test_a_urdf_path_records_its_folders_locks_gravity_and_flange(tmp_path):
    robot = A.load_robot(
        TILTED, chain=("base", "l2"), package_dirs=[str(DATA)], gravity=[0.0, -1.0, -9.0],
        flange="l2",
    )  # fmt: skip
    res = A.track(robot, A.default_reference(robot), 0.02, controller="pd_gravity")
    source = res.info["robot_source"]
    assert source["kind"] == "urdf" and source["source"] == str(TILTED.resolve())
    assert source["package_dirs"] == [str(DATA)] and source["gravity"] == [0.0, -1.0, -9.0]
    again = res.load_robot()
    assert again.chain == ("base", "l2") and again.flange == "l2"
    np.testing.assert_array_equal(again.gravity, robot.gravity)


def test_locked_joints_and_their_configuration_are_loaded_again(ur5):
    robot = A.load_robot("ur5", locked_joints=["wrist_3_joint"], locked_configuration=[0.1] * 6)
    res = A.track(robot, A.default_reference(robot), 0.02, controller="pd_gravity")
    assert res.info["robot_source"]["locked_joints"] == ["wrist_3_joint"]
    again = res.load_robot()
    assert again.n == 5 and again.locked_positions == robot.locked_positions


def test_gravity_set_after_loading_is_what_loads_again(two_link):
    robot = A.load_robot("two_link")
    robot.set_gravity(3.0)
    res = A.track(robot, A.default_reference(robot), 0.02, controller="pd_gravity")
    np.testing.assert_array_equal(res.load_robot().gravity, [0.0, 0.0, -3.0])


def test_a_generated_chain_is_recorded_by_its_parameters():
    robot = A.load_chain(3, mass=6.0)
    res = A.track(robot, A.default_reference(robot), 0.02, controller="pd_gravity")
    assert res.info["robot_source"]["kind"] == "nlink_chain"
    assert res.info["robot_source"]["parameters"] == {"n": 3, "mass": 6.0}
    again = res.load_robot()
    assert again.name == "chain3"
    np.testing.assert_array_equal(again.mass_matrix(np.ones(3)), robot.mass_matrix(np.ones(3)))


def test_a_robot_built_by_hand_records_no_source_and_says_so(two_link):
    robot = A.Robot("hand_made", two_link.model)
    res = A.track(robot, A.default_reference(robot), 0.02, controller="pd_gravity")
    assert res.info["robot_source"] is None
    with pytest.raises(A.InvalidInputError, match=r"no robot source for robot 'hand_made'"):
        res.load_robot()


def test_info_holds_descriptions_never_addresses(two_link):
    def q_d(t):
        return np.array([0.1 * np.sin(t), 0.0])

    res = A.track(two_link, q_d, 0.02, plant=EulerPlant(two_link), controller="computed_torque")
    text = json.dumps(res.info)
    assert " at 0x" not in text and "object at" not in text
    assert res.info["reference"]["kind"] == "callable"
    assert res.info["reference"]["q_d"].endswith("q_d") and res.info["plant"]["type"].endswith(
        "EulerPlant"
    )
    disturbed = A.track(
        two_link, A.default_reference(two_link), 0.02, disturbance=lambda t: np.zeros(2)
    )
    assert " at 0x" not in json.dumps(disturbed.info)


def test_a_sine_reference_is_described_by_all_its_parameters(two_link):
    res = A.track(two_link, A.SineReference([0.3, 0.5], 2.0, phase=0.1, offset=0.2), 0.02)
    assert res.info["reference"] == {
        "kind": "sine", "n": 2, "amplitude": [0.3, 0.5], "frequency": [2.0, 2.0],
        "phase": [0.1, 0.1], "offset": [0.2, 0.2],
    }  # fmt: skip


def test_animate_rebuilds_a_chain_robot_without_robot(talos_run, tmp_path):
    pytest.importorskip("meshcat")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        path = talos_run.animate(html=tmp_path / "talos.html")
    assert path.stat().st_size > 0 and "afbdsc-nlink: talos" in path.read_text(encoding="utf-8")
