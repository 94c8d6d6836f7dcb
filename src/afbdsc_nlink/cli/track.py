"""``afbdsc-nlink track``: one robot, one reference, one or several controllers."""

from __future__ import annotations

import argparse
import json
import logging
import math
import os
import re
from pathlib import Path
from typing import Any

from ..errors import DivergenceError, InvalidInputError
from ..registry import controller_entry, controller_names
from .certificate import certify_runs
from .figure_options import add_figure_options, dpi_of, figure_file
from .files import atomic_file, check_file_target
from .json_output import emit_json
from .logs import CLI_LOGGER
from .memory import check_log_fits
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
from .track_report import document, print_table

__all__ = ["add_parser", "run"]

_log = logging.getLogger(CLI_LOGGER)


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
    reference.add_argument(
        "--amplitude", type=float, default=None, help="sine amplitude [rad] (default 0.3)"
    )
    reference.add_argument(
        "--frequency", type=float, default=None, help="sine frequency [rad/s] (default 1)"
    )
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
    p.add_argument(
        "--model-error",
        type=float,
        default=None,
        help="δ: plant has ΔM = δ M0, Δh = δ h0 (default: none)",
    )
    p.add_argument(
        "--out",
        type=Path,
        default=Path("afbdsc-out/track"),
        help=(
            "output folder (default afbdsc-out/track); a run replaces it as a whole and lists "
            f"what it wrote in {MANIFEST}; a non-empty folder with other "
            "files is refused unless --overwrite"
        ),
    )
    p.add_argument(
        "--overwrite",
        action="store_true",
        help="replace --out even if it holds files this tool did not write (they are deleted)",
    )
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
        help=(
            "write the animation as one offline HTML file; a bare file name (no folder, e.g. "
            "anim.html) goes into --out with the run's other outputs, a path with a folder "
            "(./anim.html, /tmp/anim.html) is written there (default: none)"
        ),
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
    add_figure_options(p)
    p.set_defaults(func=run)


def _check_numbers(args: argparse.Namespace) -> None:
    """Refuse the numbers no run can use, naming the option (before anything is loaded)."""
    check_timing(args)
    dpi_of(args)
    if getattr(args, "certify", False) and args.log_every != 1:
        raise InvalidInputError(
            f"--certify replays the controller's filter from every control sample; it needs "
            f"--log-every 1, got --log-every {args.log_every}"
        )
    if args.duration / args.dt > _MAX_STEPS:
        raise InvalidInputError(
            f"--duration {args.duration:g} s at --dt {args.dt:g} s is "
            f"{args.duration / args.dt:.3g} control periods, more than {_MAX_STEPS:.3g}"
        )


#: The most control periods one run may count (far beyond any feasible run).
_MAX_STEPS = 2.0**53


def _check_memory(args: argparse.Namespace, n: int, runs: int) -> None:
    """Refuse a horizon whose logs (all the controllers' results at once) would not fit."""
    steps = round(args.duration / args.dt)
    samples = steps // args.log_every + 2
    per_sample = 8 * (5 * n + 3) + (n if args.torque_limit is not None else 0)
    need = float(runs) * samples * per_sample

    def hint(factor: float) -> str:
        every = math.ceil(args.log_every * factor)
        return (
            f"keep fewer samples with --log-every {every} or more (the metrics still cover "
            "every control sample), or a shorter --duration"
        )

    check_log_fits(
        need,
        f"{runs} controller(s) x {samples:,} samples x {per_sample} bytes for n = {n} joints",
        hint,
    )


def _html_target(args: argparse.Namespace, folder: RunFolder) -> tuple[Path | None, Path | None]:
    """Where ``--html`` goes: ``(path in the run's folder, None)`` or ``(None, path)``.

    A bare file name (no folder part) or a path inside ``--out`` is part of the run's
    folder; any other path is written on its own (atomically), checked here.
    """
    if args.html is None:
        return None, None
    text = str(args.html)
    if not text or text.endswith(("/", os.sep)):
        raise InvalidInputError(f"--html {text!r} must name a file, e.g. animation.html")
    if os.path.dirname(text) == "":
        inside: Path | None = Path(text)
    else:
        real = Path(os.path.realpath(text))
        try:
            inside = real.relative_to(folder.target)
        except ValueError:
            inside = None
    if inside is not None:
        if inside.as_posix() in (MANIFEST, "metrics.json") or re.fullmatch(
            r"(result_.*\.npz|(errors|tracking_.*|certificate_.*)\.(png|pdf|svg))",
            inside.as_posix(),
        ):
            raise InvalidInputError(
                f"--html {text} would overwrite an output of the run ({inside}); choose "
                "another name, e.g. animation.html"
            )
        if Path(os.path.realpath(folder.target / inside)).is_dir():
            raise InvalidInputError(f"--html {text} is a folder, expected a file name")
        return inside, None
    return None, check_file_target(Path(text), "--html")


