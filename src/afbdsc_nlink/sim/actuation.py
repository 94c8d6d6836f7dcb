"""What the actuator does with a command: :class:`Actuation`, and :class:`Actuators` in a loop.

The paper is silent on actuation: its torque reaches the joints at once (``docs/realism.md``).

At control sample ``k`` the commanded ``τ_c`` becomes the torque that reaches the joints over
the period, in this order (each step off by default):

1. delayed by ``delay`` samples (before the first command arrives, the first one);
2. low-passed, ``y_k = a x_k + (1 − a) y_{k−1}``, with libfranka's ``a``
   (:func:`~afbdsc_nlink.sim.signal_fields.lowpass_gain`) and ``y_{k−1}`` the torque applied
   last, as ``Robot::control`` filters against ``tau_J_d``;
3. rate-limited as libfranka's ``limitRate``: ``y_k = y_{k−1} + clip(y_k − y_{k−1}, ±ρ dt)``,
   so ``|y_k − y_{k−1}| / dt <= ρ`` always;
4. dropped with probability ``drop``: the torque applied last is held (never at ``k = 0``).

At ``k = 0`` nothing came before: the first command is applied as it is (steps 2 and 3 start
from it). Perfect actuation (the default) is not applied at all: the loop is today's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..errors import InvalidInputError
from .signal_fields import check_fields, lowpass_gain, numeric, stream

__all__ = ["FRANKA_TORQUE_RATE", "Actuation", "Actuators"]

#: libfranka's ``kMaxTorqueRate`` [N·m/s] per joint (``rate_limiting.h``: 1 N·m per 1 ms).
FRANKA_TORQUE_RATE = 1000.0

#: libfranka's ``kDefaultCutoffFrequency`` [Hz] of ``Robot::control``.
FRANKA_CUTOFF = 100.0

#: The stream of the dropped commands (:func:`~afbdsc_nlink.sim.signal_fields.stream`).
_DROP = 10


@dataclass(frozen=True)
class Actuation:
    """How a commanded torque reaches the joints (default: exactly, at once).

    Parameters
    ----------
    delay : int
        Samples between a command and the joints receiving it.
    cutoff : float
        Cutoff of the first-order low-pass [Hz], libfranka's form; 0: none.
    rate_limit : float
        Largest torque rate [N·m/s] per joint reaching the joints; 0: none.
    drop : float
        Probability that a command is dropped (the last torque is held), in [0, 1).
    seed : int
        The run's random stream of dropped commands.
    """

    delay: int = numeric(0, "samples", "samples before the joints receive a command")
    cutoff: float = numeric(0.0, "Hz", "low-pass cutoff on the torque, 0: none")
    rate_limit: float = numeric(0.0, "N·m/s", "largest torque rate reaching the joints, 0: none")
    drop: float = numeric(0.0, "", "probability that a command is dropped")
    seed: int = numeric(0, "", "seed of the run's dropped commands")

    def __post_init__(self) -> None:
        check_fields(self)
        if not self.drop < 1.0:
            raise InvalidInputError(
                f"Actuation drop must be a probability in [0, 1), got {self.drop!r}",
                field="drop", value=self.drop,
            )  # fmt: skip

    @classmethod
    def franka(cls, **changes: Any) -> Actuation:
        """The torque control of libfranka: 100 Hz low-pass, 1000 N·m/s rate limit (use dt = 1 ms).

        ``Robot::control(..., limit_rate = true, cutoff_frequency = kDefaultCutoffFrequency)``;
        ``drop=`` models commands that miss the 1 ms deadline (libfranka stops the robot after
        20 consecutive drops; that stop is not modelled).
        """
        return replace(cls(cutoff=FRANKA_CUTOFF, rate_limit=FRANKA_TORQUE_RATE), **changes)

    @classmethod
    def ur(cls, **changes: Any) -> Actuation:
        """A UR e-Series over RTDE ``directTorque`` (use dt = 2 ms: 500 Hz): one sample late.

        UR publishes no torque filter or rate limit for it; the one sample of delay is the
        command sent at one cycle and applied at the next (an assumption, say it where used).
        """
        return replace(cls(delay=1), **changes)

    @property
    def perfect(self) -> bool:
        """Whether the command reaches the joints as it is (nothing to apply)."""
        return self == Actuation(seed=self.seed)

    def for_run(self, run: int) -> Actuation:
        """The same actuation with the seed of the study's run ``run`` (its own stream)."""
        seed = int(np.random.SeedSequence([self.seed, int(run), 1]).generate_state(1)[0])
        return replace(self, seed=seed)

    def describe(self) -> dict[str, Any]:
        """JSON-able: every field."""
        return dict(self.__dict__)


