"""A result knows its robot: load_robot() never silently returns another arm."""

import re

import numpy as np
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.model.provenance import dynamics_digest
from afbdsc_nlink.model.reload import robot_from_info


def copy_urdf(tmp_path, text=None):
    path = tmp_path / "arm.urdf"
    path.write_text(text if text is not None else A.load_robot("two_link").urdf_path.read_text())
    return path


def heavier(text, added):
    def more(match):
        return f'<mass value="{float(match.group(1)) + added}"'

    return re.sub(r'<mass value="([0-9.]+)"', more, text, count=1)


@pytest.fixture
def run_on_a_copy(tmp_path):
    path = copy_urdf(tmp_path)
    return path, A.track(str(path), None, 0.05)


def test_a_result_records_its_robots_digest(run_on_a_copy):
    path, res = run_on_a_copy
    assert res.info["robot_digest"] == dynamics_digest(A.load_robot(str(path)))


def test_an_unchanged_urdf_loads(run_on_a_copy):
    _, res = run_on_a_copy
    assert res.load_robot().n == 2


def test_a_renamed_robot_is_the_same_arm():
    robot = A.load_robot("two_link")
    digest = dynamics_digest(robot)
    robot.name = "other"
    assert dynamics_digest(robot) == digest


def test_an_edited_mass_is_refused_naming_it(run_on_a_copy):
    path, res = run_on_a_copy
    path.write_text(heavier(path.read_text(), 2.0))
    with pytest.raises(A.RobotLoadError, match=r"mass of body 1 \(joint 'joint1'\): 1 -> 3 kg"):
        res.load_robot()


def test_an_edited_mass_is_refused_after_a_save_and_load(run_on_a_copy, tmp_path):
    path, res = run_on_a_copy
    back = A.TrackingResult.load(res.save(tmp_path / "run.npz"))
    path.write_text(heavier(path.read_text(), 2.0))
    with pytest.raises(A.RobotLoadError, match="is not the run's"):
        back.load_robot()


def test_a_urdf_replaced_by_a_three_joint_arm_is_refused(run_on_a_copy):
    path, res = run_on_a_copy
    chain = A.load_chain(3)
    path.write_text(chain.urdf_path.read_text())
    with pytest.raises(A.RobotLoadError, match="n: 2 -> 3 joints"):
        res.load_robot()


def test_a_changed_robot_can_be_loaded_with_a_warning(run_on_a_copy):
    path, res = run_on_a_copy
    path.write_text(heavier(path.read_text(), 2.0))
    with pytest.warns(UserWarning, match="mass of body 1"):
        robot = robot_from_info(res.info, changed="warn")
    assert robot.model.inertias[1].mass == pytest.approx(3.0)


def test_another_gravity_is_another_digest():
    robot = A.load_robot("two_link")
    digest = dynamics_digest(robot)
    robot.set_gravity(np.array([0.0, 0.0, -1.62]))
    assert dynamics_digest(robot) != digest


def test_a_result_of_a_release_without_a_digest_loads(run_on_a_copy):
    _, res = run_on_a_copy
    info = {k: v for k, v in res.info.items() if k not in ("robot_digest", "robot_dynamics")}
    assert robot_from_info(info).n == 2


def test_a_wrong_changed_option_is_refused(run_on_a_copy):
    _, res = run_on_a_copy
    with pytest.raises(A.InvalidInputError, match="changed must be 'refuse' or 'warn'"):
        robot_from_info(res.info, changed="ignore")
