"""Task space: UR5 draws a circle on a table, Panda a square, under model error and a payload.

Each path is for the arm's tool frame and starts where the tool is at the arm's home pose:
UR5 runs a 10 cm-radius circle in a horizontal plane at 0.1 m/s and a rest-to-rest 30 cm
straight line, Panda the same circle and line and a 20 cm square at 0.1 m/s (at rest at each
corner). Every run is on a plant whose links are 20 % heavier than the controller's model
and which carries a 1 kg payload at the flange (``Uncertainty(inertia_scale=1.2,
payload=1.0)``), with the default AFBDSC; each lasts its path's duration plus 1 s at rest.

Prints, per run, the frame's position error (RMSE and max after 1 s) [mm], its orientation
error [deg], and the largest joint position and speed as shares of the URDF's limits; writes
``task_space.csv`` (that table) and, for the UR5 circle and the Panda square, the figure
``task_space_<robot>_<path>.png`` and the browser page ``task_space_<robot>_<path>.html`` in
``--out`` (the figures into ``docs/figures/`` with ``--refresh-docs``). Five runs of 4 to
11 s: 28 s in all on the shared 2-core machine of ``docs/task_space.md`` (load average 5-6
from other work).

Run: ``python examples/task_space.py [--out DIR] [--refresh-docs] [--no-pages]``
(default ``--out afbdsc-out/examples/task_space``).
"""

from __future__ import annotations

import argparse
import csv
import math
import time

import numpy as np
from _outputs import example_parser, figures_dir

import afbdsc_nlink as A
from afbdsc_nlink.views.task_path import plot_task_path

UNCERTAINTY = A.Uncertainty(inertia_scale=1.2, payload=1.0)
#: The figures and pages drawn (the others are in the table only).
DRAWN = {("ur5", "circle"), ("panda", "square")}
#: The control period of every run [s] (the library's default): durations are multiples.
DT = 0.001


def paths(robot: A.Robot) -> dict[str, A.TaskPath]:
    """The paths of one arm, each starting at its tool's position at the home pose."""
    p0 = A.frame_position(robot)
    out = {
        "circle": A.TaskPath.circle(p0 - [0.1, 0.0, 0.0], 0.1, 0.1),  # horizontal, from p0
        "line": A.TaskPath.line(p0, p0 + [0.0, 0.3, 0.0], 0.1),
    }
    if robot.name == "panda":
        corners = p0 + np.array([[0, 0, 0], [0, 0.2, 0], [-0.2, 0.2, 0], [-0.2, 0, 0], [0, 0, 0]])
        out["square"] = A.TaskPath.waypoints(corners, speed=0.1)
    return out


def limit_shares(robot: A.Robot, result: A.TrackingResult) -> tuple[float, float]:
    """The largest joint position (of its distance to the limits) and speed shares used."""
    lower, upper = np.asarray(robot.lower), np.asarray(robot.upper)
    centre, half = 0.5 * (lower + upper), 0.5 * (upper - lower)
    position = float(np.max(np.abs(result.q - centre) / half))
    speed = float(np.max(np.abs(result.dq) / np.asarray(robot.velocity_limit)))
    return position, speed


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    parser = example_parser("task_space", __doc__.splitlines()[0], refresh_docs=True)
    parser.add_argument(
        "--no-pages", action="store_true",
        help="do not write the browser pages (default: write them; meshcat is needed)",
    )  # fmt: skip
    return parser.parse_args(argv)


def main(argv: list[str] | None = None) -> None:
    args = parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    figures = figures_dir(args)
    rows = []
    for name in ("ur5", "panda"):
        robot = A.load_robot(name)
        for kind, path in paths(robot).items():
            start = time.perf_counter()
            ref = A.task_reference(robot, path)
            built = time.perf_counter() - start
            duration = math.ceil((path.duration + 1.0) / DT) * DT
            result = A.track(robot, ref, round(duration, 3), uncertainty=UNCERTAINTY)
            ran = time.perf_counter() - start - built
            metrics = A.task_metrics(result, ref, robot)
            position, speed = limit_shares(robot, result)
            row = {"robot": name, "path": kind, "duration_s": round(duration, 3), **metrics,
                   "position_share": position, "speed_share": speed, "reference_s": built,
                   "run_s": ran}  # fmt: skip
            rows.append(row)
            print(
                f"{name:6s} {kind:7s} {path.length:.3f} m in {duration:6.3f} s: position "
                f"error after 1 s RMSE {metrics['position_rmse_mm']:.3f} mm, max "
                f"{metrics['position_max_mm']:.3f} mm; orientation max "
                f"{metrics['orientation_max_deg']:.3f}°; joints at most {100 * position:.0f} % "
                f"of their range, {100 * speed:.0f} % of their speed limit (reference "
                f"{built:.2f} s, run {ran:.1f} s)"
            )
            if (name, kind) in DRAWN:
                stem = f"task_space_{name}_{kind}"
                title = {
                    "task_space_ur5_circle.png": "UR5 draws a 10 cm circle at 0.1 m/s",
                    "task_space_panda_square.png": "Panda follows a 20 cm square at 0.1 m/s",
                }[f"{stem}.png"]
                print("  wrote", plot_task_path(result, ref, figures / f"{stem}.png", robot, title))
                if not args.no_pages:
                    page = result.animate(robot, html=args.out / f"{stem}.html", task=ref)
                    print("  wrote", page)
    table = args.out / "task_space.csv"
    with table.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    print("wrote", table)


if __name__ == "__main__":
    main()
