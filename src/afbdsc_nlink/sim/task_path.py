"""Paths in task space: where a frame of the robot should be, as a function of time.

A :class:`TaskPath` gives the position ``p(t)`` ``(K, 3)`` [m] of a frame in the world and,
optionally, its orientation ``R(t)`` ``(K, 3, 3)`` (None: the IK holds the orientation the
frame has at the start). It is built from

- a straight line (:meth:`TaskPath.line`), waypoints (:meth:`TaskPath.waypoints`): rest to
  rest along each segment at a cruise speed, with smooth speed ramps;
- a circle or an arc (:meth:`TaskPath.circle`, :meth:`TaskPath.arc`): rest to rest along the
  arc at a cruise speed;
- samples of poses over time (:meth:`TaskPath.samples`): a cubic spline through the
  positions, and orientations interpolated by slerp between samples.

The timed kinds move rest to rest along each segment or arc by the timing law of
:mod:`.path_timing`, whose ``s``, ``ṡ``, ``s̈`` are closed forms, so the path's velocity is
exact wherever it is needed. Everything here is plain numpy data and pickles.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._validate import number
from ..errors import InvalidInputError
from .path_timing import DEFAULT_ACCELERATION, RestToRest, TimedRestToRest

__all__ = ["KINDS", "TaskPath", "quaternion_to_matrix"]

#: The kinds of path.
KINDS = ("line", "circle", "arc", "waypoints", "samples")


def quaternion_to_matrix(quaternions: ArrayLike) -> np.ndarray:
    """Rotation matrices ``(K, 3, 3)`` of unit quaternions ``(K, 4)`` ordered ``(x, y, z, w)``."""
    qv = np.asarray(quaternions, dtype=float)
    x, y, z, w = qv[:, 0], qv[:, 1], qv[:, 2], qv[:, 3]
    out = np.empty((qv.shape[0], 3, 3))
    out[:, 0, 0] = 1 - 2 * (y * y + z * z)
    out[:, 0, 1] = 2 * (x * y - z * w)
    out[:, 0, 2] = 2 * (x * z + y * w)
    out[:, 1, 0] = 2 * (x * y + z * w)
    out[:, 1, 1] = 1 - 2 * (x * x + z * z)
    out[:, 1, 2] = 2 * (y * z - x * w)
    out[:, 2, 0] = 2 * (x * z - y * w)
    out[:, 2, 1] = 2 * (y * z + x * w)
    out[:, 2, 2] = 1 - 2 * (x * x + y * y)
    return out


def _slerp(q0: np.ndarray, q1: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Unit quaternions ``(K, 4)`` between ``q0`` and ``q1`` ``(K, 4)`` at fractions ``u``."""
    dot = np.sum(q0 * q1, axis=1)
    q1 = np.where(dot[:, None] < 0, -q1, q1)  # the short way round
    dot = np.abs(dot)
    theta = np.arccos(np.clip(dot, -1.0, 1.0))
    small = theta < 1e-9
    sin = np.where(small, 1.0, np.sin(theta))
    a = np.where(small, 1.0 - u, np.sin((1.0 - u) * theta) / sin)
    b = np.where(small, u, np.sin(u * theta) / sin)
    out = a[:, None] * q0 + b[:, None] * q1
    return out / np.linalg.norm(out, axis=1, keepdims=True)