class Actuators:
    """The state of ``B`` runs' actuation in one loop.

    Parameters
    ----------
    actuation : sequence of B Actuation
    n : int
    dt : float
        Control period [s].
    """

    def __init__(self, actuation: tuple[Actuation, ...], n: int, dt: float) -> None:
        self.actuation = tuple(actuation)
        self.n, self.dt = n, float(dt)
        self.delay = np.array([a.delay for a in self.actuation], dtype=np.int64)
        self.depth = int(self.delay.max(initial=0)) + 1
        self.a = np.array([lowpass_gain(a.cutoff, dt) for a in self.actuation])[:, None]
        self.filter = bool(np.any(self.a < 1.0))
        rate = np.array([a.rate_limit for a in self.actuation])
        self.step = np.where(rate > 0, rate * self.dt, math.inf)[:, None]  # ρ dt [N·m]
        self.limited = (rate > 0)[:, None]
        self.limit = bool(np.any(rate > 0))
        self.dropping = any(a.drop > 0 for a in self.actuation)
        # What every run does needs no np.where (a subset of the runs, after keep, still does).
        self.all_limited = bool(np.all(rate > 0))
        #: One delay for every run: its slot is a plain row of the buffer, no fancy index.
        self.uniform_delay = bool(self.delay.size == 0 or np.all(self.delay == self.delay[0]))

    def reset(self) -> None:
        """Before sample 0."""
        B = len(self.actuation)
        self.rows = np.arange(B)
        self._rng = [stream(a.seed, _DROP) for a in self.actuation]
        self.p = {
            "delay": self.delay, "a": self.a, "b": 1.0 - self.a, "step": self.step,
            "low": -self.step, "limited": self.limited,
        }  # fmt: skip
        self.col = np.arange(B)  # the fancy index of the buffer's rows, per delay
        self.k = 0
        self.buf = np.zeros((self.depth, B, self.n))
        ring = self.depth > 1 and self.uniform_delay  # the ring, else the buffer
        self.ring = [np.zeros((B, self.n)) for _ in range(self.depth if ring else 0)]
        self.last = np.zeros((B, self.n))

    def block(self, count: int) -> None:
        """Draw the dropped commands of the next ``count`` samples, each run from its stream."""
        self.dropped = np.zeros((count, self.rows.size), dtype=bool)
        for i, r in enumerate(self.rows):
            if self.actuation[r].drop > 0:
                self.dropped[:, i] = self._rng[r].random(count) < self.actuation[r].drop

    def apply(self, j: int, tau: np.ndarray) -> np.ndarray:
        """The torque reaching the joints at the ``j``-th sample of the block, ``(R, n)``.

        Each step computes what the module docstring writes, in its order, with the ufuncs
        themselves into an array made fresh at each sample: ``clip(x, −s, s)`` as
        ``minimum(maximum(x, −s), s)``, which is numpy's clip, NaN included; the bits are those
        of the formulas (``tests/test_signal_kernels.py``).
        """
        p, k = self.p, self.k
        tau = np.asarray(tau, dtype=float)
        out: np.ndarray | None = None
        if self.depth > 1 and self.uniform_delay:
            # One delay d = depth − 1: a ring of copies of the commands (the caller's array may
            # change), slot k mod depth written, slot (k + 1) mod depth (sent at k − d) read
            # once and then free to change in place; k = 0 fills every slot with its own copy.
            ring, slot = self.ring, k % self.depth
            if k == 0:
                ring[:] = [tau.copy() for _ in range(self.depth)]
            else:
                ring[slot] = tau.copy()
            out = ring[(slot + 1) % self.depth]
        elif self.depth > 1:
            if k == 0:
                self.buf[:] = tau
            else:
                self.buf[k % self.depth] = tau
            read = (k - p["delay"]) % self.depth  # k < d: k = 0's (see Sensors)
            out = self.buf[read, self.col]
        if k > 0:
            last = self.last
            if self.filter:  # a x + (1 − a) y, in that order
                out = np.multiply(p["a"], tau if out is None else out, out=out)
                out += np.multiply(p["b"], last)
            elif out is None:
                out = tau.copy()
            if self.limit:  # y + clip(x − y, −s, s); a run without a limit keeps its bits
                change = np.subtract(out, last)
                np.maximum(change, p["low"], out=change)
                np.minimum(change, p["step"], out=change)
                if self.all_limited:
                    out = np.add(last, change, out=out)
                else:
                    out = np.where(p["limited"], np.add(last, change, out=change), out)
            if self.dropping and self.dropped[j].any():
                out = np.where(self.dropped[j][:, None], last, out)
        elif out is None:
            out = tau.copy()
        self.last = out
        self.k += 1
        return out

    def keep(self, keep: np.ndarray) -> None:
        """Keep only the runs at ``keep`` (indices into the current ones)."""
        self.rows = self.rows[keep]
        self.p = {name: value[keep] for name, value in self.p.items()}
        self.buf = self.buf[:, keep]
        self.ring = [x[keep] for x in self.ring]
        self.last = self.last[keep]
        self.dropped = self.dropped[:, keep]
        self.col = np.arange(self.rows.size)
