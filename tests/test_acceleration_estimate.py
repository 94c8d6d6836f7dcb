"""The q̈ the AFBDSC's φ̂² sees: a difference of q̇, that difference low-passed, or q̈_d."""

import numpy as np
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.control.spec import ControllerSpec
from afbdsc_nlink.errors import InvalidInputError

DT = 1e-3


def _estimates(robot, settings, dq):
    """The ``q̈`` each sample's control used, for the velocities ``dq`` ``(K, n)``."""
    ctrl = ControllerSpec("afbdsc", settings=settings).build(robot, DT)
    ctrl.reset()
    zero = np.zeros(robot.n)
    out = []
    from afbdsc_nlink.control.law import network_acceleration

    for k, v in enumerate(dq):
        out.append(network_acceleration(ctrl.params, ctrl.state, v, zero).copy())
        ctrl.torque(k * DT, zero, v, zero, zero, zero)
    return np.array(out)


def test_the_filtered_difference_is_the_difference_low_passed_at_its_cutoff(two_link):
    dq = np.random.default_rng(0).normal(0.0, 1e-2, (300, 2))
    f_c = 20.0
    got = _estimates(two_link, A.AfbdscSettings(acceleration="filtered_difference",
                                                acceleration_cutoff=f_c), dq)  # fmt: skip
    a = DT / (DT + 1 / (2 * np.pi * f_c))
    want = np.zeros_like(dq)
    for k in range(1, len(dq)):
        want[k] = a * ((dq[k] - dq[k - 1]) / DT) + (1 - a) * want[k - 1]
    assert np.array_equal(got, want)


def test_under_velocity_noise_the_filter_cuts_the_estimates_noise(two_link):
    dq = np.random.default_rng(1).normal(0.0, 1e-2, (3000, 2))
    raw = _estimates(two_link, A.AfbdscSettings(acceleration="finite_difference"), dq)
    low = _estimates(two_link, A.AfbdscSettings(acceleration="filtered_difference"), dq)
    # White q̇ noise σ: the difference has std √2 σ / dt = 14 rad/s²; filtered far less.
    assert np.std(raw[1:]) == pytest.approx(np.sqrt(2) * 1e-2 / DT, rel=0.05)
    assert np.std(low[1:]) < 0.5 * np.std(raw[1:])


def test_a_cutoff_must_be_positive():
    with pytest.raises(InvalidInputError, match="acceleration_cutoff"):
        A.AfbdscSettings(acceleration="filtered_difference", acceleration_cutoff=0.0)
