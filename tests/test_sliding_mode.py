"""Sliding mode with a boundary layer: its nominal term, the bound on chattering, batches."""

import dataclasses

import numpy as np
import pinocchio as pin
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.control.batch import batched
from afbdsc_nlink.control.sliding_mode import TUNE_SPACE, SlidingMode, SlidingModeGains
from afbdsc_nlink.model.batch import BatchDynamics

#: The nominal term against M q̈_r + C q̇_r + g by other algorithms (crba, Coriolis matrix,
#: gravity), relative to the largest torque: rounding only (1e-16 measured).
RELATIVE = 1e-10


def test_inside_the_layer_at_zero_s_the_torque_is_m_ddq_r_plus_c_dq_r_plus_g(panda, rng):
    # With k sat(s/φ) = 0 (s = 0: q̇ = q̇_r) the law is the nominal Slotine–Li term.
    ctrl = SlidingMode(panda)
    lam = ctrl.gains.lam
    q, q_d = rng.uniform(-1, 1, (2, 7))
    dq_d, ddq_d = rng.normal(size=(2, 7))
    dq_r = dq_d - lam * (q - q_d)
    dq = dq_r  # s = 0
    tau = ctrl.torque(0.0, q, dq, q_d, dq_d, ddq_d)
    model, data = panda.model, panda.model.createData()
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    C = pin.computeCoriolisMatrix(model, data, q, dq)
    g = pin.computeGeneralizedGravity(model, data, q)
    want = M @ (ddq_d - lam * (dq - dq_d)) + C @ dq_r + g
    assert np.max(np.abs(tau - want)) <= RELATIVE * np.max(np.abs(want))


def _run(robot, phi, duration=3.0):
    with np.errstate(all="ignore"):
        return A.track(
            robot, A.default_reference(robot), duration, controller="sliding_mode",
            controller_options={"phi": phi}, model_error=0.2, disturbance=0.5,
        )  # fmt: skip


def test_the_boundary_layer_bounds_the_chattering(two_link):
    # Documented (control/sliding_mode.py): inside the layer the robust acceleration moves by
    # at most k |Δs| / φ per sample, not the 2k of a flipping sign. On a plant with a 20 %
    # model error and the paper's disturbance, after 1 s: with the default φ the surface stays
    # in the layer (|s| <= φ, so |e| <= φ/Λ) and τ moves by far less than a sign law's jumps.
    gains = SlidingModeGains()
    smooth = _run(two_link, gains.phi)
    after = smooth.t >= 1.0
    e = (smooth.q - smooth.q_d)[after]
    assert np.max(np.abs(e)) <= gains.phi / gains.lam
    jumps = np.max(np.abs(np.diff(smooth.tau[after], axis=0)))
    sign_like = _run(two_link, 1e-6)
    sign_jumps = np.max(np.abs(np.diff(sign_like.tau[sign_like.t >= 1.0], axis=0)))
    assert jumps < 0.01 * sign_jumps


def test_a_batch_is_each_run_alone_to_the_last_bit(panda):
    limit = 0.3 * np.asarray(panda.effort_limit)
    ctrl = A.make_controller("sliding_mode", panda, torque_limit=limit)
    form = batched(ctrl, BatchDynamics(panda))
    rng = np.random.default_rng(5)
    states = rng.uniform(-1, 1, (10, 2, 3, 7))
    refs = rng.normal(size=(10, 3, 7))
    form.reset(3)
    for k in range(10):
        batch = form.torque(k * 1e-3, states[k, 0], states[k, 1], *refs[k])
        for b in range(3):
            one = ctrl.torque(k * 1e-3, states[k, 0, b], states[k, 1, b], *refs[k])
            assert np.array_equal(one, batch[b])


@pytest.mark.parametrize(
    ("changes", "words"),
    [
        ({"phi": 0.0}, r"SlidingModeGains.phi must be a finite number > 0 rad/s, got 0.0"),
        ({"k": "5"}, r"SlidingModeGains.k must be a finite number > 0 rad/s², got '5'"),
        ({"lam": float("inf")}, r"SlidingModeGains.lam must be a finite number > 0"),
    ],
)
def test_bad_gains_are_refused_by_name(changes, words):
    with pytest.raises(A.InvalidInputError, match=words):
        SlidingModeGains(**changes)


def test_every_gain_has_the_field_metadata_and_the_space_holds_the_defaults():
    defaults = SlidingModeGains()
    for f in dataclasses.fields(SlidingModeGains):
        assert {"unit", "help", "minimum", "strict"} <= set(f.metadata), f.name
    for name, (low, high) in TUNE_SPACE.items():
        assert low <= getattr(defaults, name) <= high


def test_the_closed_form_two_link_model_runs_it():
    # Only RNEA of the nominal model is used: any NominalModel, not only a Robot.
    model = A.PrintedTwoLink()
    ctrl = SlidingMode(model)
    tau = ctrl.step(0.0, np.zeros(2), np.zeros(2), A.ReferenceSample(*np.full((3, 2), 0.1)))
    assert tau.shape == (2,) and np.all(np.isfinite(tau))
