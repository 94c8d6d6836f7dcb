"""``afbdsc-nlink track``: one robot, one reference, one or several controllers."""

from __future__ import annotations

import argparse
import json
import logging
import os
import re
from pathlib import Path
from typing import Any

from ..errors import DivergenceError, InvalidInputError
from ..registry import controller_entry
from .controller_options import (
    build_once,
    controllers_of,
    gains_of,
    limit_of_gains,
    tuned_under_limit,
)
from .figure_options import add_figure_options, dpi_of, figure_file
from .json_output import emit_json
from .logs import CLI_LOGGER
from .options import add_shared_options
from .robot_options import load_robot_of
from .run_folder import (
    MANIFEST,
    RunFolder,
    add_out_options,
    atomic_file,
    check_file_target,
    open_run_folder,
)
from .run_options import (
    add_signal_options,
    add_uncertainty_options,
    signals_of,
    torque_limit_of,
    uncertainty_of,
)
from .track_report import document, print_table

__all__ = ["add_parser", "run"]

_log = logging.getLogger(CLI_LOGGER)

#: The sine's amplitude [rad] and frequency [rad/s] without ``--amplitude``/``--frequency``.
_SINE = (0.3, 1.0)


def add_parser(sub: Any) -> None:
    """Register ``track`` on the sub-parsers."""
    p = sub.add_parser(
        "track",
        help="track a sine reference on a robot and write metrics, figures and results",
        description=(
            "Track a sine per joint (about the middle of each joint's range) with one or several "
            "controllers on a possibly uncertain plant; write result_<controller>.npz, "
            "metrics.json (per controller: its window_s and per-joint metrics), the figures "
            "tracking_<controller> and errors (--format) to --out. The folder is "
            "written aside and then replaces --out as a whole: an interrupted or failed run "
            "leaves the previous outputs as they were."
        ),
    )
    reference = p.add_argument_group("reference", "a sine per joint, or a task-space --path")
    for name, unit, value in (("amplitude", "rad", _SINE[0]), ("frequency", "rad/s", _SINE[1])):
        reference.add_argument(f"--{name}", type=float, default=None,
                               help=f"sine {name} [{unit}] (default {value:g})")  # fmt: skip
    reference.add_argument(
        "--path",
        default=None,
        metavar="FILE",
        help="a task-space path for the tool frame (or the frame the file names): a .csv of "
        "t,x,y,z[,qx,qy,qz,qw] rows (s, m, unit quaternion) or a .json line {kind, start, "
        "end, speed} or circle {kind, centre, radius, speed[, normal, start_angle, turns]}; "
        "the reference is its IK, refused before the run if it is out of reach, near a "
        "singularity or over a joint limit (default: none, the sine)",
    )
    p.add_argument("--model-error", type=float, default=None,
                   help="δ: plant has ΔM = δ M0, Δh = δ h0 (default: none)")  # fmt: skip
    add_out_options(p, "track")
    p.add_argument(
        "--certify",
        action="store_true",
        help="check the paper's Theorem 1 along the AFBDSC run: print what it guarantees "
        "for these gains and write certificate_afbdsc.png (needs --log-every 1)",
    )
    p.add_argument("--view", action="store_true", help="animate the AFBDSC run live in meshcat")
    p.add_argument(
        "--html",
        default=None,
        metavar="FILE",
        help="write the animation as one offline HTML file; a bare file name (no folder, e.g. "
        "anim.html) goes into --out with the run's other outputs, a path with a folder "
        "(./anim.html, /tmp/anim.html) is written there (default: none)",
    )
    p.add_argument(
        "--json",
        action="store_true",
        help="print one JSON document on stdout (each controller's metrics and info, the "
        "conditions, the files written; non-finite numbers as null) and everything else on "
        "stderr",
    )
    add_shared_options(p, robot="two_link", controllers="afbdsc", log_every=True)
    add_uncertainty_options(p, ranges=False)
    add_signal_options(p)
    add_figure_options(p)
    p.set_defaults(func=run)


def _check_options(args: argparse.Namespace) -> None:
    """Refuse what only the command line says (before anything is loaded).

    ``--path`` is the reference the sine's options would shape. Without ``--path`` the sine's
    defaults are filled in (the run's conditions show them).
    """
    dpi_of(args)
    given = [f"--{f}" for f in ("amplitude", "frequency") if getattr(args, f) is not None]
    if args.path is not None and given:
        raise InvalidInputError(
            f"--path {args.path} is the reference; {' and '.join(given)} shape the sine it "
            "replaces: give one or the other"
        )
    if args.path is None:
        args.amplitude = _SINE[0] if args.amplitude is None else args.amplitude
        args.frequency = _SINE[1] if args.frequency is None else args.frequency


