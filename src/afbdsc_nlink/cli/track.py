"""``afbdsc-nlink track``: one robot, one reference, one or several controllers."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from ..errors import DivergenceError, InvalidInputError

#: The controllers' names (``control.CONTROLLERS``; a test checks they agree), here so that
#: building the parser imports nothing heavy.
CONTROLLERS = ("afbdsc", "bafc", "computed_torque", "pd_gravity")

__all__ = ["add_parser", "run"]


def add_parser(sub: Any) -> None:
    """Register ``track`` on the sub-parsers."""
    p = sub.add_parser(
        "track",
        help="track a sine reference on a robot and write metrics, figures and results",
        description=(
            "Track a sine per joint (about the middle of each joint's range) with one or several "
            "controllers on a possibly uncertain plant; write result_<controller>.npz, "
            "metrics.json, tracking_<controller>.png and errors.png to --out."
        ),
    )
    p.add_argument(
        "--robot", default="two_link", help="two_link, an example-robot-data name or a URDF path"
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
        help="plant carries a point mass [kg] at the last joint",
    )
    p.add_argument(
        "--disturbance",
        type=float,
        default=None,
        help="amplitude of d = a sin(2t) on every joint [rad/s²] (default: none)",
    )
    p.add_argument("--structure", choices=("auto", "coupled", "per_joint"), default="auto")
    p.add_argument("--robust", choices=("sign", "tanh", "sat"), default="sign")
    p.add_argument(
        "--torque-limit",
        choices=("urdf",),
        default=None,
        help="saturate the torque at the URDF effort limits",
    )
    p.add_argument("--log-every", type=int, default=1, help="keep every k-th sample")
    p.add_argument("--out", type=Path, default=Path("afbdsc-out/track"), help="output folder")
    p.add_argument("--view", action="store_true", help="animate the AFBDSC run live in meshcat")
    p.add_argument(
        "--html", type=Path, default=None, help="write the animation as one offline HTML file"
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


def run(args: argparse.Namespace) -> int:
    """Run ``track``; returns the exit status (3 if a controller diverged)."""
    from ..control import AfbdscSettings
    from ..model import Payload, load_robot
    from ..progress import progress_bar
    from ..results import TrackingResult
    from ..tracking import default_reference, track
    from ..views.plots import plot_errors, plot_tracking

    names = _controllers(args.controller)
    robot = load_robot(args.robot)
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
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    print(f"robot {robot.name}: n = {robot.n} joints {robot.joint_names}", file=sys.stderr)
    results: dict[str, TrackingResult] = {}
    metrics: dict[str, Any] = {}
    diverged: list[str] = []
    for name in names:
        kwargs: dict[str, Any] = {}
        if name in ("afbdsc", "bafc"):
            kwargs["settings"] = settings
        try:
            res = track(
                robot, ref, args.duration, controller=name, model_error=model_error,
                disturbance=args.disturbance, dt=args.dt, torque_limit=args.torque_limit,
                log_every=args.log_every, progress=progress_bar(f"{name:>16}"), **kwargs,
            )  # fmt: skip
        except DivergenceError as exc:
            path = exc.result.save(out / f"result_{name}_partial.npz")
            print(
                f"afbdsc-nlink track: {name} diverged at t = {exc.time:.4f} s; the "
                f"{exc.result.t.size} samples computed are saved in {path}; the other "
                "controllers go on",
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
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2))
    _print_table({k: v for k, v in metrics.items() if k in results})
    print(f"wrote {out}/ (metrics.json, errors.png, tracking_*.png, result_*.npz)", file=sys.stderr)
    if results and (args.view or args.html is not None):
        from ..views.meshcat import animate

        shown = results.get("afbdsc", next(iter(results.values())))
        if args.html is not None:
            path = animate(shown, robot, html=args.html)
            print(f"wrote the animation to {path}", file=sys.stderr)
        if args.view:
            try:
                animate(shown, robot, live=True)
            except KeyboardInterrupt:
                print(
                    "afbdsc-nlink track: interrupted; the meshcat server is stopped",
                    file=sys.stderr,
                )
                return 130
    if diverged:
        print(f"afbdsc-nlink track: diverged: {', '.join(diverged)}", file=sys.stderr)
        return 3
    return 0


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
    print("(worst joint for errors and max|τ|, sum over joints for TV)")
