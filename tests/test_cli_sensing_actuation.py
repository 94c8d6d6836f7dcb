"""``track --q-noise ... --actuation ur``: the arm's signals as flags made from their fields."""

import dataclasses

import numpy as np
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.cli import main
from afbdsc_nlink.cli.main import build_parser, sub_parser

RUN = ["track", "--robot", "two_link", "--duration", "0.3", "--controllers", "pd_gravity",
       "--t-settle", "0.1", "--quiet"]  # fmt: skip


def ran(tmp_path, *flags):
    out = tmp_path / "o"
    assert main([*RUN, *flags, "--out", str(out)]) == 0
    return A.TrackingResult.load(out / "result_pd_gravity.npz")


def library(**signals):
    return A.track("two_link", None, 0.3, controller="pd_gravity", t_settle=0.1, **signals)


def same(one, two):
    return np.array_equal(one.q, two.q) and np.array_equal(one.tau, two.tau)


def test_the_sensing_flags_are_the_librarys_sensing_to_the_bit(tmp_path):
    got = ran(tmp_path, "--q-noise", "1e-4", "--dq-noise", "2e-3", "--sensing-delay", "2",
              "--sensing-seed", "7")  # fmt: skip
    expected = library(sensing=A.Sensing(q_noise=1e-4, dq_noise=2e-3, delay=2, seed=7))
    assert same(got, expected)
    assert not same(got, library())  # the flags reached the run


def test_a_preset_with_a_flag_is_the_presets_classmethod_with_that_field(tmp_path):
    got = ran(tmp_path, "--actuation", "ur", "--rate-limit", "500", "--sensing", "franka")
    expected = library(actuation=A.Actuation.ur(rate_limit=500.0), sensing=A.Sensing.franka())
    assert same(got, expected)


def test_every_numeric_field_of_sensing_and_actuation_has_a_flag():
    parser = sub_parser(build_parser(), "track")
    dests = {a.dest for a in parser._actions}
    for prefix, cls in (("sensing", A.Sensing), ("actuation", A.Actuation)):
        for f in dataclasses.fields(cls):
            if "help" in f.metadata:
                assert f.name in dests or f"{prefix}_{f.name}" in dests, f.name


@pytest.mark.parametrize(
    ("flags", "made"),
    [
        (["--sensing-delay", "-1"], lambda: A.Sensing(delay=-1)),
        (["--q-noise", "-0.1"], lambda: A.Sensing(q_noise=-0.1)),
        (["--drop", "1"], lambda: A.Actuation(drop=1.0)),
        (["--actuation-delay", "-2"], lambda: A.Actuation(delay=-2)),
    ],
)
def test_a_refused_signal_value_is_the_librarys_message_with_its_flag(
    tmp_path, capsys, flags, made
):
    with pytest.raises(A.InvalidInputError) as info:
        made()
    assert main([*RUN, *flags, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert err == f"afbdsc-nlink track: error: {flags[0]}: {info.value}"
    assert not (tmp_path / "o").exists()


def test_the_inertia_scale_and_payload_are_the_uncertaintys_plant_as_a_studys_row(tmp_path):
    got = ran(tmp_path, "--inertia-scale", "1.3", "--payload", "0.5")
    plant = A.Uncertainty(inertia_scale=1.3, payload=0.5)
    assert same(got, library(uncertainty=plant))


class _Caught(Exception):
    """Raised by the stand-in verb: the scenario it was given is the test's answer."""


@pytest.mark.parametrize(("command", "module", "verb"), [
    ("sweep", "afbdsc_nlink.study", "sweep"),
    ("tune", "afbdsc_nlink.tuning", "tune"),
])  # fmt: skip
def test_sweep_and_tune_give_their_signal_flags_to_the_scenario(
    tmp_path, monkeypatch, command, module, verb
):
    import importlib

    seen = {}

    def caught(scenario, *args, **kwargs):
        seen["scenario"] = scenario
        raise _Caught

    monkeypatch.setattr(importlib.import_module(module), verb, caught)
    argv = [command, "--robot", "two_link", "--runs", "2", "--duration", "0.3", "--quiet",
            "--sensing", "franka", "--sensing-delay", "2", "--actuation-delay", "1",
            "--out", str(tmp_path / "o")]  # fmt: skip
    with pytest.raises(_Caught):
        main(argv)
    assert seen["scenario"].sensing == dataclasses.replace(A.Sensing.franka(), delay=2)
    assert seen["scenario"].actuation == A.Actuation(delay=1)
