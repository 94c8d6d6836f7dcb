"""``afbdsc-nlink sweep``: a robustness study over sampled plants, with a table and figures."""

from __future__ import annotations

import argparse
import json
import logging
import math
import os
from pathlib import Path
from typing import Any

from ..errors import InvalidInputError
from ..registry import controller_entry, engine_names
from .figure_options import add_figure_options, dpi_of, figure_file
from .files import write_text_atomic
from .json_output import conditions_of, emit_json, jsonable
from .logs import CLI_LOGGER
from .options import (
    add_shared_options,
    add_uncertainty_options,
    build_once,
    check_timing,
    controller_options_of,
    controllers_of,
    gains_of,
    load_robot_of,
    torque_limit_of,
    tuned_under_limit,
    uncertainty_of,
)
from .run_folder import MANIFEST, RunFolder

__all__ = ["add_parser", "run"]

_log = logging.getLogger(CLI_LOGGER)


def add_parser(sub: Any) -> None:
    """Register ``sweep`` on the sub-parsers."""
    p = sub.add_parser(
        "sweep",
        help="robustness study: every controller on many sampled plants (needs the sweep extra)",
        description=(
            "Sample --runs plants of --robot (inertia scale, payload, disturbance, friction, "
            "initial error: each LOW,HIGH sampled uniformly, or one value), run every "
            "controller on each, batched, in worker processes or on a Dask scheduler; write "
            "study.parquet (one row per run and controller), summary.json and summary.md (per "
            "controller: median, 95th percentile and worst of max |e| after 1 s, the fraction "
            "within --tolerance), error_distribution and robustness_curve figures (--format) to "
            "--out. "
            "A range with a negative LOW is written with '=': --q0-error=-0.05,0.05."
        ),
    )
    p.add_argument("--runs", type=int, default=100, help="sampled plants (default 100)")
    add_shared_options(p, robot="panda", controllers="all", batched_only=True)
    add_figure_options(p)
    add_uncertainty_options(p, ranges=True)
    p.add_argument("--seed", type=int, default=0, help="seed of the sampling (default 0)")
    p.add_argument(
        "--tolerance",
        type=float,
        default=1e-2,
        help="max |e| counted as tracking [rad] (default 1e-2)",
    )
    p.add_argument(
        "--curve",
        default=None,
        metavar="FIELD",
        help="the parameter of the robustness curve (default: the first that varies)",
    )
    p.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="a Dask scheduler (tcp://HOST:8786): batches run as tasks on its workers "
        "(default: none, local worker processes)",
    )
    p.add_argument(
        "--workers", type=int, default=None, help="local worker processes (default: one per core)"
    )
    p.add_argument(
        "--batch-size", type=int, default=128, help="runs stepped together (default 128)"
    )
    p.add_argument(
        "--store",
        type=Path,
        default=None,
        help="folder of finished batches: a rerun resumes (default: none)",
    )
    p.add_argument(
        "--out",
        type=Path,
        default=Path("afbdsc-out/sweep"),
        help=f"output folder (default afbdsc-out/sweep), replaced as a whole; lists {MANIFEST}",
    )
    p.add_argument(
        "--overwrite",
        action="store_true",
        help="replace --out even if it holds files this tool did not write",
    )
    p.add_argument(
        "--json",
        action="store_true",
        help="print one JSON document on stdout (each controller's summary, the study's "
        "info, the conditions, the files written; non-finite numbers as null) and "
        "everything else on stderr",
    )
    p.set_defaults(func=run)


def _check_apart(store: Path, out_real: Path, out: Path) -> None:
    """Refuse a ``--store`` inside ``--out`` (a run replaces it as a whole) or around it."""
    real = Path(os.path.realpath(store))
    if real == out_real or out_real in real.parents:
        raise InvalidInputError(
            f"--store {store} is inside --out {out}, which a run replaces as a whole (the "
            "store would go with it): put the store beside the output folder"
        )
    if real in out_real.parents:
        raise InvalidInputError(
            f"--out {out} is inside --store {store}, which holds only a study's batches: put "
            "the output folder beside the store"
        )


