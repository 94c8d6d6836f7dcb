"""The timing of a run as data: :class:`Timing`, the periods, the metrics window and the log."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

from .._validate import integer, meta, number
from ..errors import InvalidInputError
from .simulate import plant_substeps

__all__ = ["FRANKA_DT", "UR_DT", "Timing"]

#: A UR e-Series controller's cycle [s]: RTDE at 500 Hz.
UR_DT = 2e-3

#: libfranka's control cycle [s]: 1 kHz.
FRANKA_DT = 1e-3


@dataclass(frozen=True)
class Timing:
    """How a run is sampled, integrated, measured and logged (validated when made).

    Parameters
    ----------
    dt : float
        Control period [s] (default 1 ms, the paper's 1 kHz).
    plant_dt : float, optional
        Plant (RK4) step [s], a whole fraction of ``dt``; default ``dt``.
    t_settle : float
        Start of the metrics window [s] (default 1 s, the protocol's).
    log_every : int, optional
        Keep every ``log_every``-th sample; None: the caller's default (``track`` logs every
        sample, ``sweep`` none, to keep a large study in memory).
    """

    dt: float = field(default=1e-3, metadata=meta("control period", "s", 0.0))
    plant_dt: float | None = field(
        default=None, metadata=meta("plant RK4 step, a whole fraction of dt (default dt)", "s", 0.0)
    )
    t_settle: float = field(
        default=1.0, metadata=meta("start of the metrics window", "s", 0.0, strict=False)
    )
    log_every: int | None = field(
        default=None, metadata=meta("keep every k-th sample in the log", "", 1.0, strict=False)
    )

    def __post_init__(self) -> None:
        object.__setattr__(self, "dt", number("control period dt", self.dt, minimum=0.0, unit="s",
                                              field="dt"))  # fmt: skip
        if self.plant_dt is not None:
            object.__setattr__(self, "plant_dt", number("plant_dt", self.plant_dt, minimum=0.0,
                                                        unit="s"))  # fmt: skip
        try:
            plant_substeps(self.dt, self.plant_dt)  # a whole number of plant steps per period
        except InvalidInputError as exc:
            if exc.field is None:
                exc.within("plant_dt")
            raise
        object.__setattr__(self, "t_settle", number("t_settle", self.t_settle, minimum=0.0,
                                                    strict=False, unit="s"))  # fmt: skip
        if self.log_every is not None:
            object.__setattr__(self, "log_every", integer("log_every", self.log_every, minimum=1))

    @classmethod
    def ur(cls, **changes: Any) -> Timing:
        """A UR e-Series arm's: 500 Hz control, ``dt`` = 2 ms (RTDE's cycle).

        With :meth:`~afbdsc_nlink.sim.actuation.Actuation.ur` (one sample of delay).
        """
        return replace(cls(dt=UR_DT), **changes)

    @classmethod
    def franka(cls, **changes: Any) -> Timing:
        """A Franka arm's: 1 kHz control, ``dt`` = 1 ms (libfranka's cycle, the default)."""
        return replace(cls(dt=FRANKA_DT), **changes)

    @property
    def substeps(self) -> int:
        """Plant steps per control period."""
        return plant_substeps(self.dt, self.plant_dt)

    def replace(self, **changes: Any) -> Timing:
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)

    def describe(self) -> dict[str, Any]:
        """JSON-able fields."""
        return dict(vars(self))
