"""The generated n-link chain: loads for any n, is a sane rigid body, AFBDSC tracks on it."""

import os
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

import afbdsc_nlink as A

#: Pinocchio's algorithms agree with each other to rounding on O(1) quantities.
TOL_DYN = 1e-9


@pytest.mark.parametrize("n", [1, 2, 6, 15, 30])
def test_chain_loads_with_n_joints_and_limits(n):
    robot = A.load_chain(n)
    assert robot.n == n and robot.name == f"chain{n}"
    assert robot.joint_names == [f"joint{i}" for i in range(1, n + 1)]
    np.testing.assert_allclose(robot.upper, np.pi, rtol=1e-9)
    np.testing.assert_allclose(robot.lower, -np.pi, rtol=1e-9)
    assert np.all(robot.effort_limit == 200.0)


def test_chain_axes_alternate_and_mass_is_split_evenly():
    root = ET.fromstring(A.nlink_chain_urdf(4, mass=8.0))
    axes = [j.find("axis").get("xyz") for j in root.iter("joint") if j.get("type") == "revolute"]
    assert axes == ["0 0 1", "0 1 0", "0 0 1", "0 1 0"]
    masses = [float(m.get("value")) for m in root.iter("mass")]
    assert masses == [2.0] * 4


@pytest.mark.parametrize("n", [3, 10])
def test_chain_dynamics_identities(n, rng):
    robot = A.load_chain(n)
    for _ in range(5):
        q, dq, tau = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n), rng.uniform(-5, 5, n)
        M = robot.mass_matrix(q)
        np.testing.assert_allclose(M, M.T, rtol=0, atol=TOL_DYN)
        assert np.linalg.eigvalsh(M).min() > 0
        np.testing.assert_allclose(
            robot.nonlinear_effects(q, np.zeros(n)), robot.gravity_torque(q), atol=TOL_DYN
        )
        ddq = robot.forward_dynamics(q, dq, tau)
        h = robot.nonlinear_effects(q, dq)
        np.testing.assert_allclose(M @ ddq + h, tau, rtol=0, atol=TOL_DYN)


def test_chain_bends_under_gravity_in_3d():
    robot = A.load_chain(4)
    g = robot.gravity_torque(np.array([0.3, 0.4, 0.5, 0.6]))
    assert abs(g[0]) < 1e-12  # the base turns about the vertical
    assert np.all(np.abs(g[1:]) > 1e-3)  # every other joint carries the links above it


def test_chain_rejects_bad_sizes():
    with pytest.raises(A.InvalidInputError, match=r"n must be an integer in \[1, 200\]"):
        A.nlink_chain_urdf(0)
    with pytest.raises(A.InvalidInputError, match="length must be"):
        A.nlink_chain_urdf(3, length=-1.0)


def test_afbdsc_tracks_a_ten_link_chain_under_model_error():
    robot = A.load_chain(10)
    res = A.track(robot, A.default_reference(robot), 2.0, model_error=0.2, disturbance=0.5)
    assert res.info["structure"] == "per_joint"
    assert max(res.metrics["max_abs_error"]) < 0.01  # rad, on a 0.3 rad sine


def test_a_chain_file_is_written_through_a_temporary_file_of_this_process(tmp_path, monkeypatch):
    monkeypatch.setattr(tempfile, "gettempdir", lambda: str(tmp_path))
    real_replace = Path.replace
    written = []

    def recording_replace(self, target):
        written.append(self.name)
        return real_replace(self, target)

    monkeypatch.setattr(Path, "replace", recording_replace)
    A.load_chain(3, name="own_temp")
    (name,) = written
    assert name.startswith(".chain3_") and f".{os.getpid()}-" in name and name.endswith(".tmp")


def test_a_chain_write_that_fails_leaves_no_temporary_file(tmp_path, monkeypatch):
    monkeypatch.setattr(tempfile, "gettempdir", lambda: str(tmp_path))

    def full_disk(self, target):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(Path, "replace", full_disk)
    with pytest.raises(OSError, match="No space left"):
        A.load_chain(3)
    assert os.listdir(tmp_path / "afbdsc_nlink_chains") == []
