"""``reproduce``: every case of the preset on both plant models, figures, metrics and a report."""

from __future__ import annotations

import contextlib
import importlib.util
import json
import logging
import math
import os
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

from .._log import get_logger
from .._memory import check_log_memory
from ..errors import AfbdscError, InvalidInputError
from ..model import load_robot
from ..results import TrackingResult
from ..runs import run_many
from ..study.workers import local_pool
from .baselines import BASELINES, baseline_spec
from .baselines import MODEL as BASELINE_MODEL
from .certificate import fig4_certificates, write_certificate_figures
from .claims import judge_claims
from .preset import (
    CASES,
    METRICS,
    MODELS,
    PAPER_DT,
    PAPER_HORIZON,
    SENSITIVITY_CASES,
    SMOOTH_CASE,
    PaperCase,
    paper_spec,
)
from .report import ReproductionReport, render_report

__all__ = ["reproduce"]

_log = get_logger(__name__)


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
    figure_format: str = "png",
    dpi: float = 150.0,
    baselines: bool = True,
) -> ReproductionReport:
    """Regenerate the paper's Figs. 4, 5 and 6 with metrics and an honest report.

    Parameters
    ----------
    out_dir : path
        Output folder (created). Written: ``fig4.png``, ``fig5.png``, ``fig6a.png``,
        ``fig6b.png`` ((a) tracking, (b) control input, per joint, both models),
        ``tracking_error.png``, ``afbdsc_vs_bafc.png``, ``smooth_variant.png``, ``metrics.json``,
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
        Write the fig4 physical run as ``fig4_two_link.html`` when meshcat is importable
        (the ``viz`` extra; ``afbdsc_nlink.views.meshcat``).
    figures : bool
        Draw the PNG figures (False: numbers, runs and report only).
    sensitivity : bool
        Also rerun fig4 and the printed sign with ``q1(0) = 1e-12 rad``
        (:data:`SENSITIVITY_CASES`, ``sensitivity.json``) to show how far two correct
        implementations of the protocol can be expected to agree.
    figure_format : {"png", "pdf", "svg"}
        The figures' file format; ``report.md`` links whichever was written.
    dpi : float
        The figures' resolution [dots per inch], in [10, 2400].
    baselines : bool
        With the ``physical`` model, also run Slotine–Li and sliding mode under Fig. 4's
        conditions (:mod:`~afbdsc_nlink.paper.baselines`, ``baselines.json``, a section of
        the report): a comparison the paper did not make.

    Returns
    -------
    ReproductionReport
    """
    started = time.perf_counter()
    if not (isinstance(horizon, int | float) and math.isfinite(horizon) and horizon > 1.0):
        raise InvalidInputError(
            f"horizon must be a finite number > 1 s (metrics start at 1 s), got {horizon!r}",
            field="horizon", value=horizon,
        )  # fmt: skip
    models = tuple(models)
    if not models:
        raise InvalidInputError(f"models must name at least one of {list(MODELS)}")
    for name in models:
        if name not in MODELS:
            raise InvalidInputError(f"paper model must be one of {list(MODELS)}, got {name!r}")
    if len(set(models)) != len(models):
        raise InvalidInputError(f"models must not repeat, got {list(models)}")
    if figure_format not in ("png", "pdf", "svg"):
        raise InvalidInputError(f"figure_format must be png, pdf or svg, got {figure_format!r}")
    if not (isinstance(dpi, int | float) and math.isfinite(dpi) and 10 <= dpi <= 2400):
        raise InvalidInputError(f"dpi must be dots per inch in [10, 2400], got {dpi!r}")
    n_workers = _default_workers() if workers is None else workers
    if not (isinstance(n_workers, int) and n_workers >= 1):
        raise InvalidInputError(
            f"workers must be an integer >= 1, got {workers!r}", field="workers", value=workers
        )
    out = Path(out_dir)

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
    specs = [paper_spec(m, c, float(horizon)) for m, c in jobs]
    extra = BASELINES if baselines and BASELINE_MODEL in models else ()
    specs += [baseline_spec(name, float(horizon)) for name in extra]
    check_log_memory(  # every run is kept for the figures
        round(horizon / PAPER_DT), 1, 2, runs=len(specs), limited=True, field="horizon",
        hint=lambda factor: f"choose a horizon of at most {horizon / factor:.4g} s",
    )  # fmt: skip
    out.mkdir(parents=True, exist_ok=True)  # once the horizon is known to fit: none left empty
    if n_workers == 1:
        done = run_many(specs, progress=bar)
    else:
        with (
            _one_blas_thread(),
            local_pool(n_workers) as pool,
        ):
            done = run_many(specs, pool, progress=bar)
    for (m, c), res in zip(jobs, done[: len(jobs)], strict=True):
        results[(m, c.name)] = res
        times[m][c.name] = float(res.info.get("wall_time_s", math.nan))
    baseline_metrics: dict[str, dict[str, Any]] = {}
    for name, res in zip(extra, done[len(jobs) :], strict=True):
        baseline_metrics[name] = _metrics_of(res)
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
    if baseline_metrics:
        files["baselines.json"] = _write_json(out / "baselines.json", baseline_metrics)

    if figures:
        from ..views import paper_figures

        suffix = f".{figure_format}"
        files.update(paper_figures.write_all(results, models, cases, out, dpi=dpi, suffix=suffix))
    else:
        notes.append("figures not drawn (figures=False)")

    certificates = fig4_certificates(results, models)  # Theorem 1 along Fig. 4's run
    if figures:
        files.update(
            write_certificate_figures(certificates, out, dpi=dpi, suffix=f".{figure_format}")
        )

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
        certificates=certificates,
        baseline_metrics=baseline_metrics,
    )
    report.run_time_s = time.perf_counter() - started
    files["report.md"] = out / "report.md"
    files["report.md"].write_text(render_report(report, results), encoding="utf-8")
    return report


def _progress(enabled: bool, total: int) -> Callable[[float], None] | None:
    if not enabled:
        return None
    from ..progress import progress_bar

    return progress_bar(f"reproduce ({total} runs)")


@contextlib.contextmanager
def _one_blas_thread() -> Iterator[None]:
    """Worker processes started meanwhile get one BLAS thread each.

    The matrices are tiny; processes are the parallelism, and two workers' BLAS pools would
    oversubscribe two cores.
    """
    names = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
    saved = {k: os.environ.get(k) for k in names}
    try:
        for k in names:
            os.environ.setdefault(k, "1")
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def _write_json(path: Path, data: object) -> Path:
    path.write_text(json.dumps(data, indent=2) + "\n", encoding="utf-8")
    return path


def _write_html(result: TrackingResult, out: Path) -> tuple[Path | None, str]:
    """Animate the fig4 physical run if the viewer is there; return (path, note)."""
    if importlib.util.find_spec("meshcat") is None:
        return None, "fig4_two_link.html not written: meshcat is not installed (extra 'viz')"
    from ..views.meshcat import animate

    path = out / "fig4_two_link.html"
    try:
        written = animate(result, load_robot("two_link"), html=path)
    except (AfbdscError, ImportError, OSError, RuntimeError) as exc:
        return None, f"fig4_two_link.html not written: the viewer failed: {exc}"
    return Path(written) if written is not None else path, ""


def main() -> int:  # pragma: no cover - convenience for ``python -m afbdsc_nlink.paper``
    """Run :func:`reproduce` with the defaults and print where the report is."""
    logging.basicConfig(level=logging.INFO, format="%(message)s")  # a program: it shows them
    rep = reproduce()
    _log.info("wrote %s/report.md in %.1f s", rep.out_dir, rep.run_time_s)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
