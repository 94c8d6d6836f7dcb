"""``afbdsc-nlink track``: one robot, one reference, one or several controllers."""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import re
import sys
import warnings
from pathlib import Path
from typing import Any

from ..errors import DivergenceError, InvalidInputError, MimicJointWarning, TorqueLimitWarning
from .outputs import MANIFEST, RunFolder, atomic_file, check_file_target, check_log_fits

#: The controllers' names (``control.CONTROLLERS``; a test checks they agree), here so that
#: building the parser imports nothing heavy.
CONTROLLERS = ("afbdsc", "bafc", "computed_torque", "pd_gravity")

__all__ = ["add_parser", "run"]

#: The gain options: flag -> (fields set, the paper's default, help with the unit). The defaults
#: are those of ``control.AfbdscGains``/``AfbdscSettings`` (a test checks they agree), here
#: so that building the parser imports nothing heavy.
GAIN_FLAGS: dict[str, tuple[tuple[str, ...], float, str]] = {
    "--k1": (("k1",), 100.0, "virtual-control gain k1 of eq. 20 [1/s], > 0"),
    "--k2": (("k2",), 25.0, "surface gain k2 of eq. 25 [1/s], > 0"),
    "--tau-f": (("tau_f",), 0.04, "DSC filter time constant of eq. 21 [s], >= --dt"),
    "--gamma": (
        ("gamma1", "gamma2"),
        0.01,
        "adaptation gains gamma1 = gamma2 of eq. 26 (the law uses their inverse; no unit "
        "of their own), > 0",
    ),
    "--d0": (("d0",), 1.0, "disturbance bound d0 of eq. 6 [rad/s²], >= 0"),
    "--epsilon": (
        ("epsilon",),
        0.01,
        "boundary-layer width of --robust tanh or sat [rad/s], > 0; unused with sign (the "
        "paper's sgn(s), which has none)",
    ),
}


