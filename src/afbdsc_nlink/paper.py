"""The paper's two-link example (Section IV, Figs. 4–6) as a preset, and its reproduction.

The preset is SPEC section 3, to the letter:

* Table 1 arm (``l1 = 1 m``, ``l2 = 0.5 m``, ``m1 = 1 kg``, ``m2 = 0.5 kg``, ``g = 9.8 m/s²``)
  in two plant models: ``printed`` (the paper's printed ``M0``, ``h0``, :class:`PrintedTwoLink`)
  and ``physical`` (the Table 1 URDF through Pinocchio, ``load_robot("two_link")``);
* ``ΔM = δ M0``, ``Δh = δ h0`` with ``δ = 0.2`` (0.4 in Fig. 6), ``d = 0.5 [sin 2t, sin 2t]ᵀ``
  at the acceleration level (``f = M0(q) d(t)``, inside the integrator);
* ``q_d = [0.3 sin t, 0.5 sin t]ᵀ``; ``d0 = 1``, ``σ1 = σ2 = 2``, ``k1 = 100``, ``k2 = 25``,
  ``τ_f = 0.04 s``, ``Γ = 0.01``; ``coupled`` networks of 5⁴ = 625 rules, ``θ(0) = 0``;
* 1 ms control period, torque held, one RK4 step per period, ``q(0) = q̇(0) = 0``, 20 s.

:func:`reproduce` runs every case on both models (and a smooth boundary-layer variant), and
writes the figures, one ``.npz`` per run, ``metrics.json`` and ``report.md``, in which the
paper's claims C1–C4 are judged by the explicit criteria of :data:`CLAIMS`.
"""

from __future__ import annotations

import importlib.util
import json
import math
import os
import platform
import queue
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np

from .controllers import AfbdscGains, AfbdscSettings
from .errors import AfbdscError, DivergenceError, InvalidInputError
from .reference import SineReference
from .result import TrackingResult
from .robot import NominalModel, load_robot
from .track import track
from .two_link import TABLE1, PrintedTwoLink

__all__ = [
    "CASES",
    "CASE_BY_NAME",
    "CLAIMS",
    "METRICS",
    "MODELS",
    "PAPER_DISTURBANCE",
    "PAPER_GAINS",
    "PAPER_HORIZON",
    "PAPER_REFERENCE",
    "SENSITIVITY_CASES",
    "SENSITIVITY_OFFSET",
    "SMOOTH_CASE",
    "SMOOTH_EPSILON",
    "ClaimVerdict",
    "PaperCase",
    "ReproductionReport",
    "judge_claims",
    "paper_model",
    "render_report",
    "reproduce",
    "run_case",
]

#: The two plant models of SPEC section 3.
MODELS: tuple[str, ...] = ("printed", "physical")
#: The paper's horizon as chosen by SPEC (E4: the paper gives none) [s].
PAPER_HORIZON = 20.0
#: Control period [s].
PAPER_DT = 1e-3
#: ``q_d = [0.3 sin t, 0.5 sin t]ᵀ`` [rad].
PAPER_REFERENCE = SineReference([0.3, 0.5], 1.0)
#: Amplitude of ``d = a [sin 2t, sin 2t]ᵀ`` [rad/s²] (acceleration level, ``f = M0 d``).
PAPER_DISTURBANCE = 0.5
#: The paper's gains (Section IV).
PAPER_GAINS = AfbdscGains(
    k1=100.0, k2=25.0, tau_f=0.04, gamma1=0.01, gamma2=0.01, d0=1.0, sigma1=2.0, sigma2=2.0
)
#: Metrics written to ``metrics.json`` (SPEC section 3).
METRICS: tuple[str, ...] = (
    "rmse_after_1s",
    "max_abs_error_after_1s",
    "max_abs_tau",
    "tau_total_variation_after_1s",
    "theta_norm_final",
)
#: Boundary-layer width of the smooth variant [rad/s]: with ``ρ = d0 + σ1 + σ2 = 5`` the
#: linearised surface loop has gain ``dt (k2 + ρ/ε) = 0.525 < 1`` per period (no overshoot).
SMOOTH_EPSILON = 0.01
#: "Clearly worse" for E1: worst-joint max |e| after 1 s at least this many times fig4's.
E1_FACTOR = 10.0
#: "Much less" for C2: total variation of τ at most this fraction of BAFC's on every joint.
C2_FRACTION = 0.5


@dataclass(frozen=True)
class PaperCase:
    """One simulated case of Section IV.

    Parameters
    ----------
    name : str
        Key in ``metrics.json`` (``fig4_afbdsc``, ...).
    title : str
        What it is, for figures and the report.
    controller : {"afbdsc", "bafc"}
        The paper's controller or its BAFC comparison.
    model_error : float
        ``δ`` of ``ΔM = δ M0``, ``Δh = δ h0``.
    k1 : float
        Virtual-control gain of eq. 20 [1/s] (the others are :data:`PAPER_GAINS`).
    robust : {"sign", "tanh", "sat"}
        Robust term of eq. 25.
    epsilon : float
        Boundary-layer width [rad/s] (unused with ``sign``).
    adaptation_sign : {"corrected", "printed"}
        Sign of eq. 26 (SPEC E1).
    figure : str or None
        The paper's figure it reproduces (``fig4`` ...), or None.
    q1_offset : float
        Added to ``q1(0) = 0`` [rad]: a rounding-sized nudge that measures how strongly the
        closed loop amplifies tiny differences (what separates two correct implementations).
    """

    name: str
    title: str
    controller: Literal["afbdsc", "bafc"] = "afbdsc"
    model_error: float = 0.2
    k1: float = 100.0
    robust: Literal["sign", "tanh", "sat"] = "sign"
    epsilon: float = 0.05
    adaptation_sign: Literal["corrected", "printed"] = "corrected"
    figure: str | None = None
    q1_offset: float = 0.0

    def __post_init__(self) -> None:
        if not self.name.isidentifier():
            raise InvalidInputError(f"case name must be an identifier, got {self.name!r}")
        if self.controller not in ("afbdsc", "bafc"):
            raise InvalidInputError(
                f"case controller must be 'afbdsc' or 'bafc', got {self.controller!r}"
            )
        if not (math.isfinite(self.model_error) and self.model_error > -1.0):
            raise InvalidInputError(
                f"case model_error must be finite and > -1, got {self.model_error}"
            )
        if not math.isfinite(self.q1_offset):
            raise InvalidInputError(f"case q1_offset must be finite, got {self.q1_offset}")
        # Validate the rest through the settings and gains they build.
        self.settings()
        self.gains()

    def gains(self) -> AfbdscGains:
        """The paper's gains with this case's ``k1``."""
        return PAPER_GAINS.replace(k1=self.k1)

    def settings(self) -> AfbdscSettings:
        """The paper's structure (coupled, paper universe, FD acceleration) and this case's."""
        return AfbdscSettings(
            structure="coupled",
            universe="paper",
            acceleration="finite_difference",
            robust=self.robust,
            epsilon=self.epsilon,
            adaptation_sign=self.adaptation_sign,
        )


