"""Divergence keeps its data, actuator and effort limits are reported, runs are deterministic."""

import json
import re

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


def test_track_all_goes_on_after_one_controller_diverges(tmp_path):
    import json

    from afbdsc_nlink.cli import main

    out = tmp_path / "out"
    # At dt = 20 ms BAFC's discrete loop is unstable on the two-link arm; the others track.
    rc = main(["track", "--robot", "two_link", "--controller", "all", "--dt", "0.02",
               "--duration", "1.2", "--out", str(out)])  # fmt: skip
    assert rc == 3
    metrics = json.loads((out / "metrics.json").read_text())
    assert set(metrics) == set(A.CONTROLLERS)
    assert metrics["bafc"]["diverged_at"] > 0
    for name in ("afbdsc", "computed_torque", "pd_gravity"):
        assert "rmse" in metrics[name]
        assert (out / f"tracking_{name}.png").is_file() and (out / f"result_{name}.npz").is_file()
    assert (out / "result_bafc_partial.npz").is_file() and (out / "errors.png").is_file()


@pytest.mark.filterwarnings("always::afbdsc_nlink.errors.TorqueLimitWarning")
def test_panda_over_its_effort_limit_warns_once_unless_limited(tmp_path, capsys):
    argv = ["track", "--robot", "panda", "--payload", "8", "--duration", "1.1", "--log-every",
            "10"]  # fmt: skip
    assert main([*argv, "--out", str(tmp_path / "a")]) == 0
    err = capsys.readouterr().err
    (line,) = [x for x in err.splitlines() if "effort limit" in x]  # the library's, as it is
    said = r"afbdsc asked [0-9.]+ N·m of joint 'panda_joint\d', above its effort limit 87 N·m"
    assert re.search(said + r" \(not applied; --torque-limit urdf saturates", line)
    assert line.startswith("afbdsc-nlink track: warning: ") and "(TorqueLimitWarning)" in line
    assert main([*argv, "--out", str(tmp_path / "b"), "--torque-limit", "urdf"]) == 0
    assert "effort limit" not in capsys.readouterr().err


def test_track_warns_once_when_the_torque_exceeds_the_effort_limits(panda):
    import warnings

    import afbdsc_nlink as A

    ref = A.default_reference(panda)
    start = ref(0.0).q + 0.05  # a 50 mrad start: the transient asks more than the URDF allows
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        A.track(panda, ref, 1.2, q0=start)
    over = [w for w in caught if issubclass(w.category, A.TorqueLimitWarning)]
    assert len(over) == 1 and "effort limit" in str(over[0].message)
    with warnings.catch_warnings():
        warnings.simplefilter("error", A.TorqueLimitWarning)
        A.track(panda, ref, 1.2, q0=start, torque_limit="urdf")