def add_parser(sub: Any) -> None:
    """Register ``track`` on the sub-parsers."""
    p = sub.add_parser(
        "track",
        help="track a sine reference on a robot and write metrics, figures and results",
        description=(
            "Track a sine per joint (about the middle of each joint's range) with one or several "
            "controllers on a possibly uncertain plant; write result_<controller>.npz, "
            "metrics.json, tracking_<controller>.png and errors.png to --out. The folder is "
            "written aside and then replaces --out as a whole: an interrupted or failed run "
            "leaves the previous outputs as they were."
        ),
    )
    p.add_argument(
        "--robot", default="two_link", help="two_link, an example-robot-data name or a URDF path"
    )
    p.add_argument(
        "--lock",
        default=None,
        metavar="JOINT,...",
        help="joints to lock at their neutral position, comma-separated (default: none, "
        "Panda's fingers by name; mimic joints are always locked)",
    )
    p.add_argument(
        "--chain",
        default=None,
        metavar="ROOT,TIP",
        help="cut an arm out of a bigger robot: keep the joints from link ROOT down to link "
        "TIP, lock the rest and weld ROOT to the world (floating-base robots need it; "
        "afbdsc-nlink robots lists ours)",
    )
    p.add_argument(
        "--package-dir",
        action="append",
        default=[],
        metavar="DIR",
        help="a folder where package:// URIs of the URDF are resolved (repeatable)",
    )
    p.add_argument(
        "--controller",
        default="afbdsc",
        help=f"one of {', '.join(CONTROLLERS)}, comma-separated for a comparison, or 'all'",
    )
    p.add_argument("--duration", type=float, default=10.0, help="horizon [s] (default 10)")
    p.add_argument("--dt", type=float, default=1e-3, help="control period [s] (default 1e-3)")
    p.add_argument(
        "--amplitude", type=float, default=0.3, help="sine amplitude [rad] (default 0.3)"
    )
    p.add_argument(
        "--frequency", type=float, default=1.0, help="sine frequency [rad/s] (default 1)"
    )
    p.add_argument(
        "--model-error",
        type=float,
        default=None,
        help="δ: plant has ΔM = δ M0, Δh = δ h0 (default: none)",
    )
    p.add_argument(
        "--inertia-scale",
        type=float,
        default=None,
        help="plant = URDF with every inertia scaled by this factor",
    )
    p.add_argument(
        "--payload",
        type=float,
        default=None,
        help="plant carries a point mass [kg] at the flange (the --chain tip, else the last "
        "joint's frame)",
    )
    p.add_argument(
        "--disturbance",
        type=float,
        default=None,
        help="amplitude of d = a sin(2t) on every joint [rad/s²] (default: none)",
    )
    p.add_argument(
        "--structure",
        choices=("auto", "coupled", "per_joint"),
        default="auto",
        help="fuzzy networks: coupled (the paper's, 5^(2n) rules), per_joint (25 rules per joint) "
        "or auto (coupled for n <= 2, per_joint beyond; default)",
    )
    p.add_argument(
        "--robust",
        choices=("sign", "tanh", "sat"),
        default="sign",
        help="robust term of eq. 25: sign (the paper's sgn(s); chatters at the sampling rate) or "
        "a boundary layer tanh(s/epsilon) / sat(s/epsilon) (default sign)",
    )
    gains = p.add_argument_group(
        "AFBDSC/BAFC gains",
        "the gains of the afbdsc and bafc runs (the other controllers ignore them); each "
        "defaults to the paper's value. The paper's Fig. 6(b) is --k1 200 with the others at "
        "their defaults (and 40 % model error, --model-error 0.4)",
    )
    for flag, (_, default, what) in GAIN_FLAGS.items():
        source = "the library's " if flag == "--epsilon" else "the paper's "
        gains.add_argument(
            flag,
            type=float,
            default=None,
            metavar="X",
            help=f"{what} (default: {source}{default:g})",
        )
    p.add_argument(
        "--engine",
        choices=("pinocchio", "mujoco"),
        default="pinocchio",
        help="the plant: our RK4 on Pinocchio (default) or MuJoCo compiled from the same URDF "
        '(needs pip install "afbdsc-nlink[mujoco]")',
    )
    p.add_argument(
        "--torque-limit",
        choices=("urdf",),
        default=None,
        help="saturate the torque at the URDF effort limits",
    )
    p.add_argument(
        "--log-every",
        type=int,
        default=1,
        help="keep every k-th sample in the saved results (the metrics use every sample)",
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
    p.add_argument("--view", action="store_true", help="animate the AFBDSC run live in meshcat")
    p.add_argument(
        "--html",
        default=None,
        metavar="FILE",
        help=(
            "write the animation as one offline HTML file; a bare file name (no folder, e.g. "
            "anim.html) goes into --out with the run's other outputs, a path with a folder "
            "(./anim.html, /tmp/anim.html) is written there"
        ),
    )
    p.set_defaults(func=run)


def _controllers(text: str) -> list[str]:
    names = (
        list(CONTROLLERS) if text == "all" else [c.strip() for c in text.split(",") if c.strip()]
    )
    unknown = [c for c in names if c not in CONTROLLERS]
    if unknown or not names:
        raise InvalidInputError(f"Unknown controller(s) {unknown}; choose from {list(CONTROLLERS)}")
    return names


def _gains(args: argparse.Namespace) -> tuple[Any, float | None]:
    """``(AfbdscGains or None, epsilon or None)`` from the gain options given.

    Each value is checked by ``AfbdscGains``/``AfbdscSettings``; a refused one is reported
    with the option's name.
    """
    from ..control import AfbdscGains, AfbdscSettings

    changes: dict[str, float] = {}
    epsilon: float | None = None
    for flag, (names, _, _) in GAIN_FLAGS.items():
        value = getattr(args, flag[2:].replace("-", "_"))
        if value is None:
            continue
        try:
            if names == ("epsilon",):
                AfbdscSettings(epsilon=value)
                epsilon = value
            else:
                AfbdscGains(**dict.fromkeys(names, value))
                changes.update(dict.fromkeys(names, value))
        except InvalidInputError as exc:
            raise InvalidInputError(f"{flag} {value:g} is refused: {exc}") from exc
        if flag == "--tau-f" and value < args.dt:
            raise InvalidInputError(
                f"--tau-f {value:g} s is shorter than the control period --dt {args.dt:g} s; "
                "the forward-Euler DSC filter needs tau_f >= dt"
            )
    given = [flag for flag in GAIN_FLAGS if getattr(args, flag[2:].replace("-", "_")) is not None]
    if given and not set(_controllers(args.controller)) & {"afbdsc", "bafc"}:
        print(
            f"afbdsc-nlink track: note: {', '.join(given)} only apply to the afbdsc and bafc "
            "controllers, which this run does not include",
            file=sys.stderr,
        )
    if epsilon is not None and args.robust == "sign":
        print(
            "afbdsc-nlink track: note: --epsilon is unused with --robust sign (the paper's "
            "sgn(s)); it sets the boundary layer of --robust tanh or sat",
            file=sys.stderr,
        )
    return (AfbdscGains(**changes) if changes else None), epsilon


def _check_numbers(args: argparse.Namespace) -> None:
    """Refuse the numbers no run can use, naming the option (before anything is loaded)."""
    for flag, value in (("--duration", args.duration), ("--dt", args.dt)):
        if not (math.isfinite(value) and value > 0):
            raise InvalidInputError(f"{flag} must be a finite number > 0 s, got {value:g}")
    if args.log_every < 1:
        raise InvalidInputError(f"--log-every must be an integer >= 1, got {args.log_every}")
    if args.inertia_scale is not None and not (
        math.isfinite(args.inertia_scale) and args.inertia_scale > 0
    ):
        raise InvalidInputError(
            "--inertia-scale must be a finite number > 0 (the factor on every link inertia), "
            f"got {args.inertia_scale:g}"
        )
    if args.payload is not None and not (math.isfinite(args.payload) and args.payload > 0):
        raise InvalidInputError(f"--payload must be a finite mass > 0 kg, got {args.payload:g}")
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
        if inside.as_posix() in (MANIFEST, "metrics.json", "errors.png") or re.fullmatch(
            r"(result_.*\.npz|tracking_.*\.png)", inside.as_posix()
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
    names = _controllers(args.controller)
    _check_numbers(args)
    gains, epsilon = _gains(args)  # refused values fail here, before anything is written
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
        done = _track_all(args, names, out, folder, html_inside, html_alone, gains, epsilon)
    results, metrics, diverged, html_written, robot = done
    _print_table({k: v for k, v in metrics.items() if k in results})
    if args.torque_limit is None:
        _warn_effort(robot, results)
    print(
        f"wrote {folder.out}/ (metrics.json, errors.png, tracking_*.png, result_*.npz)",
        file=sys.stderr,
    )
    if html_written is not None:
        print(f"wrote the animation to {html_written}", file=sys.stderr)
    if results and args.view:
        from ..views.meshcat import animate

        shown = results.get("afbdsc", next(iter(results.values())))
        try:
            animate(shown, robot, live=True)
        except KeyboardInterrupt:
            print("afbdsc-nlink track: interrupted; the meshcat server is stopped", file=sys.stderr)
            return 130
    if diverged:
        print(f"afbdsc-nlink track: diverged: {', '.join(diverged)}", file=sys.stderr)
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
    epsilon: float | None = None,
) -> tuple[dict[str, Any], dict[str, Any], list[str], Path | None, Any]:
    """Run every controller and write the outputs into ``out`` (the run's new folder).

    ``gains`` (an ``AfbdscGains``) and ``epsilon`` (the boundary layer of
    ``AfbdscSettings``) go to the afbdsc and bafc runs; ``None``: the defaults.

    Returns ``(results, metrics, diverged, html_written, robot)``.
    """
    from ..control import AfbdscSettings
    from ..model import Payload, load_robot
    from ..progress import progress_bar
    from ..results import TrackingResult
    from ..tracking import default_reference, track
    from ..views.plots import plot_errors, plot_tracking

    with warnings.catch_warnings():
        # The mimic joints locked are in the robot's notes, printed once below.
        warnings.simplefilter("ignore", MimicJointWarning)
        robot = load_robot(args.robot, **_load_options(args))
    for note in robot.notes:
        print(f"afbdsc-nlink track: note: robot {robot.name}: {note}", file=sys.stderr)
    ref = default_reference(robot, args.amplitude, args.frequency)
    model_error: Any = args.model_error
    if args.inertia_scale is not None or args.payload is not None:
        if model_error is not None:
            raise InvalidInputError("--model-error and --inertia-scale/--payload are exclusive")
        payload = Payload(args.payload) if args.payload is not None else None
        model_error = robot.perturbed(
            1.0 if args.inertia_scale is None else args.inertia_scale, payload
        )
    settings = AfbdscSettings(structure=args.structure, robust=args.robust)
    if epsilon is not None:
        settings = dataclasses.replace(settings, epsilon=epsilon)
    _check_memory(args, robot.n, len(names))
    print(f"robot {robot.name}: n = {robot.n} joints {robot.joint_names}", file=sys.stderr)
    results: dict[str, TrackingResult] = {}
    metrics: dict[str, Any] = {}
    diverged: list[str] = []
    for name in names:
        kwargs: dict[str, Any] = {}
        if name in ("afbdsc", "bafc"):
            kwargs["settings"] = settings
            if gains is not None:
                kwargs["gains"] = gains
        try:
            with warnings.catch_warnings():
                # The command reports the effort limits in one line of its own after the runs.
                warnings.simplefilter("ignore", TorqueLimitWarning)
                res = track(
                    robot, ref, args.duration, controller=name, model_error=model_error,
                    disturbance=args.disturbance, dt=args.dt, torque_limit=args.torque_limit,
                    log_every=args.log_every, progress=progress_bar(f"{name:>16}"),
                    engine=args.engine, **kwargs,
                )  # fmt: skip
        except DivergenceError as exc:
            path = exc.result.save(out / f"result_{name}_partial.npz")
            print(
                f"afbdsc-nlink track: {name} diverged at t = {exc.time:.4f} s; the "
                f"{exc.result.t.size} samples computed are saved in {folder.final(path)}; "
                "the other controllers go on",
                file=sys.stderr,
            )
            diverged.append(name)
            metrics[name] = {"diverged_at": exc.time}
            continue
        results[name] = res
        metrics[name] = res.metrics
        res.save(out / f"result_{name}.npz")
        plot_tracking(res, out / f"tracking_{name}.png", title=f"{robot.name}: {name}")
    if results:
        plot_errors(results, out / "errors.png", title=f"{robot.name}: tracking error")
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2), encoding="utf-8")
    html_written: Path | None = None
    if results and (html_inside is not None or html_alone is not None):
        from ..views.meshcat import animate

        shown = results.get("afbdsc", next(iter(results.values())))
        if html_inside is not None:
            animate(shown, robot, html=out / html_inside)
            html_written = folder.out / html_inside
        else:
            assert html_alone is not None
            with atomic_file(html_alone) as tmp:
                animate(shown, robot, html=tmp)
            html_written = html_alone
    return results, metrics, diverged, html_written, robot


