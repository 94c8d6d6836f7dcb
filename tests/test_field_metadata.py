"""User-facing numeric fields carry unit, help and bounds in their metadata, read in one place."""

import dataclasses

import pytest

import afbdsc_nlink as A
from afbdsc_nlink._validate import check_numbers, field_info, meta

#: The keys of every user-facing numeric field's metadata (the convention of every branch).
KEYS = {"unit", "help", "minimum", "strict"}


@pytest.mark.parametrize("cls", [A.AfbdscGains, A.Timing, A.Search])
def test_every_numeric_field_carries_unit_help_and_bounds(cls):
    numeric = [f for f in dataclasses.fields(cls) if f.name not in ("space", "prune",
                                                                    "study_name")]  # fmt: skip
    for f in numeric:
        assert set(f.metadata) == KEYS, (cls.__name__, f.name)
        assert f.metadata["help"] and "\n" not in f.metadata["help"]


def test_the_reader_gives_each_gain_its_default_and_bound():
    infos = {i.name: i for i in field_info(A.AfbdscGains)}
    assert {k: i.default for k, i in infos.items()} == dataclasses.asdict(A.AfbdscGains())
    assert (infos["tau_f"].unit, infos["tau_f"].bound) == ("s", "> 0")
    assert infos["d0"].bound == ">= 0"


@pytest.mark.parametrize(
    ("make", "field"),
    [(lambda: A.AfbdscGains(k2=0.0), "k2"), (lambda: A.AfbdscGains(sigma1=-1e-9), "sigma1"),
     (lambda: A.AfbdscSettings(leakage=-1.0), "leakage"),
     (lambda: A.AfbdscSettings(epsilon=0.0), "epsilon"),
     (lambda: A.Timing(t_settle=-1), "t_settle")],
)  # fmt: skip
def test_a_value_at_or_past_its_bound_is_refused_naming_the_field(make, field):
    with pytest.raises(A.InvalidInputError) as info:
        make()
    assert info.value.field == field


def test_check_numbers_reads_the_bound_of_a_class_of_ones_own():
    @dataclasses.dataclass(frozen=True)
    class Rates:
        rate: float = dataclasses.field(default=1.0, metadata=meta("a rate", "1/s", 0.0))

        def __post_init__(self):
            check_numbers(self)

    assert Rates(2.0).rate == 2.0
    with pytest.raises(A.InvalidInputError, match=r"rate must be a finite number > 0 1/s") as info:
        Rates(0.0)
    assert (info.value.field, info.value.value) == ("rate", 0.0)
