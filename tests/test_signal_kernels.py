"""The signals' per-sample kernels give the bits of their formulas, written the plain way.

``Sensors.measure`` and ``Actuators.apply`` compute each step with the ufuncs themselves
(``np.rint``, ``np.minimum``/``np.maximum``, ``out=``) and skip ``np.where`` and the fancy
index when every run does the same. The references below are the formulas as numpy's
wrappers write them (``np.round``, ``np.clip``, ``np.where`` on every run, a fancy index per
run); every comparison is of the bits (``int64`` views), NaN included, never a tolerance.
"""

import numpy as np
import pytest

from afbdsc_nlink.sim.actuation import Actuation, Actuators
from afbdsc_nlink.sim.sensing import Sensing, Sensors

DT = 1e-3
N = 7


class _PlainSensors(Sensors):
    """The sensing's formulas, each on every run, with numpy's wrappers."""

    def measure(self, j, q, dq):
        p, k = self.p, self.k
        qm = q + p["bias"] + p["sq"] * self.wq[j] if self.noisy else q.copy()
        if self.quantise:
            safe = p["safe"]
            qm = np.where(p["res"] > 0, np.round(qm / safe) * safe, qm)
        dqm = dq + p["sdq"] * self.wdq[j] if self.measured_noise else dq.copy()
        if self.any_diff and k > 0:
            differenced = (qm - self.q_prev) / self.dt
            dqm = np.where(p["diff"], differenced, dqm)
        self.q_prev = qm
        if self.filter:
            if k > 0:
                a = p["a"]
                dqm = a * dqm + (1.0 - a) * self.y_prev
            self.y_prev = dqm
        if self.depth > 1:
            if k == 0:
                self.buf_q[:] = qm
                self.buf_dq[:] = dqm
            else:
                self.buf_q[k % self.depth] = qm
                self.buf_dq[k % self.depth] = dqm
            read = (k - p["delay"]) % self.depth
            col = np.arange(read.size)
            qm, dqm = self.buf_q[read, col], self.buf_dq[read, col]
        if self.lossy and k > 0:
            lost = self.lost[j][:, None]
            qm = np.where(lost, self.seen_q, qm)
            dqm = np.where(lost, self.seen_dq, dqm)
        self.seen_q, self.seen_dq = qm, dqm
        self.k += 1
        return qm, dqm


class _PlainActuators(Actuators):
    """The actuation's formulas, each on every run, with numpy's wrappers."""

    def apply(self, j, tau):
        p = self.p
        out = np.array(tau, dtype=float)
        if self.depth > 1:
            if self.k == 0:
                self.buf[:] = tau
            else:
                self.buf[self.k % self.depth] = tau
            read = (self.k - p["delay"]) % self.depth
            out = self.buf[read, np.arange(read.size)]
        if self.k > 0:
            last = self.last
            if self.filter:
                a = p["a"]
                out = a * out + (1.0 - a) * last
            if self.limit:
                step = p["step"]
                out = np.where(p["limited"], last + np.clip(out - last, -step, step), out)
            if self.dropping:
                out = np.where(self.dropped[j][:, None], last, out)
        self.last = out
        self.k += 1
        return out


def _bits(x):
    return np.ascontiguousarray(x, dtype=np.float64).view(np.int64)


