"""``certify(result)``: what Theorem 1 guarantees for a run's gains, checked along the run.

The proof (eqs. 27–37) ends in ``V̇ <= −2rC + 1/2`` with ``C = (eᵀe + sᵀs + yᵀy)/2`` under
sufficient conditions on the gains (:data:`~afbdsc_nlink.theorem.conditions.CONDITIONS`).
:func:`certify` evaluates each along the logged run and returns a :class:`Certificate`: from
when they all hold (:attr:`Certificate.holds_from`), the ``r`` they admit from then on, and
the bound on ``‖e‖`` that follows (:class:`ErrorBound`), with what it rests on.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from .._validate import number
from ..errors import InvalidInputError, MissingExtraError
from ..results import TrackingResult
from .conditions import CONDITIONS, disturbance_of, margins
from .replay import LoggedGains, Replay, logged_gains, replay

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["Certificate", "ErrorBound", "certify"]

#: Relative rounding allowed when the run's ``C`` is compared with ``C̄`` (equal at ``t0``).
_ULP = 1e-12

#: What every bound rests on, beyond the conditions the run witnessed.
ASSUMPTION = (
    "the conditions hold between the logged samples as they do at them (the proof is in "
    "continuous time, the law runs at dt), and the robust condition is witnessed with the "
    "weights the run had, so the weight error ½Σθ̃ᵀΓθ̃ of V (eq. 27) is not needed"
)


@dataclass(frozen=True)
class ErrorBound:
    r"""``‖e(t)‖ <= sqrt(2 C̄(t))`` for ``t >= t0``: the comparison lemma on ``Ċ <= −2rC + 1/2``.

    .. math::  \bar C(t) = C(t_0)\, e^{-2r(t-t_0)} + \frac{1 - e^{-2r(t-t_0)}}{4r},
               \qquad \|e\|^2 \le 2C

    ``1 − e^{−x}`` is evaluated as ``−expm1(−x)``: at a small rate (``r = 1e-18``) ``1 − exp``
    rounds to 0 and the bound would fall to ``C(t0)``, below the true ``‖e‖``; ``expm1`` keeps
    it ``≈ (t − t0)/2``, the bound's true value.

    Attributes
    ----------
    t0 : float
        Start [s].
    r : float
        The rate of eq. 37 [1/s], > 0.
    c0 : float
        ``C(t0)`` of the run.
    assumption : str
        What the bound rests on besides the witnessed conditions.
    """

    t0: float
    r: float
    c0: float
    assumption: str = ASSUMPTION

    def __post_init__(self) -> None:
        number("t0", self.t0, minimum=0.0, strict=False, unit="s")
        number("r", self.r, minimum=0.0, unit="1/s")
        number("c0", self.c0, minimum=0.0, strict=False)

    @property
    def ultimate(self) -> float:
        """``sqrt(1/(2r))`` [rad]: the bound as ``t → ∞`` (``C̄ → 1/(4r)``)."""
        return math.sqrt(0.5 / self.r)

    def c_bar(self, t: np.ndarray | float) -> np.ndarray:
        """The bound ``C̄(t)`` on ``C`` at ``t`` [s] (NaN before ``t0``), shape of ``t``."""
        t = np.asarray(t, dtype=float)
        span = t - self.t0
        x = -2.0 * self.r * np.maximum(span, 0.0)
        c = self.c0 * np.exp(x) - np.expm1(x) / (4.0 * self.r)  # 1 - e^x without cancellation
        return np.where(span >= 0.0, c, np.nan)

    def __call__(self, t: np.ndarray | float) -> np.ndarray:
        """The bound ``sqrt(2 C̄(t))`` on ``‖e‖`` [rad] at ``t`` [s] (NaN before ``t0``)."""
        return np.sqrt(2.0 * self.c_bar(t))


@dataclass(frozen=True, eq=False)
class Certificate:
    """What Theorem 1 guarantees for one AFBDSC run, condition by condition.

    Attributes
    ----------
    t : (K,)
        Sample times [s].
    margins : dict of (K,)
        Each evaluated condition's margin (``>= 0``: holds; units in :data:`CONDITIONS`).
    r_t : (K,)
        The largest ``r`` eq. 37 admits at each sample [1/s].
    holds : (K,) bool
        Every evaluated condition holds, with ``r(t) > 0``.
    holds_from : float or None
        The first time after which every condition holds to the end of the run [s]; None if
        none holds at the last sample.
    r : float or None
        The smallest ``r(t)`` from ``holds_from`` on: the rate the run certifies [1/s].
    bound : ErrorBound or None
        The bound on ``‖e‖`` from ``holds_from`` on.
    witnessed : bool or None
        At every sample from ``holds_from`` on, the run's ``C`` is within ``C̄``: the sampled
        run agrees with the continuous-time argument the bound rests on. False flags a run
        sampled too coarsely for it (the report says where); None if not certified.
    e_norm : (K,)
        The measured ``‖e‖`` [rad].
    replayed : Replay
        ``x̄₂``, ``α``, ``y``, ``s``, ``A``, ``C`` at every sample.
    gains : LoggedGains
    disturbance : str
        How eq. 6 was evaluated, or why not.
    info : dict
        What the run was (``robot``, ``controller``, ``label``, ``diverged_at`` if given).
    """

    t: np.ndarray
    margins: dict[str, np.ndarray]
    r_t: np.ndarray
    holds: np.ndarray
    holds_from: float | None
    r: float | None
    bound: ErrorBound | None
    witnessed: bool | None
    e_norm: np.ndarray
    replayed: Replay
    gains: LoggedGains
    disturbance: str
    info: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        k = self.t.shape[0] if self.t.ndim == 1 else -1
        arrays = {"r_t": self.r_t, "holds": self.holds, "e_norm": self.e_norm, **self.margins}
        wrong = {name: a.shape for name, a in arrays.items() if a.shape != (k,)}
        if k < 2 or wrong:
            raise InvalidInputError(
                f"a Certificate needs t of shape (K,), K >= 2, and every series of shape (K,); "
                f"got t {self.t.shape} and {wrong}"
            )
        given = {self.holds_from is None, self.r is None, self.bound is None}
        if len(given | {self.witnessed is None}) != 1:
            raise InvalidInputError(
                "holds_from, r, bound and witnessed are all given (certified) or all None, "
                f"got {self.holds_from!r}, {self.r!r}, {self.bound!r}, {self.witnessed!r}"
            )
        for a in (self.t, *arrays.values()):
            a.setflags(write=False)  # handed out read-only

    def bound_from(self, t0: float) -> ErrorBound | None:
        """The bound restarted at a later ``t0 >= holds_from`` [s], with the ``r`` from there.

        Later starts usually admit a larger ``r`` (the transient of ``A`` is over). None if
        the conditions do not all hold from ``t0`` on.
        """
        t0 = number("t0", t0, minimum=0.0, strict=False, unit="s")
        if self.holds_from is None or t0 < self.holds_from or t0 > self.t[-1]:
            return None
        k = int(np.searchsorted(self.t, t0))
        return ErrorBound(float(self.t[k]), float(self.r_t[k:].min()), float(self.replayed.c[k]))

    @property
    def summary(self) -> Any:
        """One row per condition (pandas DataFrame indexed by its name).

        Columns: equation, statement, unit, evaluated, min margin, samples failing, first and
        last failure [s]. Needs pandas (the ``sweep`` extra).
        """
        pd = _pandas()
        rows = []
        for c in CONDITIONS:
            m = self.margins.get(c.name)
            bad = np.flatnonzero(m < 0.0) if m is not None else np.zeros(0, int)
            rows.append({
                "condition": c.name, "equation": c.equation, "statement": c.statement,
                "unit": c.unit, "evaluated": m is not None,
                "min_margin": float(m.min()) if m is not None else math.nan,
                "failing_samples": int(bad.size) if m is not None else None,
                "first_failure": float(self.t[bad[0]]) if bad.size else None,
                "last_failure": float(self.t[bad[-1]]) if bad.size else None,
            })  # fmt: skip
        return pd.DataFrame(rows).set_index("condition")

    @property
    def table(self) -> Any:
        """The margins over time (pandas DataFrame indexed by ``t`` [s]).

        One column per evaluated condition, ``r`` (the admissible rate [1/s]), ``holds``,
        ``C`` (eq. 37), ``e_norm`` and ``bound`` [rad] (NaN before ``holds_from``). Needs
        pandas.
        """
        pd = _pandas()
        cols: dict[str, np.ndarray] = dict(self.margins)
        cols["r"] = self.r_t
        cols["holds"] = self.holds
        cols["C"] = self.replayed.c
        cols["e_norm"] = self.e_norm
        cols["bound"] = self.bound(self.t) if self.bound else np.full(self.t.shape, np.nan)
        return pd.DataFrame(cols, index=pd.Index(self.t, name="t"))

    def report(self) -> str:
        """What is and is not guaranteed, in plain words (Markdown-friendly text)."""
        from .report import certificate_report  # one job per module

        return certificate_report(self)

    def plot(self) -> Figure:
        """The margins and the bound against the measured ``‖e‖`` (a Figure; pyplot untouched)."""
        from ..views.certificate import plot_certificate

        bounds = []
        if self.bound is not None:
            bounds.append((f"bound from t = {self.bound.t0:.3g} s", self.bound(self.t)))
            later = self.bound_from(min(self.t[-1], max(self.bound.t0, 1.0)))
            if later is not None and later.r > self.bound.r:
                bounds.append((f"restarted at t = {later.t0:.3g} s", later(self.t)))
        return plot_certificate(
            self.t, self.margins, self.r_t, self.e_norm, bounds, self.holds_from, self.r,
            info=self.info,
        )  # fmt: skip


def _pandas() -> Any:
    try:
        import pandas as pd
    except ImportError as exc:
        raise MissingExtraError(
            "Certificate.table and .summary need pandas (the 'sweep' extra): "
            'pip install "afbdsc-nlink[sweep]"; report() and plot() do not'
        ) from exc
    return pd


def certify(
    result: TrackingResult,
    *,
    reference: Any = None,
    disturbance: Any = None,
) -> Certificate:
    """Evaluate every condition of Theorem 1 along an AFBDSC run (see :class:`Certificate`).

    Parameters
    ----------
    result : TrackingResult
        An ``afbdsc`` run logged at every control sample (``log_every = 1``).
    reference : Reference, optional
        The run's reference, for the exact ``q̈_d`` in ``A`` (eq. 35). Default: the
        second-order difference of the logged ``q̇_d`` (error ``O(dt²)``: 1.5e-7 rad/s² on
        the paper's reference at 1 ms).
    disturbance : callable t -> (n,), optional
        The plant's disturbance at the acceleration level [rad/s²], for eq. 6. Default: what
        the run recorded (``info["disturbance_sine"]``); where that is unknown eq. 6 is not
        evaluated and the report says so.

    Raises
    ------
    InvalidInputError
        Not an AFBDSC result, a thinned log, a reference or disturbance of the wrong shape.
    """
    gains = logged_gains(result)
    if reference is None:
        ddq_d = np.gradient(result.dq_d, result.t, axis=0, edge_order=2)
    else:
        ddq_d = _samples("reference", lambda: reference.samples(result.t)[2], result)
    if disturbance is None:
        d, how = disturbance_of(result)
    else:
        d = _samples("disturbance", lambda: np.array([disturbance(t) for t in result.t]), result)
        how = f"d(t) = {disturbance!r}, given"
    rp = replay(result, gains, ddq_d)
    m, r_t = margins(rp, gains, d)
    holds = r_t > 0.0
    for name, margin in m.items():
        if name not in ("k1", "k2", "filter"):
            holds &= margin >= 0.0
    failing = np.flatnonzero(~holds)
    start = 0 if failing.size == 0 else int(failing[-1]) + 1
    holds_from = r = bound = witnessed = None
    if start < holds.size:
        holds_from = float(result.t[start])
        r = float(r_t[start:].min())
        bound = ErrorBound(holds_from, r, float(rp.c[start]))
        witnessed = bool(np.all(rp.c[start:] <= bound.c_bar(result.t[start:]) * (1 + _ULP)))
    e_norm = np.sqrt(np.einsum("ki,ki->k", rp.e, rp.e))
    keys = ("robot", "controller", "paper_case", "label", "diverged_at", "model_error",
            "disturbance", "disturbance_level", "friction", "uncertainty", "gains", "settings",
            "torque_limit")  # fmt: skip
    info = {k: result.info[k] for k in keys if k in result.info}
    t = np.array(result.t, dtype=float)  # a copy: the certificate's arrays are read-only
    return Certificate(
        t, m, r_t, holds, holds_from, r, bound, witnessed, e_norm, rp, gains, how, info
    )


def _samples(name: str, fn: Any, result: TrackingResult) -> np.ndarray:
    """``fn()`` as a ``(K, n)`` float array, or an error naming ``name`` and the shape."""
    want = (result.t.size, result.n)
    try:
        values = np.asarray(fn(), dtype=float)
    except (TypeError, ValueError, AttributeError) as exc:
        raise InvalidInputError(f"certify could not evaluate the {name}: {exc}") from exc
    if values.shape != want or not np.all(np.isfinite(values)):
        raise InvalidInputError(
            f"the {name} must give finite values of shape {want} at the run's samples, got "
            f"shape {values.shape}"
        )
    return values
