"""The closed-loop result: the logged time series, the metrics of every sample, save and load."""

from __future__ import annotations

import contextlib
import copy
import errno
import json
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .._validate import number
from ..errors import InvalidInputError
from .files import (
    NPY_MAGIC,
    READ_ERRORS,
    ZIP_MAGIC,
    check_arrays,
    check_metrics,
    check_parameters,
    json_default,
    json_object,
    member,
    not_npz,
    save_error,
    temp_file,
    unreadable,
    upgraded,
)
from .metric_set import Metrics
from .metrics import compute_metrics, upgrade_keys, warn_empty_window
from .tables import html_table, joint_labels, result_facts, result_frame, result_repr

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["TrackingResult"]


@dataclass
class TrackingResult:
    """A closed-loop run, logged at the control samples (every ``log_every``-th one).

    Attributes
    ----------
    t : (K,)
        Sample times [s].
    q, dq : (K, n)
        Joint positions [rad] and velocities [rad/s] of the plant: the true state, whatever
        the controller measured.
    q_d, dq_d : (K, n)
        Reference positions and velocities.
    tau : (K, n)
        Torque that reached the joints over the period that starts at each sample [N·m].
    theta_norm : (K,)
        Norm of all adaptive weights (0 for non-adaptive controllers).
    saturated : (K, n) bool or None
        Where the torque was clipped by actuator limits (None without limits).
    info : dict
        What produced the run (robot and how it was loaded, controller, gains, settings, dt,
        the metrics window ``t_settle`` [s], ...), JSON-able descriptions.
    run_metrics : dict or None
        The metrics accumulated over *every* control sample while the run was simulated,
        whatever ``log_every`` kept; :attr:`metrics` gives them with their joints, units and
        window. ``None`` for a result built by hand: the metrics then come from the log.
    q_measured, dq_measured : (K, n) or None
        What the controller saw (a run with a ``Sensing``), else None: it saw ``q``, ``dq``.
    tau_commanded : (K, n) or None
        What the controller commanded (a run with an ``Actuation``), else None: ``tau``.
    theta_hat : (K, p) or None
        The adaptive controller's parameter estimate after each logged sample's update (a
        controller with ``adaptive_parameters``, as Slotine–Li), else None; its names are
        ``info["parameter_names"]``, its start ``info["theta_hat_initial"]``.
    """

    t: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    q_d: np.ndarray
    dq_d: np.ndarray
    tau: np.ndarray
    theta_norm: np.ndarray
    saturated: np.ndarray | None = None
    info: dict[str, Any] = field(default_factory=dict)
    run_metrics: dict[str, Any] | None = None
    q_measured: np.ndarray | None = None
    dq_measured: np.ndarray | None = None
    tau_commanded: np.ndarray | None = None
    theta_hat: np.ndarray | None = None

    _ARRAYS = ("t", "q", "dq", "q_d", "dq_d", "tau", "theta_norm")
    #: The optional ``(K, n)`` arrays of what was seen and commanded.
    _SIGNALS = ("q_measured", "dq_measured", "tau_commanded")

    @property
    def e(self) -> np.ndarray:
        """Tracking error ``q − q_d``, ``(K, n)`` [rad] (eq. 16)."""
        return self.q - self.q_d

    @property
    def n(self) -> int:
        """Number of joints."""
        return int(self.q.shape[1])

    @property
    def t_settle(self) -> float:
        """Start of the metrics window ``t >= t_settle`` [s] (``info["t_settle"]``, else 1)."""
        return float(self.info.get("t_settle", 1.0))

    def metrics_at(self, t_settle: float = 1.0) -> Metrics:
        """The metrics (``docs/protocol.md``) of the logged samples with window ``t >= t_settle``.

        The keys are those of :attr:`metrics`, the window is ``metrics_at(...).window_s``.
        Computed from the log: with ``log_every > 1`` that is every ``log_every``-th sample;
        :attr:`metrics` is exact.
        """
        t_settle = number("t_settle", t_settle, minimum=0.0, strict=False, unit="s")
        rate = self.info.get("torque_rate_limit")
        values = compute_metrics(
            self.t, self.e, self.tau, self.theta_norm, t_settle, saturated=self.saturated,
            commanded=self.tau_commanded, rate_limit=None if rate is None else np.asarray(rate),
        )  # fmt: skip
        return self._metrics(values, t_settle)

    @property
    def metrics(self) -> Metrics:
        """The metrics over every control sample (``docs/protocol.md``), a copy.

        A :class:`~afbdsc_nlink.results.Metrics`: ``metrics["rmse"]`` is the per-joint list;
        it knows the ``joints``, the ``units`` of each key and the window ``window_s`` (the
        run's ``t_settle``, 1 s unless it chose another), and gives a ``table()``. A run that
        ended before its window gives NaN there and a
        :class:`~afbdsc_nlink.errors.ShortRunWarning`.
        """
        if self.run_metrics is not None:
            values = copy.deepcopy(self.run_metrics)
            if any(math.isnan(v) for v in values.get("rmse", ())):
                warn_empty_window(self.t_settle, float(self.t[-1]) if self.t.size else 0.0)
            return self._metrics(values, self.t_settle)
        return self.metrics_at(self.t_settle)

    def summary(self) -> Any:
        """The metrics as a table: one row per joint, one column per metric (needs pandas).

        :meth:`Metrics.table <afbdsc_nlink.results.Metrics.table>` of :attr:`metrics`: the
        units in ``attrs["units"]``, the window in ``attrs["window_s"]`` [s].
        """
        return self.metrics.table()

    def _metrics(self, values: dict[str, Any], t_settle: float) -> Metrics:
        types = self.info.get("joint_types")
        return Metrics(
            values, joints=joint_labels(self), window_s=t_settle,
            joint_types=types if isinstance(types, list) and len(types) == self.n else None,
        )  # fmt: skip

    def load_robot(self) -> Any:
        """The robot this run was on, loaded again from ``info["robot_source"]``.

        A robot loaded by name or URDF path (with its ``chain``, locked joints, package
        folders, gravity and flange) or a generated chain; what ``animate()`` shows and what a
        rerun (``track(result.load_robot(), ...)``) drives.

        Raises
        ------
        InvalidInputError
            ``info`` records no source (a robot built by hand, or a result of a release that
            did not record it: pass the robot yourself).
        RobotLoadError
            The source no longer loads (a URDF file moved).
        """
        from ..model.reload import robot_from_info

        return robot_from_info(self.info)

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write every array and ``info`` to ``.npz``; :meth:`load` returns them bit for bit.

        The file is written to a temporary file in the same folder, then renamed into place:
        a save that fails half-way (disk full, a file-size limit, Ctrl-C) leaves a previous
        file of that name intact and removes the temporary file.

        Returns
        -------
        Path
            The file written (``.npz`` is appended when ``path`` has another suffix).

        Raises
        ------
        InvalidInputError
            An array holds no numbers (objects, text): :meth:`load` would refuse the file.
        OSError
            The file cannot be written; of the same class and ``errno`` as the operating
            system's error, with ``filename`` the target path and a message that says so.
        """
        p = Path(path)
        if p.suffix != ".npz":
            p = p.with_suffix(p.suffix + ".npz") if p.suffix else p.with_suffix(".npz")
        arrays: dict[str, Any] = {name: getattr(self, name) for name in self._ARRAYS}
        if self.saturated is not None:
            arrays["saturated"] = self.saturated
        for name in (*self._SIGNALS, "theta_hat"):
            if getattr(self, name) is not None:
                arrays[name] = getattr(self, name)
        for name, value in arrays.items():  # what load would refuse is not written
            kind = np.asarray(value).dtype.kind
            if kind not in ("b" if name == "saturated" else "fiu"):
                raise InvalidInputError(
                    f"cannot save the result to {p}: {name} must hold "
                    f"{'booleans' if name == 'saturated' else 'real numbers'}, got dtype "
                    f"{np.asarray(value).dtype}"
                )
        if self.run_metrics is not None:
            arrays["metrics"] = np.array(json.dumps(self.run_metrics))
        arrays["info"] = np.array(json.dumps(self.info, default=json_default))
        if p.is_dir():
            raise IsADirectoryError(
                errno.EISDIR, "cannot save a result: the path is a folder, expected a file", str(p)
            )
        tmp: Path | None = None
        try:
            p.parent.mkdir(parents=True, exist_ok=True)
            tmp, f = temp_file(p)
            with f:
                np.savez(f, **arrays)
                f.flush()
                os.fsync(f.fileno())
            os.replace(tmp, p)
            tmp = None
        except OSError as exc:
            raise save_error(exc, p) from exc
        finally:
            if tmp is not None:
                with contextlib.suppress(OSError):
                    tmp.unlink()
        return p

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> TrackingResult:
        """Read a result written by :meth:`save`.

        Only numbers and JSON text are read (never pickled objects), and the file is checked:
        every array is there, with the shape that matches ``t`` and the other arrays.

        Raises
        ------
        InvalidInputError
            Naming the file and what is wrong: missing, a folder, empty, not an ``.npz``
            archive (text, a single ``.npy`` array, random bytes), truncated or corrupt, a
            missing or inconsistent array, ``info`` or ``metrics`` that is not a JSON object.

        A file of a release whose metric keys named the window (``rmse_after_1s``, in the
        member ``summary``) loads with today's keys (``rmse``) and its window in
        ``info["t_settle"]``.
        """
        p = Path(path)
        if p.is_dir():
            raise InvalidInputError(f"{p} is a folder, not a result file (.npz)")
        if not p.exists():
            raise InvalidInputError(f"No result file {p}")
        if not p.is_file():
            raise InvalidInputError(f"{p} is not a regular file, expected a result file (.npz)")
        try:
            with open(p, "rb") as f:
                head = f.read(len(NPY_MAGIC))
        except OSError as exc:
            raise InvalidInputError(
                f"cannot read the result file {p}: {exc.strerror or exc}"
            ) from exc
        if not head.startswith(ZIP_MAGIC):
            raise InvalidInputError(not_npz(p, head))
        try:  # our own file object: numpy leaks the one it opens when the archive is bad
            with open(p, "rb") as f, np.load(f, allow_pickle=False) as data:
                keys = set(data.files)
                missing = [k for k in (*cls._ARRAYS, "info") if k not in keys]
                if missing:
                    raise InvalidInputError(
                        f"{p} is not a TrackingResult file: missing {missing} "
                        f"(it holds {sorted(keys)})"
                    )
                arrays = {k: member(p, data, k) for k in cls._ARRAYS}
                saturated = member(p, data, "saturated") if "saturated" in keys else None
                signals = {k: member(p, data, k) for k in cls._SIGNALS if k in keys}
                theta_hat = member(p, data, "theta_hat") if "theta_hat" in keys else None
                info_text = member(p, data, "info")
                # "summary": the member of releases whose keys named the window
                stored = "metrics" if "metrics" in keys else "summary"
                metrics_text = member(p, data, stored) if stored in keys else None
        except InvalidInputError:
            raise
        except READ_ERRORS as exc:
            raise InvalidInputError(unreadable(p, "the archive", exc)) from exc
        check_arrays(p, arrays, saturated)
        for name, value in signals.items():
            if value.shape != arrays["q"].shape or value.dtype.kind not in "fiu":
                raise InvalidInputError(
                    f"{p} is inconsistent: {name} must be real numbers of q's shape "
                    f"{arrays['q'].shape}, got {value.dtype} of shape {value.shape}"
                )
        info = json_object(p, "info", info_text)
        if theta_hat is not None:
            check_parameters(p, theta_hat, arrays["t"].shape[0], info.get("parameter_names"))
        run_metrics = None
        if metrics_text is not None:
            run_metrics, window = upgraded(p, json_object(p, stored, metrics_text))
            if window is not None:
                info.setdefault("t_settle", window)
        if isinstance(info.get("n"), int) and arrays["q"].shape[1] != info["n"]:
            raise InvalidInputError(
                f"{p} is inconsistent: q has {arrays['q'].shape[1]} columns but info says "
                f"n = {info['n']} joints"
            )
        if run_metrics is not None:
            check_metrics(p, run_metrics, arrays["q"].shape[1])
        return cls(
            **arrays, saturated=saturated, info=info, run_metrics=run_metrics,
            theta_hat=theta_hat, **signals,
        )  # fmt: skip

    def truncated(self, count: int, run_metrics: dict[str, Any] | None = None) -> TrackingResult:
        """The first ``count`` logged samples (a copy), with the ``run_metrics`` of those."""
        sat = None if self.saturated is None else self.saturated[:count].copy()
        arrays = {k: getattr(self, k)[:count].copy() for k in self._ARRAYS}
        signals = {
            k: getattr(self, k)[:count].copy()
            for k in self._SIGNALS
            if getattr(self, k) is not None
        }
        theta_hat = None if self.theta_hat is None else self.theta_hat[:count].copy()
        return TrackingResult(
            **arrays, saturated=sat, info=dict(self.info), run_metrics=run_metrics,
            theta_hat=theta_hat, **signals,
        )  # fmt: skip

    def __setstate__(self, state: dict[str, Any]) -> None:
        """Unpickle; a result pickled by a release that stored ``summary`` gets today's keys."""
        if "summary" in state:
            old = state.pop("summary")
            info = dict(state.get("info") or {})
            upgraded, window = (None, None) if old is None else upgrade_keys(old)
            if window is not None:
                info.setdefault("t_settle", window)
            state = {**state, "run_metrics": upgraded, "info": info}
        self.__dict__.update(state)

    def animate(self, robot: Any = None, **kwargs: Any) -> Path | str:
        """Animate this run in meshcat; see :func:`afbdsc_nlink.views.meshcat.animate`.

        ``result.animate(html="run.html")`` writes one offline HTML file;
        ``result.animate(live=True)`` serves it on 127.0.0.1. Needs the ``viz`` extra.
        """
        from ..views.meshcat import animate  # the view layer, imported only when asked

        return animate(self, robot, **kwargs)

    def plot(self, kind: str = "tracking", joints: Sequence[int | str] | None = None) -> Figure:
        """A figure of this run, one panel per joint against t [s] (nothing is written).

        Parameters
        ----------
        kind : {"tracking", "error", "torque", "torque_rate", "theta_hat"}
            ``"tracking"``: q and q_d [rad]; ``"error"``: the true |e| [rad] on a log axis
            floored at half the 1st percentile of |e| > 0 after ``t_settle`` (the floor is in
            the axis label; a dotted line at ``t_settle``), and what the controller saw
            beside it when it had a sensing; ``"torque"``: τ [N·m] as its min/max band and
            mean over 50 ms windows (the sign term makes it chatter at the sampling rate);
            ``"torque_rate"``: the commanded torque's |dτ/dt| [N·m/s] between logged
            samples on a log axis, the applied one's after an actuation, and the arm's
            rate limit when known; ``"theta_hat"`` (an adaptive controller's run): ``θ̂(t) −
            θ̂(0)`` of each body's parameters (θ̂(0) is the URDF's for Slotine–Li), one panel
            per body, ``joints`` choosing the bodies by the joint that carries them.
        joints : sequence of int or str, optional
            The joints to draw, by index or name (default: all), in a grid of up to 4 columns.

        Returns
        -------
        matplotlib.figure.Figure
            Made without pyplot: no backend is selected, pyplot's figures are untouched (a
            notebook shows it as the cell's value; ``fig.savefig(path)`` writes it).

        Raises
        ------
        InvalidInputError
            An unknown ``kind`` (naming the choices) or joint.
        """
        from ..views.plots import result_figure  # the view layer, imported only when asked

        return result_figure(self, kind, joints)

    def to_pandas(self, wide: bool = False) -> Any:
        """The logged samples as a pandas DataFrame (needs the ``sweep`` extra).

        Parameters
        ----------
        wide : bool
            False (default): the long form, ``K · n`` rows, one per sample and joint, with
            the columns ``t`` [s], ``joint`` (the joint's name, a categorical in the robot's
            order), ``q``, ``q_d``, ``e`` [rad] and ``tau`` [N·m]; sample by sample, the
            joints in order within each. True: ``K`` rows, one per sample, with the columns
            ``t`` then ``q[<joint>]`` for every joint, then ``q_d[<joint>]``, ``e[<joint>]``
            and ``tau[<joint>]`` (``<joint>`` a name in ``info["joint_names"]``, else
            ``joint 1``, ``joint 2``, ...).

        Returns
        -------
        pandas.DataFrame

        Raises
        ------
        MissingExtraError
            pandas is not installed (``pip install "afbdsc-nlink[sweep]"``).
        """
        return result_frame(self, wide)

    def __repr__(self) -> str:
        """The controller, robot, samples, plant and headline metrics, in a few lines."""
        return result_repr(self)

    def _repr_html_(self) -> str:
        """The facts of :meth:`__repr__` as a small HTML table (a notebook shows it)."""
        return html_table("TrackingResult", result_facts(self))
