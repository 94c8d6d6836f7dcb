"""Every robot ``list_robots()`` lists, tracking its ``default_reference`` with the defaults.

For each robot: 3 s of the AFBDSC (the paper's gains, the library's defaults) on the nominal
plant and on a plant with 30 % model error and the paper's disturbance ``d = 0.5 sin 2t``;
the worst joint's max |e| after 1 s of each, against the error bounds for any URDF (1e-2 rad
nominal, 2e-2 rad under model error), and the closed loop's speed (control steps per second
of wall time, the uncertain run). Writes a Markdown table (the README's) and a JSON file.

Run: ``python examples/robots_table.py [--duration 3] [--out afbdsc-out/examples/robots_table]``.
"""

from __future__ import annotations

import argparse
import json
import warnings
from pathlib import Path

import afbdsc_nlink as A

#: The bounds a robot must meet to be listed as tracking [rad or m], worst joint, t >= 1 s.
NOMINAL_BOUND = 1e-2
UNCERTAIN_BOUND = 2e-2


def measure(info: A.RobotInfo, duration: float) -> dict:
    """Both runs of one catalog entry."""
    robot = info.load()
    ref = A.default_reference(robot)
    row: dict = {"robot": info.name, "n": robot.n, "chain": info.chain}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", A.TorqueLimitWarning)  # the limits are not applied
        for key, options in (
            ("nominal", {}),
            ("uncertain", {"model_error": 0.3, "disturbance": 0.5}),
        ):
            try:
                res = A.track(robot, ref, duration, **options)
            except A.DivergenceError as exc:
                row[key] = float("inf")
                row[f"{key}_diverged_at"] = exc.time
                continue
            row[key] = float(max(res.metrics["max_abs_error"]))
            row["steps_per_s"] = round(duration / 1e-3 / res.info["wall_time_s"])
    row["tracks"] = row["nominal"] < NOMINAL_BOUND and row["uncertain"] < UNCERTAIN_BOUND
    return row


def table(rows: list[dict]) -> str:
    lines = [
        "| robot | n | max\\|e\\| after 1 s, nominal [rad] | with 30 % model error + d [rad] "
        "| steps/s | tracks |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        name = f"`{r['robot']}`"
        if r["chain"] is not None:
            name += f" (chain `{r['chain'][0]}` → `{r['chain'][1]}`)"
        lines.append(
            f"| {name} | {r['n']} | {r['nominal']:.1e} | {r['uncertain']:.1e} | "
            f"{r.get('steps_per_s', 0):,} | {'yes' if r['tracks'] else '**no**'} |"
        )
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=3.0)
    parser.add_argument("--out", type=Path, default=Path("afbdsc-out/examples/robots_table"))
    args = parser.parse_args()
    rows = []
    for info in A.list_robots():
        row = measure(info, args.duration)
        rows.append(row)
        print(f"{info.name:28s} n={row['n']:2d} {row['nominal']:.2e} {row['uncertain']:.2e}")
    text = table(rows)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "robots.md").write_text(text + "\n", encoding="utf-8")
    (args.out / "robots.json").write_text(json.dumps(rows, indent=2), encoding="utf-8")
    print(text)


if __name__ == "__main__":
    main()
