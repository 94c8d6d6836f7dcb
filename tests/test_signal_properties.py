"""Sensing and Actuation, given random wrong types and values: our error naming the field, or
a valid object that runs (5 control periods on the two-link arm), never a foreign exception.

The pool of kinds and the run are those of ``test_constructor_properties``.
"""

import pytest
from hypothesis import given
from hypothesis import strategies as st

import afbdsc_nlink as A
from test_constructor_properties import SETTINGS, VALUES, names, run_briefly


@pytest.fixture(scope="module")
def robot():
    return A.load_robot("two_link")


def made_or_refused(cls, field, value):
    """``cls(field=value)``, or None when refused with our error whose ``.field`` is ``field``."""
    try:
        return cls(**{field: value})
    except A.InvalidInputError as exc:
        assert exc.field == field and field in str(exc), f"{field}={value!r}: {exc!r}"
        return None


def runs_or_names(robot, where, made, field, value):
    """A run with it; a refusal only for this robot or horizon, naming the field."""
    try:
        run_briefly(robot, **{where: made})
    except A.InvalidInputError as exc:
        assert exc.field in (field, f"{where}.{field}"), f"{field}={value!r}: {exc!r}"


@SETTINGS
@given(field=st.sampled_from(names(A.Sensing)), value=VALUES)
def test_sensing(robot, field, value):
    made = made_or_refused(A.Sensing, field, value)
    if made is not None:
        runs_or_names(robot, "sensing", made, field, value)


@SETTINGS
@given(field=st.sampled_from(names(A.Actuation)), value=VALUES)
def test_actuation(robot, field, value):
    made = made_or_refused(A.Actuation, field, value)
    if made is not None:
        runs_or_names(robot, "actuation", made, field, value)
