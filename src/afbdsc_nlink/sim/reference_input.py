"""The reference a user gives, taken and checked: :func:`as_reference`, the defaults.

:func:`as_reference` turns what ``track`` and ``sweep`` take as ``q_d`` (a
:class:`~afbdsc_nlink.sim.reference.Reference`, a function of time, samples or a constant)
into a reference; :func:`default_reference` is a sine per joint inside the robot's limits;
:func:`reference_universes` spreads the fuzzy sets over the range a reference visits;
:func:`checked_samples` evaluates it where the runs will, refusing a non-finite value.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .._validate import number
from ..errors import InvalidInputError
from ..fuzzy import Universe
from ..model import NominalModel, Robot
from .reference import CallableReference, Reference, SampledReference, SineReference

__all__ = ["as_reference", "checked_samples", "default_reference", "reference_universes"]


def as_reference(q_d: object, n: int) -> Reference:
    """Turn what a user passes as ``q_d`` into a :class:`Reference` for ``n`` joints.

    Accepts a :class:`Reference`, a callable ``t -> (n,)``, a ``(t, q)`` pair of samples
    (``t`` a 1-D array of times), or a constant ``(n,)`` position (held still; a tuple of
    ``n`` numbers is a constant, even for ``n = 2``).
    """
    if isinstance(q_d, Reference):
        ref = q_d
    elif callable(q_d):
        ref = CallableReference(q_d, n=n)
    elif isinstance(q_d, tuple) and len(q_d) == 2 and np.ndim(q_d[0]) == 1:
        ref = SampledReference(*q_d)
    else:
        if isinstance(q_d, str | bytes) or q_d is None:
            raise InvalidInputError(
                "q_d must be a Reference, a callable t -> (n,), a (t, q) pair of samples or a "
                f"constant (n,) position, got {q_d!r}"
            )
        try:
            const = np.asarray(q_d)
        except (TypeError, ValueError) as exc:
            raise InvalidInputError(
                "q_d must be a Reference, a callable t -> (n,), a (t, q) pair of samples or a "
                f"constant (n,) position, got {type(q_d).__name__}"
            ) from exc
        if const.dtype.kind not in "iuf" or const.shape != (n,):
            raise InvalidInputError(
                f"A constant q_d must be {n} real numbers (shape ({n},)), got {q_d!r}"
            )
        ref = SineReference(0.0, 0.0, 0.0, const.astype(float), n=n)
    if ref.n != n:
        raise InvalidInputError(f"The reference has {ref.n} joints, the robot has {n}")
    return ref


def default_reference(
    robot: NominalModel, amplitude: float = 0.3, frequency: float = 1.0
) -> SineReference:
    """A sine per joint about the robot's working pose, or the middle of its limits.

    The centre is :attr:`Robot.home <afbdsc_nlink.model.Robot.home>` where the robot has one
    (UR arms loaded by name: elbow up, the tool above the table), otherwise the middle of each
    joint's limits (0 where a limit is infinite). The amplitude is capped at a quarter of each
    joint's range and at the distance from the centre to its limits, so that the reference stays
    inside them; joint i is phase-shifted by i·π/4 so that joints do not move in lockstep.
    """
    lower, upper = np.asarray(robot.lower, float), np.asarray(robot.upper, float)
    finite = np.isfinite(lower) & np.isfinite(upper) & (upper > lower)
    lo, hi = np.where(finite, lower, 0.0), np.where(finite, upper, 0.0)  # no inf arithmetic
    centre = np.where(finite, 0.5 * (lo + hi), 0.0)
    span = np.where(finite, hi - lo, np.inf)
    amp = np.minimum(amplitude, 0.25 * span)
    home = robot.home if isinstance(robot, Robot) else None
    if home is not None:
        centre = np.asarray(home, dtype=float)
        room = np.where(finite, np.minimum(centre - lo, hi - centre), np.inf)
        amp = np.minimum(amp, np.maximum(room, 0.0))
    phase = np.arange(robot.n) * np.pi / 4
    return SineReference(amp, frequency, phase, centre, n=robot.n)


def reference_universes(
    reference: Reference, duration: float, margin: float = 0.2, samples: int = 2001
) -> tuple[Universe, Universe, Universe]:
    """Fuzzy sets spread over the range the reference visits, for ``AfbdscSettings(universe=...)``.

    Each input's five sets cover ``[min, max]`` of ``q_d``, ``q̇_d`` and ``q̈_d`` over
    ``[0, duration]``, widened by ``margin`` of the span on each side (and to at least
    ±0.05 about the centre, so that a joint that does not move still has distinct sets).

    Returns
    -------
    tuple of Universe
        ``(q, q̇, q̈)`` universes of ``reference.n`` inputs each.
    """
    duration = number("duration", duration, minimum=0.0, unit="s")
    values = reference.samples(np.linspace(0.0, duration, samples))
    out = []
    for v in values:
        lo, hi = v.min(axis=0), v.max(axis=0)
        mid, half = 0.5 * (lo + hi), np.maximum(0.5 * (hi - lo) * (1 + 2 * margin), 0.05)
        out.append(Universe.from_ranges(mid - half, mid + half))
    return out[0], out[1], out[2]


def checked_samples(
    reference: Reference, times: np.ndarray, n: int, names: Sequence[str] | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The reference at ``times``: each part ``(K, n)`` float and finite, or a clear error.

    ``names`` (the joints') make the message say which joint; otherwise its index.
    """
    parts = tuple(np.asarray(p, dtype=float) for p in reference.samples(times))
    for label, arr in zip(("q_d", "dq_d", "ddq_d"), parts, strict=True):
        if arr.shape != (times.size, n):
            raise InvalidInputError(
                f"The reference gives {label} of shape {arr.shape[1:]}, expected ({n},)"
            )
        bad = ~np.isfinite(arr)
        if bad.any():
            k, i = (int(v) for v in np.argwhere(bad)[0])
            joint = f"joint {names[i]!r}" if names is not None else f"joint {i}"
            raise InvalidInputError(
                f"The reference is not finite at t = {times[k]:.6g} s: {label} of {joint} is "
                f"{arr[k, i]}"
            )
    return parts[0], parts[1], parts[2]
