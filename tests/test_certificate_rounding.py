"""certify in floating point: the bound at tiny and huge rates, and logs it must refuse."""

import json
import math
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import afbdsc_nlink as A
from afbdsc_nlink.paper.preset import PAPER_GAINS, PAPER_REFERENCE
from afbdsc_nlink.theorem import ErrorBound

#: The bound against a value computed without cancellation: a few ulp of a product, a
#: quotient and a square root (expm1 and exp are within 1 ulp each); 1e-15 relative.
ULPS = 1e-15

#: ‖e‖ <= sqrt(2C) and the bound at t0 is sqrt(2C(t0)): equal up to the rounding of a sum of
#: squares and a square root, a few ulp; 1e-12 relative leaves room and catches any slack.
ROUNDING = 1e-12


def test_a_tiny_rate_keeps_the_bound_of_the_growing_term():
    # C̄(1) = (1 - e^{-2e-18}) / 4e-18 = 0.5 - 5e-19: the bound is 1 rad, not C(0) = 0.
    assert ErrorBound(0.0, 1e-18, 0.0)(1.0) == pytest.approx(1.0, rel=ULPS)


@pytest.mark.parametrize("r", [1e-18, 1e-9, 1e-3])
def test_the_bound_at_small_rates_is_the_series_value(r):
    t = 2.0
    x = 2.0 * r * t  # 1 - e^{-x} = x - x²/2 + x³/6 - ..., exact enough at x <= 4e-3 to x⁵
    series = x - x**2 / 2 + x**3 / 6 - x**4 / 24 + x**5 / 120
    expected = math.sqrt(2.0 * series / (4.0 * r))
    assert float(ErrorBound(0.0, r, 0.0)(t)) == pytest.approx(expected, rel=ULPS)


def test_a_huge_rate_gives_the_ultimate_bound_and_the_short_time_value():
    bound = ErrorBound(0.0, 1e6, 0.25)
    assert float(bound(1.0)) == pytest.approx(bound.ultimate, rel=ULPS)  # e^{-2e6} = 0
    t = 1e-12  # x = 2e-6: 1 - e^{-x} loses 10 digits to cancellation, expm1 none
    x = 2.0 * 1e6 * t
    c = 0.25 * math.exp(-x) + (x - x**2 / 2 + x**3 / 6) / 4e6
    assert float(bound.c_bar(t)) == pytest.approx(c, rel=ULPS)


def test_the_bound_never_falls_below_its_start_before_it_decays():
    bound = ErrorBound(0.0, 1e-18, 0.02)
    times = np.array([0.0, 1e-9, 1.0, 1e3])
    values = bound(times)
    assert np.all(np.diff(values) >= 0.0)  # C(t0) < 1/(4r): the bound grows towards it
    assert values[0] == pytest.approx(math.sqrt(0.04), rel=ULPS)


@pytest.fixture(scope="module")
def short_run():
    return A.track("two_link", PAPER_REFERENCE, 0.05, model_error=0.2)


def copy_of(result, **arrays):
    fields = {k: getattr(result, k).copy() for k in result._ARRAYS}
    fields.update(arrays)
    return A.TrackingResult(**fields, info=json.loads(json.dumps(result.info, default=str)))


@pytest.mark.parametrize("count", [1, 2])
def test_a_run_of_fewer_than_three_samples_is_refused(short_run, count):
    with pytest.raises(A.InvalidInputError, match="at least 3 logged samples"):
        A.certify(short_run.truncated(count))


@pytest.mark.parametrize("name", ["t", "q", "dq", "q_d", "dq_d", "tau"])
def test_nan_in_a_logged_array_is_refused_naming_it_and_the_sample(short_run, name):
    values = getattr(short_run, name).copy()
    values[7] = np.nan
    with pytest.raises(A.InvalidInputError, match=rf"result\.{name} is not finite at sample 7"):
        A.certify(copy_of(short_run, **{name: values}))


def test_times_that_do_not_increase_are_refused(short_run):
    t = short_run.t.copy()
    t[5] = t[4]
    with pytest.raises(A.InvalidInputError, match=r"result.t\[5\]"):
        A.certify(copy_of(short_run, t=t))


@pytest.mark.parametrize("value", ["abc", None, True, [1.0, "x"], float("nan"), {"a": 1}])
def test_a_saved_result_whose_gain_was_edited_is_refused_naming_it(short_run, tmp_path, value):
    path = short_run.save(tmp_path / "run.npz")
    loaded = A.TrackingResult.load(path)
    loaded.info["gains"]["k2"] = value
    with pytest.raises(A.InvalidInputError, match=r"\['k2'\]"):
        A.certify(loaded)


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    k1=st.floats(3.0, 100.0),
    k2=st.floats(3.0, 40.0),
    tau_f=st.floats(0.005, 0.05),
    inertia=st.floats(0.6, 1.5),
    disturbance=st.floats(0.0, 1.5),
    friction=st.floats(0.0, 0.5),
    q0_error=st.floats(-0.1, 0.1),
    duration=st.sampled_from([0.3, 0.6]),
)
def test_a_given_bound_is_never_below_the_measured_error(
    k1, k2, tau_f, inertia, disturbance, friction, q0_error, duration
):
    gains = PAPER_GAINS.replace(k1=k1, k2=k2, tau_f=tau_f)
    plant = A.Uncertainty(inertia_scale=inertia, disturbance=disturbance,
                          viscous_friction=friction, q0_error=q0_error)  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", A.TorqueLimitWarning)
        res = A.track("two_link", PAPER_REFERENCE, duration, gains=gains, uncertainty=plant)
    cert = A.certify(res)
    if cert.holds_from is None:
        return
    after = cert.t >= cert.holds_from
    assert np.all(cert.bound(cert.t[after]) >= cert.e_norm[after] * (1.0 - ROUNDING)), res.info
