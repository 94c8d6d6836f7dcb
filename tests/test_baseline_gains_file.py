"""The gains file of a controller with its own gains class: Slotine–Li's, sliding mode's."""

import json

import pytest

import afbdsc_nlink as A
from afbdsc_nlink.control import SlidingModeGains, SlotineLiGains
from afbdsc_nlink.tuning import read_gains_file, spec_of_gains, write_gains_file

CASES = [
    ("slotine_li", SlotineLiGains(lam=7.5, kd=30.0, gamma=0.2, friction=True, leakage=1.0)),
    ("sliding_mode", SlidingModeGains(lam=12.0, k=20.0, phi=0.1)),
]


def _file(tmp_path, doc):
    path = tmp_path / "gains.json"
    path.write_text(json.dumps(doc), encoding="utf-8")
    return path


@pytest.mark.parametrize(("name", "gains"), CASES)
def test_a_written_file_reads_back_the_same_gains_and_no_settings(tmp_path, name, gains):
    path = write_gains_file(tmp_path / "g.json", gains, None, name)
    assert read_gains_file(path) == (name, gains, None)


@pytest.mark.parametrize(("name", "gains"), CASES)
def test_its_spec_runs_the_gains_as_track_does_from_the_options(tmp_path, name, gains):
    path = write_gains_file(tmp_path / "g.json", gains, None, name)
    spec = spec_of_gains(*read_gains_file(path))
    by_hand = A.ControllerSpec(name, options=vars(gains))
    a = A.track("two_link", None, 0.3, controller=spec, model_error=0.2)
    b = A.track("two_link", None, 0.3, controller=by_hand, model_error=0.2)
    assert (a.tau == b.tau).all()


def test_settings_in_a_slotine_li_file_are_refused(tmp_path):
    path = _file(tmp_path, {"controller": "slotine_li", "gains": {}, "settings": {"robust": "x"}})
    with pytest.raises(A.InvalidInputError, match="slotine_li has no settings"):
        read_gains_file(path)


def test_an_afbdsc_gain_in_a_sliding_mode_file_is_refused_with_the_fields(tmp_path):
    path = _file(tmp_path, {"controller": "sliding_mode", "gains": {"k1": 1.0}})
    with pytest.raises(A.InvalidInputError, match=r"unknown gains field\(s\) \['k1'\].*phi"):
        read_gains_file(path)


def test_a_refused_value_names_the_file_and_the_field(tmp_path):
    path = _file(tmp_path, {"controller": "sliding_mode", "gains": {"phi": -1.0}})
    with pytest.raises(A.InvalidInputError, match=r"gains\.json.*phi"):
        read_gains_file(path)


def test_afbdsc_gains_written_for_slotine_li_are_refused(tmp_path):
    with pytest.raises(A.InvalidInputError, match="holds SlotineLiGains and no settings"):
        write_gains_file(tmp_path / "g.json", A.AfbdscGains(), A.AfbdscSettings(), "slotine_li")


def test_a_controller_without_gains_to_hold_is_refused(tmp_path):
    with pytest.raises(A.InvalidInputError, match="no gains a file holds"):
        write_gains_file(tmp_path / "g.json", A.AfbdscGains(), A.AfbdscSettings(), "pd_gravity")


@pytest.mark.parametrize(("name", "gains"), CASES)
def test_track_from_the_command_line_runs_the_file_as_the_library_does(tmp_path, name, gains):
    from afbdsc_nlink.cli import main

    path = write_gains_file(tmp_path / "g.json", gains, None, name)
    out = tmp_path / "out"
    argv = ["track", "--robot", "two_link", "--controllers", name, "--gains", str(path),
            "--duration", "1.2", "--torque-limit", "none", "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    saved = A.TrackingResult.load(next(out.rglob("*.npz")))
    by_hand = A.track("two_link", None, 1.2, controller=A.ControllerSpec(name, options=vars(gains)))
    assert (saved.tau == by_hand.tau).all()
