"""Every public constructor, given random wrong types and values: our error naming the field,
or a valid object that runs. Never a foreign exception.

Hypothesis draws one field at a time from a pool of kinds (None, bools, integers, floats with
NaN and infinities, text, bytes, lists, tuples, dicts, arrays, an object); every other field
keeps its default. A value that is accepted is run: a controller built and one closed-loop
run of 5 control periods on the two-link arm. The examples are few (the suite's time), the
kinds are many: Hypothesis keeps the failing ones in its database and shrinks them.
"""

import dataclasses
import math
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import afbdsc_nlink as A
from afbdsc_nlink.tuning.space import DEFAULT_SPACE, resolve_space

#: Examples per constructor: under a minute for the whole file on a loaded 2-core machine.
EXAMPLES = 60

#: A few control periods: enough to run every part of the loop once.
STEPS = 5

VALUES = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**6), 10**6),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=8),
    st.binary(max_size=4),
    st.lists(st.floats(-1e3, 1e3), max_size=4),
    st.tuples(st.floats(-10, 10), st.floats(-10, 10)),
    st.tuples(st.text(max_size=3), st.text(max_size=3)),
    st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
    st.builds(lambda v: np.full(2, v), st.floats(-1e3, 1e3)),
    st.just(object()),
)

SETTINGS = settings(
    max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)


@pytest.fixture(scope="module")
def robot():
    return A.load_robot("two_link")


def run_briefly(robot, **kwargs):
    """A run of :data:`STEPS` periods; one that diverges (a huge gain) has run: None."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a valid but odd value may warn (a short run, ...)
        try:
            return A.track(robot, None, STEPS * 1e-3, t_settle=0.0, **kwargs)
        except A.DivergenceError:  # the project's own: a valid controller that diverged
            return None


#: How a message may name a field besides by its own name: a spec's ``name`` is its
#: controller; the initial error a run refuses is said of the run's ``q0``.
ALIASES = {"name": ("controller",), "q0_error": ("q0",)}


def named(exc, field):
    said = str(exc)
    return any(n in said for n in (field, *ALIASES.get(field, ())))


def accepted_or_named(build, field, value):
    """``build()`` or None when refused with our error naming ``field``."""
    try:
        return build()
    except A.InvalidInputError as exc:
        said = str(exc)
        assert any(n in said for n in (field, *ALIASES.get(field, ()))), (
            f"{field}={value!r}: {said}"
        )
        return None


def names(cls):
    return [f.name for f in dataclasses.fields(cls) if f.init]


@SETTINGS
@given(field=st.sampled_from(names(A.AfbdscGains)), value=VALUES)
def test_gains(robot, field, value):
    gains = accepted_or_named(lambda: A.AfbdscGains(**{field: value}), field, value)
    if gains is not None:
        try:
            run_briefly(robot, gains=gains)
        except A.InvalidInputError as exc:  # valid alone, refused for this robot: named
            assert field in str(exc) or "joint" in str(exc), f"{field}={value!r}: {exc}"


@SETTINGS
@given(field=st.sampled_from(names(A.AfbdscSettings)), value=VALUES)
def test_settings(robot, field, value):
    made = accepted_or_named(lambda: A.AfbdscSettings(**{field: value}), field, value)
    if made is not None:
        limit = "urdf" if made.anti_windup is not None else None
        try:
            run_briefly(robot, settings=made, torque_limit=limit)
        except A.InvalidInputError as exc:
            assert named(exc, field), f"{field}={value!r}: {exc}"


@SETTINGS
@given(field=st.sampled_from(names(A.Timing)), value=VALUES)
def test_timing(robot, field, value):
    timing = accepted_or_named(lambda: A.Timing(**{field: value}), field, value)
    if (
        timing is not None
        and 1e-4 <= timing.dt <= 0.1
        and timing.dt / (timing.plant_dt or timing.dt) <= 100
    ):
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                A.track(robot, None, 20 * timing.dt, timing=timing)
        except A.DivergenceError:  # the project's own: a run that diverged has run
            pass
        except A.InvalidInputError as exc:  # a horizon of another grid, a window after it
            assert field in str(exc) or "duration" in str(exc) or "t_settle" in str(exc), exc


@SETTINGS
@given(field=st.sampled_from(names(A.Uncertainty)), value=VALUES)
def test_uncertainty(robot, field, value):
    made = accepted_or_named(lambda: A.Uncertainty(**{field: value}), field, value)
    if made is not None:
        try:
            run_briefly(robot, uncertainty=made)
        except A.InvalidInputError as exc:
            assert named(exc, field), f"{field}={value!r}: {exc}"


@SETTINGS
@given(field=st.sampled_from(["name", "gains", "settings", "options", "label"]), value=VALUES)
def test_controller_spec(robot, field, value):
    kwargs = {"name": "afbdsc", field: value}
    spec = accepted_or_named(lambda: A.ControllerSpec(**kwargs), field, value)
    if spec is not None:
        try:
            spec.build(robot, 1e-3, None)
        except A.InvalidInputError as exc:
            assert field in str(exc) or "option" in str(exc), f"{field}={value!r}: {exc}"


@SETTINGS
@given(field=st.sampled_from(sorted(DEFAULT_SPACE)), value=VALUES)
def test_tune_space(field, value):
    space = accepted_or_named(lambda: resolve_space({field: value}, 1e-3), field, value)
    if space is not None:
        entry = space[field]
        assert (
            isinstance(entry, tuple | list) or not isinstance(entry, float) or math.isfinite(entry)
        )
