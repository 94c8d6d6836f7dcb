"""What the controller measures: :class:`Sensing`, and :class:`Sensors`, its state in a loop.

The paper is silent on sensing: its controller reads the exact state (``docs/realism.md``).

At control sample ``k`` the plant's true ``(q_k, q̇_k)`` becomes the ``(q̃, q̇̃)`` the
controller sees, in this order (each step off by default):

1. ``q̃ = Q(q + b + w_q)``: a bias ``b ~ N(0, q_bias²)`` per joint drawn once per run,
   white noise ``w_q ~ N(0, q_noise²)``, then the grid ``Q(x) = r·round(x / r)`` of the
   encoder's resolution ``r``;
2. ``q̇̃``: measured, ``q̇ + w_q̇`` with ``w_q̇ ~ N(0, dq_noise²)``, or the backward difference
   ``(q̃_k − q̃_{k−1}) / dt`` of the measured position (the true ``q̇_0`` at ``k = 0``), as
   libfranka's ``dq`` is;
3. optionally low-passed, ``y_k = a x_k + (1 − a) y_{k−1}`` with libfranka's ``a``
   (:func:`~afbdsc_nlink.sim.signal_fields.lowpass_gain`);
4. delayed by ``delay`` samples (before the first measurement has arrived, the first one);
5. lost with probability ``loss``: the controller sees the previous sample again (never at
   ``k = 0``).

Every run draws from its own streams (``seed``), so what it sees does not depend on the other
runs of a batch. Perfect sensing (the default) is not applied at all: the loop is today's.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..errors import InvalidInputError
from .signal_fields import check_fields, lowpass_gain, numeric, per_joint_values, stream

__all__ = ["Sensing", "Sensors"]

#: The stream of each random draw (:func:`~afbdsc_nlink.sim.signal_fields.stream`).
_BIAS, _Q_NOISE, _DQ_NOISE, _LOSS = 0, 1, 2, 3


@dataclass(frozen=True)
class Sensing:
    """How the controller measures the arm (default: perfectly, at once).

    Parameters
    ----------
    resolution : float or tuple of n floats
        Encoder resolution [rad] (m for a prismatic joint), one for all joints or one each;
        0: not quantised. 2π/2¹⁹ (:meth:`franka`) is an assumption: no resolution is published.
    q_noise, dq_noise : float
        Standard deviation of the white noise on ``q`` [rad] and on a measured ``q̇`` [rad/s].
    q_bias : float
        Standard deviation of the bias on ``q`` [rad], drawn once per run and joint.
    velocity : {"measured", "difference"}
        ``q̇`` measured (with ``dq_noise``), or the backward difference of the measured ``q``.
    velocity_cutoff : float
        Cutoff of the first-order low-pass on ``q̇`` [Hz]; 0: none.
    delay : int
        Samples between a measurement and the controller seeing it.
    loss : float
        Probability that a sample is lost (the previous one is seen again), in [0, 1).
    seed : int
        The run's random streams.
    """

    resolution: float | tuple[float, ...] = numeric(
        0.0, "rad", "encoder resolution, 0: none", per_joint=True
    )
    q_noise: float = numeric(0.0, "rad", "std of the white noise on q")
    dq_noise: float = numeric(0.0, "rad/s", "std of the white noise on a measured dq")
    q_bias: float = numeric(0.0, "rad", "std of the bias on q, drawn once per run")
    velocity: str = "measured"
    velocity_cutoff: float = numeric(0.0, "Hz", "low-pass cutoff on dq, 0: none")
    delay: int = numeric(0, "samples", "samples before the controller sees a measurement")
    loss: float = numeric(0.0, "", "probability that a sample is lost")
    seed: int = numeric(0, "", "seed of the run's noise, bias and losses")

    def __post_init__(self) -> None:
        check_fields(self)
        if not isinstance(self.velocity, str) or self.velocity not in ("measured", "difference"):
            raise InvalidInputError(
                f"Sensing velocity must be 'measured' or 'difference', got {self.velocity!r}",
                field="velocity", value=self.velocity,
            )  # fmt: skip
        if not self.loss < 1.0:
            raise InvalidInputError(
                f"Sensing loss must be a probability in [0, 1), got {self.loss!r}",
                field="loss", value=self.loss,
            )  # fmt: skip

    @classmethod
    def franka(cls, delay: int = 1, **changes: Any) -> Sensing:
        """A Panda's: 2π/2¹⁹ rad (assumed), ``q̇`` differenced from ``q``, ``delay`` samples."""
        base = cls(resolution=2 * np.pi / 2**19, velocity="difference", delay=delay)
        return replace(base, **changes)

    @property
    def perfect(self) -> bool:
        """Whether the controller sees the true state at once (nothing to apply)."""
        return self == Sensing(seed=self.seed)

    def for_run(self, run: int) -> Sensing:
        """The same sensing with the seed of the study's run ``run`` (its own streams)."""
        seed = int(np.random.SeedSequence([self.seed, int(run)]).generate_state(1)[0])
        return replace(self, seed=seed)

    def describe(self) -> dict[str, Any]:
        """JSON-able: every field."""
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.__dict__.items()}


