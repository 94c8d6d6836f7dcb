"""UR5 and Panda under model error: AFBDSC beside computed torque and PD + gravity.

The plant is heavier than the controllers' model: every link inertia x1.3 and a 2 kg payload
at the flange, plus the paper's disturbance d = 0.5 sin 2t on every joint. The reference is a
sine per joint inside the joint limits (``default_reference``). All gains are the library's
defaults: the paper's AFBDSC gains (its ``u`` is an acceleration, so they carry over to any
arm), computed torque at ω_n = 10 rad/s, and PD + gravity with its gains scaled by the
diagonal of M0(q0). Every run is done on both plants when MuJoCo is installed (the ``mujoco``
extra): our RK4 on Pinocchio, and MuJoCo's model compiled from the same URDF. Writes a metrics
table (worst-joint max |e| after 1 s per engine) and ``showcase_errors.png`` (our plant).

Run: ``python examples/showcase_nlink.py [--duration 10] [--out DIR]`` (default ``--out
afbdsc-out/examples/showcase_nlink``).
"""

from __future__ import annotations

import argparse
import importlib.util
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import afbdsc_nlink as A  # noqa: E402

CONTROLLERS = tuple(A.CONTROLLERS)
STYLE = {"afbdsc": "tab:red", "bafc": "tab:orange", "computed_torque": "tab:blue",
         "pd_gravity": "tab:gray"}  # fmt: skip
ENGINES = ("pinocchio", "mujoco") if importlib.util.find_spec("mujoco") else ("pinocchio",)


def run(duration: float, out: Path) -> dict:
    out.mkdir(parents=True, exist_ok=True)
    metrics: dict = {}
    fig, axes = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    for ax, name in zip(axes, ("ur5", "panda"), strict=True):
        robot = A.load_robot(name)
        truth = robot.perturbed(inertia_scale=1.3, payload=A.Payload(2.0))
        ref = A.default_reference(robot)
        metrics[name] = {}
        for ctrl in CONTROLLERS:
            metrics[name][ctrl] = {}
            for engine in ENGINES:
                res = A.track(robot, ref, duration, controller=ctrl, model_error=truth,
                              disturbance=0.5, engine=engine)  # fmt: skip
                metrics[name][ctrl][engine] = res.metrics
                if engine == "pinocchio":
                    err = np.linalg.norm(res.e, axis=1)
                    ax.semilogy(res.t, np.maximum(err, 1e-7), color=STYLE[ctrl], lw=1.0,
                                label=ctrl)  # fmt: skip
        ax.set_title(f"{name} (n = {robot.n}): inertias ×1.3, 2 kg payload, d = 0.5 sin 2t")
        ax.set_ylabel("‖q − q_d‖ [rad]")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(out / "showcase_errors.png", dpi=120)
    plt.close(fig)
    (out / "showcase_metrics.json").write_text(json.dumps(metrics, indent=2))
    return metrics


def print_table(metrics: dict) -> None:
    print("| robot | controller | RMSE after 1 s | " + " | ".join(
        f"max \\|e\\| after 1 s, {e}" for e in ENGINES) + " | max \\|τ\\| [N·m] |")  # fmt: skip
    print("|---|---|---|" + "---|" * len(ENGINES) + "---|")
    for robot, rows in metrics.items():
        for ctrl, by_engine in rows.items():
            m = by_engine["pinocchio"]
            emax = " | ".join(f"{max(by_engine[e]['max_abs_error']):.2e}" for e in ENGINES)
            print(f"| {robot} | {ctrl} | {max(m['rmse']):.2e} | {emax} | "
                  f"{max(m['max_abs_tau']):.1f} |")  # fmt: skip
    print("(worst joint; errors in rad; RMSE and max |τ| on our plant)")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=10.0)
    parser.add_argument("--out", type=Path, default=Path("afbdsc-out/examples/showcase_nlink"))
    args = parser.parse_args()
    print_table(run(args.duration, args.out))
    print(f"wrote {args.out}/showcase_errors.png and showcase_metrics.json")
