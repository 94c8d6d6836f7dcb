"""The law with its temporaries in buffers (control.fused) gives the plain law's bits.

Each case steps two copies of one law state through the same random samples, one by the
plain functions of ``control.law`` and one by ``FusedLaw``, and asks for equality to the last
bit (``np.array_equal``): of ``u``, ``α``, ``α̇``, ``s``, ``ψ`` and of the state afterwards.
"""

from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.control.fused import FusedLaw, fusable
from afbdsc_nlink.control.law import LawState, advance, control
from afbdsc_nlink.sim.integrators import RK4

SAMPLES = 6  # the first sample (α(0) = x̄₂) and five with a history


def _law(settings: A.AfbdscSettings, controller: str = "afbdsc"):
    robot = A.load_chain(4)
    return A.make_controller(controller, robot, settings=settings)


def _states(rng: np.random.Generator, batch: tuple[int, ...], n: int):
    shape = (*batch, n)
    return (rng.normal(0, 0.3, shape), rng.normal(0, 1.0, shape), rng.normal(0, 0.3, n),
            rng.normal(0, 1.0, n), rng.normal(0, 5.0, n))  # fmt: skip


def _same_state(a: LawState, b: LawState) -> None:
    for name in ("alpha", "dq_prev", "theta", "s", "u"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert a.k == b.k


@pytest.mark.parametrize("batch", [(), (5,)], ids=["one run", "batch of 5"])
@pytest.mark.parametrize(
    ("controller", "settings"),
    [
        ("afbdsc", A.AfbdscSettings()),
        ("bafc", A.AfbdscSettings()),
        ("afbdsc", A.AfbdscSettings(robust="tanh", acceleration="reference")),
        ("afbdsc", A.AfbdscSettings(robust="sat", acceleration="none", leakage=0.5)),
        ("afbdsc", A.AfbdscSettings(theta_max=0.01)),
    ],
    ids=["paper", "bafc", "tanh, reference q̈", "saturation, one network, leakage", "theta_max"],
)
def test_fused_law_is_the_plain_law_bit_for_bit(batch, controller, settings):
    ctrl = _law(settings, controller)
    p = ctrl.params
    assert fusable(p)
    fused = FusedLaw(p)
    plain_state = LawState.zeros(p, batch)
    fused_state = LawState.zeros(p, batch)
    rng = np.random.default_rng(7)
    for _ in range(SAMPLES):
        q, dq, q_d, dq_d, ddq_d = _states(rng, batch, p.n)
        want = control(p, plain_state, q, dq, q_d, dq_d, ddq_d)
        got = fused.control(fused_state, q, dq, q_d, dq_d, ddq_d)
        for a, b in zip(want, got, strict=True):
            assert np.array_equal(a, b)
        advance(p, plain_state, want, dq)
        fused.advance(fused_state, got, dq)
        _same_state(plain_state, fused_state)


def test_fused_law_follows_a_new_weight_array():
    """After the state's weights are replaced (a batch's keep), the fused law reads the new ones."""
    ctrl = _law(A.AfbdscSettings())
    p = ctrl.params
    fused = FusedLaw(p)
    rng = np.random.default_rng(3)
    plain_state, fused_state = LawState.zeros(p, (4,)), LawState.zeros(p, (4,))
    for k in range(3):
        q, dq, q_d, dq_d, ddq_d = _states(rng, (4,) if k < 2 else (2,), p.n)
        if k == 2:  # two runs dropped: new arrays in both states
            plain_state.keep(np.array([0, 3]))
            fused_state.keep(np.array([0, 3]))
        want = control(p, plain_state, q, dq, q_d, dq_d, ddq_d)
        got = fused.control(fused_state, q, dq, q_d, dq_d, ddq_d)
        assert np.array_equal(want[0], got[0])
        advance(p, plain_state, want, dq)
        fused.advance(fused_state, got, dq)
        _same_state(plain_state, fused_state)


def test_fused_law_pickles_into_fresh_buffers():
    ctrl = _law(A.AfbdscSettings())
    fused = FusedLaw(ctrl.params)
    rng = np.random.default_rng(1)
    sample = _states(rng, (), ctrl.n)
    st = LawState.zeros(ctrl.params)
    first = fused.control(copy.deepcopy(st), *sample)[0]
    again = pickle.loads(pickle.dumps(fused)).control(copy.deepcopy(st), *sample)[0]
    assert np.array_equal(first, again)


def test_coupled_networks_take_the_plain_law():
    two_link = A.make_controller("afbdsc", A.load_robot("two_link"))
    assert two_link.params.structure == "coupled"
    assert not fusable(two_link.params)
    with pytest.raises(ValueError, match="per_joint"):
        FusedLaw(two_link.params)


def test_rk4_is_the_textbook_step_bit_for_bit():
    """The buffered RK4 (its scalars as arrays) against the formula written with floats."""
    rng = np.random.default_rng(5)
    x = rng.normal(size=(2, 3, 4))
    tau = rng.normal(size=(3, 4))

    def accel(t, q, dq, tau):
        return np.sin(q) * tau - 0.3 * dq + t

    t, h = 0.37, 1e-3
    k1 = np.stack((x[1], accel(t, x[0], x[1], tau)))
    y = x + h / 2 * k1
    k2 = np.stack((y[1], accel(t + h / 2, y[0], y[1], tau)))
    y = x + h / 2 * k2
    k3 = np.stack((y[1], accel(t + h / 2, y[0], y[1], tau)))
    y = x + h * k3
    k4 = np.stack((y[1], accel(t + h, y[0], y[1], tau)))
    want = x + h / 6.0 * (k1 + 2.0 * (k2 + k3) + k4)
    rk4 = RK4()
    assert np.array_equal(rk4.step(accel, t, x, h, tau), want)
    assert np.array_equal(rk4.step(accel, t, x, 2 * h, tau), RK4().step(accel, t, x, 2 * h, tau))
