"""``afbdsc-nlink sweep``: a robustness study over sampled plants, with a table and figures."""

from __future__ import annotations

import argparse
import json
import logging
import math
from pathlib import Path
from typing import Any

from ..errors import InvalidInputError
from .controller_options import (
    build_once,
    controllers_of,
    gains_of,
    limit_of_gains,
    tuned_under_limit,
)
from .figure_options import add_figure_options, dpi_of, figure_file
from .json_output import conditions_of, emit_json, jsonable
from .logs import CLI_LOGGER
from .options import add_shared_options
from .robot_options import load_robot_of
from .run_folder import add_out_options, open_run_folder, outputs_of, write_text_atomic
from .run_options import (
    add_signal_options,
    add_uncertainty_options,
    uncertainty_of,
)
from .study_options import add_study_options, study_scenario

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
    add_shared_options(p, robot="panda", controllers="all", batched_only=True)
    add_figure_options(p)
    add_uncertainty_options(p, ranges=True)
    add_signal_options(p)
    add_study_options(p, runs=100, plants="sampled plants", seed="seed of the sampling")
    p.add_argument(
        "--tolerance", type=float, default=1e-2,
        help="max |e| counted as tracking [rad] (default 1e-2)",
    )  # fmt: skip
    p.add_argument(
        "--curve", default=None, metavar="FIELD",
        help="the parameter of the robustness curve (default: the first that varies)",
    )  # fmt: skip
    p.add_argument(
        "--batch-size", type=int, default=128, help="runs stepped together (default 128)"
    )
    p.add_argument(
        "--store", type=Path, default=None,
        help="folder of finished batches: a rerun resumes (default: none)",
    )  # fmt: skip
    add_out_options(p, "sweep")
    p.add_argument(
        "--json", action="store_true",
        help="print one JSON document on stdout (each controller's summary, the study's "
        "info, the conditions, the files written; non-finite numbers as null) and "
        "everything else on stderr",
    )  # fmt: skip
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``sweep``; returns the exit status."""
    names = controllers_of(args.controllers, batched_only=True)
    dpi_of(args)
    given = uncertainty_of(args)
    read, taken = tuned_under_limit(args, "sweep")  # --gains FILE, read once
    own = gains_of(args, names, "sweep", read)
    if not (math.isfinite(args.tolerance) and args.tolerance > 0):
        raise InvalidInputError(f"--tolerance must be a number > 0 rad, got {args.tolerance:g}")
    folder = open_run_folder(args)
    folder.check_apart(args.store, "--store", "a study's batches")

    from ..study import Uncertainty, sweep
    from ..study.summary_text import summary_markdown
    from ..views.study import plot_error_distribution, plot_robustness_curve

    uncertainty = Uncertainty(**{k: v for k, v in given.items() if v is not None})
    if args.curve is not None and args.curve not in uncertainty.varied():
        raise InvalidInputError(
            f"--curve {args.curve}: choose a field that varies: {uncertainty.varied() or 'none'}"
        )
    robot = load_robot_of(args, "sweep")
    with limit_of_gains(args, taken):
        scenario = study_scenario(args, robot, uncertainty, names, **own, engine=args.engine)
        build_once(scenario)  # an option's error names its flag (the sweep would build them too)
    study = sweep(
        scenario, runs=args.runs, seed=args.seed, executor=args.scheduler, workers=args.workers,
        batch_size=args.batch_size, store=args.store, progress=not args.quiet,
    )  # fmt: skip
    summary = study.summary(args.tolerance)
    rows = jsonable({c: dict(r) for c, r in summary.iterrows()})  # non-finite: null
    table = summary_markdown(study, args.tolerance, summary)
    with folder as out:
        study.save(out / "study.parquet")
        write_text_atomic(
            out / "summary.json",
            json.dumps(jsonable({"tolerance": args.tolerance, "controllers": rows,
                                 "study": study.info}), indent=2, allow_nan=False),  # strict
        )  # fmt: skip
        write_text_atomic(out / "summary.md", table)
        plot_error_distribution(
            study, figure_file(out, "error_distribution", args), args.tolerance, dpi=args.dpi
        )
        if uncertainty.varied():
            plot_robustness_curve(
                study, figure_file(out, "robustness_curve", args), args.curve, dpi=args.dpi
            )
    print(table)
    _log.info("wrote %s/ (study.parquet, summary.md, figures)", folder.out)
    if args.json:
        emit_json({"command": "sweep", "tolerance": args.tolerance, "summary": rows,
                   "study": study.info, "conditions": conditions_of(args),
                   "outputs": outputs_of(folder)})  # fmt: skip
    return 0