def _same_bits(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return a.shape == b.shape and np.array_equal(_bits(a), _bits(b))


def _same_pair(a, b):
    return _same_bits(a[0], b[0]) and _same_bits(a[1], b[1])


def _path(K, B, seed, scale=1.0):
    """A joint path ``(K, B, N)`` [rad], its velocity [rad/s] and a torque [N·m]."""
    rng = np.random.default_rng(seed)
    q = np.cumsum(rng.normal(0.0, 1e-3, (K, B, N)), axis=0)
    return q, rng.normal(0.0, 1.0, (K, B, N)), scale * rng.normal(0.0, 30.0, (K, B, N))


def _blocks(K, block):
    return [(k0, min(block, K - k0)) for k0 in range(0, K, block)]


def _sense_both(sensing, q, dq, block=64, keep_at=None):
    """Each sample's ``(q̃, q̇̃)`` of the kernels and of the formulas, the runs kept as given."""
    out = []
    for cls in (Sensors, _PlainSensors):
        s = cls(tuple(sensing), N, DT)
        s.reset()
        rows, seen = np.arange(q.shape[1]), []
        for k0, count in _blocks(q.shape[0], block):
            s.block(count)
            for j in range(count):
                if keep_at is not None and k0 + j == keep_at[0]:
                    s.keep(keep_at[1])
                    rows = rows[keep_at[1]]
                seen.append(s.measure(j, q[k0 + j, rows], dq[k0 + j, rows]))
        out.append(seen)
    return out


def _act_both(actuation, tau, block=64, keep_at=None):
    out = []
    for cls in (Actuators, _PlainActuators):
        a = cls(tuple(actuation), N, DT)
        a.reset()
        rows, applied = np.arange(tau.shape[1]), []
        for k0, count in _blocks(tau.shape[0], block):
            a.block(count)
            for j in range(count):
                if keep_at is not None and k0 + j == keep_at[0]:
                    a.keep(keep_at[1])
                    rows = rows[keep_at[1]]
                applied.append(a.apply(j, tau[k0 + j, rows]))
        out.append(applied)
    return out


#: Every preset and every branch of the kernels: each effect alone, all together, one run
#: without the effect among runs with it (the np.where kept), a delay per run (the fancy index).
SENSINGS = {
    "perfect": [Sensing()],
    "franka": [Sensing.franka()],
    "franka delay 0": [Sensing.franka(delay=0)],
    "franka delay 3": [Sensing.franka(delay=3)],
    "noise, measured": [Sensing(q_noise=1e-4, dq_noise=1e-2, q_bias=1e-3, seed=4)],
    "everything": [
        Sensing(
            resolution=1e-4,
            q_noise=1e-4,
            q_bias=1e-3,
            velocity="difference",
            velocity_cutoff=50.0,
            delay=2,
            loss=0.2,
            seed=9,
        )
    ],  # fmt: skip
    "a resolution per joint": [Sensing(resolution=(1e-4, 0.0, 2e-4, 0, 1e-3, 0, 1e-5))],
    "a study's rows": [Sensing.franka(q_noise=1e-4, loss=0.1).for_run(r) for r in range(8)],
    "mixed runs": [
        Sensing.franka(),
        Sensing(dq_noise=1e-2, seed=1),
        Sensing(resolution=1e-3, velocity_cutoff=20.0, delay=2, loss=0.3, seed=2),
        Sensing(velocity="difference", delay=4, seed=3),
    ],
}
ACTUATIONS = {
    "perfect": [Actuation()],
    "franka": [Actuation.franka()],
    "ur": [Actuation.ur()],
    "franka delay 2, drops": [Actuation.franka(delay=2, drop=0.2, seed=5)],
    "rate limit alone": [Actuation(rate_limit=1000.0)],
    "a study's rows": [Actuation.franka(delay=1, drop=0.1).for_run(r) for r in range(8)],
    "mixed runs": [
        Actuation.franka(),
        Actuation(),
        Actuation(cutoff=30.0, delay=3, drop=0.3, seed=2),
        Actuation(rate_limit=500.0, delay=1, seed=3),
    ],
}


@pytest.mark.parametrize("name", list(SENSINGS))
def test_what_the_controller_sees_has_the_formulas_bits(name):
    q, dq, _ = _path(300, len(SENSINGS[name]), seed=1)
    new, plain = _sense_both(SENSINGS[name], q, dq)
    assert all(_same_pair(a, b) for a, b in zip(new, plain, strict=True))


@pytest.mark.parametrize("name", list(ACTUATIONS))
def test_the_torque_at_the_joints_has_the_formulas_bits(name):
    _, _, tau = _path(300, len(ACTUATIONS[name]), seed=2)
    new, plain = _act_both(ACTUATIONS[name], tau)
    assert all(_same_bits(a, b) for a, b in zip(new, plain, strict=True))


def test_the_rate_limit_bites_in_the_compared_torques():
    """The Franka comparison above is not vacuous: its limit is hit at most samples."""
    _, _, tau = _path(300, 1, seed=2)
    new, _ = _act_both(ACTUATIONS["franka"], tau)
    rate = np.abs(np.diff(np.array(new)[:, 0], axis=0)) / DT
    assert np.mean(np.isclose(rate, 1000.0, rtol=1e-9)) > 0.5


@pytest.mark.parametrize("name", ["mixed runs", "a study's rows"])
def test_runs_kept_midway_keep_the_formulas_bits(name):
    """A batch whose runs end (``keep``) between two samples of a block: every effect mixed,
    or one delay for all (the ring of the sensing)."""
    keep = np.array([0, 2, 3])
    q, dq, tau = _path(200, len(SENSINGS[name]), seed=3)
    new, plain = _sense_both(SENSINGS[name], q, dq, keep_at=(77, keep))
    assert all(_same_pair(a, b) for a, b in zip(new, plain, strict=True))
    new_t, plain_t = _act_both(ACTUATIONS[name], tau, keep_at=(77, keep))
    assert all(_same_bits(a, b) for a, b in zip(new_t, plain_t, strict=True))


def test_a_uniform_delay_is_kept_from_the_next_samples_writes():
    """The delayed sample returned is a copy: the next samples' writes do not change it."""
    q, dq, tau = _path(20, 2, seed=4)
    s = Sensors((Sensing(delay=1),) * 2, N, DT)
    s.reset()
    s.block(20)
    seen = [s.measure(j, q[j], dq[j]) for j in range(20)]
    assert all(_same_bits(seen[j][0], q[max(j - 1, 0)]) for j in range(20))
    a = Actuators((Actuation(delay=1),) * 2, N, DT)
    a.reset()
    a.block(20)
    applied = [a.apply(j, tau[j]) for j in range(20)]
    assert all(_same_bits(applied[j], tau[max(j - 1, 0)]) for j in range(20))


def test_a_command_array_reused_by_the_caller_does_not_change_the_delayed_torque():
    """A controller may write each command into the same array: the delay keeps its own."""
    _, _, tau = _path(20, 2, seed=6)
    a = Actuators((Actuation(delay=2),) * 2, N, DT)
    a.reset()
    a.block(20)
    command, applied = np.empty_like(tau[0]), []
    for j in range(20):
        command[:] = tau[j]
        applied.append(a.apply(j, command))
    assert all(_same_bits(applied[j], tau[max(j - 2, 0)]) for j in range(20))


#: Values at which a minimum/maximum and numpy's clip could part: NaN, ±inf, ±0, the bounds.
EDGES = np.array([np.nan, -np.nan, np.inf, -np.inf, 0.0, -0.0, 1.0, -1.0, 0.5, -0.5, 1e300])


def test_minimum_of_maximum_is_numpys_clip_at_nan_inf_signed_zero_and_the_bounds():
    for s in (1.0, 0.5, np.inf):
        x = EDGES.copy()
        clipped = np.clip(x, -s, s)
        ours = np.minimum(np.maximum(x, -s), s)
        finite = ~np.isnan(clipped)
        assert np.array_equal(np.isnan(ours), np.isnan(clipped))
        assert _same_bits(ours[finite], clipped[finite])


def test_rint_is_round_with_no_decimals_at_halves_nan_inf_and_signed_zero():
    x = np.concatenate([EDGES, np.arange(-6.5, 7.0, 0.5), [-0.4, 2.0**52 + 0.5, 2.0**53 + 1]])
    assert _same_bits(np.rint(x)[~np.isnan(x)], np.round(x)[~np.isnan(x)])
    assert np.array_equal(np.isnan(np.rint(x)), np.isnan(np.round(x)))


def test_the_kernels_pass_nan_and_inf_as_the_formulas_do():
    """A diverging run's NaN and inf go through both kernels as through the formulas."""
    q, dq, tau = _path(40, 2, seed=5)
    q[10:, 1] = np.nan
    dq[12, 0] = np.inf
    tau[10, 0, 3], tau[11, 1, :] = np.nan, np.inf
    tau[15, 0, 2] = -np.inf
    new, plain = _sense_both([Sensing.franka(velocity_cutoff=30.0)] * 2, q, dq)
    for a, b in zip(new, plain, strict=True):
        for x, y in zip(a, b, strict=True):
            assert np.array_equal(np.isnan(x), np.isnan(y))
            assert _same_bits(np.where(np.isnan(x), 0.0, x), np.where(np.isnan(y), 0.0, y))
    new_t, plain_t = _act_both([Actuation.franka(), Actuation.franka(drop=0.3, seed=1)], tau)
    for x, y in zip(new_t, plain_t, strict=True):
        assert np.array_equal(np.isnan(x), np.isnan(y))
        assert _same_bits(np.where(np.isnan(x), 0.0, x), np.where(np.isnan(y), 0.0, y))