def _html_target(args: argparse.Namespace, folder: RunFolder) -> tuple[Path | None, Path | None]:
    """Where ``--html`` goes: ``(path in the run's folder, None)`` or ``(None, path)``.

    A bare file name or a path inside ``--out`` is part of the run's folder; any other path is
    written on its own (atomically), checked here.
    """
    if args.html is None:
        return None, None
    text = str(args.html)
    if not text or text.endswith(("/", os.sep)):
        raise InvalidInputError(f"--html {text!r} must name a file, e.g. animation.html")
    inside: Path | None = Path(text)
    if os.path.dirname(text) != "":
        try:
            inside = Path(os.path.realpath(text)).relative_to(folder.target)
        except ValueError:
            return None, check_file_target(Path(text), "--html")
    assert inside is not None
    if inside.as_posix() in (MANIFEST, "metrics.json") or re.fullmatch(
        r"(result_.*\.npz|(errors|tracking_.*|certificate_.*)\.(png|pdf|svg))", inside.as_posix()
    ):
        raise InvalidInputError(f"--html {text} would overwrite an output of the run ({inside}); "
                                "choose another name, e.g. animation.html")  # fmt: skip
    if Path(os.path.realpath(folder.target / inside)).is_dir():
        raise InvalidInputError(f"--html {text} is a folder, expected a file name")
    return inside, None


def run(args: argparse.Namespace) -> int:
    """Run ``track``; returns the exit status (3 if a controller diverged)."""
    from .._memory import check_log_memory
    from ..scenario_checks import whole_periods

    names = controllers_of(args.controllers)
    _check_options(args)
    read, taken = tuned_under_limit(args, "track")  # --gains FILE, read once
    limit = torque_limit_of(args.torque_limit)
    own = gains_of(args, names, "track", read)  # refused values fail here
    robot = load_robot_of(args, "track")
    if args.view or args.html is not None:
        from ..views.meshcat._imports import import_meshcat

        import_meshcat()  # the viewer or a mesh is missing: say so now, not after the runs
        robot.load_visual_model()
    with limit_of_gains(args, taken):  # the library's checks, once
        scenario = _scenario_of(args, robot, limit, names, own)
    if args.certify:  # what certify needs of the runs, refused before any
        from ..theorem.replay import check_certifiable

        check_certifiable(scenario)
    # Every controller's log is kept at once (the figures, --json): more than the one run
    # each track checks.
    timing = scenario.timing
    steps = whole_periods(scenario.duration, timing.dt)
    limited = scenario.torque_limit is not None
    check_log_memory(steps, timing.log_every or 1, robot.n, runs=len(names), limited=limited)
    with limit_of_gains(args, taken):
        build_once(scenario)
    folder = open_run_folder(args)
    html_inside, html_alone = _html_target(args, folder)
    with folder as out:  # created now: a folder that cannot be written fails before the runs
        results, metrics, diverged = _track_all(args, scenario, out, folder)
        html_written = _animation(results, robot, out, folder, html_inside, html_alone)
        reports = certify_runs(args, names, results, robot, out, scenario.reference) if (
            args.certify) else {}  # fmt: skip
    print_table({k: v for k, v in metrics.items() if k in results}, args.t_settle)
    for name, report in reports.items():
        print(f"\n{report}")
        if name in results:
            _log.info("wrote %s", folder.final(figure_file(out, f"certificate_{name}", args)))
    fmt = args.figure_format
    _log.info("wrote %s/ (metrics.json, errors.%s, tracking_*.%s, result_*.npz)",
              folder.out, fmt, fmt)  # fmt: skip
    if html_written is not None:
        _log.info("wrote the animation to %s", html_written)
    if args.json:
        emit_json(document(args, robot, results, metrics, diverged, reports, folder, html_alone))
    if results and args.view:
        from ..views.meshcat import animate

        try:  # the first controller named
            animate(next(iter(results.values())), robot, live=True)
        except KeyboardInterrupt:
            _log.warning("afbdsc-nlink track: interrupted; the meshcat server is stopped")
            return 130
    if diverged:
        _log.warning("afbdsc-nlink track: diverged: %s", ", ".join(diverged))
        return 3
    return 0


def _scenario_of(
    args: argparse.Namespace, robot: Any, limit: Any, names: list[str], own: dict[str, Any]
) -> Any:
    """The run's ``Scenario``, every controller of ``names`` in it: built, and so checked, once.

    The plant is the uncertainty's fields (``--inertia-scale``, ``--payload`` ... as a study's
    row), ``--model-error`` and ``--disturbance``; the signals are :func:`signals_of`'s;
    ``own``: the controllers' gains, settings and options (:func:`gains_of`).
    """
    from ..scenario import scenario_of
    from ..sim.uncertainty import Uncertainty

    plant = {k: v for k, v in uncertainty_of(args).items() if k != "disturbance"}
    return scenario_of(
        robot, _reference_of(args, robot), args.duration, model_error=args.model_error,
        disturbance=args.disturbance, uncertainty=Uncertainty(**plant) if plant else None,
        dt=args.dt, plant_dt=args.plant_dt, t_settle=args.t_settle, log_every=args.log_every,
        torque_limit=limit, engine=args.engine, controllers=names, **own, **signals_of(args),
    )  # fmt: skip


