"""The command line's flags come from the dataclasses' field metadata, through cli/fields.json."""

import json

import pytest

import afbdsc_nlink as A
from afbdsc_nlink._validate import field_info
from afbdsc_nlink.cli import fields as cli_fields
from afbdsc_nlink.cli.controller_options import gain_flags
from afbdsc_nlink.cli.main import build_parser, sub_parser
from afbdsc_nlink.sim.uncertainty import DRAW_FIELDS


def test_the_field_file_is_what_the_dataclasses_say_now():
    # python -m afbdsc_nlink.cli.fields rewrites it after a field changes
    on_disk = json.loads(cli_fields.FIELDS_FILE.read_text(encoding="utf-8"))
    assert on_disk == cli_fields.describe()


def test_write_gives_the_file_the_parser_reads(tmp_path):
    path = cli_fields.write(tmp_path / "fields.json")
    assert path.read_text(encoding="utf-8") == cli_fields.FIELDS_FILE.read_text(encoding="utf-8")


@pytest.mark.parametrize("command", ["track", "sweep", "tune"])
def test_every_plant_field_is_a_flag_of_every_command(command):
    flags = sub_parser(build_parser(), command)._option_string_actions
    for name, *_ in DRAW_FIELDS:
        if name not in cli_fields.SIGNAL_FIELDS:
            assert cli_fields.flag_of_field(name) in flags, (command, name)


@pytest.mark.parametrize("command", ["track", "sweep"])
def test_every_gain_and_numeric_setting_is_a_flag(command):
    flags = sub_parser(build_parser(), command)._option_string_actions
    set_by_flags = {name for _, names, _ in gain_flags().values() for name in names}
    for cls in (A.AfbdscGains, A.AfbdscSettings):
        assert {f.name for f in field_info(cls)} <= set_by_flags, cls
    assert set(gain_flags()) <= set(flags)


def test_a_pair_of_twin_gains_is_one_flag_and_distinct_gains_are_two():
    flags = gain_flags()
    assert flags["--gamma"][1] == ("gamma1", "gamma2")
    assert flags["--sigma"][1] == ("sigma1", "sigma2")
    assert flags["--k1"][1] == ("k1",) and flags["--k2"][1] == ("k2",)  # other defaults


def test_a_flags_help_gives_the_fields_unit_bound_and_default():
    parser = sub_parser(build_parser(), "track")
    helps = {a.option_strings[0]: " ".join(a.help.split()) for a in parser._actions
             if a.option_strings}  # fmt: skip
    assert helps["--tau-f"] == (
        "DSC filter time constant (eq. 21), >= dt [s], > 0 (default the paper's 0.04)"
    )
    assert helps["--viscous-friction"].endswith("[N·m·s/rad], >= 0 (default none)")
    assert helps["--dt"] == "control period [s], > 0 (default 0.001)"


def test_every_registered_gains_dataclass_gives_its_numbers_as_flags():
    import importlib

    from afbdsc_nlink.registry import CONTROLLER_ENTRIES

    flags = sub_parser(build_parser(), "track")._option_string_actions
    named = [e for e in CONTROLLER_ENTRIES.values() if e.gains is not None]
    assert {e.name for e in named} >= {"slotine_li", "sliding_mode"}
    for entry in named:
        module, attribute = entry.gains.split(":")
        for f in field_info(getattr(importlib.import_module(module), attribute)):
            if not isinstance(f.default, bool):
                assert cli_fields.flag_of_field(f"{entry.name}_{f.name}") in flags


def test_a_controllers_option_flag_is_its_run_bit_for_bit(tmp_path):
    import numpy as np

    from afbdsc_nlink.cli import main

    out = tmp_path / "o"
    argv = ["track", "--robot", "two_link", "--controllers", "slotine_li", "--duration", "1.1",
            "--slotine-li-lam", "5", "--quiet", "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    ran = A.TrackingResult.load(out / "result_slotine_li.npz")
    same = A.track("two_link", None, 1.1, controller="slotine_li",
                   controller_options={"slotine_li": {"lam": 5.0}})  # fmt: skip
    assert np.array_equal(ran.q, same.q) and np.array_equal(ran.tau, same.tau)


def test_a_refused_option_names_its_flag_before_any_run(tmp_path, capsys):
    from afbdsc_nlink.cli import main

    out = tmp_path / "o"
    argv = ["track", "--robot", "two_link", "--controllers", "pd_gravity,sliding_mode",
            "--sliding-mode-phi", "0", "--out", str(out)]  # fmt: skip
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert err.startswith("afbdsc-nlink track: error: --sliding-mode-phi: ")
    assert not out.exists()