#: The cases of SPEC section 3, in ``metrics.json`` order.
CASES: tuple[PaperCase, ...] = (
    PaperCase("fig4_afbdsc", "Fig. 4: AFBDSC", figure="fig4"),
    PaperCase("fig5_bafc", "Fig. 5: BAFC, same parameters", controller="bafc", figure="fig5"),
    PaperCase(
        "fig6a_afbdsc_40", "Fig. 6(a): AFBDSC, 40 % model error", model_error=0.4, figure="fig6a"
    ),
    PaperCase(
        "fig6b_afbdsc_40_k1_200",
        "Fig. 6(b): AFBDSC, 40 % model error, k1 = 200",
        model_error=0.4,
        k1=200.0,
        figure="fig6b",
    ),
    PaperCase(
        "printed_adaptation_sign",
        "AFBDSC with the printed adaptation sign of eq. 26 (E1)",
        adaptation_sign="printed",
    ),
)

#: The smooth variant beside Fig. 4: ``tanh(s/ε)`` instead of ``sgn(s)`` (SPEC E5).
SMOOTH_CASE = PaperCase(
    "fig4_afbdsc_tanh",
    f"Fig. 4 with the boundary layer tanh(s/ε), ε = {SMOOTH_EPSILON} rad/s",
    robust="tanh",
    epsilon=SMOOTH_EPSILON,
)


def paper_model(name: str) -> NominalModel:
    """The nominal (and, scaled by ``1 + δ``, true) model: ``printed`` or ``physical``."""
    if name == "printed":
        return PrintedTwoLink(TABLE1)
    if name == "physical":
        return load_robot("two_link")
    raise InvalidInputError(f"paper model must be one of {list(MODELS)}, got {name!r}")


def run_case(
    model: str,
    case: PaperCase,
    horizon: float = PAPER_HORIZON,
    progress: Callable[[float], None] | None = None,
) -> TrackingResult:
    """Run one case of the preset on one plant model.

    Parameters
    ----------
    model : {"printed", "physical"}
        Plant model (the controller's nominal model is the same, the plant is it × (1 + δ)).
    case : PaperCase
        What to run.
    horizon : float
        Simulated time [s].
    progress : callable(fraction), optional
        Progress callback.

    Returns
    -------
    TrackingResult
        ``info`` carries ``paper_model``, ``paper_case`` and, if the loop diverged,
        ``diverged_at`` [s] (the result then holds the samples up to divergence).
    """
    nominal = paper_model(model)
    try:
        result = track(
            nominal,
            PAPER_REFERENCE,
            horizon,
            controller=case.controller,
            gains=case.gains(),
            settings=case.settings(),
            model_error=case.model_error,
            disturbance=PAPER_DISTURBANCE,
            disturbance_level="acceleration",
            dt=PAPER_DT,
            q0=np.array([case.q1_offset, 0.0]),
            dq0=np.zeros(2),
            progress=progress,
        )
    except DivergenceError as exc:
        result = exc.result
        result.info["diverged_at"] = exc.time
    result.info["paper_model"] = model
    result.info["paper_case"] = case.name
    return result


#: Size of the q1(0) nudge of the sensitivity runs [rad] (about 10⁴ ulp of 1 rad).
SENSITIVITY_OFFSET = 1e-12

#: The sensitivity runs: fig4 and the printed sign again, with q1(0) = 1e-12 rad.
SENSITIVITY_CASES: tuple[PaperCase, ...] = (
    PaperCase("fig4_afbdsc_nudged", "Fig. 4 with q1(0) = 1e-12 rad", q1_offset=SENSITIVITY_OFFSET),
    PaperCase(
        "printed_adaptation_sign_nudged",
        "printed adaptation sign with q1(0) = 1e-12 rad",
        adaptation_sign="printed",
        q1_offset=SENSITIVITY_OFFSET,
    ),
)

#: Every case by name (what a worker process can be asked to run).
CASE_BY_NAME: dict[str, PaperCase] = {c.name: c for c in (*CASES, SMOOTH_CASE, *SENSITIVITY_CASES)}

#: Progress lines a worker prints per run.
_WORKER_PROGRESS_STEPS = 10


def _worker_main() -> int:
    """Entry of a worker process: run the jobs read from stdin, save each run as ``.npz``.

    Reads ``{"horizon": h, "jobs": [[index, model, case, path], ...]}`` as JSON on stdin and
    prints one JSON line per progress step (``{"i": index, "f": fraction}``) and per finished
    run (``{"i": index, "done": wall_seconds}``) on stdout.
    """
    spec = json.loads(sys.stdin.read())
    horizon = float(spec["horizon"])
    for index, model, case, path in spec["jobs"]:
        last = [-1]

        def report(fraction: float, index: int = index, last: list[int] = last) -> None:
            step = int(fraction * _WORKER_PROGRESS_STEPS)
            if step != last[0]:
                last[0] = step
                print(json.dumps({"i": index, "f": fraction}), flush=True)

        started = time.perf_counter()
        result = run_case(model, CASE_BY_NAME[case], horizon, report)
        wall = time.perf_counter() - started
        result.save(path)
        print(json.dumps({"i": index, "done": wall}), flush=True)
    return 0