def _points(name: str, value: ArrayLike, count: int | None = None) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim != 2 or arr.shape[1] != 3 or (count is not None and arr.shape[0] != count):
        want = f"({count}, 3)" if count is not None else "(k, 3)"
        raise InvalidInputError(f"{name} must be positions of shape {want} [m], got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        row = int(np.flatnonzero(~np.all(np.isfinite(arr), axis=1))[0])
        raise InvalidInputError(f"{name} must be finite; row {row} is {arr[row]}")
    return arr


def _quaternions(name: str, value: ArrayLike | None, count: int) -> np.ndarray | None:
    if value is None:
        return None
    arr = np.asarray(value, dtype=float)
    if arr.shape != (count, 4):
        raise InvalidInputError(
            f"{name} must be unit quaternions (x, y, z, w) of shape ({count}, 4), got {arr.shape}"
        )
    norm = np.linalg.norm(arr, axis=1)
    bad = ~np.isfinite(norm) | (np.abs(norm - 1.0) > 1e-3)
    if bad.any():
        row = int(np.flatnonzero(bad)[0])
        raise InvalidInputError(
            f"{name}: row {row} is {arr[row]} of norm {norm[row]:.6g}; expected a unit "
            "quaternion (x, y, z, w), of norm 1 within 1e-3"
        )
    return arr / norm[:, None]


def _unit(name: str, value: ArrayLike) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)) or np.linalg.norm(arr) == 0:
        raise InvalidInputError(f"{name} must be a finite non-zero 3-vector, got {value!r}")
    return arr / np.linalg.norm(arr)


