"""A gains file merged with the fields a caller changes: the shorthands every verb takes."""

import dataclasses

import pytest

import afbdsc_nlink as A
from afbdsc_nlink.control import SlotineLiGains
from afbdsc_nlink.tuning.gains_file import gains_shorthands, write_gains_file

TUNED = A.AfbdscGains(k1=80.0, k2=(30.0, 35.0), tau_f=0.02, gamma1=0.05, gamma2=0.05, d0=0.5)
SETTINGS = A.AfbdscSettings(robust="tanh", epsilon=0.05, universe="limits")


@pytest.fixture
def gains_file(tmp_path):
    return write_gains_file(tmp_path / "g.json", TUNED, SETTINGS)


def test_without_a_file_or_a_change_the_defaults_are_kept():
    assert gains_shorthands(None, ["afbdsc"]) == {}


def test_a_change_overrides_the_file_and_keeps_its_other_values(gains_file):
    got = gains_shorthands(gains_file, ["afbdsc"], gains={"k1": 120.0}, settings={"epsilon": 0.1})
    assert got == {
        "gains": TUNED.replace(k1=120.0),
        "settings": dataclasses.replace(SETTINGS, epsilon=0.1),
    }


def test_changes_alone_are_the_dataclasses_of_their_fields():
    got = gains_shorthands(None, ["afbdsc"], gains={"k1": 200.0}, settings={"robust": "sat"})
    assert got == {"gains": A.AfbdscGains(k1=200.0), "settings": A.AfbdscSettings(robust="sat")}


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"gains": {"tau_f": -1.0}}, "gains.tau_f"),
        ({"settings": {"epsilon": -1.0}}, "settings.epsilon"),
    ],
)
def test_a_refused_change_names_its_field(gains_file, change, field):
    with pytest.raises(A.InvalidInputError) as info:
        gains_shorthands(gains_file, ["afbdsc"], **change)
    assert info.value.field == field


def test_a_file_for_a_controller_the_run_lacks_names_the_gains_shorthand(gains_file):
    with pytest.raises(A.InvalidInputError, match="holds the gains of afbdsc, which is not one"):
        gains_shorthands(gains_file, ["pd_gravity"])
    with pytest.raises(A.InvalidInputError, match="No gains file") as info:
        gains_shorthands(gains_file.with_name("none.json"), ["afbdsc"])
    assert info.value.field == "gains"


def test_a_file_of_its_own_gains_class_becomes_options_a_change_overrides(tmp_path):
    own = SlotineLiGains(lam=7.5, kd=30.0)
    path = write_gains_file(tmp_path / "g.json", own, None, controller="slotine_li")
    got = gains_shorthands(path, ["slotine_li"], options={"slotine_li": {"kd": 12.0}})
    changed = dataclasses.asdict(dataclasses.replace(own, kd=12.0))
    assert got == {"controller_options": {"slotine_li": changed}}


def test_track_runs_the_merge_as_it_runs_the_dataclasses(gains_file):
    own = gains_shorthands(gains_file, ["afbdsc"], gains={"k1": 120.0})
    merged = A.track("two_link", None, 0.05, **own)
    direct = A.track("two_link", None, 0.05, gains=TUNED.replace(k1=120.0), settings=SETTINGS)
    assert (merged.q == direct.q).all() and (merged.tau == direct.tau).all()


@pytest.mark.parametrize(
    ("change", "field", "named", "taken"),
    [
        ({"gains": {"k9": 1.0}}, "gains.k9", "AfbdscGains has no field 'k9'", "tau_f"),
        ({"settings": {"epsilonx": 1.0}}, "settings.epsilonx", "no field 'epsilonx'", "robust"),
    ],
)
@pytest.mark.parametrize("with_file", [False, True])
def test_an_unknown_field_is_refused_naming_it_and_the_fields_taken(
    gains_file, change, field, named, taken, with_file
):
    with pytest.raises(A.InvalidInputError, match=named) as info:
        gains_shorthands(gains_file if with_file else None, ["afbdsc"], **change)
    assert info.value.field == field and taken in str(info.value)  # the fields it takes
