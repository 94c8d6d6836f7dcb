"""The anti-windup comparison of docs/design.md: Panda, torque clipped, every scheme.

The README's plants (every link's inertia × 1–2, a 0–3 kg payload, the paper's disturbance
with an amplitude 0–1 rad/s²), the paper's gains, the torque clipped at Panda's URDF effort
limits; the AFBDSC with each ``anti_windup`` scheme and BAFC with the paper's law and the
recommended one. Prints, per scheme, the results by required effort (at most 0.9 of a limit,
0.9–1, above 1), saves the table as ``anti_windup_panda.parquet`` in ``--out`` and draws
``anti_windup_panda.png`` (the error against the inertia scale) there, or, with
``--refresh-docs``, into ``docs/figures/`` (the one ``docs/design.md`` shows). Seven studies
of 200 plants x 10 s for the defaults: they took about 4.5 minutes each on the 2-core machine
of ``docs/design.md`` (2 worker processes, beside other work).

Run: ``python examples/anti_windup_panda.py [--runs N] [--duration S] [--seed K] [--out DIR]
[--refresh-docs]`` (default ``--out afbdsc-out/examples/anti_windup_panda``).
"""

from __future__ import annotations

import argparse

import numpy as np
import pandas as pd
from _outputs import example_parser, figures_dir

import afbdsc_nlink as A
from afbdsc_nlink.control.gains import ANTI_WINDUP_SCHEMES
from afbdsc_nlink.control.spec import ControllerSpec
from afbdsc_nlink.views.study import plot_robustness_curve

UNCERTAINTY = {"inertia_scale": (1.0, 2.0), "payload": (0.0, 3.0), "disturbance": (0.0, 1.0)}
#: Runs per batch (the library's default); the table is the same bits for any batch size.
BATCH_SIZE = 128
#: Drawn in the figure (all schemes are in the table).
DRAWN = ("afbdsc", "afbdsc, conditional", "afbdsc, bypass", "bafc")


def bands(table: pd.DataFrame, column: str) -> dict[str, str]:
    """The table's results of one controller by required effort, as printed cells."""
    effort = table["required_effort"].to_numpy()
    error = table[column].to_numpy()
    out = {}
    for label, rows in (
        ("<= 0.9", effort <= 0.9),
        ("0.9-1", (effort > 0.9) & (effort <= 1.0)),
        ("> 1", effort > 1.0),
        ("all", np.ones_like(effort, dtype=bool)),
    ):
        e = error[rows]
        if e.size == 0:
            out[label] = "none"
            continue
        within = 100.0 * np.mean(e <= 1e-2)
        p95 = np.nanpercentile(e, 95)
        lost = int(np.sum(e > 0.1))
        out[label] = f"{rows.sum()}: {within:.0f} % within 1e-2, {lost} > 0.1, p95 {p95:.2g}"
    return out


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    parser = example_parser("anti_windup_panda", __doc__.splitlines()[0], refresh_docs=True)
    parser.add_argument("--runs", type=int, default=200, help="plants (default 200)")
    parser.add_argument("--duration", type=float, default=10.0, help="[s] (default 10)")
    parser.add_argument("--seed", type=int, default=0, help="of the plants (default 0)")
    return parser.parse_args(argv)


def main() -> None:
    args = parse_args()
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    figure = figures_dir(args) / "anti_windup_panda.png"
    cases = [("afbdsc", None)] + [("afbdsc", s) for s in ANTI_WINDUP_SCHEMES]
    cases += [("bafc", None), ("bafc", A.AfbdscSettings(anti_windup=True).anti_windup)]
    tables, info = [], {}
    for name, scheme in cases:
        spec = ControllerSpec(name, settings=A.AfbdscSettings(anti_windup=scheme))
        study = A.sweep(
            "panda", None, args.duration, runs=args.runs, seed=args.seed, controllers=(spec,),
            uncertainty=A.Uncertainty(**UNCERTAINTY), torque_limit="urdf", workers=2,
            batch_size=BATCH_SIZE,
        )  # fmt: skip
        label = name if scheme is None else f"{name}, {scheme}"
        table = study.table.assign(controller=label)
        tables.append(table)
        info = study.info
        cells = bands(table, study.error_column)
        print(f"{label:22s} " + " | ".join(f"{k} ({v})" for k, v in cells.items()), flush=True)
    combined = pd.concat(tables, ignore_index=True)
    combined.to_parquet(out / "anti_windup_panda.parquet")
    drawn = combined[combined.controller.isin(DRAWN)]
    plot_robustness_curve(
        A.Study(drawn, {**info, "controllers": list(DRAWN)}),
        figure, "inertia_scale",
    )  # fmt: skip
    print(f"wrote {out / 'anti_windup_panda.parquet'} and {figure}")


if __name__ == "__main__":
    main()