def _load_options(args: argparse.Namespace) -> dict[str, Any]:
    """``load_robot`` options of ``--lock``, ``--chain`` and ``--package-dir``."""
    options: dict[str, Any] = {"package_dirs": list(args.package_dir)}
    if args.lock is not None:
        options["locked_joints"] = [j.strip() for j in args.lock.split(",") if j.strip()]
    if args.chain is not None:
        links = [link.strip() for link in args.chain.split(",")]
        if len(links) != 2 or not all(links):
            raise InvalidInputError(
                f"--chain {args.chain!r} must be two link names ROOT,TIP, e.g. "
                "--chain torso_2_link,arm_left_7_link"
            )
        options["chain"] = (links[0], links[1])
    return options


def _warn_effort(robot: Any, results: dict[str, Any]) -> None:
    """One stderr line if a run commanded more torque than the URDF's effort limits.

    Without ``--torque-limit`` the limits are not applied, so such a run asks for a torque
    the real robot cannot give; for each controller the line names the joint most beyond
    its limit, the peak and the limit. Peaks come from the metrics (every control sample)
    and the saved ``result.tau``.
    """
    import numpy as np

    limit = np.asarray(robot.effort_limit, dtype=float)
    known = np.isfinite(limit) & (limit > 0)
    if not known.any():
        return
    over: list[str] = []
    for name, res in results.items():
        peak = np.max(np.abs(np.asarray(res.tau, dtype=float)), axis=0, initial=0.0)
        peak = np.maximum(peak, np.asarray(res.metrics.get("max_abs_tau", peak), dtype=float))
        ratio = np.where(known, peak / np.where(known, limit, 1.0), 0.0)
        j = int(np.argmax(ratio))
        if ratio[j] > 1.0:
            unit = _effort_unit(robot, j)
            more = int(np.sum(ratio > 1.0)) - 1
            also = f", {more} other joint(s) over their limits too" if more else ""
            over.append(
                f"{name} asks {peak[j]:.4g} {unit} of joint {robot.joint_names[j]} (limit "
                f"{limit[j]:.4g} {unit}){also}"
            )
    if over:
        print(
            "afbdsc-nlink track: warning: the commanded torque exceeds the URDF effort limits, "
            f"which this run does not apply: {'; '.join(over)}; --torque-limit urdf saturates "
            "the torque at them",
            file=sys.stderr,
        )