def run(args: argparse.Namespace) -> int:
    """Run ``sweep``; returns the exit status."""
    names = controllers_of(args.controllers, batched_only=True)
    check_timing(args)
    dpi_of(args)
    given = uncertainty_of(args)
    tuned_under_limit(args, "sweep")
    limit = torque_limit_of(args.torque_limit)
    gains, settings = gains_of(args, names, "sweep")
    if not any(controller_entry(name).takes_gains for name in names):
        gains = settings = None  # noted by gains_of: no controller of this sweep takes them
    if not (math.isfinite(args.tolerance) and args.tolerance > 0):
        raise InvalidInputError(f"--tolerance must be a number > 0 rad, got {args.tolerance:g}")
    folder = RunFolder(
        args.out,
        "sweep",
        {k: v for k, v in vars(args).items() if k not in ("func", "command")},
        overwrite=args.overwrite,
    )
    if args.store is not None:
        _check_apart(args.store, folder.target, args.out)

    from ..study import Uncertainty, sweep
    from ..views.study import plot_error_distribution, plot_robustness_curve

    uncertainty = Uncertainty(**{k: v for k, v in given.items() if v is not None})
    if args.curve is not None and args.curve not in uncertainty.varied():
        raise InvalidInputError(
            f"--curve {args.curve}: choose a field that varies: {uncertainty.varied() or 'none'}"
        )
    robot = load_robot_of(args, "sweep")
    options = controller_options_of(args, names, "sweep")
    build_once(robot, names, gains, settings, options, args.dt, limit)
    optional: dict[str, Any] = {}
    if options:  # only when given: without them the call is the one it was
        optional["controller_options"] = options
    # engine= and plant_dt= go to sweep() only when asked for: at their defaults the call is
    # the one a sweep() without those arguments takes.
    if args.engine != engine_names()[0]:
        optional["engine"] = args.engine
    if args.plant_dt is not None:
        optional["plant_dt"] = args.plant_dt
    study = sweep(
        robot, None, args.duration, runs=args.runs, seed=args.seed,
        uncertainty=uncertainty, controllers=names, executor=args.scheduler,
        workers=args.workers, batch_size=args.batch_size, store=args.store,
        gains=gains, settings=settings, dt=args.dt,
        progress=not args.quiet, t_settle=args.t_settle, torque_limit=limit, **optional,
    )  # fmt: skip
    summary = study.summary(args.tolerance)
    with folder as out:
        study.save(out / "study.parquet")
        rows = {c: {k: _plain(v) for k, v in r.items()} for c, r in summary.iterrows()}
        write_text_atomic(
            out / "summary.json",
            json.dumps(jsonable({"tolerance": args.tolerance, "controllers": rows,
                                 "study": study.info}), indent=2, allow_nan=False),  # strict
        )  # fmt: skip
        write_text_atomic(out / "summary.md", _markdown(study, summary, args.tolerance))
        plot_error_distribution(
            study, figure_file(out, "error_distribution", args), args.tolerance, dpi=args.dpi
        )
        if uncertainty.varied():
            plot_robustness_curve(
                study, figure_file(out, "robustness_curve", args), args.curve, dpi=args.dpi
            )
    print(_markdown(study, summary, args.tolerance))
    _log.info("wrote %s/ (study.parquet, summary.md, figures)", folder.out)
    if args.json:
        emit_json(
            {
                "command": "sweep",
                "tolerance": args.tolerance,
                "summary": rows,
                "study": study.info,
                "conditions": conditions_of(args),
                "outputs": {
                    "folder": str(folder.out),
                    "files": [str(folder.out / name) for name in folder.files],
                },
            }
        )
    return 0


def _plain(value: Any) -> Any:
    try:
        return value.item()
    except AttributeError:
        return value


def _percent(value: float) -> str:
    return "n/a" if math.isnan(value) else f"{100 * value:.1f} %"


def _markdown(study: Any, summary: Any, tolerance: float) -> str:
    info = study.info
    head = (
        f"# Sweep: {info['robot']}, {info['runs']} plants, {info['duration']:g} s, "
        f"seed {info['seed']}\n\n"
        f"Uncertainty: {', '.join(f'{k} = {v}' for k, v in info['uncertainty'].items())}.\n\n"
        f"max |e| after {study.t_settle:g} s of the worst joint [rad]; a diverged run counts "
        f"as an infinite error; over effort: the runs that asked a joint more than its URDF "
        "effort limit (a sweep does not saturate).\n\n"
        f"| controller | median | p95 | worst | within {tolerance:g} rad | over effort | "
        "diverged |\n|---|---|---|---|---|---|---|\n"
    )
    lines = [
        f"| {c} | {r['median']:.3g} | {r['p95']:.3g} | {r['worst']:.3g} | "
        f"{100 * r['within_tolerance']:.1f} % | {_percent(r['over_effort'])} | "
        f"{int(r['diverged'])} |"
        for c, r in summary.iterrows()
    ]
    return head + "\n".join(lines) + "\n"
