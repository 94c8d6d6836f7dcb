"""The options track and sweep share (cli.options, the readers): defined once, read alike."""

import argparse
import json
import subprocess
import sys

import numpy as np
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.cli import controller_options, main, robot_options, run_options
from afbdsc_nlink.cli.main import build_parser
from afbdsc_nlink.cli.options import add_shared_options
from afbdsc_nlink.study import Study


def sub_parser(command: str) -> argparse.ArgumentParser:
    parser = build_parser()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return action.choices[command]


def shared_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser()
    add_shared_options(parser, robot="two_link", controllers="all")
    return parser


def shared_actions() -> list[argparse.Action]:
    return [
        a
        for a in shared_parser()._actions
        if not isinstance(a, argparse._HelpAction) and a.help != argparse.SUPPRESS
    ]


def flags_of(parser: argparse.ArgumentParser) -> dict[str, argparse.Action]:
    return {flag: a for a in parser._actions for flag in a.option_strings}


@pytest.mark.parametrize("argv", [["--help"], ["track", "--help"], ["sweep", "--help"]])
def test_the_help_imports_no_numpy(argv):
    code = (
        "import sys\nfrom afbdsc_nlink.cli import main\n"
        f"try:\n    main({argv!r})\nexcept SystemExit:\n    pass\n"
        "print('numpy' in sys.modules, file=sys.stderr)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stderr.strip().splitlines()[-1] == "False"
    assert "usage: afbdsc-nlink" in out.stdout


def test_track_and_sweep_list_the_same_shared_options():
    track, sweep = flags_of(sub_parser("track")), flags_of(sub_parser("sweep"))
    shared = [flag for a in shared_actions() for flag in a.option_strings]
    new_on_sweep = {"--chain", "--lock", "--package-dir", "--k1", "--sigma", "--robust",
                    "--epsilon", "--dt", "--plant-dt", "--engine"}  # fmt: skip
    assert new_on_sweep | {"--t-settle", "--torque-limit", "--controllers"} <= set(shared)
    for flag in shared:
        assert flag in track and flag in sweep, flag
        if flag not in ("--robot", "--controllers"):  # their defaults differ per command
            assert track[flag].help == sweep[flag].help, flag
            assert track[flag].default == sweep[flag].default, flag
    for command in ("track", "sweep"):
        text = " ".join(sub_parser(command).format_help().split())
        for flag in shared:
            assert flag in text, (command, flag)


def test_every_shared_option_shows_its_default_in_the_help():
    for action in shared_actions():
        assert "default" in (action.help or ""), action.option_strings


def test_controller_stays_an_alias_of_controllers_on_track():
    parser = build_parser()
    one = parser.parse_args(["track", "--controller", "pd_gravity"])
    two = parser.parse_args(["track", "--controllers", "pd_gravity"])
    assert one.controllers == two.controllers == "pd_gravity"
    assert parser.parse_args(["track"]).controllers == "afbdsc"
    assert parser.parse_args(["sweep"]).controllers == "all"
    assert parser.parse_args(["tune"]).controllers == "afbdsc"


def test_the_controller_alias_is_hidden_from_the_help():
    for command in ("track", "sweep", "tune"):
        text = sub_parser(command).format_help()
        assert "--controllers" in text and "--controller " not in text.replace(",", " ")


def test_tune_shares_the_robot_controller_timing_and_torque_limit_options():
    tune, track = flags_of(sub_parser("tune")), flags_of(sub_parser("track"))
    for flag in ("--robot", "--chain", "--lock", "--package-dir", "--controllers",
                 "--duration", "--dt", "--t-settle", "--torque-limit"):  # fmt: skip
        assert flag in tune, flag
        if flag not in ("--robot", "--duration", "--torque-limit", "--controllers"):
            assert tune[flag].help == track[flag].help, flag
    assert tune["--torque-limit"].default == "urdf"  # every trial saturates, unless none
    assert "(default: urdf)" in tune["--torque-limit"].help


def test_the_engine_choices_are_the_registry_engines():
    assert tuple(flags_of(sub_parser("sweep"))["--engine"].choices) == A.engine_names()


def test_sweep_parses_the_robot_gain_and_timing_options():
    args = build_parser().parse_args(
        ["sweep", "--robot", "two_link", "--chain", "base, link1", "--lock", "j1,j2",
         "--package-dir", "a", "--package-dir", "b", "--k1", "200", "--sigma", "1.5",
         "--robust", "tanh", "--epsilon", "0.02", "--structure", "per_joint", "--dt", "5e-4",
         "--plant-dt", "2.5e-4", "--engine", "mujoco"]
    )  # fmt: skip
    assert robot_options.load_options(args) == {
        "package_dirs": ["a", "b"],
        "locked_joints": ["j1", "j2"],
        "chain": ("base", "link1"),
    }
    own = controller_options.gains_of(args, ["afbdsc"], "sweep")
    assert own["gains"] == A.AfbdscGains(k1=200.0, sigma1=1.5, sigma2=1.5)
    assert own["settings"] == A.AfbdscSettings(structure="per_joint", robust="tanh", epsilon=0.02)
    assert (args.dt, args.plant_dt, args.engine) == (5e-4, 2.5e-4, "mujoco")


def test_no_gain_option_gives_the_library_defaults():
    args = build_parser().parse_args(["sweep"])
    assert controller_options.gains_of(args, ["afbdsc"], "sweep") == {}
    assert run_options.torque_limit_of(args.torque_limit) is None


def test_gains_for_controllers_that_take_none_are_noted(caplog):
    args = build_parser().parse_args(["sweep", "--k1", "150"])
    with caplog.at_level("INFO", logger="afbdsc_nlink"):
        controller_options.gains_of(args, ["pd_gravity"], "sweep")
    assert "afbdsc-nlink sweep: note: --k1 only apply to the afbdsc and bafc controllers" in (
        caplog.text
    )


@pytest.mark.parametrize(
    ("text", "expected"),
    [("urdf", "urdf"), (" urdf ", "urdf"), ("150,80", [150.0, 80.0]), ("5", [5.0]), ("none", None)],
)
def test_the_torque_limit_is_urdf_or_values(text, expected):
    assert run_options.torque_limit_of(text) == expected


@pytest.mark.parametrize("text", ["big", "", "1,,x"])
def test_a_torque_limit_that_is_neither_is_refused(text):
    with pytest.raises(A.InvalidInputError, match="--torque-limit takes urdf, none or n comma"):
        run_options.torque_limit_of(text)


def test_all_is_every_controller_or_every_batched_one():
    assert controller_options.controllers_of("all") == list(A.controller_names())
    batched = [n for n in A.controller_names() if A.controller_entry(n).batched]
    assert controller_options.controllers_of("all", batched_only=True) == batched
    assert controller_options.controllers_of(" afbdsc , pd_gravity ") == ["afbdsc", "pd_gravity"]


@pytest.mark.parametrize("command", ["track", "sweep"])
def test_a_mistyped_controller_is_refused_with_a_suggestion(tmp_path, capsys, command):
    rc = main([command, "--robot", "two_link", "--controllers", "afbsdc",
               "--out", str(tmp_path / "o")])  # fmt: skip
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert rc == 2 and err.startswith(f"afbdsc-nlink {command}: error: Unknown controller")
    assert "did you mean 'afbdsc'?" in err
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize(
    ("extra", "words"),
    [
        (["--plant-dt", "0"], "--plant-dt: plant_dt must be a finite number > 0 s, got 0.0"),
        (["--t-settle", "-1"], "--t-settle: t_settle must be a finite number >= 0 s, got -1.0"),
        (["--dt", "nan"], "--dt: control period dt must be a finite number > 0 s, got nan"),
        (["--chain", "base"], "--chain 'base' must be two link names ROOT,TIP"),
        (["--sigma", "-1"], "--sigma: sigma1 must be finite and >= 0"),
    ],
)
@pytest.mark.parametrize("command", ["track", "sweep"])
def test_bad_shared_values_are_refused_naming_the_option(tmp_path, capsys, command, extra, words):
    rc = main([command, "--robot", "two_link", "--out", str(tmp_path / "o"), *extra])
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert rc == 2 and err.startswith(f"afbdsc-nlink {command}: error: "), err
    assert words in err
    assert not (tmp_path / "o").exists()


def test_sweep_runs_a_cut_chain_with_the_gains_given(tmp_path):
    out = tmp_path / "out"
    rc = main(["sweep", "--robot", "two_link", "--chain", "base,link1", "--runs", "2",
               "--duration", "0.05", "--t-settle", "0.01", "--controllers", "afbdsc",
               "--k1", "150", "--workers", "1", "--quiet", "--out", str(out)])  # fmt: skip
    assert rc == 0
    study = Study.load(out / "study.parquet")
    assert study.info["joint_names"] == ["joint1"] and len(study.table) == 2
    assert json.loads((out / "summary.json").read_text())["study"]["gains"]["k1"] == 150.0


def test_track_measures_after_t_settle(tmp_path, capsys):
    out = tmp_path / "out"
    rc = main(["track", "--robot", "two_link", "--controllers", "computed_torque",
               "--duration", "0.6", "--t-settle", "0.5", "--torque-limit", "150,80",
               "--out", str(out)])  # fmt: skip
    assert rc == 0
    metrics = json.loads((out / "metrics.json").read_text())["computed_torque"]
    assert "rmse" in metrics and "saturated_fraction" in metrics
    assert "RMSE after 0.5 s" in capsys.readouterr().out


def test_k1_flag_reaches_the_afbdsc_run(run_track, tmp_path):
    rc, out = run_track(tmp_path, "--k1", "200")
    assert rc == 0
    gains = A.TrackingResult.load(out / "result_afbdsc.npz").info["gains"]
    assert gains["k1"] == 200.0
    assert gains["k2"] == A.AfbdscGains().k2  # the others keep the paper's values


def test_gamma_sets_both_adaptation_gains_and_the_others_reach_bafc(run_track, tmp_path):
    rc, out = run_track(
        tmp_path, "--controller", "afbdsc,bafc,pd_gravity", "--gamma", "0.02", "--k2", "30",
        "--tau-f", "0.05", "--d0", "0.5",
    )  # fmt: skip
    assert rc == 0
    for name in ("afbdsc", "bafc"):
        gains = A.TrackingResult.load(out / f"result_{name}.npz").info["gains"]
        assert gains["gamma1"] == gains["gamma2"] == 0.02
        assert gains["k2"] == 30.0 and gains["d0"] == 0.5 and gains["tau_f"] == 0.05


def test_epsilon_flag_builds_the_settings(run_track, tmp_path):
    rc, out = run_track(tmp_path, "--robust", "tanh", "--epsilon", "0.2")
    assert rc == 0
    settings = A.TrackingResult.load(out / "result_afbdsc.npz").info["settings"]
    assert settings["epsilon"] == 0.2 and settings["robust"] == "tanh"


def test_epsilon_with_sign_and_gains_without_afbdsc_say_they_are_unused(
    run_track, tmp_path, capsys
):
    rc, _ = run_track(tmp_path, "--epsilon", "0.2", "--k1", "150", "--controller", "pd_gravity")
    err = capsys.readouterr().err
    assert rc == 0
    assert "--epsilon is unused with --robust sign" in err
    assert "--k1, --epsilon only apply to the afbdsc and bafc controllers" in err


@pytest.mark.parametrize(
    ("flag", "value", "piece"),
    [
        ("--k1", "-1", "k1 must be finite and > 0"),
        ("--k2", "nan", "k2 must be finite and > 0"),
        ("--gamma", "0", "gamma1 must be finite and > 0"),
        ("--d0", "-0.5", "d0 must be finite and >= 0"),
        ("--tau-f", "1e-4", "shorter than the control period"),
        ("--epsilon", "0", "epsilon"),
    ],
)
def test_bad_gain_is_refused_with_the_flag_and_status_2(
    run_track, tmp_path, capsys, flag, value, piece
):
    rc, out = run_track(tmp_path, flag, value)
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2
    assert err[-1].startswith(f"afbdsc-nlink track: error: {flag}: ")
    assert piece in err[-1]
    assert not out.exists()  # refused before anything is written


def test_gain_flags_help_gives_the_library_defaults():
    gains, settings = A.AfbdscGains(), A.AfbdscSettings()
    parser = build_parser()
    sub = next(a for a in parser._actions if getattr(a, "choices", None) and "track" in a.choices)
    help_text = " ".join(sub.choices["track"].format_help().split())
    for flag, (group, names, _) in controller_options.gain_flags().items():
        source = gains if group == "gains" else settings
        default = getattr(source, names[0])
        assert flag in help_text
        if default is not None:
            assert (
                f"(default the {'paper' if group == 'gains' else 'library'}'s {default:g})"
                in help_text
            )
    assert "the paper's 100" in help_text and "Fig. 6(b)" in help_text


def test_the_payload_option_says_it_goes_to_the_flange(capsys):
    with pytest.raises(SystemExit):
        main(["track", "--help"])
    assert "the payload is a point mass at the flange" in " ".join(capsys.readouterr().out.split())


def test_a_mistyped_torque_limit_word_names_the_closest():
    with pytest.raises(A.InvalidInputError, match="did you mean urdf"):
        run_options.torque_limit_of("urfd")


def test_sweep_takes_torque_limit_values(tmp_path):
    out = tmp_path / "out"
    rc = main(["sweep", "--robot", "two_link", "--runs", "2", "--duration", "0.05",
               "--t-settle", "0.01", "--controllers", "pd_gravity", "--torque-limit", "150,80",
               "--workers", "1", "--quiet", "--out", str(out)])  # fmt: skip
    assert rc == 0
    assert Study.load(out / "study.parquet").info["torque_limit"] == [150.0, 80.0]


@pytest.mark.parametrize(
    ("flags", "library"),
    [
        (["--dt", "0"], lambda: A.Timing(dt=0.0)),
        (["--plant-dt", "3e-4"], lambda: A.Timing(plant_dt=3e-4)),
        (["--duration", "-2"], lambda: A.Scenario("two_link", None, -2.0)),
        (["--k1", "-1"], lambda: A.AfbdscGains(k1=-1.0)),
        (["--tau-f", "5e-4"],
         lambda: A.AFBDSC(A.load_robot("two_link"), gains=A.AfbdscGains(tau_f=5e-4), dt=1e-3)),
        (["--viscous-friction", "-1"], lambda: A.Uncertainty(viscous_friction=-1.0)),
    ],
)  # fmt: skip
def test_the_command_line_says_the_librarys_message_with_the_flag_of_its_field(
    tmp_path, capsys, flags, library
):
    with pytest.raises(A.InvalidInputError) as info:
        library()
    rc = main(["track", "--robot", "two_link", "--out", str(tmp_path / "o"), *flags])
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert rc == 2 and err == f"afbdsc-nlink track: error: {flags[0]}: {info.value}"


def test_track_takes_the_friction_and_initial_error_flags_as_the_librarys_uncertainty(tmp_path):
    out = tmp_path / "o"
    argv = ["track", "--robot", "two_link", "--duration", "1.1", "--controllers", "afbdsc",
            "--viscous-friction", "0.3", "--coulomb-friction", "0.1", "--q0-error", "0.02",
            "--quiet", "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    ran = A.TrackingResult.load(out / "result_afbdsc.npz")
    plant = A.Uncertainty(viscous_friction=0.3, coulomb_friction=0.1, q0_error=0.02)
    same = A.track("two_link", None, 1.1, uncertainty=plant)
    assert np.array_equal(ran.q, same.q) and np.array_equal(ran.tau, same.tau)


def test_a_refused_friction_flag_is_named(tmp_path, capsys):
    argv = ["track", "--robot", "two_link", "--viscous-friction=-1", "--out", str(tmp_path / "o")]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert err.startswith("afbdsc-nlink track: error: --viscous-friction: Uncertainty")


def test_an_anti_windup_without_a_torque_limit_is_the_controllers_refusal_before_any_run(
    tmp_path, capsys
):
    out = tmp_path / "o"
    argv = ["track", "--robot", "two_link", "--controllers", "pd_gravity,afbdsc",
            "--anti-windup", "conditional", "--out", str(out)]  # fmt: skip
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert err.startswith("afbdsc-nlink track: error: --torque-limit: afbdsc: --anti-windup")
    assert "give --torque-limit urdf (or values)" in err
    assert not out.exists()  # pd_gravity, named first, did not run either


@pytest.mark.parametrize(
    "flags", [["--structure", "coupled"], ["--robust", "tanh"], ["--anti-windup", "bypass"]]
)
def test_settings_flags_without_a_controller_that_takes_them_are_noted_and_dropped(
    run_track, tmp_path, caplog, flags
):
    with caplog.at_level("INFO", logger="afbdsc_nlink"):
        rc, out = run_track(tmp_path, "--controllers", "slotine_li", *flags)
    assert rc == 0 and (out / "result_slotine_li.npz").is_file()
    assert f"note: {flags[0]} only apply to the afbdsc and bafc controllers" in caplog.text
