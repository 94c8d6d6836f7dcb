"""The figure of an adaptive controller's parameter estimate: ``θ̂(t) − θ̂(0)`` per body.

What ``TrackingResult.plot("theta_hat")`` returns for a run whose controller logged its
parameters (``result.theta_hat`` ``(K, p)``, Slotine–Li's ten inertial parameters per body
and, with friction, two per joint). ``θ̂(0)`` is ``info["theta_hat_initial"]``: for
Slotine–Li the URDF's parameters, so a panel shows how far the estimate moved from the
URDF, in SI units (kg, kg·m, kg·m², N·m·s/rad, N·m).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from ..errors import InvalidInputError
from .conditions import run_conditions, wrapped
from .panels import fonts, grid, legend_below, subplots

if TYPE_CHECKING:  # only for annotations: results imports the views lazily
    from ..results import TrackingResult

__all__ = ["UNITS", "parameter_groups", "theta_hat_figure", "unit"]

#: The heading of the figure.
HEAD = "Parameter estimate θ̂(t) − θ̂(0) per body (θ̂(0): the URDF's)"


#: The unit of a parameter by the start of its name (``m``, ``mc_x``, ``I_xx``, friction).
UNITS = {"mc": "kg·m", "m": "kg", "I": "kg·m²", "viscous": "N·m·s/rad", "coulomb": "N·m"}


def unit(kind: str) -> str:
    """The SI unit of the parameter ``kind`` (``"mc_x"`` -> ``"kg·m"``; unknown: ``"SI"``)."""
    for start, value in UNITS.items():  # "mc" before "m"
        if kind.startswith(start):
            return value
    return "SI"


def parameter_groups(names: Sequence[str]) -> dict[str, list[int]]:
    """The indices of ``names`` (``"<joint>.<parameter>"``) by joint, in their order."""
    groups: dict[str, list[int]] = {}
    for i, name in enumerate(names):
        joint, _, _ = name.rpartition(".")
        groups.setdefault(joint or name, []).append(i)
    return groups


def theta_hat_figure(result: TrackingResult, joints: Sequence[int | str] | None = None) -> Figure:
    """One panel per body (the joint that carries it): ``θ̂_j(t) − θ̂_j(0)`` against t [s].

    Parameters
    ----------
    result : TrackingResult
        A run with ``theta_hat`` ``(K, p)`` and ``info["parameter_names"]`` (p labels).
    joints : sequence of int or str, optional
        The bodies to draw, by the name or index (in ``parameter_names``' order) of the joint
        that carries them; default all.

    Raises
    ------
    InvalidInputError
        The run logged no parameters (its controller does not adapt any), or an unknown
        joint.
    """
    theta = result.theta_hat
    names = result.info.get("parameter_names")
    if theta is None or not isinstance(names, list) or len(names) != theta.shape[1]:
        raise InvalidInputError(
            "plot('theta_hat') needs a run whose controller logged its adaptive parameters "
            f"(result.theta_hat with info['parameter_names'], as slotine_li), got "
            f"{result.info.get('controller')!r} without them"
        )
    start = np.asarray(result.info.get("theta_hat_initial", theta[0]), dtype=float)
    groups = parameter_groups(names)
    bodies = list(groups)
    chosen = bodies if joints is None else _chosen(bodies, joints)
    kinds = sorted({names[i].rpartition(".")[2] for b in chosen for i in groups[b]},
                   key=lambda k: [n.rpartition(".")[2] for n in names].index(k))  # fmt: skip
    colours = {k: f"C{j % 10}" for j, k in enumerate(kinds)}
    styles = {k: "--" if j >= 10 else "-" for j, k in enumerate(kinds)}
    rows, cols = grid(len(chosen))
    with fonts():
        fig, axes = subplots(rows, cols, figsize=(3.8 * cols + 0.4, 2.6 * rows + 1.8),
                             squeeze=False)  # fmt: skip
        for ax, body in zip(axes.flat, chosen, strict=False):
            for i in groups[body]:
                kind = names[i].rpartition(".")[2]
                ax.plot(result.t, theta[:, i] - start[i], color=colours[kind],
                        ls=styles[kind], lw=1.0)  # fmt: skip
            ax.set_title(body)
            ax.set_xlabel("t [s]")
            ax.set_ylabel("θ̂ − θ̂(0) [SI]")
            ax.grid(True, alpha=0.3)
        for ax in list(axes.flat)[len(chosen) :]:
            ax.set_visible(False)
        handles: list[Any] = [
            Line2D([], [], color=colours[k], ls=styles[k], lw=1.0, label=f"{k} [{unit(k)}]")
            for k in kinds
        ]
        legend_below(fig, handles, ncol=min(len(handles), 6))
        fig.suptitle(wrapped(HEAD, run_conditions(result.info)))
    return fig


def _chosen(bodies: list[str], joints: Sequence[int | str]) -> list[str]:
    if isinstance(joints, (str, int)):
        joints = [joints]
    out = []
    for j in joints:
        if isinstance(j, str) and j in bodies:
            out.append(j)
        elif isinstance(j, (int, np.integer)) and not isinstance(j, bool) and 0 <= j < len(bodies):
            out.append(bodies[int(j)])
        else:
            raise InvalidInputError(
                f"joints: {j!r} is neither a body's joint name {bodies} nor an index "
                f"0..{len(bodies) - 1}"
            )
    if not out:
        raise InvalidInputError("joints: name at least one body")
    return out