@dataclass(frozen=True, eq=False)
class TaskPath:
    """Where a frame should be over time: positions, optionally orientations.

    Build one with :meth:`line`, :meth:`circle`, :meth:`arc`, :meth:`waypoints` or
    :meth:`samples`; turn it into a joint reference with
    :func:`~afbdsc_nlink.sim.task_reference.task_reference`.

    Attributes
    ----------
    kind : str
        ``"line"``, ``"circle"``, ``"arc"``, ``"waypoints"`` or ``"samples"``.
    frame : str or None
        The robot's frame that follows the path; None: the tool frame
        (:meth:`Robot.end_effector_frame <afbdsc_nlink.model.Robot.end_effector_frame>`).
    duration : float
        When the path ends [s]; it starts at 0.
    speed : float or None
        The cruise speed asked [m/s] (None for samples, which are timed by the user).
    """

    kind: str
    frame: str | None
    duration: float = field(metadata={"unit": "s", "help": "when the path ends (it starts at 0)",
                                      "minimum": 0.0, "strict": True})  # fmt: skip
    speed: float | None = field(metadata={"unit": "m/s", "help": "cruise speed along the path",
                                          "minimum": 0.0, "strict": True})  # fmt: skip
    #: Line and waypoints: the vertices (k, 3) [m]; circle and arc: centre, u and w axes.
    _points: np.ndarray = field(repr=False)
    #: Orientations at the vertices or samples (k, 4) (x, y, z, w), or None (held).
    _quaternions: np.ndarray | None = field(repr=False)
    #: Line and waypoints: one timing law per segment and their start times; circle: one.
    _laws: tuple[RestToRest | TimedRestToRest, ...] = field(default=(), repr=False)
    _starts: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    #: Circle and arc: (radius [m], start angle [rad], sweep [rad]).
    _arc: tuple[float, float, float] | None = field(default=None, repr=False)
    #: Samples: times (k,) [s] and the spline of the positions.
    _times: np.ndarray | None = field(default=None, repr=False)
    _spline: Any = field(default=None, repr=False)

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise InvalidInputError(f"kind must be one of {KINDS}, got {self.kind!r}")
        if self.frame is not None and not isinstance(self.frame, str):
            raise InvalidInputError(f"frame must be a frame name or None, got {self.frame!r}")
        number("duration", self.duration, minimum=0.0, unit="s")
        if self.speed is not None:
            number("speed", self.speed, minimum=0.0, unit="m/s")
        if self.speed is None and self.kind not in ("samples", "waypoints"):
            raise InvalidInputError(f"a path of kind {self.kind!r} needs a speed, got None")

    # --- constructors ------------------------------------------------------------------
    @classmethod
    def line(
        cls,
        start: ArrayLike,
        end: ArrayLike,
        speed: float,
        *,
        acceleration: float = DEFAULT_ACCELERATION,
        frame: str | None = None,
    ) -> TaskPath:
        """A straight line from ``start`` to ``end`` (3,) [m], rest to rest at ``speed`` [m/s].

        The orientation is held at the frame's start orientation; ``acceleration`` [m/s²] is
        the peak along the line.
        """
        points = np.stack([np.asarray(start, dtype=float), np.asarray(end, dtype=float)])
        return cls.waypoints(points, speed=speed, acceleration=acceleration, frame=frame,
                             kind="line")  # fmt: skip

    @classmethod
    def waypoints(
        cls,
        points: ArrayLike,
        *,
        speed: float | None = None,
        times: ArrayLike | None = None,
        orientations: ArrayLike | None = None,
        acceleration: float = DEFAULT_ACCELERATION,
        frame: str | None = None,
        kind: str = "waypoints",
    ) -> TaskPath:
        """Straight segments through ``points`` (k, 3) [m], at rest at each, by speed or times.

        Parameters
        ----------
        points : (k, 3)
            The vertices [m], ``k ≥ 2``, consecutive ones distinct.
        speed : float, optional
            Cruise speed along each segment [m/s]; or
        times : (k,), optional
            Arrival times at the points [s], strictly increasing from 0: each segment then
            moves by the minimum-jerk profile in its time. Exactly one of ``speed`` and
            ``times``.
        orientations : (k, 4), optional
            Unit quaternions ``(x, y, z, w)`` at the vertices, slerped along each segment in
            step with the position; None: the start orientation is held.
        acceleration : float
            Peak acceleration along each segment [m/s²].
        frame : str, optional
            The frame that follows the path (default: the tool frame).
        """
        pts = _points("points", points)
        if pts.shape[0] < 2:
            raise InvalidInputError(f"points must have at least 2 rows, got {pts.shape[0]}")
        if (speed is None) == (times is None):
            raise InvalidInputError(
                f"waypoints need exactly one of speed= [m/s] and times= [s], got speed={speed!r}"
                f" and times={times!r}"
            )
        acceleration = number("acceleration", acceleration, minimum=0.0, unit="m/s²")
        lengths = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        if np.any(lengths < 1e-9):
            i = int(np.flatnonzero(lengths < 1e-9)[0])
            raise InvalidInputError(
                f"points {i} and {i + 1} are the same position {pts[i]}; each segment must have "
                "a length > 1e-9 m"
            )
        laws: tuple[RestToRest | TimedRestToRest, ...]
        if times is not None:
            t = np.asarray(times, dtype=float)
            if t.shape != (pts.shape[0],) or not np.all(np.isfinite(t)) or t[0] != 0.0:
                raise InvalidInputError(
                    f"times must be {pts.shape[0]} finite arrival times [s] from 0, got {times!r}"
                )
            if np.any(np.diff(t) <= 0):
                i = int(np.flatnonzero(np.diff(t) <= 0)[0]) + 1
                raise InvalidInputError(
                    f"times must increase strictly: point {i} at {t[i]:g} s after {t[i - 1]:g} s"
                )
            laws = tuple(TimedRestToRest(float(L), float(T))
                         for L, T in zip(lengths, np.diff(t), strict=True))  # fmt: skip
        else:
            speed = number("speed", speed, minimum=0.0, unit="m/s")
            laws = tuple(RestToRest(float(L), speed, acceleration) for L in lengths)
        starts = np.concatenate([[0.0], np.cumsum([law.duration for law in laws])])
        quats = _quaternions("orientations", orientations, pts.shape[0])
        return cls(kind, frame, float(starts[-1]), speed, pts, quats, laws, starts)

    @classmethod
    def circle(
        cls,
        centre: ArrayLike,
        radius: float,
        speed: float,
        *,
        normal: ArrayLike = (0.0, 0.0, 1.0),
        start_angle: float = 0.0,
        turns: float = 1.0,
        acceleration: float = DEFAULT_ACCELERATION,
        frame: str | None = None,
    ) -> TaskPath:
        """A circle of ``radius`` [m] about ``centre`` (3,) [m], rest to rest at ``speed``.

        The circle lies in the plane through ``centre`` normal to ``normal`` (default: the
        horizontal plane, world z up) and is run ``turns`` times counter-clockwise about
        ``normal`` from ``start_angle`` [rad], measured from the axis ``u``: world x
        projected on the plane (world y if ``normal`` is along x). The orientation is held.
        """
        turns = number("turns", turns, minimum=0.0)
        return cls.arc(centre, radius, 2 * math.pi * turns, speed, normal=normal,
                       start_angle=start_angle, acceleration=acceleration, frame=frame,
                       kind="circle")  # fmt: skip

    @classmethod
    def arc(
        cls,
        centre: ArrayLike,
        radius: float,
        angle: float,
        speed: float,
        *,
        normal: ArrayLike = (0.0, 0.0, 1.0),
        start_angle: float = 0.0,
        acceleration: float = DEFAULT_ACCELERATION,
        frame: str | None = None,
        kind: str = "arc",
    ) -> TaskPath:
        """An arc of ``angle`` [rad] (negative: clockwise) of a circle; see :meth:`circle`."""
        c = _points("centre", np.reshape(np.asarray(centre, dtype=float), (1, -1)), 1)[0]
        radius = number("radius", radius, minimum=0.0, unit="m")
        angle = number("angle", angle, unit="rad")
        if angle == 0.0:
            raise InvalidInputError("angle must be non-zero [rad], got 0")
        speed = number("speed", speed, minimum=0.0, unit="m/s")
        start_angle = number("start_angle", start_angle, unit="rad")
        acceleration = number("acceleration", acceleration, minimum=0.0, unit="m/s²")
        nrm = _unit("normal", normal)
        ref = np.array([1.0, 0.0, 0.0]) if abs(nrm[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        u = ref - (ref @ nrm) * nrm
        u /= np.linalg.norm(u)
        w = np.cross(nrm, u)
        law = RestToRest(radius * abs(angle), speed, acceleration)
        return cls(kind, frame, law.duration, speed, np.stack([c, u, w]), None, (law,),
                   np.zeros(1), (radius, start_angle, angle))  # fmt: skip

    @classmethod
    def samples(
        cls,
        times: ArrayLike,
        positions: ArrayLike,
        orientations: ArrayLike | None = None,
        *,
        frame: str | None = None,
    ) -> TaskPath:
        """Poses sampled over time: a cubic spline through ``positions``, slerp between poses.

        Parameters
        ----------
        times : (k,)
            Strictly increasing times [s], ``k ≥ 4``, the first 0 or more (shifted to start
            at 0 if not).
        positions : (k, 3)
            Positions of the frame [m].
        orientations : (k, 4), optional
            Unit quaternions ``(x, y, z, w)``; None: the start orientation is held.
        frame : str, optional
            The frame that follows the path (default: the tool frame).
        """
        t = np.asarray(times, dtype=float)
        if t.ndim != 1 or t.size < 4:
            raise InvalidInputError(f"times must be 1-D with at least 4 samples, got {t.shape}")
        if not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
            k = int(np.flatnonzero(~(np.diff(t) > 0))[0]) + 1 if t.size > 1 else 0
            raise InvalidInputError(
                f"times must be finite and strictly increasing; sample {k} is {t[k]} s after "
                f"{t[k - 1]} s"
            )
        pts = _points("positions", positions, t.size)
        quats = _quaternions("orientations", orientations, t.size)
        t = t - t[0]
        from scipy.interpolate import CubicSpline

        spline = CubicSpline(t, pts, axis=0, bc_type="natural")
        return cls("samples", frame, float(t[-1]), None, pts, quats, _times=t, _spline=spline)

    # --- evaluation --------------------------------------------------------------------
    def position(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Position ``p`` ``(K, 3)`` [m] and velocity ``ṗ`` ``(K, 3)`` [m/s] at ``t`` ``(K,)``.

        Held at the ends outside ``[0, duration]`` (zero velocity there).
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if self._spline is not None:
            tc = np.clip(t, 0.0, self.duration)
            inside = (t >= 0.0) & (t <= self.duration)
            return self._spline(tc), np.where(inside[:, None], self._spline(tc, 1), 0.0)
        if self._arc is not None:
            radius, a0, sweep = self._arc
            s, ds, _ = self._laws[0](t)
            phi = a0 + np.sign(sweep) * s / radius
            c, u, w = self._points
            cos, sin = np.cos(phi)[:, None], np.sin(phi)[:, None]
            dphi = (np.sign(sweep) * ds / radius)[:, None]
            return c + radius * (cos * u + sin * w), radius * dphi * (cos * w - sin * u)
        seg, s, ds = self._segments(t)
        a, b = self._points[seg], self._points[seg + 1]
        direction = (b - a) / np.linalg.norm(b - a, axis=1, keepdims=True)
        return a + s[:, None] * direction, ds[:, None] * direction

    def quaternion(self, t: ArrayLike) -> np.ndarray | None:
        """Orientation ``(K, 4)`` ``(x, y, z, w)`` at ``t`` ``(K,)``, or None (held)."""
        if self._quaternions is None:
            return None
        t = np.atleast_1d(np.asarray(t, dtype=float))
        q = self._quaternions
        if self._times is not None:
            tc = np.clip(t, 0.0, self.duration)
            k = np.clip(np.searchsorted(self._times, tc, side="right") - 1, 0, q.shape[0] - 2)
            u = (tc - self._times[k]) / (self._times[k + 1] - self._times[k])
            return _slerp(q[k], q[k + 1], np.clip(u, 0.0, 1.0))
        seg, s, _ = self._segments(t)
        lengths = np.array([law.length for law in self._laws])
        return _slerp(q[seg], q[seg + 1], s / lengths[seg])

    def rotation(self, t: ArrayLike) -> np.ndarray | None:
        """Orientation as rotation matrices ``(K, 3, 3)`` at ``t`` ``(K,)``, or None (held)."""
        quats = self.quaternion(t)
        return None if quats is None else quaternion_to_matrix(quats)

    def _segments(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Segment index ``(K,)``, arc length along it [m] and speed [m/s] at ``t``."""
        starts = self._starts
        seg = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(self._laws) - 1)
        s, ds = np.empty_like(t), np.empty_like(t)
        for i, law in enumerate(self._laws):
            mask = seg == i
            if mask.any():
                si, dsi, _ = law(t[mask] - starts[i])
                s[mask], ds[mask] = si, dsi
        return seg, s, ds

    @property
    def at_rest(self) -> bool:
        """Whether the path starts and ends at rest (every kind but samples)."""
        return self.kind != "samples"

    @property
    def length(self) -> float:
        """Length of the path [m] (of the spline's polyline through the samples for samples)."""
        if self._laws:
            return float(sum(law.length for law in self._laws))
        return float(np.sum(np.linalg.norm(np.diff(self._points, axis=0), axis=1)))

    def scaled_speed(self, speed: float) -> TaskPath:
        """The same geometry at another cruise ``speed`` [m/s] (line, circle, arc, waypoints)."""
        if self.speed is None:
            raise InvalidInputError(
                f"a path of {self.kind} timed by the user has no speed to change; retime it"
            )
        speed = number("speed", speed, minimum=0.0, unit="m/s")
        laws = tuple(
            RestToRest(law.length, speed, law.acceleration)
            for law in self._laws
            if isinstance(law, RestToRest)
        )
        starts = np.concatenate([[0.0], np.cumsum([law.duration for law in laws])])
        if self._arc is not None:
            starts = np.zeros(1)
        duration = float(laws[0].duration if self._arc is not None else starts[-1])
        return TaskPath(self.kind, self.frame, duration, speed, self._points, self._quaternions,
                        laws, starts, self._arc)  # fmt: skip

    def describe(self) -> dict[str, Any]:
        """``{"kind", "frame", "duration" [s], "speed" [m/s] or None, "length" [m]}``."""
        return {"kind": self.kind, "frame": self.frame, "duration": self.duration,
                "speed": self.speed, "length": self.length}  # fmt: skip

    def __repr__(self) -> str:
        speed = f", speed={self.speed:g} m/s" if self.speed is not None else ""
        return (
            f"TaskPath({self.kind}, frame={self.frame!r}, {self.length:.4g} m in "
            f"{self.duration:.4g} s{speed})"
        )
