"""The command line shows the library's hints in its own syntax: ``--chain a,b``, not ``chain=``."""

from pathlib import Path

import pytest

import afbdsc_nlink as A
from afbdsc_nlink.cli import main
from afbdsc_nlink.cli.wording import cli_wording

FLOATING = Path(__file__).parent / "data" / "floating_torso.urdf"


@pytest.mark.parametrize(
    ("library", "command_line"),
    [
        ("e.g. load_robot('talos', chain=('torso_2_link', 'arm_left_7_link'))",
         "e.g. --robot talos --chain torso_2_link,arm_left_7_link"),
        ("cut an arm out of it with chain=(root_link, tip_link)",
         "cut an arm out of it with --chain ROOT,TIP"),
        ("(lock it, or cut the arm out with chain=)",
         "(lock it, or cut the arm out with --chain ROOT,TIP)"),
        ("did you mean chain=('b', 'a')?", "did you mean --chain b,a?"),
        ("lock one of them: load_robot(..., locked_joints=['j1', 'j2'])",
         "lock one of them: --lock j1,j2"),
        ("use engine='pinocchio' for this model", "use --engine pinocchio for this model"),
        ("torque_limit='urdf' saturates", "--torque-limit urdf saturates"),
        ("anti_windup='bypass' replaces", "--anti-windup bypass replaces"),
        ("give package_dirs (--package-dir) the folder", "give --package-dir the folder"),
        ("Give either model_error or the uncertainty's inertia_scale/payload, not both",
         "Give either --model-error or --inertia-scale/--payload, not both"),
        ("certify checks Theorem 1, the proof of afbdsc", "--certify checks Theorem 1, the proof "
         "of afbdsc"),
        ("certify replays the DSC filter", "--certify replays the DSC filter"),
    ],
)  # fmt: skip
def test_a_python_hint_becomes_the_options_that_do_the_same(library, command_line):
    assert cli_wording(library) == command_line


def test_a_message_without_hints_is_unchanged():
    text = "URDF x.urdf: joint 'j' has no limit; expected lower <= upper"
    assert cli_wording(text) == text


@pytest.mark.parametrize("command", ["track", "sweep"])
def test_the_floating_base_hint_gives_the_chain_option(tmp_path, capsys, command):
    assert main([command, "--robot", str(FLOATING), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert err.startswith(f"afbdsc-nlink {command}: error: ") and "--chain ROOT,TIP" in err
    assert "chain=" not in err


def test_the_library_keeps_its_python_hint():
    with pytest.raises(A.RobotLoadError, match=r"chain=\(root_link, tip_link\)"):
        A.load_robot(FLOATING)


def test_certify_with_no_proven_controller_names_the_certify_option(tmp_path, capsys):
    argv = ["track", "--controllers", "bafc", "--certify", "--out", str(tmp_path / "o")]
    assert main(argv) == 2
    line = capsys.readouterr().err.strip().splitlines()[-1]
    assert line == ("afbdsc-nlink track: error: --controllers: --certify checks Theorem 1, the "
                    "proof of afbdsc: add afbdsc to --controllers (got bafc)")  # fmt: skip


def test_a_message_whose_subject_names_its_flag_gets_no_flag_before_it(tmp_path, capsys):
    argv = ["track", "--model-error", "0.2", "--inertia-scale", "1.2", "--out", str(tmp_path)]
    assert main(argv) == 2
    line = capsys.readouterr().err.strip().splitlines()[-1]
    assert line == ("afbdsc-nlink track: error: Give either --model-error or "
                    "--inertia-scale/--payload, not both")  # fmt: skip
