"""The figures of a tune: the error objective per trial, and the Pareto front."""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["plot_history", "plot_pareto"]


def plot_history(table: Any) -> Any:
    """A Figure: the error objective [rad] per trial (pruned: its last stage), best so far."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7, 4), layout="constrained")
    ax = fig.add_subplot()
    done = table[table["state"] == "COMPLETE"]
    pruned = table[table["state"] == "PRUNED"]
    ax.semilogy(done["number"], done["error_p95"], "o", ms=4, label="completed")
    if len(pruned):
        last = [float(np.fromstring(s.strip("[]"), sep=",")[-1]) for s in pruned["stage_errors"]]
        ax.semilogy(pruned["number"], last, "x", ms=5, color="0.5", label="pruned (its stage)")
    if len(done):
        order = done.sort_values("number")
        ax.step(order["number"], np.minimum.accumulate(order["error_p95"].to_numpy()),
                where="post", color="C3", label="best so far")  # fmt: skip
    paper = table[table["paper"] & (table["state"] == "COMPLETE")]
    if len(paper):
        ax.axhline(float(paper["error_p95"].iloc[0]), ls="--", color="0.3", label="paper gains")
    ax.set_xlabel("trial")
    ax.set_ylabel("p95 of max |e| after t_settle [rad]")
    ax.legend(loc="best", fontsize=8)
    return fig


def plot_pareto(table: Any) -> Any:
    """A Figure: error [rad] against TV(τ) [N·m] of the completed trials, the front marked."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6, 4.5), layout="constrained")
    ax = fig.add_subplot()
    done = table[table["state"] == "COMPLETE"]
    ax.loglog(done["tv_median"], done["error_p95"], "o", ms=4, color="0.6", label="trials")
    front = done[done["pareto"]].sort_values("tv_median")
    ax.loglog(front["tv_median"], front["error_p95"], "o-", ms=5, color="C0", label="Pareto front")
    best = done[done["best"]]
    if len(best):
        ax.loglog(best["tv_median"], best["error_p95"], "*", ms=14, color="C3", label="best")
    paper = done[done["paper"]]
    if len(paper):
        ax.loglog(paper["tv_median"], paper["error_p95"], "s", ms=7, color="k", label="paper")
    ax.set_xlabel("median TV(τ) after t_settle [N·m]")
    ax.set_ylabel("p95 of max |e| after t_settle [rad]")
    ax.legend(loc="best", fontsize=8)
    return fig