class Sensors:
    """The state of ``B`` runs' sensing in one loop: what each controller sees, sample by sample.

    Parameters
    ----------
    sensing : sequence of B Sensing
        One per run (each its own seed and settings).
    n : int
    dt : float
        Control period [s].
    """

    def __init__(self, sensing: tuple[Sensing, ...], n: int, dt: float) -> None:
        self.sensing = tuple(sensing)
        B = len(self.sensing)
        self.n, self.dt = n, float(dt)
        res = np.array([per_joint_values("Sensing", "resolution", s.resolution, n)
                        for s in self.sensing])  # fmt: skip
        bias = np.zeros((B, n))
        for r, s in enumerate(self.sensing):
            if s.q_bias > 0:
                bias[r] = s.q_bias * stream(s.seed, _BIAS).standard_normal(n)
        # Each run's parameters, (B, 1) or (B, n): sliced with the runs (keep), not per sample.
        self._all = {
            "res": res,
            "safe": np.where(res > 0, res, 1.0),
            "bias": bias,
            "sq": np.array([s.q_noise for s in self.sensing])[:, None],
            "sdq": np.array([s.dq_noise for s in self.sensing])[:, None],
            "diff": np.array([s.velocity == "difference" for s in self.sensing])[:, None],
            "a": np.array([lowpass_gain(s.velocity_cutoff, dt) for s in self.sensing])[:, None],
            "delay": np.array([s.delay for s in self.sensing], dtype=np.int64),
        }
        # What no run does is skipped (a run that does not do it gets x + 0 from the others).
        self.noisy = bool(np.any(bias) or np.any(self._all["sq"] > 0))
        self.quantise = bool(np.any(res > 0))
        self.measured_noise = bool(np.any(self._all["sdq"] > 0))
        self.any_diff = bool(np.any(self._all["diff"]))
        self.all_diff = bool(np.all(self._all["diff"]))
        self.filter = bool(np.any(self._all["a"] < 1.0))
        self.depth = int(self._all["delay"].max(initial=0)) + 1
        self.lossy = any(s.loss > 0 for s in self.sensing)
        # What every run does needs no np.where (a subset of the runs, after keep, still does).
        self.all_quantise = bool(np.all(res > 0))
        self._all["quantised"] = res > 0
        self._all["b"] = 1.0 - self._all["a"]  # the low-pass's 1 − a, once
        delays = self._all["delay"]
        #: One delay for every run: its slot is a plain row of the buffers, no fancy index.
        self.uniform_delay = bool(delays.size == 0 or np.all(delays == delays[0]))

    def reset(self) -> None:
        """Before sample 0."""
        B, n = len(self.sensing), self.n
        self.rows = np.arange(B)
        self.p = dict(self._all)
        self._rng = [
            (stream(s.seed, _Q_NOISE), stream(s.seed, _DQ_NOISE), stream(s.seed, _LOSS))
            for s in self.sensing
        ]
        self.k = 0
        self.q_prev = np.zeros((B, n))
        self.y_prev = np.zeros((B, n))
        ring = self.depth > 1 and self.uniform_delay  # the ring, else the buffers
        self.buf_q = np.zeros((self.depth, B, n))
        self.buf_dq = np.zeros((self.depth, B, n))
        self.ring_q = [np.zeros((B, n)) for _ in range(self.depth if ring else 0)]
        self.ring_dq = [np.zeros((B, n)) for _ in range(self.depth if ring else 0)]
        self.seen_q = np.zeros((B, n))
        self.seen_dq = np.zeros((B, n))
        self.col = np.arange(B)  # the fancy index of the buffers' rows, per delay

    def block(self, count: int) -> None:
        """Draw the noise and losses of the next ``count`` samples, each run from its streams."""
        R, n = self.rows.size, self.n
        self.wq = np.zeros((count, R, n))
        self.wdq = np.zeros((count, R, n))
        self.lost = np.zeros((count, R), dtype=bool)
        for i, r in enumerate(self.rows):
            s, (gq, gdq, gl) = self.sensing[r], self._rng[r]
            if s.q_noise > 0:
                self.wq[:, i] = gq.standard_normal((count, n))
            if s.dq_noise > 0 and s.velocity == "measured":
                self.wdq[:, i] = gdq.standard_normal((count, n))
            if s.loss > 0:
                self.lost[:, i] = gl.random(count) < s.loss

    def measure(self, j: int, q: np.ndarray, dq: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """What the runs see at the ``j``-th sample of the block: ``(q̃, q̇̃)`` ``(R, n)``.

        Each step computes what the module docstring writes, in its order, with the ufuncs
        themselves (``np.rint`` is what ``np.round`` computes with no decimals) into arrays
        made fresh at each sample: the bits are those of the formulas
        (``tests/test_signal_kernels.py``).
        """
        p, k = self.p, self.k
        # New arrays, never views of the plant's state (which it may step in place).
        if self.noisy:
            qm = np.add(q, p["bias"])
            qm += np.multiply(p["sq"], self.wq[j])
        else:
            qm = None
        if self.quantise:  # r·round(x / r) where r > 0
            safe, raw = p["safe"], q if qm is None else qm
            grid = np.divide(raw, safe)
            np.rint(grid, out=grid)
            np.multiply(grid, safe, out=grid)
            qm = grid if self.all_quantise else np.where(p["quantised"], grid, raw)
        elif qm is None:
            qm = q.copy()
        if self.any_diff and k > 0:
            differenced = np.subtract(qm, self.q_prev)
            differenced /= self.dt
            if self.all_diff:
                dqm = differenced
            else:
                dqm = self._measured_dq(j, dq)
                dqm = np.where(p["diff"], differenced, dqm)
        else:
            dqm = self._measured_dq(j, dq)
        self.q_prev = qm
        if self.filter:
            if k > 0:  # a x + (1 − a) y, in that order
                np.multiply(p["a"], dqm, out=dqm)  # dqm: made at this sample
                dqm += np.multiply(p["b"], self.y_prev)
            self.y_prev = dqm
        if self.depth > 1 and self.uniform_delay:
            # One delay d = depth − 1: a ring of the arrays made at the last depth samples
            # (never changed after), slot k mod depth written, slot (k + 1) mod depth (made at
            # k − d) read once; k = 0 fills every slot with its own copy of the first one.
            ring_q, ring_dq, slot = self.ring_q, self.ring_dq, k % self.depth
            if k == 0:  # before the first measurement arrives, the first one
                ring_q[:] = [qm] + [qm.copy() for _ in range(self.depth - 1)]
                ring_dq[:] = [dqm] + [dqm.copy() for _ in range(self.depth - 1)]
            else:
                ring_q[slot], ring_dq[slot] = qm, dqm
            read_one = (slot + 1) % self.depth
            qm, dqm = ring_q[read_one], ring_dq[read_one]
        elif self.depth > 1:
            if k == 0:  # before the first measurement arrives, the first one
                self.buf_q[:] = qm
                self.buf_dq[:] = dqm
            else:
                slot = k % self.depth
                self.buf_q[slot] = qm
                self.buf_dq[slot] = dqm
            # Slot (k − d) mod depth; for k < d a slot not yet written since k = 0's fill.
            read = (k - p["delay"]) % self.depth
            qm, dqm = self.buf_q[read, self.col], self.buf_dq[read, self.col]
        if self.lossy and k > 0 and self.lost[j].any():
            lost = self.lost[j][:, None]
            qm = np.where(lost, self.seen_q, qm)
            dqm = np.where(lost, self.seen_dq, dqm)
        self.seen_q, self.seen_dq = qm, dqm
        self.k += 1
        return qm, dqm

    def _measured_dq(self, j: int, dq: np.ndarray) -> np.ndarray:
        """``q̇ + w_q̇`` (a new array), or a copy of ``q̇`` if no run's is noisy."""
        if self.measured_noise:
            return np.add(dq, np.multiply(self.p["sdq"], self.wdq[j]))
        return dq.copy()

    def keep(self, keep: np.ndarray) -> None:
        """Keep only the runs at ``keep`` (indices into the current ones)."""
        self.rows = self.rows[keep]
        self.p = {name: value[keep] for name, value in self.p.items()}
        for name in ("q_prev", "y_prev", "seen_q", "seen_dq"):
            setattr(self, name, getattr(self, name)[keep])
        self.buf_q = self.buf_q[:, keep]
        self.buf_dq = self.buf_dq[:, keep]
        self.ring_q = [x[keep] for x in self.ring_q]
        self.ring_dq = [x[keep] for x in self.ring_dq]
        self.wq = self.wq[:, keep]
        self.wdq = self.wdq[:, keep]
        self.lost = self.lost[:, keep]
        self.col = np.arange(self.rows.size)
