"""The study of docs/realism.md: each sensing and actuation effect alone and combined, on Panda.

Panda on its default reference, the nominal plant, the torque clipped at the URDF effort
limits, dt = 1 ms; every controller under each condition: clean, q quantised to 2π/2¹⁹ rad
(an assumed encoder: none is published), q̇ with white noise of std 1e-2 rad/s, q̇ the
difference of the quantised q (libfranka's ``dq``), a 1 ms delay, ``Actuation.franka()``
(libfranka's 100 Hz low-pass and 1000 N·m/s rate limit), all of these together, and all
together with q̇ low-passed at 100 Hz. Each run goes through ``simulate``; a run whose true
error reaches 1 rad is stopped and counted as diverged.

Prints the table (the true max |e| after 1 s, what the controller saw, the commanded torque's
largest rate and its fraction of samples above 1000 N·m/s), writes it to ``realism.csv`` and
``realism.md`` in ``--out`` and draws ``realism_panda.png`` there, or, with
``--refresh-docs``, into ``docs/figures/``.

Run: ``python examples/realism.py [--duration S] [--out DIR] [--refresh-docs]`` (default
``--out afbdsc-out/examples/realism``).
"""

from __future__ import annotations

import argparse
import math
import time
import warnings

import numpy as np
import pandas as pd
from _outputs import example_parser, figures_dir

import afbdsc_nlink as A
from afbdsc_nlink.control.spec import ControllerSpec
from afbdsc_nlink.sim.actuation import FRANKA_TORQUE_RATE, Actuation
from afbdsc_nlink.sim.plant import engine_plants
from afbdsc_nlink.sim.sensing import Sensing
from afbdsc_nlink.sim.simulate import simulate
from afbdsc_nlink.sim.uncertainty import PlantDraw
from afbdsc_nlink.views.signals import plot_signal_comparison

#: The encoder resolution assumed for a Panda joint [rad] (no resolution is published).
RESOLUTION = 2 * math.pi / 2**19
FRANKA = Sensing.franka()  # RESOLUTION, q̇ differenced, 1 sample of delay

#: (label, sensing, actuation) of each condition.
CONDITIONS: tuple[tuple[str, Sensing | None, Actuation | None], ...] = (
    ("clean", None, None),
    ("q quantised", Sensing(resolution=RESOLUTION), None),
    ("q̇ noise 1e-2", Sensing(dq_noise=1e-2), None),
    ("q̇ differenced", Sensing(resolution=RESOLUTION, velocity="difference"), None),
    ("delay 1 ms", Sensing(delay=1), None),
    ("Actuation.franka()", None, Actuation.franka()),
    ("all together", FRANKA, Actuation.franka()),
    ("all, q̇ low-passed 100 Hz", Sensing.franka(velocity_cutoff=100.0), Actuation.franka()),
)

#: (label, controller spec) of each controller.
CONTROLLERS = (
    ("afbdsc", ControllerSpec("afbdsc")),
    ("afbdsc tanh", ControllerSpec("afbdsc", settings=A.AfbdscSettings(robust="tanh"))),
    (
        "afbdsc tanh, q̈ filtered",
        ControllerSpec(
            "afbdsc",
            settings=A.AfbdscSettings(robust="tanh", acceleration="filtered_difference"),
        ),
    ),
    ("bafc", ControllerSpec("bafc")),
    ("computed_torque", ControllerSpec("computed_torque")),
    ("pd_gravity", ControllerSpec("pd_gravity")),
)

#: A run whose true |q − q_d| reaches this is stopped as diverged [rad].
ERROR_BOUND = 1.0


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    parser = example_parser("realism", __doc__.splitlines()[0], refresh_docs=True)
    parser.add_argument("--duration", type=float, default=3.0, help="[s] (default 3)")
    return parser.parse_args(argv)


def one_run(robot: A.Robot, spec: ControllerSpec, sensing, actuation, duration: float) -> dict:
    """One row: the true metrics, what the controller saw, the commanded torque's rate."""
    ref = A.default_reference(robot)
    limit = robot.effort_limit
    plant = engine_plants("pinocchio")(robot, [PlantDraw()])
    ctrl = spec.build(robot, 1e-3, limit)
    try:
        result = simulate(
            plant, ctrl, ref, duration, torque_limit=limit, sensing=sensing,
            actuation=actuation, error_bound=ERROR_BOUND,
        )  # fmt: skip
        diverged = False
    except A.DivergenceError as exc:
        result, diverged = exc.result, True
    m = result.metrics
    seen = result.q if result.q_measured is None else result.q_measured
    window = result.t >= 1.0
    seen_error = float(np.max(np.abs(seen - result.q_d)[window])) if window.any() else np.nan
    return {
        "max_abs_error": max(m["max_abs_error"]),
        "seen_max_abs_error": seen_error,
        "max_tau_rate": max(m["max_tau_rate"]),
        "rate_exceeded_fraction": max(m["rate_exceeded_fraction"]),
        "max_abs_tau": max(m["max_abs_tau"]),
        "diverged": diverged,
    }


def markdown(table: pd.DataFrame) -> str:
    """The table as Markdown: one row per condition and controller."""
    head = ("| condition | controller | max true \\|e\\| [rad] | max seen \\|e\\| [rad] | "
            "max \\|dτ/dt\\| [N·m/s] | over 1000 N·m/s | diverged |")  # fmt: skip
    lines = [head, "|" + "---|" * 7]
    for row in table.itertuples():
        lines.append(
            f"| {row.condition} | {row.controller} | {row.max_abs_error:.2g} | "
            f"{row.seen_max_abs_error:.2g} | {row.max_tau_rate:.3g} | "
            f"{100 * row.rate_exceeded_fraction:.0f} % | {'yes' if row.diverged else ''} |"
        )
    return "\n".join(lines) + "\n"


def main() -> None:
    args = parse_args()
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    robot = A.load_robot("panda")
    rows = []
    started = time.perf_counter()
    for cond, sensing, actuation in CONDITIONS:
        for name, spec in CONTROLLERS:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", A.TorqueLimitWarning)
                warnings.simplefilter("ignore", A.ShortRunWarning)  # a run stopped before 1 s
                row = one_run(robot, spec, sensing, actuation, args.duration)
            rows.append({"condition": cond, "controller": name, **row})
            print(f"{cond:28s} {name:26s} e {row['max_abs_error']:.2e}  seen "
                  f"{row['seen_max_abs_error']:.2e}  rate {row['max_tau_rate']:.3g} "
                  f"({100 * row['rate_exceeded_fraction']:.0f} % over)"
                  f"{'  diverged' if row['diverged'] else ''}", flush=True)  # fmt: skip
    table = pd.DataFrame(rows)
    table.to_csv(out / "realism.csv", index=False)
    (out / "realism.md").write_text(markdown(table), encoding="utf-8")
    figure = figures_dir(args) / "realism_panda.png"
    title = (
        "The true error and the commanded torque rate under each sensing and actuation effect\n"
        f"panda · nominal plant · {args.duration:g} s, dt = 1 ms · default gains · "
        "torque clipped at ±[87×4, 12×3] N·m · diverged: |e| reached 1 rad"
    )
    plot_signal_comparison(
        table, figure, title=title, rate_limit=FRANKA_TORQUE_RATE,
        conditions=[c[0] for c in CONDITIONS],
    )  # fmt: skip
    print(f"{len(rows)} runs in {time.perf_counter() - started:.0f} s; wrote "
          f"{out / 'realism.csv'}, {out / 'realism.md'} and {figure}")  # fmt: skip


if __name__ == "__main__":
    main()
