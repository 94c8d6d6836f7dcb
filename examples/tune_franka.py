"""The target of docs/realism.md: the AFBDSC tuned for a Franka's interface, measured held out.

Panda on its default reference, the torque clipped at the URDF effort limits,
``Actuation.franka()`` (libfranka's 100 Hz low-pass and 1000 N·m/s rate limit) and
``Sensing.franka()`` (q quantised to 2π/2¹⁹ rad, an assumed encoder; q̇ the difference of the
measured q; a 1 ms delay), dt = 1 ms, on the plants of ``Uncertainty(inertia_scale=(1, 1.5),
payload=(0, 2), disturbance=(0, 1))``. A run whose true error reaches 1 rad is stopped as
diverged.

1. ``tune`` over k1, k2, τ_f, Γ, d0, σ, the robust term (tanh or sat: the sign term cannot run
   behind a rate limiter) with its ε, the universe and the anti-windup scheme, its trials run
   with that sensing and actuation, with the constraint that at most 1 % of the commanded
   torque's samples are above 1000 N·m/s (``Search(max_rate_exceeded=0.01)``: a trial over
   it is infeasible, not merely worse);
2. on held-out plants (another seed), the tuned gains beside the paper's (sign, and tanh)
   and computed torque, all under the same conditions: the fraction of the feasible plants
   within 1e-2 rad, and the pooled fraction of commanded-torque samples above 1000 N·m/s.

The target: >= 90 % of the feasible held-out plants within 1e-2 rad with <= 1 % of the samples
over the rate. Prints the held-out table and the verdict, writes ``held_out.csv``,
``trials.csv``, ``tune_franka.md`` and ``tune_franka.png`` (the trials' error against their
rate, with the held-out controllers) to ``--out``, the figure to ``docs/figures/`` with
``--refresh-docs``.

Run: ``python examples/tune_franka.py [--trials N] [--runs N] [--held-out N] [--duration S]
[--workers N] [--no-prune] [--out DIR] [--refresh-docs] [--redraw]``. The docs' figures:
``--no-prune`` (``tune_franka.png``) and the default (``tune_franka_pruned.png``, renamed).
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import time
import warnings

import numpy as np
import pandas as pd
from _outputs import example_parser, figures_dir

import afbdsc_nlink as A
from afbdsc_nlink.control.spec import ControllerSpec
from afbdsc_nlink.sim.feasibility import FEASIBLE_EFFORT
from afbdsc_nlink.views.save import save_figure

#: The target: share of the feasible held-out plants within TOLERANCE [rad] ...
TOLERANCE, WITHIN = 1e-2, 0.9
#: ... with at most this pooled fraction of commanded-torque samples above the rate limit.
RATE_SHARE = 0.01
#: A run whose true |q − q_d| reaches this is stopped as diverged [rad].
ERROR_BOUND = 1.0

#: The tune's space: the default one with a smooth robust term only.
SPACE = {"robust": ["tanh", "sat"]}

UNCERTAINTY = A.Uncertainty(inertia_scale=(1.0, 1.5), payload=(0.0, 2.0), disturbance=(0.0, 1.0))


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    parser = example_parser("tune_franka", __doc__.splitlines()[0], refresh_docs=True)
    parser.add_argument("--trials", type=int, default=120, help="tune trials (default 120)")
    parser.add_argument("--runs", type=int, default=16, help="training plants (default 16)")
    parser.add_argument("--held-out", type=int, default=48, help="held-out plants (default 48)")
    parser.add_argument("--duration", type=float, default=3.0, help="[s] (default 3)")
    parser.add_argument("--workers", type=int, default=2, help="processes (default 2)")
    parser.add_argument(
        "--redraw", action="store_true",
        help="draw the figure again from --out's trials.csv and held_out.csv (no tune)",
    )  # fmt: skip
    parser.add_argument(
        "--no-prune", action="store_true",
        help="run every trial on all its plants (default: the median rule)",
    )  # fmt: skip
    return parser.parse_args(argv)


def scenario(duration: float) -> A.Scenario:
    """The Franka conditions of the target, on the target's plants."""
    return A.Scenario(
        "panda", duration=duration, controller="afbdsc", torque_limit="urdf",
        uncertainty=UNCERTAINTY, sensing=A.Sensing.franka(), actuation=A.Actuation.franka(),
        error_bound=ERROR_BOUND,
    )  # fmt: skip


def verdicts(table: pd.DataFrame) -> pd.DataFrame:
    """Per controller, over the feasible plants: within 1e-2 rad, rate over, the target."""
    rows = []
    for name, group in table.groupby("controller", sort=False):
        feasible = group[~(group["required_effort"].to_numpy(float) > FEASIBLE_EFFORT)]
        err = feasible["max_abs_error"].to_numpy(float)
        bad = feasible["diverged"].to_numpy(bool) | ~np.isfinite(err)
        frac = feasible["rate_exceeded_fraction"].to_numpy(float).copy()
        frac[bad] = 1.0  # a diverged plant: every sample over
        within = float(np.mean(~bad & (err <= TOLERANCE))) if len(err) else np.nan
        over = float(np.mean(frac)) if len(frac) else np.nan
        rows.append(
            {
                "controller": name, "plants": len(group), "feasible": len(feasible),
                "diverged": int(np.sum(bad)), "within": within,
                "median_error": float(np.median(np.where(bad, np.inf, err))),
                "rate_exceeded": over,
                "max_tau_rate_median": float(np.median(feasible["max_tau_rate"])),
                "target_met": bool(within >= WITHIN and over <= RATE_SHARE),
            }
        )  # fmt: skip
    return pd.DataFrame(rows)


