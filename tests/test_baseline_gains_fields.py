"""The baselines' gains (Slotine–Li, sliding mode) name the field a bad value is in."""

import dataclasses

import pytest

import afbdsc_nlink as A
from afbdsc_nlink._validate import field_info
from afbdsc_nlink.control.sliding_mode import SlidingMode, SlidingModeGains
from afbdsc_nlink.control.slotine_li import SlotineLi, SlotineLiGains


def _bad_values(cls):
    """(field, a value its metadata refuses) for every field of ``cls``."""
    out = []
    for info in field_info(cls):
        if isinstance(info.default, bool):
            out.append((info.name, 1))  # a bool field takes True or False only
        elif info.strict:
            out.append((info.name, info.minimum))  # the minimum itself is refused
        else:
            out.append((info.name, info.minimum - 1.0))
    return out


CASES = [(SlotineLiGains, SlotineLi, *bad) for bad in _bad_values(SlotineLiGains)] + [
    (SlidingModeGains, SlidingMode, *bad) for bad in _bad_values(SlidingModeGains)
]


def test_every_field_of_the_baseline_gains_is_described_for_the_validator():
    # The reader (field_info) sees every field, each with a unit, a help line and a bound.
    for cls in (SlotineLiGains, SlidingModeGains):
        assert [i.name for i in field_info(cls)] == [f.name for f in dataclasses.fields(cls)]
        for f in dataclasses.fields(cls):
            assert set(f.metadata) == {"unit", "help", "minimum", "strict"}


@pytest.mark.parametrize(("cls", "controller", "name", "value"), CASES)
def test_a_bad_gain_names_its_field(cls, controller, name, value):
    with pytest.raises(A.InvalidInputError, match=rf"{cls.__name__}\.{name} must be") as info:
        cls(**{name: value})
    assert info.value.field == name
    assert info.value.value == value


@pytest.mark.parametrize(("cls", "controller", "name", "value"), CASES)
def test_a_bad_gain_of_a_controller_is_under_gains(cls, controller, name, value, ur5):
    with pytest.raises(A.InvalidInputError, match=rf"{cls.__name__}\.{name} must be") as info:
        controller(ur5, **{name: value})
    assert info.value.field == f"gains.{name}"


def test_a_leakage_against_the_period_names_its_gain(ur5):
    with pytest.raises(A.InvalidInputError, match="leakage < 1/dt") as info:
        SlotineLi(ur5, leakage=2000.0, dt=1e-3)
    assert info.value.field == "gains.leakage"


def test_a_bad_gain_given_as_a_controller_option_to_track_names_its_field():
    spec = A.ControllerSpec("sliding_mode", options={"phi": 0.0})
    with pytest.raises(A.InvalidInputError, match=r"SlidingModeGains\.phi") as info:
        A.track("two_link", None, 0.01, controller=spec, t_settle=0.0)
    assert info.value.field == "gains.phi"


def test_gains_beside_their_fields_are_refused_naming_gains(ur5):
    with pytest.raises(A.InvalidInputError, match="not both") as info:
        SlotineLi(ur5, gains=SlotineLiGains(), kd=3.0)
    assert info.value.field == "gains"
