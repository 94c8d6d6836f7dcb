"""The AFBDSC's refusals that depend on the run (its dt, its torque limit) name their field."""

import pytest

import afbdsc_nlink as A


def test_a_filter_shorter_than_the_control_period_names_gains_tau_f(two_link):
    with pytest.raises(A.InvalidInputError, match="tau_f >= dt") as info:
        A.AFBDSC(two_link, gains=A.AfbdscGains(tau_f=5e-4), dt=1e-3)
    assert info.value.field == "gains.tau_f" and info.value.value == 5e-4


def test_an_anti_windup_without_a_torque_limit_names_torque_limit(two_link):
    settings = A.AfbdscSettings(anti_windup="conditional")
    with pytest.raises(A.InvalidInputError, match="acts on the actuators' limits") as info:
        A.AFBDSC(two_link, settings=settings, dt=1e-3)
    assert info.value.field == "torque_limit"
