"""A run's metrics with their joints, units and window: :class:`Metrics`.

``result.metrics`` is a :class:`Metrics`: a ``dict`` of ``key -> values`` (per-joint lists,
``theta_norm_final`` and ``required_effort`` single numbers) that also knows the joint names,
the unit of each key and the window ``t >= window_s`` the error metrics were measured over.
Being a dict, it pickles, compares and ``json.dumps`` as one; :meth:`Metrics.table` gives the
per-joint values as a pandas table, one row per joint.

The keys are the same whatever the window (``rmse``, not ``rmse_after_1s``). A key of the
releases that named the window (``metrics["rmse_after_1s"]``) still reads, with a
:class:`DeprecationWarning` naming today's key, when it names this run's window; a key that
names another window raises :class:`~afbdsc_nlink.errors.MetricKeyError` naming today's key
and the run's window (``result.metrics_at(0.5)`` measures another window).
"""

from __future__ import annotations

import difflib
import warnings
from collections.abc import Mapping, Sequence
from typing import Any

from ..errors import MetricKeyError
from .metrics import windowed_key

__all__ = ["UNITS", "Metrics"]

#: The unit of each metric on a revolute (or continuous) joint; ``""``: a pure number.
UNITS: dict[str, str] = {
    "rmse": "rad",
    "max_abs_error": "rad",
    "max_abs_tau": "N·m",
    "tau_total_variation": "N·m",
    "saturated_fraction": "",  # of the samples
    "max_tau_rate": "N·m/s",  # of the commanded torque
    "rate_exceeded_fraction": "",  # of the sample pairs, above the rate limit
    "required_effort": "",  # of the torque limit
    "required_effort_per_joint": "",
    "required_rate": "",  # of the torque-rate limit
    "required_rate_per_joint": "",
    "theta_norm_final": "",  # the adaptive weights' norm (no one physical unit)
}

#: The same units on a prismatic joint.
_PRISMATIC = {"rad": "m", "N·m": "N", "N·m/s": "N/s"}


class Metrics(dict[str, Any]):
    """The metrics of one run: ``key -> values``, with the joints, units and window.

    Parameters
    ----------
    values : mapping
        ``key -> (n,) list`` per joint, or a number (``theta_norm_final``,
        ``required_effort``).
    joints : sequence of str
        The ``n`` joint names, in the order of the lists.
    window_s : float
        Start of the window ``t >= window_s`` [s] of ``rmse``, ``max_abs_error`` and
        ``tau_total_variation`` (``result.info["t_settle"]``).
    joint_types : sequence of str, optional
        ``"revolute"``, ``"continuous"`` or ``"prismatic"`` per joint (default: revolute); a
        prismatic joint's errors are in m and its forces in N.

    Attributes
    ----------
    joints : tuple of str
    window_s : float
    joint_types : tuple of str
    """

    def __init__(
        self,
        values: Mapping[str, Any] = (),  # type: ignore[assignment]
        *,
        joints: Sequence[str] = (),
        window_s: float = 1.0,
        joint_types: Sequence[str] | None = None,
    ) -> None:
        super().__init__(values)
        self.joints = tuple(str(j) for j in joints)
        self.window_s = float(window_s)
        types = ("revolute",) * len(self.joints) if joint_types is None else joint_types
        self.joint_types = tuple(str(t) for t in types)

    @property
    def units(self) -> dict[str, str]:
        """The unit of each key (``"rad"``, ``"N·m"``, ``""`` for a pure number).

        On an arm of prismatic joints ``"m"`` and ``"N"``; of both kinds ``"rad or m"`` and
        ``"N·m or N"`` (:meth:`joint_units` then tells each joint's).
        """
        out = {}
        for key in self:
            units = list(dict.fromkeys(self.joint_units(key)))  # revolute's first
            units.sort(key=lambda u: u in _PRISMATIC.values())
            out[key] = " or ".join(units)
        return out

    def joint_units(self, key: str) -> tuple[str, ...]:
        """The unit of ``key`` on each joint (a prismatic joint's in m and N)."""
        unit = UNITS.get(key, "")
        if not self.joint_types:
            return (unit,)
        return tuple(
            _PRISMATIC.get(unit, unit) if kind == "prismatic" else unit for kind in self.joint_types
        )

    def table(self) -> Any:
        """The per-joint metrics as a pandas DataFrame: one row per joint, one column per key.

        The index is the joint names (``joint``); the units are in ``frame.attrs["units"]``
        and the window in ``frame.attrs["window_s"]`` [s]. The single numbers
        (``theta_norm_final``, ``required_effort``) are in ``frame.attrs["run"]``. Needs
        pandas (the ``sweep`` extra).
        """
        from .tables import require_pandas

        pd = require_pandas("Metrics.table")
        n = len(self.joints)
        columns = {k: list(v) for k, v in self.items() if _per_joint(v) and len(v) == n}
        frame = pd.DataFrame(columns, index=pd.Index(list(self.joints), name="joint"))
        units = self.units
        frame.attrs["units"] = {k: units[k] for k in columns}
        frame.attrs["window_s"] = self.window_s
        frame.attrs["run"] = {k: v for k, v in self.items() if k not in columns}
        return frame

    def __missing__(self, key: str) -> Any:
        """A key of the releases that named the window, else a :class:`MetricKeyError`."""
        old = windowed_key(key) if isinstance(key, str) else None
        if old is not None and old[0] in self:
            name, window = old
            if f"{window:g}" == f"{self.window_s:g}":
                warnings.warn(
                    f"metrics[{key!r}] is metrics[{name!r}] now: the keys no longer name the "
                    f"window (t >= {self.window_s:g} s is metrics.window_s, "
                    "result.info['t_settle'])",
                    DeprecationWarning,
                    stacklevel=3,
                )
                return self[name]
            raise MetricKeyError(
                f"no metric {key!r}: the keys no longer name the window, and this run's "
                f"window is t >= {self.window_s:g} s, not {window:g} s; "
                f"metrics[{name!r}] is over t >= {self.window_s:g} s, and "
                f"result.metrics_at({window:g})[{name!r}] measures t >= {window:g} s (from the "
                "logged samples)"
            )
        close = difflib.get_close_matches(str(key), list(self), n=3)
        hint = f"; did you mean {close}?" if close else ""
        raise MetricKeyError(f"no metric {key!r}: the metrics are {list(self)}{hint}")

    def get(self, key: str, default: Any = None) -> Any:
        """``self[key]``, or ``default`` if there is none (an old key as :meth:`__missing__`)."""
        if key in self:
            return dict.__getitem__(self, key)
        try:
            return self.__missing__(key)
        except MetricKeyError:
            return default

    def copy(self) -> Metrics:
        """A copy (the lists shared), with the same joints, window and joint types."""
        return Metrics(
            self, joints=self.joints, window_s=self.window_s, joint_types=self.joint_types
        )

    def __repr__(self) -> str:
        """The window, the joints and each key with its unit."""
        units = self.units
        items = ", ".join(
            f"{k!r}: {_short(v)}{f' [{units[k]}]' if units.get(k) else ''}" for k, v in self.items()
        )
        return f"Metrics(window t >= {self.window_s:g} s, joints {list(self.joints)}, {{{items}}})"


def _per_joint(value: Any) -> bool:
    return isinstance(value, Sequence) and not isinstance(value, str)


def _short(value: Any) -> str:
    if _per_joint(value):
        return "[" + ", ".join(f"{float(v):.4g}" for v in value) + "]"
    if isinstance(value, float):
        return f"{value:.4g}"
    return repr(value)
