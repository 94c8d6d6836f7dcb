"""Gaussian fuzzy sets (the universe of eq. 7) for ``m`` inputs, ``L`` sets each."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .._validate import vector
from ..errors import InvalidInputError

__all__ = ["PAPER_CENTRES", "PAPER_WIDTH", "Universe"]

#: The paper's five sets NB, NS, ZO, PS, PB on every input [rad, rad/s, rad/s²].
PAPER_CENTRES = (-math.pi / 6, -math.pi / 12, 0.0, math.pi / 12, math.pi / 6)
#: The paper's Gaussian width π/24 (``μ = exp(−((x − c)/w)²)``).
PAPER_WIDTH = math.pi / 24


@dataclass(frozen=True)
class Universe:
    """Gaussian fuzzy sets for ``m`` inputs: ``L`` centres each and one width per input.

    Parameters
    ----------
    centres : array, shape (m, L)
        Set centres per input, increasing along each row.
    widths : array, shape (m,)
        Gaussian width ``w`` per input (``μ = exp(−((x − c)/w)²)``), > 0.
    """

    centres: np.ndarray
    widths: np.ndarray

    def __post_init__(self) -> None:
        c = np.array(self.centres, dtype=float)
        w = np.array(self.widths, dtype=float)
        if c.ndim != 2 or c.shape[1] < 1:
            raise InvalidInputError(f"Universe centres must have shape (m, L), got {c.shape}")
        if w.shape != (c.shape[0],):
            raise InvalidInputError(
                f"Universe widths must have shape ({c.shape[0]},) to match centres {c.shape}, "
                f"got {w.shape}"
            )
        if not (np.all(np.isfinite(c)) and np.all(np.isfinite(w)) and np.all(w > 0)):
            raise InvalidInputError(f"Universe needs finite centres and widths > 0, got {w}")
        c.setflags(write=False)
        w.setflags(write=False)
        object.__setattr__(self, "centres", c)
        object.__setattr__(self, "widths", w)

    @property
    def inputs(self) -> int:
        """Number of inputs ``m``."""
        return int(self.centres.shape[0])

    @property
    def sets(self) -> int:
        """Number of sets per input ``L``."""
        return int(self.centres.shape[1])

    @classmethod
    def paper(cls, inputs: int) -> Universe:
        """The paper's sets for ``inputs`` inputs: centres ±π/6, ±π/12, 0 and ``w = π/24``."""
        return cls(np.tile(PAPER_CENTRES, (inputs, 1)), np.full(inputs, PAPER_WIDTH))

    @classmethod
    def from_ranges(cls, lower: ArrayLike, upper: ArrayLike, sets: int = 5) -> Universe:
        """Evenly spaced sets over ``[lower_j, upper_j]`` per input, width = half the spacing.

        Half the spacing is the paper's ratio (spacing π/12, width π/24).
        """
        lo = vector("lower", lower)
        hi = vector("upper", upper)
        if lo.shape != hi.shape or lo.ndim != 1:
            raise InvalidInputError(
                f"lower and upper must be 1-D of equal shape, got {lo.shape} and {hi.shape}"
            )
        if sets < 2:
            raise InvalidInputError(f"A scaled universe needs at least 2 sets, got {sets}")
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(hi > lo)):
            raise InvalidInputError(
                f"Universe ranges must be finite with upper > lower, got {lo} .. {hi}"
            )
        frac = np.linspace(0.0, 1.0, sets)
        centres = lo[:, None] + (hi - lo)[:, None] * frac[None, :]
        return cls(centres, 0.5 * (hi - lo) / (sets - 1))
