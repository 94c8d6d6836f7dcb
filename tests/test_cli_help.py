"""Every sub-command's ``--help`` gives each option's default; a mistyped word gets the closest."""

import argparse

import pytest

from afbdsc_nlink.cli import main
from afbdsc_nlink.cli.main import build_parser, sub_parser
from afbdsc_nlink.cli.parser import UsageError

COMMANDS = ("track", "reproduce", "sweep", "tune", "bench", "robots")


def documented(parser: argparse.ArgumentParser):
    """The options of ``parser`` that take a value and are shown in its help."""
    for action in parser._actions:
        if isinstance(action, argparse._HelpAction | argparse._VersionAction):
            continue
        if action.help == argparse.SUPPRESS or not action.option_strings:
            continue
        yield action


@pytest.mark.parametrize("command", COMMANDS)
def test_every_option_that_takes_a_value_shows_its_default(command):
    parser = sub_parser(build_parser(), command)
    missing = [
        a.option_strings[0]
        for a in documented(parser)
        if a.nargs != 0 and "default" not in " ".join((a.help or "").split())
    ]
    assert not missing, (command, missing)


@pytest.mark.parametrize("command", COMMANDS)
def test_every_flag_with_a_non_false_default_shows_it(command):
    parser = sub_parser(build_parser(), command)
    missing = [
        a.option_strings[0]
        for a in documented(parser)
        if a.nargs == 0
        and a.default not in (False, None, 0, argparse.SUPPRESS)
        and "default" not in (a.help or "")
    ]
    assert not missing, (command, missing)


def test_the_top_level_options_show_their_defaults():
    parser = build_parser()
    for action in documented(parser):
        if action.dest in ("verbose", "quiet"):
            assert "default" in action.help


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["track", "--torq-limit", "urdf"], "--torq-limit: did you mean --torque-limit?"),
        (["sweep", "--controlers", "all"], "--controlers: did you mean --controllers?"),
        (["tune", "--trails", "3"], "--trails: did you mean --trials?"),
        (["track", "--anti-windup", "bypas"], "did you mean 'bypass'?"),
        (["track", "--robust", "tahn"], "did you mean 'tanh'?"),
        (["swep"], "did you mean 'sweep'?"),
        (["track", "--no-such-thing"], "unknown option --no-such-thing (no option is close)"),
        (["robots", "extra"], "unexpected argument 'extra'"),
    ],
)
def test_a_mistyped_option_or_choice_is_one_line_naming_the_closest(capsys, argv, words):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert err.startswith("afbdsc-nlink") and ": error: " in err
    assert words in err


def test_the_value_of_an_unknown_option_is_not_reported_on_its_own(capsys):
    assert main(["track", "--torq-limit", "urdf"]) == 2
    assert "'urdf'" not in capsys.readouterr().err


def test_a_parse_error_is_a_typed_error_of_the_project():
    with pytest.raises(UsageError) as info:
        build_parser().parse_args(["track", "--robust", "tahn"])
    assert isinstance(info.value, ValueError) and info.value.prog == "afbdsc-nlink track"


def test_a_mistyped_robot_name_names_the_closest(tmp_path, capsys):
    assert main(["track", "--robot", "pand", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert err.startswith("afbdsc-nlink track: error: ") and "panda" in err


@pytest.mark.parametrize("where", ["before", "after"])
def test_quiet_and_verbose_are_taken_before_or_after_the_sub_command(where):
    flags = ["--quiet", "-v"]
    argv = [*flags, "robots"] if where == "before" else ["robots", *flags]
    args = build_parser().parse_args(argv)
    assert args.quiet is True and args.verbose == 1


def test_a_flag_before_the_sub_command_is_not_reset_by_it():
    args = build_parser().parse_args(["-q", "sweep"])
    assert args.quiet is True and args.verbose == 0