def markdown(summary: pd.DataFrame) -> str:
    lines = [
        "| controller | feasible plants | diverged | within 1e-2 rad | median max \\|e\\| [rad] "
        "| samples over 1000 N·m/s | median max \\|dτ/dt\\| [N·m/s] | target |",
        "|" + "---|" * 8,
    ]
    for r in summary.itertuples(index=False):
        lines.append(
            f"| {r.controller} | {r.feasible}/{r.plants} | {r.diverged} | "
            f"{100 * r.within:.0f} % | {r.median_error:.2g} | {100 * r.rate_exceeded:.2g} % "
            f"| {r.max_tau_rate_median:.3g} | {'met' if r.target_met else 'not met'} |"
        )
    return "\n".join(lines) + "\n"


def figure(trials: pd.DataFrame, summary: pd.DataFrame, path: os.PathLike[str], title: str):
    """Each trial's training error against its rate share; the held-out controllers beside."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 5.2))
    floor = 1e-5  # a share of 0 on a log axis
    pruned = trials[trials["state"] == "PRUNED"]
    if len(pruned):
        first = [json.loads(s)[-1] for s in pruned["stage_errors"]]
        ax.scatter(np.maximum(pruned["rate_exceeded"], floor), first, s=10, marker="x", c="0.75",
                   label="pruned trials (error on their first half of the plants)")  # fmt: skip
    done = trials[trials["state"] == "COMPLETE"]
    ok = done["rate_exceeded"] <= RATE_SHARE
    rate = np.maximum(done["rate_exceeded"], floor)
    ax.scatter(rate[~ok], done["error_p95"][~ok], s=14, c="0.6",
               label="trials over the rate constraint")  # fmt: skip
    ax.scatter(rate[ok], done["error_p95"][ok], s=18, c="tab:blue",
               label="trials within it (training plants, p95 of max |e|)")  # fmt: skip
    markers = iter("s^Dv")
    for r in summary.itertuples(index=False):
        error = max(r.median_error, floor) if np.isfinite(r.median_error) else ERROR_BOUND
        ax.scatter(max(r.rate_exceeded, floor), error, marker=next(markers), s=70,
                   edgecolor="k", label=f"held out: {r.controller} (median)")  # fmt: skip
    ax.axvline(RATE_SHARE, color="tab:red", lw=1, ls="--")
    ax.axhline(TOLERANCE, color="tab:red", lw=1, ls=":")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("pooled fraction of commanded-torque samples above 1000 N·m/s")
    ax.set_ylabel("max |e| after 1 s [rad]")
    fig.suptitle(title, fontsize=9)
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    save_figure(fig, path)  # 150 dpi, the title in the file's metadata
    plt.close(fig)


def title_of(args: argparse.Namespace, trials: pd.DataFrame) -> str:
    pruned = "pruned by the median rule" if (trials["state"] == "PRUNED").any() else "no pruning"
    return (
        f"AFBDSC tuned for a Franka's interface: {len(trials)} trials ({pruned}), held out\n"
        f"panda · Sensing.franka() · Actuation.franka() · torque clipped at ±[87×4, 12×3] N·m · "
        f"{args.duration:g} s · {args.runs} training, {args.held_out} held-out plants"
    )


def main() -> None:
    args = parse_args()
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    path = figures_dir(args) / "tune_franka.png"
    if args.redraw:
        trials = pd.read_csv(out / "trials.csv")
        summary = verdicts(pd.read_csv(out / "held_out.csv"))
        figure(trials, summary, path, title_of(args, trials))
        print(markdown(summary) + f"wrote {path}")
        return
    warnings.simplefilter("ignore", A.TorqueLimitWarning)
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(message)s")  # one per trial
    sc = scenario(args.duration)
    started = time.perf_counter()
    tuning = A.tune(
        sc, trials=args.trials, runs=args.runs, seed=0, workers=args.workers,
        search=A.Search(space=SPACE, max_rate_exceeded=RATE_SHARE, prune=not args.no_prune),
        progress=True,
    )  # fmt: skip
    tuned_s = time.perf_counter() - started
    trials = tuning.table
    trials.to_csv(out / "trials.csv", index=False)
    gains, settings = tuning.best_gains, tuning.best_settings
    print(f"{len(trials)} trials in {tuned_s:.0f} s; best: {gains} {settings}", flush=True)
    specs = (
        ControllerSpec("afbdsc", label="paper (sign)"),
        ControllerSpec("afbdsc", settings=A.AfbdscSettings(robust="tanh"), label="paper tanh"),
        ControllerSpec("afbdsc", gains=gains, settings=settings, label="tuned"),
        ControllerSpec("computed_torque", label="computed torque"),
    )
    started = time.perf_counter()
    held = A.sweep(sc.replace(controller=specs), runs=args.held_out, seed=1,
                   workers=args.workers, progress=False)  # fmt: skip
    held_s = time.perf_counter() - started
    held.table.to_csv(out / "held_out.csv", index=False)
    summary = verdicts(held.table)
    text = markdown(summary)
    load = os.getloadavg()[0]
    note = (
        f"{len(trials)} trials on {args.runs} training plants in {tuned_s:.0f} s, "
        f"{args.held_out} held-out plants x {len(specs)} controllers in {held_s:.0f} s, "
        f"{args.workers} worker processes (load average {load:.1f} at the end).\n\n"
        f"Tuned: {gains}, {settings}.\n"
    )
    (out / "tune_franka.md").write_text(text + "\n" + note, encoding="utf-8")
    print(text + "\n" + note)
    figure(trials, summary, path, title_of(args, trials))
    print(f"wrote {out / 'held_out.csv'}, {out / 'trials.csv'}, {out / 'tune_franka.md'}, {path}")


if __name__ == "__main__":
    main()
