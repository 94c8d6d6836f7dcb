"""One exception hierarchy for the whole library.

Every error raised on purpose by ``afbdsc_nlink`` derives from :class:`AfbdscError`.
Bad input is also a :class:`ValueError` (so ``except ValueError`` keeps working), a
diverging simulation is also a :class:`RuntimeError` and carries what was computed.
"""

from __future__ import annotations

from typing import Any


class AfbdscError(Exception):
    """Base class of every error raised by afbdsc-nlink."""


class InvalidInputError(AfbdscError, ValueError):
    """An argument has the wrong shape, type, value or name.

    Attributes
    ----------
    field : str or None
        The field refused, as a dotted path from the object the caller gave (``"duration"``,
        ``"gains.tau_f"``, ``"timing.dt"``, ``"uncertainty.payload"``); None where the error
        is not about one field. The command line maps it to its flag.
    value : object
        The value refused (None where ``field`` is None).
    """

    def __init__(self, message: str, *, field: str | None = None, value: Any = None) -> None:
        super().__init__(message)
        self.field = field
        self.value = value

    def within(self, prefix: str) -> InvalidInputError:
        """Put ``field`` under ``prefix`` (``"tau_f"`` in ``"gains"``: ``"gains.tau_f"``).

        An error without a field gets ``prefix`` itself; returns ``self`` (to ``raise``).
        """
        self.field = prefix if self.field is None else f"{prefix}.{self.field}"
        return self

    def __reduce__(self) -> Any:  # pickles with its field, value and a subclass's attributes
        return (_rebuild, (type(self), self.args), dict(vars(self)))


def _rebuild(cls: type[InvalidInputError], args: tuple[Any, ...]) -> InvalidInputError:
    err = cls.__new__(cls)
    Exception.__init__(err, *args)
    return err  # its attributes: the state pickle restores next


class RobotLoadError(InvalidInputError):
    """A robot description cannot be loaded or is not a fixed-base serial arm we support."""


class DivergenceError(AfbdscError, RuntimeError):
    """The closed loop became non-finite or left its sane bounds.

    Attributes
    ----------
    result : TrackingResult
        Everything logged up to and including the last finite sample.
    time : float
        Simulated time [s] at which divergence was detected.
    """

    def __init__(self, message: str, result: Any, time: float) -> None:
        super().__init__(message)
        self.result = result
        self.time = time


class PathInfeasibleError(InvalidInputError):
    """A task-space path cannot be followed: out of reach, a joint or velocity limit, a singularity.

    Attributes
    ----------
    cause : str
        ``"reach"``, ``"singularity"``, ``"position_limit"``, ``"velocity_limit"``,
        ``"acceleration_limit"`` or ``"jerk_limit"``.
    time : float
        Path time [s] of the first sample where it fails.
    joint : str or None
        The joint at fault (limits), else None.
    """

    def __init__(self, message: str, cause: str, time: float, joint: str | None = None) -> None:
        super().__init__(message)
        self.cause = cause
        self.time = time
        self.joint = joint


class MetricKeyError(AfbdscError, KeyError):
    """A metric that a run does not have, such as a key that names another window."""

    def __str__(self) -> str:  # KeyError would print the message as a quoted repr
        return str(self.args[0]) if self.args else ""


class MissingExtraError(AfbdscError, ImportError):
    """An optional dependency (an ``extra``) is not installed."""


class ViewerServerError(AfbdscError, RuntimeError):
    """The meshcat server could not be started or stopped responding."""


class AfbdscWarning(UserWarning):
    """Base class of the warnings afbdsc-nlink issues."""


class ShortRunWarning(AfbdscWarning):
    """A run ends before the settling window of its metrics starts (those metrics are NaN)."""


class TorqueLimitWarning(AfbdscWarning):
    """The commanded torque exceeded the robot's effort limits, which the run did not apply."""


class ReferenceAccelerationWarning(AfbdscWarning):
    """A reference's finite-difference acceleration is implausibly large (is ``q_d`` smooth?)."""


class ReferenceLimitWarning(AfbdscWarning):
    """The reference leaves a joint's position limits."""


class MimicJointWarning(AfbdscWarning):
    """A URDF's mimic joints were locked at load (they are not controlled as joints)."""


class StoreWarning(AfbdscWarning):
    """A study's store held a damaged batch file, which the study computes again."""
