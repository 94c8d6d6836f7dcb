"""``track``/``sweep --gains FILE`` beside the flags: what runs is the merge the run records."""

import pytest

import afbdsc_nlink as A
from afbdsc_nlink.cli import controller_options, main
from afbdsc_nlink.cli.main import build_parser
from afbdsc_nlink.tuning import gains_file as gains_file_module
from afbdsc_nlink.tuning.gains_file import write_gains_file

#: A file away from both defaults: per_joint networks, the tanh boundary layer.
AWAY = A.AfbdscSettings(structure="per_joint", robust="tanh", epsilon=0.05)


@pytest.fixture
def away_file(tmp_path):
    return write_gains_file(tmp_path / "g.json", A.AfbdscGains(), AWAY)


def merged(*argv: str, names=("afbdsc",)) -> dict:
    args = build_parser().parse_args(["track", *argv])
    read, _ = controller_options.tuned_under_limit(args, "track")
    return controller_options.gains_of(args, list(names), "track", read)


def test_an_explicit_default_structure_and_robust_override_the_file(away_file):
    settings = merged("--gains", str(away_file), "--structure", "auto", "--robust", "sign")
    assert settings["settings"] == A.AfbdscSettings(epsilon=0.05)  # auto and sign, as given


def test_without_structure_or_robust_the_file_keeps_its_own(away_file):
    assert merged("--gains", str(away_file))["settings"] == AWAY


def test_the_help_of_structure_and_robust_gives_the_file_then_the_default(capsys):
    with pytest.raises(SystemExit):
        build_parser().parse_args(["track", "--help"])
    help_text = " ".join(capsys.readouterr().out.split())
    assert "(default: the gains file's, else auto)" in help_text
    assert "(default: the gains file's, else sign)" in help_text


def test_the_run_records_the_structure_it_ran(run_track, tmp_path, away_file):
    rc, out = run_track(tmp_path, "--gains", str(away_file), "--structure", "auto")
    assert rc == 0
    info = A.TrackingResult.load(out / "result_afbdsc.npz").info
    assert info["structure"] == "coupled"  # auto on two joints, not the file's per_joint


def test_epsilon_beside_a_file_with_a_boundary_layer_is_not_said_unused(away_file, caplog):
    with caplog.at_level("INFO", logger="afbdsc_nlink"):
        own = merged("--gains", str(away_file), "--epsilon", "0.02")
    assert own["settings"].epsilon == 0.02
    assert "unused with --robust sign" not in caplog.text


def test_epsilon_beside_a_file_of_the_sign_term_is_said_unused(tmp_path, caplog):
    path = write_gains_file(tmp_path / "s.json", A.AfbdscGains(), A.AfbdscSettings())
    with caplog.at_level("INFO", logger="afbdsc_nlink"):
        merged("--gains", str(path), "--epsilon", "0.02")
    assert "--epsilon is unused with --robust sign" in caplog.text


def test_a_tuned_under_limit_that_does_not_fit_the_robot_is_the_files_fault(
    run_track, tmp_path, capsys
):
    path = write_gains_file(tmp_path / "g3.json", A.AfbdscGains(), A.AfbdscSettings(),
                            tuned_under={"torque_limit": [50.0, 50.0, 50.0]})  # fmt: skip
    rc, out = run_track(tmp_path, "--gains", str(path))
    line = capsys.readouterr().err.strip().splitlines()[-1]
    assert rc == 2 and not out.exists()
    assert line.startswith(f"afbdsc-nlink track: error: --gains: gains file {path}: its "
                           "tuned_under.torque_limit 50.0,50.0,50.0 does not fit")  # fmt: skip
    assert "shape (2,)" in line and "error: --torque-limit" not in line


def test_a_torque_limit_given_beside_the_file_keeps_its_own_blame(run_track, tmp_path, capsys):
    path = write_gains_file(tmp_path / "g.json", A.AfbdscGains(), A.AfbdscSettings(),
                            tuned_under={"torque_limit": [50.0, 50.0]})  # fmt: skip
    rc, _ = run_track(tmp_path, "--gains", str(path), "--torque-limit", "1,2,3")
    line = capsys.readouterr().err.strip().splitlines()[-1]
    assert rc == 2 and line.startswith("afbdsc-nlink track: error: --torque-limit: ")


def test_the_gains_file_is_read_once(run_track, tmp_path, away_file, monkeypatch):
    opened = []
    document = gains_file_module._document
    monkeypatch.setattr(gains_file_module, "_document",
                        lambda p: opened.append(p) or document(p))  # fmt: skip
    rc, _ = run_track(tmp_path, "--gains", str(away_file))
    assert rc == 0 and opened == [away_file]


def test_sweep_blames_a_tuned_under_limit_on_the_file_too(tmp_path, capsys):
    path = write_gains_file(tmp_path / "g3.json", A.AfbdscGains(), A.AfbdscSettings(),
                            tuned_under={"torque_limit": [50.0, 50.0, 50.0]})  # fmt: skip
    out = tmp_path / "o"
    argv = ["sweep", "--robot", "two_link", "--runs", "2", "--duration", "0.1", "--workers",
            "1", "--controllers", "afbdsc", "--gains", str(path), "--out", str(out)]  # fmt: skip
    assert main(argv) == 2
    line = capsys.readouterr().err.strip().splitlines()[-1]
    assert line.startswith(f"afbdsc-nlink sweep: error: --gains: gains file {path}: its ")