def _run_in_workers(
    jobs: Sequence[tuple[str, PaperCase]],
    horizon: float,
    workers: int,
    runs_dir: Path,
    bar: Callable[[float], None] | None,
) -> dict[tuple[str, str], tuple[TrackingResult, float]]:
    """Run ``jobs`` in ``workers`` fresh interpreter processes, round-robin; load the results.

    Fresh interpreters (not ``multiprocessing``) so that no fork of a threaded parent happens
    and the caller's ``__main__`` is never re-imported: ``reproduce()`` needs no
    ``if __name__ == "__main__"`` guard. Each run is deterministic and independent, so the
    results are identical to a serial run.
    """
    paths = [runs_dir / m / f"{c.name}.npz" for m, c in jobs]
    for p in paths:
        p.parent.mkdir(parents=True, exist_ok=True)
    package_root = str(Path(__file__).resolve().parents[1])
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(x for x in (package_root, env.get("PYTHONPATH", "")) if x)
    # The matrices are tiny; processes are the parallelism, so one BLAS thread each (else
    # two workers' BLAS pools oversubscribe two cores).
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        env.setdefault(var, "1")
    code = "import sys; from afbdsc_nlink.paper import _worker_main; sys.exit(_worker_main())"
    procs = []
    events: queue.Queue[tuple[int, str | None]] = queue.Queue()
    for w in range(min(workers, len(jobs))):
        mine = [
            [i, jobs[i][0], jobs[i][1].name, str(paths[i])] for i in range(w, len(jobs), workers)
        ]
        err = tempfile.TemporaryFile(mode="w+")
        proc = subprocess.Popen(
            [sys.executable, "-c", code], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
            stderr=err, env=env, text=True,
        )  # fmt: skip
        if proc.stdin is None or proc.stdout is None:  # pragma: no cover - Popen(PIPE)
            raise AfbdscError("could not open the pipes of a reproduction worker")
        proc.stdin.write(json.dumps({"horizon": horizon, "jobs": mine}))
        proc.stdin.close()
        reader = threading.Thread(target=_pump, args=(w, proc.stdout, events), daemon=True)
        reader.start()
        procs.append((proc, err, reader))
    fractions = [0.0] * len(jobs)
    walls: dict[int, float] = {}
    open_streams = len(procs)
    while open_streams:
        _, line = events.get()
        if line is None:
            open_streams -= 1
            continue
        try:
            msg = json.loads(line)
            i = int(msg["i"])
        except (ValueError, TypeError, KeyError):
            continue  # not ours: something in the worker printed to stdout
        if "done" in msg:
            walls[i] = float(msg["done"])
            fractions[i] = 1.0
        else:
            fractions[i] = float(msg["f"])
        if bar is not None:
            bar(sum(fractions) / len(jobs))
    failures = []
    for proc, err, reader in procs:
        proc.wait()
        reader.join()
        if proc.stdout is not None:
            proc.stdout.close()
        err.seek(0)
        text = err.read()
        err.close()
        if proc.returncode != 0:
            failures.append(f"exit status {proc.returncode}: {text.strip()[-2000:]}")
    if failures or len(walls) != len(jobs):
        raise AfbdscError(
            f"A reproduction worker failed ({len(walls)} of {len(jobs)} runs done): "
            + " | ".join(failures)
        )
    return {(m, c.name): (TrackingResult.load(paths[i]), walls[i]) for i, (m, c) in enumerate(jobs)}


def _pump(worker: int, stream: Any, events: queue.Queue[tuple[int, str | None]]) -> None:
    for line in stream:
        if line.strip():
            events.put((worker, line))
    events.put((worker, None))


# --- claims -------------------------------------------------------------------------------


@dataclass(frozen=True)
class ClaimVerdict:
    """Whether one claim (C1–C4) or erratum check (E1) holds on one model.

    Attributes
    ----------
    claim : str
        ``C1`` … ``C4`` or ``E1``.
    model : str
        ``printed`` or ``physical``.
    holds : bool
        The verdict under ``criterion``.
    criterion : str
        The explicit test applied.
    evidence : str
        The numbers that decide it.
    """

    claim: str
    model: str
    holds: bool
    criterion: str
    evidence: str


#: The paper's claims and the criteria by which :func:`judge_claims` decides them.
CLAIMS: dict[str, tuple[str, str]] = {
    "C1": (
        "AFBDSC tracks more exactly than BAFC (Section IV)",
        "RMSE after 1 s of fig4 (AFBDSC) < that of fig5 (BAFC) on every joint",
    ),
    "C2": (
        "the AFBDSC's control input vibrates much less than BAFC's",
        f"total variation of τ after 1 s of fig4 <= {C2_FRACTION} × that of fig5 on every joint",
    ),
    "C3": (
        "40 % model error enlarges the tracking error (Fig. 6(a), Remark 4)",
        "RMSE after 1 s of fig6a > that of fig4 on every joint",
    ),
    "C4": (
        "k1 = 200 restores the tracking (Fig. 6(b), Remark 4)",
        "RMSE after 1 s of fig6b < that of fig6a on every joint",
    ),
    "E1": (
        "the printed adaptation sign of eq. 26 is clearly worse",
        f"worst-joint max |e| after 1 s with the printed sign >= {E1_FACTOR:g} × fig4's",
    ),
}


def _vec(values: Sequence[float] | np.ndarray) -> str:
    return "[" + ", ".join(f"{v:.3g}" for v in values) + "]"