def run(args: argparse.Namespace) -> int:
    """Run ``track``; returns the exit status (3 if a controller diverged)."""
    names = controllers_of(args.controllers)
    _check_numbers(args)
    _check_reference(args)
    if args.certify and not any(controller_entry(n).proven for n in names):
        proven = [n for n in controller_names() if controller_entry(n).proven]
        raise InvalidInputError(
            f"--certify checks Theorem 1, the proof of {', '.join(proven)}: add "
            f"{proven[0]} to --controllers (got {', '.join(names)})"
        )
    tuned_under_limit(args, "track")
    limit = torque_limit_of(args.torque_limit)
    # refused values fail here, before anything is written
    gains, settings = gains_of(args, names, "track")
    if args.certify:  # the filter bypass is refused before any run, as the rest is
        from ..theorem.replay import check_scheme

        check_scheme(getattr(settings, "anti_windup", None), "--anti-windup bypass")
    folder = RunFolder(
        args.out,
        "track",
        {k: v for k, v in vars(args).items() if k not in ("func", "command")},
        overwrite=args.overwrite,
    )
    html_inside, html_alone = _html_target(args, folder)
    if args.view or args.html is not None:
        from ..views.meshcat._imports import import_meshcat

        import_meshcat()  # the viewer is missing: say so now, not after the runs
    with folder as out:  # created now: a folder that cannot be written fails before the runs
        done = _track_all(args, names, out, folder, html_inside, html_alone, gains, settings, limit)
        reports = certify_runs(args, names, done[0], done[4], out, done[5]) if args.certify else {}
    results, metrics, diverged, html_written, robot, _ = done
    print_table({k: v for k, v in metrics.items() if k in results}, args.t_settle)
    for name, report in reports.items():
        print(f"\n{report}")
        if name in results:
            _log.info("wrote %s", folder.final(figure_file(out, f"certificate_{name}", args)))
    fmt = args.figure_format
    _log.info(
        "wrote %s/ (metrics.json, errors.%s, tracking_*.%s, result_*.npz)", folder.out, fmt, fmt
    )
    if html_written is not None:
        _log.info("wrote the animation to %s", html_written)
    if args.json:
        emit_json(document(args, robot, results, metrics, diverged, reports, folder, html_alone))
    if results and args.view:
        from ..views.meshcat import animate

        shown = next(iter(results.values()))  # the first controller named
        try:
            animate(shown, robot, live=True)
        except KeyboardInterrupt:
            _log.warning("afbdsc-nlink track: interrupted; the meshcat server is stopped")
            return 130
    if diverged:
        _log.warning("afbdsc-nlink track: diverged: %s", ", ".join(diverged))
        return 3
    return 0


