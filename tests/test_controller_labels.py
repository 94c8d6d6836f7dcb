"""A controller's label: two specs of one controller side by side in one study."""

import warnings

import pytest

import afbdsc_nlink as A
from afbdsc_nlink.control.spec import ControllerSpec
from afbdsc_nlink.study import Uncertainty, sweep

FIELDS = ("inertia_scale", "payload", "disturbance", "viscous_friction", "coulomb_friction",
          "q0_error")  # fmt: skip
PAPER = ControllerSpec("afbdsc", label="afbdsc, paper gains")
FAST = ControllerSpec("afbdsc", gains=A.AfbdscGains(k1=80.0), label="afbdsc, k1 = 80")


def test_two_labelled_specs_of_one_controller_are_rows_of_their_own(two_link, tmp_path):
    ref = A.default_reference(two_link)
    u = Uncertainty(inertia_scale=(1.0, 1.4), disturbance=(0.0, 1.0))
    kw = dict(runs=3, uncertainty=u, controllers=[PAPER, FAST], workers=1, progress=False,
              t_settle=0.5)  # fmt: skip
    study = sweep(two_link, ref, 1.0, store=tmp_path / "store", **kw)
    assert study.info["controllers"] == ["afbdsc, paper gains", "afbdsc, k1 = 80"]
    assert study.info["controller_specs"]["afbdsc, k1 = 80"]["gains"]["k1"] == 80.0
    assert list(study.summary().index) == ["afbdsc, paper gains", "afbdsc, k1 = 80"]
    for spec in (PAPER, FAST):
        rows = study.table[study.table["controller"] == spec.key]
        assert len(rows) == 3
        for _, row in rows.iterrows():  # each row is track of its plant with its own spec
            plant = Uncertainty(**{f: float(row[f]) for f in FIELDS})
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", A.TorqueLimitWarning)
                one = A.track(two_link, ref, 1.0, uncertainty=plant, controller=spec,
                              t_settle=0.5)  # fmt: skip
            assert max(one.metrics["max_abs_error"]) == row["max_abs_error"]
    again = sweep(two_link, ref, 1.0, store=tmp_path / "store", **kw)  # resumed from the store
    assert again.table.equals(study.table)


def test_two_specs_of_one_controller_without_labels_are_refused_saying_how(two_link):
    with pytest.raises(A.InvalidInputError, match="label="):
        sweep(two_link, None, 1.5, runs=1, workers=1, progress=False,
              controllers=[ControllerSpec("afbdsc"), ControllerSpec("afbdsc")])  # fmt: skip


def test_a_label_that_repeats_a_name_is_refused(two_link):
    with pytest.raises(A.InvalidInputError, match="twice"):
        sweep(two_link, None, 1.5, runs=1, workers=1, progress=False,
              controllers=["bafc", ControllerSpec("afbdsc", label="bafc")])  # fmt: skip


@pytest.mark.parametrize("label", ["", "   ", "two\nlines", 3])
def test_a_label_must_be_a_non_empty_line(label):
    with pytest.raises(A.InvalidInputError, match="label must be"):
        ControllerSpec("afbdsc", label=label)


def test_an_unlabelled_spec_describes_itself_as_before():
    # A study's store key and info come from describe(): an unlabelled spec adds no key.
    assert "label" not in ControllerSpec("afbdsc").describe()
    assert FAST.describe()["label"] == "afbdsc, k1 = 80"
    assert FAST.key == "afbdsc, k1 = 80" and ControllerSpec("bafc").key == "bafc"
    assert "label='afbdsc, k1 = 80'" in repr(FAST)