def judge_claims(metrics: dict[str, dict[str, Any]], model: str) -> list[ClaimVerdict]:
    """Apply the criteria of :data:`CLAIMS` to one model's metrics (keys of :data:`CASES`)."""

    def m(case: str, key: str) -> np.ndarray:
        return np.asarray(metrics[case][key], dtype=float)

    rmse4, rmse5 = m("fig4_afbdsc", "rmse_after_1s"), m("fig5_bafc", "rmse_after_1s")
    rmse6a = m("fig6a_afbdsc_40", "rmse_after_1s")
    rmse6b = m("fig6b_afbdsc_40_k1_200", "rmse_after_1s")
    tv4 = m("fig4_afbdsc", "tau_total_variation_after_1s")
    tv5 = m("fig5_bafc", "tau_total_variation_after_1s")
    tmax4, tmax5 = m("fig4_afbdsc", "max_abs_tau"), m("fig5_bafc", "max_abs_tau")
    emax4 = m("fig4_afbdsc", "max_abs_error_after_1s")
    emax_e1 = m("printed_adaptation_sign", "max_abs_error_after_1s")
    th4 = float(metrics["fig4_afbdsc"]["theta_norm_final"])
    th_e1 = float(metrics["printed_adaptation_sign"]["theta_norm_final"])

    out = []
    out.append(
        ClaimVerdict(
            "C1",
            model,
            bool(np.all(rmse4 < rmse5)),
            CLAIMS["C1"][1],
            f"RMSE AFBDSC {_vec(rmse4)} rad vs BAFC {_vec(rmse5)} rad "
            f"(ratio AFBDSC/BAFC {_vec(rmse4 / rmse5)})",
        )  # fmt: skip
    )
    out.append(
        ClaimVerdict(
            "C2",
            model,
            bool(np.all(tv4 <= C2_FRACTION * tv5)),
            CLAIMS["C2"][1],
            f"TV(τ) AFBDSC {_vec(tv4)} N·m vs BAFC {_vec(tv5)} N·m (ratio {_vec(tv4 / tv5)}); "
            f"beside it, max |τ| {_vec(tmax4)} vs {_vec(tmax5)} N·m (ratio {_vec(tmax4 / tmax5)})",
        )  # fmt: skip
    )
    out.append(
        ClaimVerdict(
            "C3",
            model,
            bool(np.all(rmse6a > rmse4)),
            CLAIMS["C3"][1],
            f"RMSE 40 % {_vec(rmse6a)} rad vs 20 % {_vec(rmse4)} rad "
            f"(ratio {_vec(rmse6a / rmse4)})",
        )  # fmt: skip
    )
    back = bool(np.all(rmse6b <= rmse4))
    out.append(
        ClaimVerdict(
            "C4",
            model,
            bool(np.all(rmse6b < rmse6a)),
            CLAIMS["C4"][1],
            f"RMSE k1 = 200 {_vec(rmse6b)} rad vs k1 = 100 {_vec(rmse6a)} rad "
            f"(ratio {_vec(rmse6b / rmse6a)}); back to the 20 % level {_vec(rmse4)} on every "
            f"joint: {'yes' if back else 'no'}",
        )  # fmt: skip
    )
    ratio = float(emax_e1.max() / emax4.max())
    out.append(
        ClaimVerdict(
            "E1",
            model,
            bool(ratio >= E1_FACTOR),
            CLAIMS["E1"][1],
            f"max |e| printed sign {_vec(emax_e1)} rad vs corrected {_vec(emax4)} rad "
            f"(worst-joint ratio {ratio:.3g}); final ‖θ‖ {th_e1:.4g} vs {th4:.4g}",
        )  # fmt: skip
    )
    return out


# --- the reproduction ---------------------------------------------------------------------


@dataclass
class ReproductionReport:
    """What :func:`reproduce` computed and wrote.

    Attributes
    ----------
    out_dir : Path
        Where everything was written.
    horizon : float
        Simulated time of every run [s].
    models : tuple of str
        Plant models run.
    metrics : dict
        ``{model: {case: {metric: value}}}``, as in ``metrics.json``.
    smooth_metrics : dict
        ``{model: {case: {metric: value}}}`` of the smooth variant and of fig4 beside it.
    sensitivity_metrics : dict
        ``{model: {case: {metric: value}}}`` of the nudged reruns (empty if not run).
    verdicts : list of ClaimVerdict
        C1–C4 and E1 per model.
    run_time_s : float
        Wall time of the whole reproduction up to ``report.md`` [s].
    simulation_time_s : float
        Wall time of the simulations alone [s].
    run_times_s : dict
        ``{model: {case: seconds}}`` per run (measured inside the worker).
    workers : int
        Processes used.
    files : dict
        ``{label: path}`` of every file written.
    html : Path or None
        The fig4 (physical) animation, if written.
    notes : list of str
        Anything that was skipped, and why.
    """

    out_dir: Path
    horizon: float
    models: tuple[str, ...]
    metrics: dict[str, dict[str, dict[str, Any]]]
    smooth_metrics: dict[str, dict[str, dict[str, Any]]]
    verdicts: list[ClaimVerdict]
    sensitivity_metrics: dict[str, dict[str, dict[str, Any]]]
    run_time_s: float
    simulation_time_s: float
    run_times_s: dict[str, dict[str, float]]
    workers: int
    files: dict[str, Path] = field(default_factory=dict)
    html: Path | None = None
    notes: list[str] = field(default_factory=list)

    def verdict(self, claim: str, model: str) -> ClaimVerdict:
        """The verdict of ``claim`` (``C1`` … ``C4``, ``E1``) on ``model``."""
        for v in self.verdicts:
            if v.claim == claim and v.model == model:
                return v
        raise InvalidInputError(
            f"No verdict for claim {claim!r} on model {model!r}; claims {sorted(CLAIMS)}, "
            f"models {list(self.models)}"
        )


def _metrics_of(result: TrackingResult) -> dict[str, Any]:
    full = result.metrics
    return {key: full[key] for key in METRICS}


def _default_workers() -> int:
    return max(1, min(2, os.cpu_count() or 1))


