"""All six controllers on the README's Panda plants (clipped and not) and on the xArm7 study.

The question a control researcher asks of an adaptive fuzzy controller: is it better than the
classic adaptive controller for manipulators (Slotine–Li, ``slotine_li``) and than the robust
law whose chattering its robust term shares (sliding mode with a boundary layer,
``sliding_mode``)? Every controller runs with its defaults (the AFBDSC and BAFC with the
paper's gains) on the same sampled plants, and Slotine–Li once more with a σ-modification
(``slotine_li_sigma10``: ``leakage=10`` 1/s), the textbook fix for the drift a disturbance
outside its model class causes:

* **Panda**, the plants of ``examples/robustness_panda.py``: every link's inertia × 1–2, a
  0–3 kg payload at the flange, the paper's disturbance with an amplitude 0–1 rad/s²; once
  with unlimited torque, once clipped at the URDF's effort limits;
* **xArm7**, the plants of ``docs/design.md``'s xArm7 study: inertia × 1–1.5, 0–1.5 kg,
  disturbance 0–1 rad/s², clipped at the URDF's limits (20–50 N·m).

Prints, per study and controller, the median and 95th percentile of max |e| (over ``t >= 1``
s, worst joint), the fraction of plants within ``--tolerance``, the median torque total
variation (worst joint), the median of the worst joint's largest commanded torque rate
``max |dτ/dt|`` and of the fraction of samples above the arm's published rate limit (Panda's
1000 N·m/s; "n/a" on xArm7, which publishes none), and the same quantiles over the feasible
plants; writes the tables
(``*.parquet``), ``compare_baselines.md`` (the tables as Markdown) and one distribution figure
per study to ``--out`` (``--refresh-docs``: the figures to ``docs/figures/``). The studies
resume from ``--out``'s ``*.store`` folders when interrupted.

Run: ``python examples/compare_baselines.py [--runs N] [--duration S] [--xarm-runs N]
[--xarm-duration S] [--out DIR] [--refresh-docs]``.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import time

from _outputs import example_parser, figures_dir

import afbdsc_nlink as A
from afbdsc_nlink.views.study import plot_error_distribution

#: Runs per batch (the library's default); the table is the same bits for any batch size.
BATCH_SIZE = 128

#: The six registered controllers with their defaults, and Slotine–Li with a σ-modification
#: (``leakage`` 10 1/s toward the URDF's parameters), which its own law does not have.
CONTROLLERS = (
    *A.controller_names(),
    A.ControllerSpec("slotine_li", options={"leakage": 10.0}, label="slotine_li_sigma10"),
)


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    parser = example_parser("compare_baselines", __doc__.splitlines()[0], refresh_docs=True)
    parser.add_argument("--runs", type=int, default=200, help="Panda plants (default 200)")
    parser.add_argument("--duration", type=float, default=10.0, help="Panda [s] (default 10)")
    parser.add_argument("--xarm-runs", type=int, default=32, help="xArm7 plants (default 32)")
    parser.add_argument("--xarm-duration", type=float, default=4.0, help="xArm7 [s] (default 4)")
    parser.add_argument("--tolerance", type=float, default=1e-2, help="[rad] (default 1e-2)")
    parser.add_argument("--workers", type=int, default=None, help="worker processes")
    return parser.parse_args(argv)


def table_of(study: A.Study, tolerance: float) -> str:
    """One Markdown row per controller: the summary's quantiles, TV(τ) and the torque rate.

    The rate columns are the median of the worst joint's ``max_tau_rate`` [N·m/s] and the
    median fraction of samples whose commanded rate is above the robot's published limit
    (Panda's 1000 N·m/s), "n/a" for an arm that publishes none (the column is NaN).
    """
    summary = study.summary(tolerance)
    grouped = study.table.groupby("controller", sort=False)
    tv = grouped["tau_total_variation"].median()
    rate = grouped["max_tau_rate"].median()
    over = grouped["rate_exceeded_fraction"].median()
    lines = [
        f"| controller | median max \\|e\\| | p95 | within {tolerance:g} rad | "
        "p95 feasible | within, feasible | median TV(τ) [N·m] | median max \\|dτ/dt\\| "
        "[N·m/s] | over the rate limit |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name, row in summary.iterrows():
        share = "n/a" if math.isnan(over[name]) else f"{over[name]:.0%}"
        lines.append(
            f"| {name} | {row['median']:.2g} | {row['p95']:.2g} | "
            f"{row['within_tolerance']:.0%} | {row['p95_feasible']:.2g} | "
            f"{row['within_tolerance_feasible']:.0%} | {tv[name]:.3g} | {rate[name]:.3g} | "
            f"{share} |"
        )
    return "\n".join(lines)


def main() -> None:
    args = parse_args()
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    figures = figures_dir(args)
    panda = A.Uncertainty(inertia_scale=(1.0, 2.0), payload=(0.0, 3.0), disturbance=(0.0, 1.0))
    xarm = A.Uncertainty(inertia_scale=(1.0, 1.5), payload=(0.0, 1.5), disturbance=(0.0, 1.0))
    studies = (
        ("panda", "panda", args.runs, args.duration, panda, None),
        ("panda_clipped", "panda", args.runs, args.duration, panda, "urdf"),
        ("xarm7_clipped", "xarm7", args.xarm_runs, args.xarm_duration, xarm, "urdf"),
    )
    when = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    report = [
        f"Machine: {platform.node()}, {os.cpu_count()} cores, load average "
        f"{os.getloadavg()[0]:.1f} at the start; {when}."
    ]
    for label, robot, runs, duration, uncertainty, limit in studies:
        start = time.perf_counter()
        study = A.sweep(
            robot, None, duration, runs=runs, seed=0, controllers=CONTROLLERS,
            uncertainty=uncertainty, torque_limit=limit, workers=args.workers,
            store=out / f"{label}.store", batch_size=BATCH_SIZE,
        )  # fmt: skip
        wall = time.perf_counter() - start
        study.save(out / f"{label}.parquet")
        plot_error_distribution(study, figures / f"compare_baselines_{label}.png", args.tolerance)
        clip = "clipped at the URDF's effort limits" if limit else "torque not limited"
        head = f"### {robot}, {runs} plants × {duration:g} s, {clip} ({wall:.0f} s wall time)"
        print(head)
        print(study.summary(args.tolerance).to_string(float_format=lambda v: f"{v:.3g}"))
        report += ["", head, "", table_of(study, args.tolerance)]
    (out / "compare_baselines.md").write_text("\n".join(report) + "\n")
    print("\n".join(report))
    print(f"wrote the tables to {out} and the figures to {figures}")


if __name__ == "__main__":
    main()