def _track_all(
    args: argparse.Namespace,
    names: list[str],
    out: Path,
    folder: RunFolder,
    html_inside: Path | None,
    html_alone: Path | None,
    gains: Any = None,
    settings: Any = None,
    torque_limit: Any = None,
) -> tuple[dict[str, Any], dict[str, Any], list[str], Path | None, Any, Any]:
    """Run every controller and write the outputs into ``out`` (the run's new folder).

    ``gains`` (an ``AfbdscGains``) and ``settings`` (an ``AfbdscSettings``) go to the runs
    of the controllers that take them (``controller_entry(name).takes_gains``); ``None``:
    the defaults. ``torque_limit``: None, ``"urdf"`` or the values of ``--torque-limit``.

    Returns ``(results, metrics, diverged, html_written, robot, reference)``.
    """
    from ..model import Payload
    from ..progress import progress_bar
    from ..results import TrackingResult
    from ..sim.uncertainty import Uncertainty
    from ..tracking import track
    from ..views.plots import plot_errors, plot_tracking

    robot = load_robot_of(args, "track")
    if args.view or args.html is not None:
        robot.load_visual_model()  # a mesh missing: say so now, not after the runs
    ref = _reference_of(args, robot)
    model_error: Any = args.model_error
    if args.inertia_scale is not None or args.payload is not None:
        if model_error is not None:
            raise InvalidInputError("--model-error and --inertia-scale/--payload are exclusive")
        try:  # 0 kg: no payload, as in a study's uncertainty
            payload = Payload(args.payload) if args.payload else None
        except InvalidInputError as exc:
            exc.field = "payload"  # the flag's name in the message
            raise
        model_error = robot.perturbed(
            1.0 if args.inertia_scale is None else args.inertia_scale, payload
        )
    plant = uncertainty_of(args)  # the run's plant fields beyond the model and disturbance
    plant = {k: v for k, v in plant.items() if k not in ("inertia_scale", "payload", "disturbance")}
    uncertainty = Uncertainty(**plant) if plant else None  # its errors name their field
    _check_memory(args, robot.n, len(names))
    options = controller_options_of(args, names, "track")
    build_once(robot, names, gains, settings, options, args.dt, torque_limit)
    _log.info("robot %s: n = %d joints %s", robot.name, robot.n, robot.joint_names)
    results: dict[str, TrackingResult] = {}
    metrics: dict[str, Any] = {}
    diverged: list[str] = []
    for name in names:
        kwargs: dict[str, Any] = {}
        if name in options:
            kwargs["controller_options"] = {name: options[name]}
        if controller_entry(name).takes_gains:
            if settings is not None:
                kwargs["settings"] = settings
            if gains is not None:
                kwargs["gains"] = gains
        try:
            res = track(  # the library's effort warning is the command's, shown as it is
                robot, ref, args.duration, controller=name, model_error=model_error,
                disturbance=args.disturbance, dt=args.dt, plant_dt=args.plant_dt,
                uncertainty=uncertainty,
                torque_limit=torque_limit, log_every=args.log_every,
                progress=None if args.quiet else _bar(progress_bar(f"{name:>16}")),
                engine=args.engine,
                t_settle=args.t_settle, **kwargs,
            )  # fmt: skip
        except DivergenceError as exc:
            path = exc.result.save(out / f"result_{name}_partial.npz")
            _log.warning(
                "afbdsc-nlink track: %s diverged at t = %.4f s; the %d samples computed are "
                "saved in %s; the other controllers go on",
                name,
                exc.time,
                exc.result.t.size,
                folder.final(path),
            )
            diverged.append(name)
            metrics[name] = {"diverged_at": exc.time}
            continue
        results[name] = res
        metrics[name] = {"window_s": res.metrics.window_s, **res.metrics}  # keys name no window
        if args.path is not None:
            from ..results import task_metrics

            metrics[name].update(task_metrics(res, ref, robot))
        res.save(out / f"result_{name}.npz")
        plot_tracking(res, figure_file(out, f"tracking_{name}", args), title=name, dpi=args.dpi)
    if results:
        plot_errors(results, figure_file(out, "errors", args), title="tracking error", dpi=args.dpi)
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2), encoding="utf-8")
    html_written: Path | None = None
    if results and (html_inside is not None or html_alone is not None):
        from ..views.meshcat import animate

        shown = next(iter(results.values()))  # the first controller named
        if html_inside is not None:
            animate(shown, robot, html=out / html_inside)
            html_written = folder.out / html_inside
        else:
            assert html_alone is not None
            with atomic_file(html_alone) as tmp:
                animate(shown, robot, html=tmp)
            html_written = html_alone
    return results, metrics, diverged, html_written, robot, ref


#: The sine's amplitude [rad] and frequency [rad/s] without ``--amplitude``/``--frequency``.
_SINE = (0.3, 1.0)


def _check_reference(args: argparse.Namespace) -> None:
    """Refuse ``--path`` beside the sine's options (before anything is loaded).

    Without ``--path``, the sine's defaults are filled in (the run's conditions show them).
    """
    if args.path is None:
        args.amplitude = _SINE[0] if args.amplitude is None else args.amplitude
        args.frequency = _SINE[1] if args.frequency is None else args.frequency
        return
    given = [f for f in ("--amplitude", "--frequency") if getattr(args, f[2:]) is not None]
    if given:
        raise InvalidInputError(
            f"--path {args.path} is the reference; {' and '.join(given)} shape the sine it "
            "replaces: give one or the other"
        )


def _reference_of(args: argparse.Namespace, robot: Any) -> Any:
    """The run's ``q_d``: the IK of ``--path`` (checked against the arm), else the sine."""
    if args.path is None:
        from ..tracking import default_reference

        return default_reference(robot, args.amplitude, args.frequency)
    from ..sim.task_file import read_task_path
    from ..sim.task_reference import task_reference

    try:
        path = read_task_path(args.path, robot)
        # a planar arm reaches few orientations: fewer than 6 joints follow the position only
        return task_reference(robot, path, orientation=robot.n >= 6)
    except InvalidInputError as exc:
        raise InvalidInputError(f"--path {args.path}: {exc}") from exc


def _bar(bar: Any) -> Any:
    """The bar's ``f(fraction)`` as the verbs' ``progress(done, total)``."""
    return lambda done, total: bar(done / total)