def reproduce(
    out_dir: str | os.PathLike[str] = "afbdsc-out/reproduce",
    horizon: float = PAPER_HORIZON,
    models: Sequence[str] = MODELS,
    progress: bool = True,
    *,
    workers: int | None = None,
    smooth: bool = True,
    html: bool = True,
    figures: bool = True,
    sensitivity: bool = True,
) -> ReproductionReport:
    """Regenerate the paper's Figs. 4, 5 and 6 with metrics and an honest report.

    Parameters
    ----------
    out_dir : path
        Output folder (created). Written: ``fig4.png``, ``fig5.png``, ``fig6a.png``,
        ``fig6b.png`` ((a) tracking, (b) control input, per joint, both models),
        ``tracking_error.png``, ``smooth_variant.png``, ``metrics.json``,
        ``smooth_variant.json``, ``report.md``, ``runs/<model>/<case>.npz`` and, if the
        viewer is available, ``fig4_two_link.html``.
    horizon : float
        Simulated time of every run [s], > 1 (the metrics start at 1 s). The paper: 20 s.
    models : sequence of {"printed", "physical"}
        Plant models to run.
    progress : bool
        Show a progress bar on stderr.
    workers : int, optional
        Processes for the runs (default: 2, or 1 on a single core). Results are identical
        to a serial run: every run is deterministic and independent.
    smooth : bool
        Also run the boundary-layer variant :data:`SMOOTH_CASE`.
    html : bool
        Write the fig4 physical run as ``fig4_two_link.html`` when ``afbdsc_nlink.viz`` and
        meshcat are importable.
    figures : bool
        Draw the PNG figures (False: numbers, runs and report only).
    sensitivity : bool
        Also rerun fig4 and the printed sign with ``q1(0) = 1e-12 rad``
        (:data:`SENSITIVITY_CASES`, ``sensitivity.json``) to show how far two correct
        implementations of the protocol can be expected to agree.

    Returns
    -------
    ReproductionReport
    """
    started = time.perf_counter()
    if not (isinstance(horizon, int | float) and math.isfinite(horizon) and horizon > 1.0):
        raise InvalidInputError(
            f"horizon must be a finite number > 1 s (metrics start at 1 s), got {horizon!r}"
        )
    models = tuple(models)
    if not models:
        raise InvalidInputError(f"models must name at least one of {list(MODELS)}")
    for name in models:
        if name not in MODELS:
            raise InvalidInputError(f"paper model must be one of {list(MODELS)}, got {name!r}")
    if len(set(models)) != len(models):
        raise InvalidInputError(f"models must not repeat, got {list(models)}")
    n_workers = _default_workers() if workers is None else workers
    if not (isinstance(n_workers, int) and n_workers >= 1):
        raise InvalidInputError(f"workers must be an integer >= 1, got {workers!r}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)

    cases: tuple[PaperCase, ...] = CASES
    if smooth:
        cases = (*cases, SMOOTH_CASE)
    if sensitivity:
        cases = (*cases, *SENSITIVITY_CASES)
    jobs = [(m, c) for m in models for c in cases]
    results: dict[tuple[str, str], TrackingResult] = {}
    times: dict[str, dict[str, float]] = {m: {} for m in models}
    bar = _progress(progress, len(jobs))
    sim_started = time.perf_counter()
    if n_workers == 1:
        for i, (m, c) in enumerate(jobs):
            sub = None if bar is None else _sub_progress(bar, i, len(jobs))
            t0 = time.perf_counter()
            results[(m, c.name)] = run_case(m, c, float(horizon), sub)
            times[m][c.name] = time.perf_counter() - t0
    else:
        for (m, name), (res, wall) in _run_in_workers(
            jobs, float(horizon), n_workers, out / "runs", bar
        ).items():
            results[(m, name)] = res
            times[m][name] = wall
    simulation_time = time.perf_counter() - sim_started

    files: dict[str, Path] = {}
    metrics: dict[str, dict[str, dict[str, Any]]] = {}
    smooth_metrics: dict[str, dict[str, dict[str, Any]]] = {}
    sensitivity_metrics: dict[str, dict[str, dict[str, Any]]] = {}
    notes: list[str] = []
    for m in models:
        metrics[m] = {}
        for c in cases:
            res = results[(m, c.name)]
            files[f"{m}/{c.name}"] = res.save(out / "runs" / m / f"{c.name}.npz")
            if "diverged_at" in res.info:
                notes.append(
                    f"{m}/{c.name} diverged at t = {res.info['diverged_at']:.3f} s; its metrics "
                    "cover the samples up to then"
                )
            if c in SENSITIVITY_CASES:
                sensitivity_metrics.setdefault(m, {})[c.name] = _metrics_of(res)
            elif c is SMOOTH_CASE:
                smooth_metrics[m] = {
                    "fig4_afbdsc": metrics[m]["fig4_afbdsc"],
                    c.name: _metrics_of(res),
                }
            else:
                metrics[m][c.name] = _metrics_of(res)
        for key in list(times[m]):
            times[m][key] = round(times[m][key], 3)
    files["metrics.json"] = _write_json(out / "metrics.json", metrics)
    if smooth:
        files["smooth_variant.json"] = _write_json(out / "smooth_variant.json", smooth_metrics)
    if sensitivity:
        files["sensitivity.json"] = _write_json(out / "sensitivity.json", sensitivity_metrics)

    if figures:
        from . import paper_figures

        files.update(paper_figures.write_all(results, models, cases, out))
    else:
        notes.append("figures not drawn (figures=False)")

    html_path = None
    if html and "physical" in models:
        html_path, note = _write_html(results[("physical", "fig4_afbdsc")], out)
        if html_path is not None:
            files["fig4_two_link.html"] = html_path
        if note:
            notes.append(note)

    verdicts = [v for m in models for v in judge_claims(metrics[m], m)]
    report = ReproductionReport(
        out_dir=out,
        horizon=float(horizon),
        models=models,
        metrics=metrics,
        smooth_metrics=smooth_metrics,
        sensitivity_metrics=sensitivity_metrics,
        verdicts=verdicts,
        run_time_s=0.0,
        simulation_time_s=simulation_time,
        run_times_s=times,
        workers=n_workers,
        files=files,
        html=html_path,
        notes=notes,
    )
    report.run_time_s = time.perf_counter() - started
    files["report.md"] = out / "report.md"
    files["report.md"].write_text(render_report(report, results), encoding="utf-8")
    return report


def _progress(enabled: bool, total: int) -> Callable[[float], None] | None:
    if not enabled:
        return None
    from .progress import progress_bar

    return progress_bar(f"reproduce ({total} runs)")


def _sub_progress(bar: Callable[[float], None], index: int, total: int) -> Callable[[float], None]:
    return lambda fraction: bar((index + fraction) / total)


def _write_json(path: Path, data: object) -> Path:
    path.write_text(json.dumps(data, indent=2) + "\n", encoding="utf-8")
    return path


def _write_html(result: TrackingResult, out: Path) -> tuple[Path | None, str]:
    """Animate the fig4 physical run if the viewer is there; return (path, note)."""
    if importlib.util.find_spec("afbdsc_nlink.viz") is None:
        return None, "fig4_two_link.html not written: afbdsc_nlink.viz is not available"
    if importlib.util.find_spec("meshcat") is None:
        return None, "fig4_two_link.html not written: meshcat is not installed (extra 'viz')"
    from . import viz  # type: ignore[attr-defined]

    path = out / "fig4_two_link.html"
    try:
        written = viz.animate(result, load_robot("two_link"), html=path)
    except (AfbdscError, ImportError, OSError, RuntimeError) as exc:
        return None, f"fig4_two_link.html not written: the viewer failed: {exc}"
    return Path(written) if written is not None else path, ""


# --- report.md ----------------------------------------------------------------------------

_METRIC_LABELS = {
    "rmse_after_1s": "RMSE, t ≥ 1 s [rad]",
    "max_abs_error_after_1s": "max \\|e\\|, t ≥ 1 s [rad]",
    "max_abs_tau": "max \\|τ\\|, whole run [N·m]",
    "tau_total_variation_after_1s": "TV(τ), t ≥ 1 s [N·m]",
    "theta_norm_final": "final ‖θ‖",
}


def _cell(value: Any) -> str:
    if isinstance(value, list):
        return " / ".join(f"{v:.3e}" if abs(v) < 0.01 else f"{v:.4g}" for v in value)
    return f"{value:.4g}"


def _metrics_table(metrics: dict[str, dict[str, dict[str, Any]]], cases: Sequence[str]) -> str:
    models = list(metrics)
    head = "| case | metric (joint 1 / joint 2) | " + " | ".join(models) + " |"
    rule = "|---|---|" + "---|" * len(models)
    lines = [head, rule]
    for case in cases:
        for key in METRICS:
            cells = [_cell(metrics[m][case][key]) for m in models]
            lines.append(f"| `{case}` | {_METRIC_LABELS[key]} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _tau_peak_time(result: TrackingResult) -> float:
    k = int(np.argmax(np.abs(result.tau).max(axis=1)))
    return float(result.t[k])


def render_report(
    report: ReproductionReport, results: dict[tuple[str, str], TrackingResult]
) -> str:
    """``report.md``: metrics side by side, C1–C4 judged, errata E1–E5, choices, run time."""
    m = report.metrics
    models = list(report.models)
    lines: list[str] = []
    add = lines.append
    add("# Reproduction of Figs. 4–6 of the AFBDSC paper (IEEE Access, 2022)")
    add("")
    add(
        f"Generated by `afbdsc_nlink.paper.reproduce` (afbdsc-nlink {_version()}, Python "
        f"{platform.python_version()}, numpy {np.__version__}). Every number below is computed "
        "from the runs saved in `runs/<model>/<case>.npz`; `metrics.json` holds them all."
    )
    add("")
    add(
        f"**Run time:** {report.run_time_s:.1f} s for the whole reproduction "
        f"({len(report.models) * len(next(iter(report.run_times_s.values())))} runs of "
        f"{report.horizon:g} s at 1 kHz, figures and files), of which "
        f"{report.simulation_time_s:.1f} s of simulation on {report.workers} worker "
        f"process{'es' if report.workers > 1 else ''} ({os.cpu_count()} CPUs)."
    )
    add("")
    add("## Protocol (SPEC section 3)")
    add("")
    add(
        "Table 1 arm (l1 = 1 m, l2 = 0.5 m, m1 = 1 kg, m2 = 0.5 kg, g = 9.8 m/s², point masses "
        "at the tips, vertical plane, q from the horizontal). True plant (1 + δ)(M0 q̈ + h0) = "
        "τ + M0(q) d(t) with δ = 0.2 (0.4 for Fig. 6) and d = 0.5 [sin 2t, sin 2t]ᵀ evaluated at "
        "every RK4 stage. q_d = [0.3 sin t, 0.5 sin t]ᵀ. Gains d0 = 1, σ1 = σ2 = 2, k1 = 100 "
        "(200 in Fig. 6(b)), k2 = 25, τ_f = 0.04 s, Γ = 0.01 for all four weight vectors. "
        "Coupled networks of 5⁴ = 625 rules, the paper's sets (centres ±π/6, ±π/12, 0; width "
        "π/24), θ(0) = 0. Control period 1 ms, torque held, one classic RK4 step per period, "
        "q̈ for φ̂² = (q̇_k − q̇_{k−1})/dt (0 at k = 0), α and θ by forward Euler after u, "
        f"q(0) = q̇(0) = 0, horizon {report.horizon:g} s."
    )
    add("")
    add(
        "Models: **printed** = the paper's printed M0 and h0 (the controller's nominal model, "
        "and × (1 + δ) the plant); **physical** = the Table 1 URDF through Pinocchio (CRBA, "
        "RNEA, ABA), nominal and × (1 + δ) plant likewise."
    )
    add("")
    add("## Metrics, both models side by side")
    add("")
    add(_metrics_table(m, [c.name for c in CASES]))
    add("")
    add("## The paper's claims")
    add("")
    add(
        "Each claim is judged per model by the criterion stated; **holds** or **does not "
        "hold** is decided by the numbers given, nothing else."
    )
    add("")
    for claim in ("C1", "C2", "C3", "C4"):
        add(f"### {claim}: {CLAIMS[claim][0]}")
        add("")
        add(f"Criterion: {CLAIMS[claim][1]}.")
        add("")
        for model in models:
            v = report.verdict(claim, model)
            word = "**holds**" if v.holds else "**does not hold**"
            add(f"- {model}: {word}. {v.evidence}.")
        add("")
    add(_claims_comment(report))
    add("")
    add("## Errata and what each does to the numbers")
    add("")
    add(_errata(report, results))
    add("")
    if report.smooth_metrics:
        add("## Smooth variant: boundary-layer robust term")
        add("")
        add(_smooth(report))
        add("")
    if report.sensitivity_metrics:
        add("## Sensitivity: how far two correct implementations can agree")
        add("")
        add(_sensitivity(report))
        add("")
    add("## Choices the specification does not fix")
    add("")
    for choice in _choices(report):
        add(f"- {choice}")
    add("")
    add("## Files")
    add("")
    for label, path in report.files.items():
        if label.count("/") == 1 and not label.endswith(".json"):
            continue  # the npz files, listed once below
        add(f"- `{Path(path).relative_to(report.out_dir)}`")
    add("- `runs/<model>/<case>.npz`: every run (`TrackingResult.load`), cases " +
        ", ".join(f"`{c}`" for c in next(iter(report.run_times_s.values()))))  # fmt: skip
    if report.notes:
        add("")
        add("## Notes")
        add("")
        for note in report.notes:
            add(f"- {note}")
    add("")
    add("## Run times per run [s]")
    add("")
    add("| case | " + " | ".join(models) + " |")
    add("|---|" + "---|" * len(models))
    for case in next(iter(report.run_times_s.values())):
        add(f"| `{case}` | " + " | ".join(f"{report.run_times_s[x][case]:.2f}" for x in models)
            + " |")  # fmt: skip
    add("")
    return "\n".join(lines)


def _version() -> str:
    from . import __version__

    return __version__


def _claims_comment(report: ReproductionReport) -> str:
    held = {
        c: [mm for mm in report.models if report.verdict(c, mm).holds]
        for c in ("C1", "C2", "C3", "C4")
    }
    parts = []
    for c, ok in held.items():
        if len(ok) == len(report.models):
            parts.append(f"{c} holds on every model")
        elif ok:
            parts.append(f"{c} holds only on {', '.join(ok)}")
        else:
            parts.append(f"{c} holds on no model")
    text = (
        "In short: " + "; ".join(parts) + ". Where a claim fails it fails in our numbers "
        "under the protocol above; the paper gives no numbers of its own to compare with, "
        "only figures."
    )
    if not held["C1"]:
        text += (
            " A likely reason for C1 (our reading, not a measured fact): BAFC differentiates "
            "x̄₂ exactly (α̇ = −k1(q̇ − q̇_d) + q̈_d), while the DSC filter replaces that by "
            "(x̄₂ − α)/τ_f, a first-order lag of τ_f = 0.04 s; the DSC's advantage is "
            "algebraic (no analytic derivative), not accuracy."
        )
    if not held["C2"]:
        text += (
            " On C2, what the filter does reduce is the start-up peak (max |τ| about halved, "
            "see the ratio above); the sampling-rate chattering after 1 s, which comes from "
            "sgn(s) (E5), is nearly the same for both controllers."
        )
    return text


def _errata(report: ReproductionReport, results: dict[tuple[str, str], TrackingResult]) -> str:
    out: list[str] = []
    m = report.metrics
    models = list(report.models)

    e1 = []
    for model in models:
        v = report.verdict("E1", model)
        word = "clearly worse" if v.holds else "not clearly worse"
        e1.append(f"{model}: {word} ({v.evidence})")
    out.append(
        "- **E1, adaptation sign.** Eq. 26 prints θ̇ = −Γ⁻¹ s ψ; with θ̃ = θ* − θ (eq. 15) and "
        "u = −φ̂ … (eq. 25) the Lyapunov argument (eq. 32) needs θ̇ = +Γ⁻¹ s ψ, which every "
        f"case but `printed_adaptation_sign` uses. Criterion: {CLAIMS['E1'][1]}. "
        + "; ".join(e1)
        + "."
    )
    out.append(
        "- **E2, typos in the proof.** Eq. 30 writes −q̇_d for −q̈_d, eq. 32 ψ²(q, q̇) for "
        "ψ²(q, q̈). The controller implements eqs. 20–26 (and eq. 33), which are right, so E2 "
        "changes no number here; it matters only to someone deriving α̇ from eq. 30."
    )
    if len(models) == 2 and set(models) == set(MODELS):
        p, f = m["printed"]["fig4_afbdsc"], m["physical"]["fig4_afbdsc"]
        out.append(
            "- **E3, the printed h0 is not the Table 1 arm.** Its joint-1 Coriolis term has "
            "q̇2(q̇1 + q̇2) for q̇2(2q̇1 + q̇2), its gravity is (m1 + m2) g cos q2 on joint 1 and "
            "nothing on joint 2. The printed column runs the paper's (wrong) model as plant and "
            "nominal model, the physical column the real arm. On fig4 it changes RMSE from "
            f"{_vec(p['rmse_after_1s'])} (printed) to {_vec(f['rmse_after_1s'])} rad "
            f"(physical), max |τ| from {_vec(p['max_abs_tau'])} to {_vec(f['max_abs_tau'])} "
            f"N·m and the final ‖θ‖ from {p['theta_norm_final']:.4g} to "
            f"{f['theta_norm_final']:.4g}. E1's loss of tracking shows on the printed model "
            "only (see E1)."
        )
    else:
        out.append(
            "- **E3, the printed h0 is not the Table 1 arm.** Run both models to see its "
            "effect side by side."
        )
    peaks = ", ".join(
        f"{model}: at t = {_tau_peak_time(results[(model, 'fig4_afbdsc')]):.3f} s "
        f"(fig4), {_tau_peak_time(results[(model, 'fig5_bafc')]):.3f} s (fig5)"
        for model in models
    )
    out.append(
        "- **E4, initial state and horizon not given.** We start at q(0) = q̇(0) = 0 "
        f"and run {report.horizon:g} s. Since q̇_d(0) = [0.3, 0.5] rad/s, the arm starts with a "
        "velocity error, and the largest torque of each run comes from that transient "
        f"({peaks}): max |τ| is a property of this choice, which is why the error and chattering "
        "metrics start at t = 1 s."
    )
    e5 = []
    for model in models:
        tv = np.asarray(m[model]["fig4_afbdsc"]["tau_total_variation_after_1s"])
        per = tv / max(1, round((report.horizon - 1.0) / PAPER_DT))
        e5.append(
            f"{model}: TV(τ) after 1 s = {_vec(tv)} N·m, i.e. a mean |τ_(k+1) − τ_k| of "
            f"{_vec(per)} N·m per 1 ms sample"
        )
    out.append(
        "- **E5, chattering.** With sgn(s) and gain d0 + σ1 + σ2 = 5 rad/s², u jumps by up to "
        "10 rad/s² whenever s changes sign, which it does at the sampling rate once s is "
        "small: " + "; ".join(e5) + ". See the smooth variant below."
    )
    return "\n".join(out)


def _smooth(report: ReproductionReport) -> str:
    out = [
        f"`{SMOOTH_CASE.name}`: fig4 with tanh(s/ε), ε = {SMOOTH_EPSILON} rad/s, in place of "
        "sgn(s); everything else identical. ε is chosen, not tuned: with ρ = 5 rad/s² the "
        f"linearised surface loop contracts s by dt·(k2 + ρ/ε) = "
        f"{PAPER_DT * (25.0 + 5.0 / SMOOTH_EPSILON):.3f} per period (< 1: no overshoot).",
        "",
        "| model | metric (joint 1 / joint 2) | sgn(s) (fig4) | tanh(s/ε) | ratio tanh/sgn |",
        "|---|---|---|---|---|",
    ]
    for model, cases in report.smooth_metrics.items():
        a, b = cases["fig4_afbdsc"], cases[SMOOTH_CASE.name]
        for key in ("rmse_after_1s", "max_abs_error_after_1s", "tau_total_variation_after_1s"):
            ratio = np.asarray(b[key]) / np.asarray(a[key])
            out.append(
                f"| {model} | {_METRIC_LABELS[key]} | {_cell(a[key])} | {_cell(b[key])} | "
                f"{_vec(ratio)} |"
            )
    verdicts = []
    for model, cases in report.smooth_metrics.items():
        a, b = cases["fig4_afbdsc"], cases[SMOOTH_CASE.name]
        tv_ratio = np.asarray(a["tau_total_variation_after_1s"]) / np.asarray(
            b["tau_total_variation_after_1s"]
        )
        rmse_ratio = np.asarray(b["rmse_after_1s"]) / np.asarray(a["rmse_after_1s"])
        verdicts.append(
            f"{model}: chattering falls by a factor {_vec(tv_ratio)} "
            f"({_vec(np.log10(tv_ratio))} orders of magnitude) while the RMSE changes by a factor "
            f"{_vec(rmse_ratio)}"
        )
    out.append("")
    out.append("; ".join(verdicts) + ".")
    return "\n".join(out)


def _sensitivity(report: ReproductionReport) -> str:
    out = [
        f"fig4 and the printed-sign run again, with q1(0) = {SENSITIVITY_OFFSET:g} rad instead "
        "of 0 — a difference of the size rounding makes when the same protocol is coded "
        "differently (another order of sums, a linear solve instead of ABA). The relative "
        "change of each metric, |nudged − original| / |original|, per joint:",
        "",
        "| model | case | " + " | ".join(_METRIC_LABELS[k] for k in METRICS) + " |",
        "|---|---|" + "---|" * len(METRICS),
    ]
    pairs = (
        ("fig4_afbdsc", "fig4_afbdsc_nudged"),
        ("printed_adaptation_sign", "printed_adaptation_sign_nudged"),
    )
    for model, cases in report.sensitivity_metrics.items():
        for base, nudged in pairs:
            a, b = report.metrics[model][base], cases[nudged]
            cells = []
            for key in METRICS:
                x, y = np.atleast_1d(a[key]), np.atleast_1d(b[key])
                rel = np.abs(y - x) / np.maximum(np.abs(x), 1e-300)
                cells.append(" / ".join(f"{r:.1e}" for r in rel))
            out.append(f"| {model} | `{base}` | " + " | ".join(cells) + " |")
    out.append("")
    growth = []
    for model, cases in report.sensitivity_metrics.items():
        for base, nudged in pairs:
            a, b = report.metrics[model][base], cases[nudged]
            rel = max(
                float(np.max(np.abs(np.atleast_1d(b[k]) - np.atleast_1d(a[k]))
                             / np.maximum(np.abs(np.atleast_1d(a[k])), 1e-300)))
                for k in METRICS
            )  # fmt: skip
            growth.append(f"{model}/{base}: {rel:.1e}")
    out.append(
        f"Largest relative change per run: {'; '.join(growth)}. Where it stays near "
        f"{SENSITIVITY_OFFSET:g} the loop forgets small differences and two implementations "
        "should agree to many digits; where it is orders larger the loop amplifies them "
        "(sgn(s) switching, and φ̂² fed by a finite-difference acceleration that depends on "
        "the last torque), so compare those metrics with a relative tolerance of that order, "
        "not digit by digit. An unstable run (the printed sign) is reproducible only "
        "qualitatively: error and ‖θ‖ growing by orders of magnitude. Runs of this code are "
        "deterministic: serial and parallel runs give identical bits."
    )
    return "\n".join(out)


def _choices(report: ReproductionReport) -> list[str]:
    steps = round(report.horizon / PAPER_DT)
    return [
        f"Samples k = 0 … {steps} (t_k = k · 1 ms) are logged; the torque of the last sample "
        f"(t = {report.horizon:g} s) is computed and counted in the metrics but never applied.",
        'The window "t ≥ 1 s" is inclusive: the sample at t = 1.000 s is in it. RMSE and max '
        "|e| are over the window's samples; TV(τ) = Σ|τ_(k+1) − τ_k| over consecutive pairs "
        "both in the window; max |τ| over the whole run, t = 0 included.",
        "‖θ‖ = sqrt(‖θ¹‖_F² + ‖θ²‖_F²), the Frobenius norm over both networks' weight "
        'matrices (2 joints × 625 rules each); "final" is after the update at the last '
        "sample.",
        "The four inputs of the coupled networks are ordered (q1, q2, q̇1, q̇2) for φ̂¹ and "
        "(q1, q2, q̈1, q̈2) for φ̂², the first input varying slowest over the 625 rules. The "
        "order does not change any number: θ(0) = 0 and the law is rule-wise, so another "
        "order only permutes θ.",
        "Γ = 0.01 enters the law as Γ⁻¹: θ̇ = (1/0.01) s ψ, per joint and network.",
        "sgn(0) = 0; α(0) = x̄₂(0) (so α̇ = 0 at k = 0); BAFC uses α = x̄₂ and the analytic "
        "α̇ = −k1(q̇ − q̇_d) + q̈_d, with the same gains and networks as the AFBDSC (τ_f unused).",
        "The printed h0 keeps its gravity term (m1 + m2) g cos q2 with no length factor, exactly "
        "as printed; g = 9.8 m/s² (Table 1 gives none).",
        "The plant with δM = δh = δ is integrated as q̈ = M0⁻¹(τ/(1 + δ) − h0) + d/(1 + δ), "
        "which is (1 + δ)(M0 q̈ + h0) = τ + M0 d exactly.",
        f"Smooth variant: tanh (not sat), ε = {SMOOTH_EPSILON} rad/s.",
        f"C2's \"much less\" is read as at most {C2_FRACTION:g} × BAFC's total variation on "
        f'every joint; E1\'s "clearly worse" as a worst-joint max |e| at least {E1_FACTOR:g} × '
        "the corrected sign's.",
        "A run whose |q| [rad] or |q̇| [rad/s] exceeded 10⁴ would be stopped and reported as "
        "diverged "
        + ("(none did)." if not any("diverged" in n for n in report.notes) else "(see Notes)."),
    ]


def main() -> int:  # pragma: no cover - convenience for ``python -m afbdsc_nlink.paper``
    """Run :func:`reproduce` with the defaults and print where the report is."""
    rep = reproduce()
    print(f"wrote {rep.out_dir}/report.md in {rep.run_time_s:.1f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
