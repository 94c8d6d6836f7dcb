"""The README's robustness study: Panda, the four controllers, 200 plants heavier than the model.

Every link's inertia × 1–2, a 0–3 kg payload at the flange, the paper's disturbance with an
amplitude 0–1 rad/s², 10 s, the paper's gains (the defaults). Writes
``robustness_panda.png`` (error quantiles against the inertia scale),
``robustness_panda_distribution.png`` and the table ``robustness_panda.parquet`` to ``--out``
and prints the summary; then the same study with the torque clipped at Panda's URDF effort
limits (``torque_limit="urdf"``), as a real arm would, its figure
``robustness_panda_clipped.png``, table and summary. ``--refresh-docs`` writes the three
figures into ``docs/figures/`` (the README's) instead of ``--out``. Each summary has the
results over all plants and over the feasible ones (``required_effort <= 0.9``: the torque a
perfect controller needs along ``q_d`` leaves 10 % of the limits); the figures draw
infeasible plants hollow. The studies resume from
``--out``'s ``*.store`` folders when interrupted.

Run: ``python examples/robustness_panda.py [--runs N] [--duration S] [--out DIR]
[--refresh-docs]`` (default ``--out afbdsc-out/examples/robustness_panda``).
"""

from __future__ import annotations

import argparse

from _outputs import example_parser, figures_dir

import afbdsc_nlink as A
from afbdsc_nlink.views.study import plot_error_distribution, plot_robustness_curve

#: Runs per batch (the library's default); the table is the same bits for any batch size.
BATCH_SIZE = 128


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    parser = example_parser("robustness_panda", __doc__.splitlines()[0], refresh_docs=True)
    parser.add_argument("--runs", type=int, default=200, help="plants (default 200)")
    parser.add_argument("--duration", type=float, default=10.0, help="[s] (default 10)")
    parser.add_argument("--tolerance", type=float, default=1e-2, help="[rad] (default 1e-2)")
    return parser.parse_args(argv)


def main() -> None:
    args = parse_args()
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    figures = figures_dir(args)
    study = A.sweep(
        "panda", None, args.duration, runs=args.runs, seed=0, controllers="all",
        uncertainty=A.Uncertainty(inertia_scale=(1.0, 2.0), payload=(0.0, 3.0),
                                  disturbance=(0.0, 1.0)),
        store=out / "robustness_panda.store", batch_size=BATCH_SIZE,
    )  # fmt: skip
    study.save(out / "robustness_panda.parquet")
    plot_robustness_curve(study, figures / "robustness_panda.png", "inertia_scale")
    plot_error_distribution(study, figures / "robustness_panda_distribution.png", args.tolerance)
    print(study.summary(args.tolerance).to_string(float_format=lambda v: f"{v:.3g}"))
    table = study.table
    for name in ("afbdsc", "bafc"):
        rows = table[table.controller == name]
        worst = rows.loc[rows[study.error_column].idxmax()]
        print(f"{name}: worst plant inertia x{worst.inertia_scale:.2f}, payload "
              f"{worst.payload:.2f} kg, d {worst.disturbance:.2f}: "
              f"{worst[study.error_column]:.3g} rad; max |tau| up to "
              f"{rows.max_abs_tau.max():.0f} N·m")  # fmt: skip
    print(f"wall time {table.wall_time_s.sum():.0f} s of batches")
    clipped = A.sweep(
        "panda", None, args.duration, runs=args.runs, seed=0, controllers="all",
        uncertainty=A.Uncertainty(inertia_scale=(1.0, 2.0), payload=(0.0, 3.0),
                                  disturbance=(0.0, 1.0)),
        torque_limit="urdf", store=out / "robustness_panda_clipped.store",
        batch_size=BATCH_SIZE,
    )  # fmt: skip
    clipped.save(out / "robustness_panda_clipped.parquet")
    plot_robustness_curve(clipped, figures / "robustness_panda_clipped.png", "inertia_scale")
    print("torque clipped at the URDF effort limits:")
    print(clipped.summary(args.tolerance).to_string(float_format=lambda v: f"{v:.3g}"))
    effort = clipped.table.drop_duplicates("run")["required_effort"]
    print(f"required effort of the plants: median {effort.median():.3g}, max {effort.max():.3g}; "
          f"{int((effort > 0.9).sum())} of {effort.size} above 0.9 (infeasible)")  # fmt: skip
    sat = clipped.table.groupby("controller", sort=False)["saturated_fraction"].median()
    print("median fraction of samples saturated (worst joint):", sat.round(4).to_dict())
    print(f"wrote the tables to {out} and the figures to {figures}")


if __name__ == "__main__":
    main()
