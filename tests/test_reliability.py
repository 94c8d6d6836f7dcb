"""Divergence keeps its data, actuator limits saturate and are reported, runs are deterministic."""

import json

import numpy as np
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.cli import main

REF2 = A.SineReference([0.3, 0.5], 1.0)


def test_cli_divergence_saves_partial_result_and_exits_nonzero(tmp_path, capsys):
    # Computed torque at a 0.2 s period is unstable (kd·dt = 4): the run blows up.
    code = main(["track", "--controller", "computed_torque", "--dt", "0.2", "--duration", "20",
                 "--out", str(tmp_path)])  # fmt: skip
    assert code != 0
    err = capsys.readouterr().err
    assert "diverged at t =" in err and "result_computed_torque_partial.npz" in err
    partial = A.TrackingResult.load(tmp_path / "result_computed_torque_partial.npz")
    assert partial.t.size >= 1 and np.all(np.isfinite(partial.q))
    assert partial.info["diverged_at"] > partial.t[-1]


def test_divergence_bound_is_a_sane_bound_not_only_nan(two_link):
    # q2 follows 0.5 sin t past 0.4 rad at t ≈ 0.93 s: a sane state, but outside the bound.
    with pytest.raises(A.DivergenceError, match="exceeded 0.4"):
        A.simulate(A.UncertainPlant(two_link), A.ComputedTorque(two_link),
                   A.SineReference([0.3, 0.5]), 1.5, q0=[0.0, 0.0], dq0=[0.0, 0.0],
                   divergence_bound=0.4)  # fmt: skip


def test_torque_saturation_clips_and_reports_fraction(two_link):
    limit = np.array([20.0, 3.0])  # joint 1 needs ~17 N·m against gravity plus the chatter
    res = A.track(two_link, REF2, 2.0, q0=[0, 0], dq0=[0, 0], torque_limit=limit)
    assert np.all(np.abs(res.tau) <= limit)
    frac = res.metrics["saturated_fraction"]
    assert len(frac) == 2 and 0 < frac[0] < 1
    np.testing.assert_allclose(frac, res.saturated.mean(axis=0))


def test_urdf_effort_limits_as_torque_limit(two_link):
    res = A.track(two_link, REF2, 1.2, torque_limit="urdf")
    assert res.info["torque_limit"] == [200.0, 100.0]
    assert res.metrics["saturated_fraction"] == [0.0, 0.0]


def test_same_inputs_give_bit_identical_results(two_link):
    runs = [A.track(two_link, REF2, 1.0, q0=[0, 0], dq0=[0, 0], model_error=0.2,
                    disturbance=0.5) for _ in range(2)]  # fmt: skip
    for name in ("q", "dq", "tau", "theta_norm"):
        np.testing.assert_array_equal(getattr(runs[0], name), getattr(runs[1], name))


def test_saved_metrics_survive_json(two_link, tmp_path):
    res = A.track(two_link, REF2, 1.2, torque_limit=[50.0, 50.0])
    back = A.TrackingResult.load(res.save(tmp_path / "r"))
    np.testing.assert_array_equal(back.saturated, res.saturated)
    assert json.loads(json.dumps(back.metrics)) == res.metrics


def test_cli_bad_robot_name_is_one_clear_line(capsys, tmp_path):
    assert main(["track", "--robot", "ur6", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("afbdsc-nlink track: error: Unknown robot 'ur6'")