def _effort_unit(robot: Any, j: int) -> str:
    """``N`` for a prismatic joint ``j``, else ``N·m``."""
    try:
        kind = str(robot.model.joints[j + 1].shortname())
    except (AttributeError, IndexError, TypeError):
        return "N·m"
    return "N" if "Prismatic" in kind or re.fullmatch(r"JointModelP[XYZ]", kind) else "N·m"


#: What the columns of the metrics table are (printed under it).
_TABLE_MEANING = (
    "  e = q - q_d is the tracking error; 'after 1 s' leaves the start-up transient out.",
    "  RMSE after 1 s: root mean square of e over t >= 1 s, of the worst joint [rad or m].",
    "  max|e| after 1 s: the largest |e| over t >= 1 s, of the worst joint [rad or m].",
    "  max|τ|: the largest commanded |torque| over the whole run, of the worst joint.",
    "  TV(τ) after 1 s: total variation sum |τ(k+1) - τ(k)| over t >= 1 s, summed over the "
    "joints [N·m]: how much the torque chatters.",
    "  Per-joint values are in metrics.json.",
)


def _print_table(metrics: dict[str, Any]) -> None:
    header = (
        f"{'controller':>16} {'RMSE after 1 s [rad]':>22} {'max|e| after 1 s':>18} "
        f"{'max|τ| [N·m]':>14} {'TV(τ) after 1 s':>16}"
    )
    print(header)
    if not metrics:
        return
    for name, m in metrics.items():
        rmse = max(m["rmse_after_1s"])
        emax = max(m["max_abs_error_after_1s"])
        tmax = max(m["max_abs_tau"])
        tv = sum(m["tau_total_variation_after_1s"])
        print(f"{name:>16} {rmse:22.3e} {emax:18.3e} {tmax:14.2f} {tv:16.3g}")
    print("\n".join(_TABLE_MEANING))
