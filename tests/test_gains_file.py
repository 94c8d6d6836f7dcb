"""The gains file: written by ``tune``, read back by ``track --gains`` and ``sweep --gains``."""

import json

import pytest

import afbdsc_nlink as A
from afbdsc_nlink.cli import main
from afbdsc_nlink.study import Study
from afbdsc_nlink.tuning.gains_file import read_gains_file, write_gains_file

TUNED = A.AfbdscGains(k1=80.0, k2=(30.0, 35.0), tau_f=0.02, gamma1=0.05, gamma2=0.05, d0=0.5)
SETTINGS = A.AfbdscSettings(robust="tanh", epsilon=0.05, universe="limits")


def _file(tmp_path, doc):
    path = tmp_path / "gains.json"
    path.write_text(json.dumps(doc), encoding="utf-8")
    return path


def test_a_written_file_reads_back_the_same_gains_and_settings(tmp_path):
    path = write_gains_file(tmp_path / "g.json", TUNED, SETTINGS)
    assert read_gains_file(path) == ("afbdsc", TUNED, SETTINGS)


def test_an_unknown_gain_field_is_refused_by_name(tmp_path):
    path = _file(tmp_path, {"controller": "afbdsc", "gains": {"k3": 1.0}, "settings": {}})
    with pytest.raises(A.InvalidInputError, match=r"unknown gains field\(s\) \['k3'\]"):
        read_gains_file(path)


def test_a_file_of_a_controller_without_gains_is_refused(tmp_path):
    path = _file(tmp_path, {"controller": "pd_gravity", "gains": {}, "settings": {}})
    with pytest.raises(A.InvalidInputError, match="'pd_gravity', which takes no AfbdscGains"):
        read_gains_file(path)


def test_track_refuses_a_file_of_a_controller_it_does_not_run(run_track, tmp_path, capsys):
    path = write_gains_file(tmp_path / "g.json", TUNED, SETTINGS, controller="bafc")
    rc, _ = run_track(tmp_path, "--gains", str(path))
    assert rc == 2
    assert (
        "holds the gains of bafc, which is not one of this run's controllers"
        in capsys.readouterr().err
    )


def test_a_gain_flag_beside_the_file_overrides_its_value(run_track, tmp_path):
    path = write_gains_file(tmp_path / "g.json", TUNED, SETTINGS)
    rc, out = run_track(tmp_path, "--gains", str(path), "--k1", "120")
    assert rc == 0
    info = A.TrackingResult.load(out / "result_afbdsc.npz").info
    assert info["gains"]["k1"] == 120.0 and info["gains"]["tau_f"] == TUNED.tau_f
    assert info["settings"]["robust"] == "tanh"


def test_tune_writes_gains_that_track_and_sweep_use_exactly(tmp_path):
    pytest.importorskip("optuna")
    tuned = tmp_path / "tune"
    argv = ["tune", "--robot", "two_link", "--duration", "1.2", "--trials", "2", "--runs", "3",
            "--workers", "1", "--torque-limit", "none", "--report-runs", "0", "--quiet",
            "--out", str(tuned)]  # fmt: skip
    assert main(argv) == 0
    controller, gains, settings = read_gains_file(tuned / "gains.json")
    assert controller == "afbdsc"
    assert main(["track", "--robot", "two_link", "--duration", "1.1", "--gains",
                 str(tuned / "gains.json"), "--out", str(tmp_path / "track")]) == 0  # fmt: skip
    info = A.TrackingResult.load(tmp_path / "track" / "result_afbdsc.npz").info
    assert info["gains"] == dict(vars(gains))
    assert {k: info["settings"][k] for k in ("robust", "epsilon", "universe")} == {
        k: getattr(settings, k) for k in ("robust", "epsilon", "universe")
    }
    assert main(["sweep", "--robot", "two_link", "--duration", "1.1", "--runs", "2",
                 "--workers", "1", "--controllers", "afbdsc", "--quiet", "--gains",
                 str(tuned / "gains.json"), "--out", str(tmp_path / "sweep")]) == 0  # fmt: skip
    study = Study.load(tmp_path / "sweep" / "study.parquet")
    assert study.info["gains"] == dict(vars(gains))
    assert study.info["settings"] == {k: repr(v) for k, v in vars(settings).items()}


def test_a_gains_file_carries_what_it_was_tuned_under(tmp_path):
    from afbdsc_nlink.tuning.gains_file import read_tuned_under

    path = tmp_path / "gains.json"
    under = {"torque_limit": "urdf", "dt": 2e-3, "t_settle": 0.5}
    write_gains_file(path, A.AfbdscGains(), A.AfbdscSettings(anti_windup="projection"),
                     tuned_under=under)  # fmt: skip
    assert read_tuned_under(path) == under
    assert read_gains_file(path)[2].anti_windup == "projection"


@pytest.mark.parametrize("limit", ["max", [1.0, -2.0], True])
def test_a_tuned_under_torque_limit_of_another_kind_is_refused_naming_it(tmp_path, limit):
    with pytest.raises(A.InvalidInputError) as info:
        write_gains_file(tmp_path / "g.json", A.AfbdscGains(), A.AfbdscSettings(),
                         tuned_under={"torque_limit": limit})  # fmt: skip
    assert info.value.field == "tuned_under.torque_limit"


def test_track_names_the_gains_flag_for_a_bad_tuned_under_entry(run_track, tmp_path, capsys):
    doc = {"controller": "afbdsc", "gains": {}, "settings": {}, "tuned_under": {"dt": -1.0}}
    rc, _ = run_track(tmp_path, "--gains", str(_file(tmp_path, doc)))
    assert rc == 2
    assert "track: error: --gains: gains file " in capsys.readouterr().err
