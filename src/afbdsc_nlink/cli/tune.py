"""``afbdsc-nlink tune``: search the gains of an arm; write them, the trials, figures, a report."""

from __future__ import annotations

import argparse
import json
import logging
from typing import Any

from .._outputs import make_folder
from ..errors import InvalidInputError
from .controller_options import add_controller_options, controllers_of
from .figure_options import add_figure_options, dpi_of, figure_file
from .json_output import jsonable
from .logs import CLI_LOGGER
from .robot_options import add_robot_options, load_robot_of
from .run_folder import add_out_options, open_run_folder, write_text_atomic
from .run_options import (
    add_plant_options,
    add_signal_options,
    add_timing_options,
    add_uncertainty_options,
    torque_limit_of,
    uncertainty_of,
)
from .study_options import add_study_options, study_scenario

__all__ = ["add_parser", "run"]

_log = logging.getLogger(CLI_LOGGER)

#: The uncertainty of the training plants when no range is given.
DEFAULT_RANGES = {"inertia_scale": (0.7, 1.3), "payload": (0.0, 1.0), "disturbance": (0.0, 1.0)}


def add_parser(sub: Any) -> None:
    """Register ``tune`` on the sub-parsers."""
    p = sub.add_parser(
        "tune",
        help="search the gains of a controller (the AFBDSC by default) for an arm with Optuna "
        "(needs the tune extra)",
        description=(
            "Search the gains and settings of --controllers on --runs sampled plants of "
            "--robot: each trial is a batched sweep of the same plants, its objectives the "
            "95th percentile of max |e| after --t-settle and the median TV(tau). Writes to "
            "--out gains.json (for track/sweep --gains), trials.parquet, history and "
            "pareto figures (--format), report.md and report.json (the paper's gains against the "
            "tuned ones "
            "on the training and held-out plants, clipped and not, all and feasible plants), "
            "tuning.json. The study is kept in --storage: the same command again continues it."
        ),
    )
    add_robot_options(p, default="panda")
    add_controller_options(p, default="afbdsc", one=True)
    add_timing_options(p, duration=5.0)
    add_plant_options(p, torque_limit="urdf", engine=False)
    add_signal_options(p)
    add_figure_options(p)
    p.add_argument("--trials", type=int, default=100, help="trials in all (default 100)")
    add_study_options(p, runs=64, plants="training plants", seed="seed of the plants and sampler")
    shown = ", ".join(
        f"--{k.replace('_', '-')} {a:g},{b:g}" for k, (a, b) in DEFAULT_RANGES.items()
    )
    add_uncertainty_options(p, ranges=True, default="none; see above",
                            note=f". With no plant flag at all: {shown}")  # fmt: skip
    p.add_argument(
        "--storage", default=None, metavar="URL",
        help="Optuna storage: sqlite:///FILE.db, or a PostgreSQL/MySQL URL shared by several "
        "machines (default sqlite:///OUT.db beside --out: a rerun continues the tune)",
    )  # fmt: skip
    p.add_argument(
        "--parallel", type=int, default=1, help="trials in flight (default 1: reproducible)"
    )
    p.add_argument("--stages", type=int, default=2, help="pruning stages of the plants (default 2)")
    p.add_argument("--no-prune", action="store_true", help="run every trial to its end")
    p.add_argument(
        "--report-runs", type=int, default=None,
        help="held-out plants of the report (default --runs; 0: no report)",
    )  # fmt: skip
    add_out_options(p, "tune")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``tune``; returns the exit status."""
    dpi_of(args)
    names = controllers_of(args.controllers)  # one, that a tune searches: the library's check
    torque_limit_of(args.torque_limit)
    given = uncertainty_of(args) or dict(DEFAULT_RANGES)
    report_runs = args.runs if args.report_runs is None else args.report_runs
    if report_runs < 0:
        raise InvalidInputError(f"--report-runs must be >= 0, got {report_runs}")
    out_dir = args.out  # a Path (the parser's type); the storage's default: OUT.db beside it
    storage = args.storage or f"sqlite:///{out_dir.parent.resolve() / f'{out_dir.name}.db'}"
    folder = open_run_folder(args)

    from ..study import Uncertainty
    from ..tuning import tune
    from ..tuning.report import report_markdown, report_table
    from ..tuning.search import check_tunable
    from ..tuning.storage import masked, storage_of_file

    # a SQLite file inside --out would go with the old outputs
    folder.check_apart(storage_of_file(storage), "--storage", "a tune's database")
    from ..views.save import save_figure

    uncertainty = Uncertainty(**given)
    robot = load_robot_of(args, "tune")
    scenario = study_scenario(args, robot, uncertainty, names)  # checked: the timing...
    check_tunable(scenario)  # ... and the controller: before the storage's folder is made
    make_folder(out_dir.parent, "--out", out_dir)  # the storage's default folder
    tuning = tune(
        scenario, runs=args.runs,
        trials=args.trials, seed=args.seed, storage=storage, executor=args.scheduler,
        workers=args.workers, parallel=args.parallel, stages=args.stages,
        prune=not args.no_prune, progress=not args.quiet,
    )  # fmt: skip
    table = None
    if report_runs:
        _log.info("afbdsc-nlink tune: the report's sweeps (paper and tuned gains)")
        table = report_table(tuning, report_runs, executor=args.scheduler, workers=args.workers)
    with folder as out:
        tuning.write_into(out)  # gains.json with what they were tuned under, for track --gains
        save_figure(tuning.plot_history(), figure_file(out, "history", args), dpi=args.dpi)
        save_figure(tuning.plot_pareto(), figure_file(out, "pareto", args), dpi=args.dpi)
        if table is not None:
            rows = jsonable(table.to_dict("records"))  # non-finite: null
            write_text_atomic(out / "report.json", json.dumps(rows, indent=2) + "\n")
            text = report_markdown(tuning, table)
            write_text_atomic(out / "report.md", text)
            print(text)
    error, tv = tuning.best_values
    _log.info(
        "afbdsc-nlink tune: best p95 %.3g rad, TV %.3g N·m on the training plants; wrote %s/ "
        "(gains.json, trials.parquet, figures%s); study in %s",
        error, tv, folder.out, ", report" if report_runs else "", masked(storage),  # no password
    )  # fmt: skip
    return 0
