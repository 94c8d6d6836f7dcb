"""Robots we cannot control are refused with a message that names the file and the reason."""

import pytest

import afbdsc_nlink as A

ARM = """<?xml version="1.0"?>
<robot name="bad">
  <link name="base"/>
  <link name="l1"><inertial><mass value="1"/>
    <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="j1" type="{jtype}">
    <parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>{extra}
  </joint>
</robot>
"""


def write(tmp_path, jtype="revolute", extra=""):
    path = tmp_path / f"{jtype}.urdf"
    path.write_text(ARM.format(jtype=jtype, extra=extra))
    return path


def test_unknown_name_suggests_close_matches():
    with pytest.raises(A.RobotLoadError, match=r"Unknown robot 'ur6'.*did you mean.*'ur5'"):
        A.load_robot("ur6")


def test_unknown_name_is_also_value_error():
    with pytest.raises(ValueError):
        A.load_robot("pandaa")


def test_missing_file_names_the_path(tmp_path):
    missing = tmp_path / "nope.urdf"
    with pytest.raises(A.RobotLoadError, match="nope.urdf does not exist"):
        A.load_robot(missing)


def test_malformed_urdf_names_the_file(tmp_path):
    path = tmp_path / "broken.urdf"
    path.write_text("<robot name='x'><link name='a'></robot>")
    with pytest.raises(A.RobotLoadError, match=r"broken.urdf is not well-formed XML"):
        A.load_robot(path)


def test_floating_joint_refused(tmp_path):
    with pytest.raises(A.RobotLoadError, match=r"joint 'j1' is floating.*fixed-base"):
        A.load_robot(write(tmp_path, "floating"))


def test_floating_base_example_robot_refused_with_chain_and_candidates():
    with pytest.raises(
        A.RobotLoadError, match=r"floating-base.*chain=\(root_link, tip_link\).*candidate root"
    ):
        A.load_robot("solo12")


def test_floating_base_refusal_suggests_our_chain():
    with pytest.raises(A.RobotLoadError, match=r"e\.g\. load_robot\('talos', chain=\("):
        A.load_robot("talos")


def test_an_arm_of_one_mimic_joint_has_nothing_left(tmp_path):
    # Its only joint is a mimic one: locked (tests/test_any_urdf.py: the warning).
    path = write(tmp_path, extra='<mimic joint="j0" multiplier="1"/>')
    with pytest.raises(A.RobotLoadError, match="no joint left to control"):
        A.load_robot(path)


def test_continuous_joint_loads(tmp_path):
    robot = A.load_robot(write(tmp_path, "continuous"))
    assert (robot.n, robot.nq, robot.continuous_joints) == (1, 2, ["j1"])


def test_unknown_locked_joint_lists_joints():
    with pytest.raises(A.InvalidInputError, match=r"Cannot lock joints \['wrist_9'\]"):
        A.load_robot("ur5", locked_joints=["wrist_9"])


def test_unknown_frame_names_close_matches(two_link):
    with pytest.raises(A.InvalidInputError, match=r"no frame 'toool'.*'tool'"):
        two_link.frame_id("toool")


def test_bad_gravity_refused():
    with pytest.raises(A.InvalidInputError, match="gravity must be"):
        A.load_robot("two_link", gravity=[0, 1])