def _track_all(
    args: argparse.Namespace, scenario: Any, out: Path, folder: RunFolder
) -> tuple[dict[str, Any], dict[str, Any], list[str]]:
    """Run every controller of ``scenario`` in turn; write each one's outputs into ``out``.

    Returns ``(results, metrics, diverged)``.
    """
    from ..progress import progress_bar
    from ..tracking import track
    from ..views.plots import plot_errors, plot_tracking

    _log.info("robot %s: n = %d joints %s", scenario.robot.name, scenario.robot.n,
              scenario.robot.joint_names)  # fmt: skip
    results: dict[str, Any] = {}
    metrics: dict[str, Any] = {}
    diverged: list[str] = []
    for spec in scenario.specs:
        name = spec.name
        bar = None if args.quiet else progress_bar(f"{name:>16}")
        try:  # the library's effort warning is the command's, shown as it is
            res = track(scenario.replace(controller=spec), progress=_counted(bar))
        except DivergenceError as exc:
            path = exc.result.save(out / f"result_{name}_partial.npz")
            _log.warning("afbdsc-nlink track: %s diverged at t = %.4f s; the %d samples computed "
                         "are saved in %s; the other controllers go on", name, exc.time,
                         exc.result.t.size, folder.final(path))  # fmt: skip
            diverged.append(name)
            metrics[name] = {"diverged_at": exc.time}
            continue
        results[name] = res
        metrics[name] = {"window_s": res.metrics.window_s, **res.metrics}  # keys name no window
        if args.path is not None:
            from ..results import task_metrics

            metrics[name].update(task_metrics(res, scenario.reference, scenario.robot))
        res.save(out / f"result_{name}.npz")
        plot_tracking(res, figure_file(out, f"tracking_{name}", args), title=name, dpi=args.dpi)
    if results:
        plot_errors(results, figure_file(out, "errors", args), title="tracking error", dpi=args.dpi)
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2), encoding="utf-8")
    return results, metrics, diverged


def _animation(results: dict[str, Any], robot: Any, out: Path, folder: RunFolder,
               inside: Path | None, alone: Path | None) -> Path | None:  # fmt: skip
    """Write ``--html`` of the first controller's run (into the folder, or alone); its path."""
    if not results or (inside is None and alone is None):
        return None
    from ..views.meshcat import animate

    shown = next(iter(results.values()))
    if inside is not None:
        animate(shown, robot, html=out / inside)
        return folder.out / inside
    assert alone is not None
    with atomic_file(alone) as tmp:
        animate(shown, robot, html=tmp)
    return alone


def _reference_of(args: argparse.Namespace, robot: Any) -> Any:
    """The run's ``q_d``: the IK of ``--path`` (checked against the arm), else the sine."""
    if args.path is None:
        from ..tracking import default_reference

        return default_reference(robot, args.amplitude, args.frequency)
    from ..sim.task_file import read_task_path
    from ..sim.task_reference import task_reference

    try:  # a planar arm reaches few orientations: fewer than 6 joints follow the position only
        return task_reference(robot, read_task_path(args.path, robot), orientation=robot.n >= 6)
    except InvalidInputError as exc:
        raise InvalidInputError(f"--path {args.path}: {exc}") from exc


def _counted(bar: Any) -> Any:
    """The bar's ``f(fraction)`` as the verbs' ``progress(done, total)`` (None: no bar)."""
    return None if bar is None else lambda done, total: bar(done / total)


def certify_runs(
    args: argparse.Namespace,
    names: list[str],
    results: dict[str, Any],
    robot: Any,
    out: Path,
    reference: Any,
) -> dict[str, str]:
    """Certify each run whose proof is Theorem 1; write its figure ``certificate_<name>``.

    ``reference``: the runs' ``q_d`` (the sine, or the task path's IK of ``--path``).
    """
    from ..theorem import certify
    from ..views.save import save_figure

    reports: dict[str, str] = {}
    for name in (n for n in names if controller_entry(n).proven):
        result = results.get(name)
        if result is None:
            reports[name] = f"Theorem 1: {name} is not certified: its run diverged."
            continue
        cert = certify(result, reference=reference)
        save_figure(cert.plot(), figure_file(out, f"certificate_{name}", args), dpi=args.dpi)
        reports[name] = cert.report()
    return reports
