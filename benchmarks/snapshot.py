"""The numbers a refactor or a speed-up must not move: single runs, a study, a seeded tune.

``python benchmarks/snapshot.py write FILE`` runs a fixed set of closed loops through the public
doors (``track``, ``sweep``, ``tune``) and saves every logged array, every metric and every
numeric column of the tables in one ``.npz``; ``python benchmarks/snapshot.py compare OLD NEW``
says, key by key, whether two such files are identical to the last bit (exit 1 if one differs).
Make OLD on the commit before a change and NEW after it, in the same environment.

The calls use the flat shorthands (``track(robot, q_d, duration, model_error=...)``), which the
package keeps; where a door's spelling changes, change the call here, never the case.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

import afbdsc_nlink as A

#: What varies in the study and the tune (small, so that the snapshot takes about a minute).
STUDY = A.Uncertainty(
    inertia_scale=(0.8, 1.3), payload=(0.0, 1.0), disturbance=(0.0, 1.0), q0_error=(0.0, 0.02)
)


def _track_cases() -> dict[str, Callable[[], Any]]:
    """One ``track`` call per case: each controller, each plant shorthand, both engines."""
    cases: dict[str, Callable[[], Any]] = {
        "two_link_paper": lambda: A.track("two_link", None, 2.0, model_error=0.2, disturbance=1.0),
        "two_link_tanh_friction": lambda: A.track(
            "two_link", None, 1.5,
            settings=A.AfbdscSettings(robust="tanh"), friction=(0.5, 0.2), q0=[0.05, -0.05],
        ),
        "panda_afbdsc_clipped": lambda: A.track(
            "panda", None, 1.5, model_error=0.2, disturbance=0.5, torque_limit="urdf",
        ),
        "panda_afbdsc_payload": lambda: A.track(
            "panda", None, 1.5,
            uncertainty=A.Uncertainty(inertia_scale=1.3, payload=2.0, disturbance=0.5),
            torque_limit="urdf",
        ),
        "ur5_plant_dt_log": lambda: A.track(
            "ur5", None, 1.5, model_error=0.3, dt=2e-3, plant_dt=5e-4, log_every=3,
        ),
        "panda_signals_franka": lambda: A.track(
            "panda", None, 1.0, settings=A.AfbdscSettings(robust="tanh"), torque_limit="urdf",
            sensing=A.Sensing.franka(), actuation=A.Actuation.franka(),
        ),
        "ur5_signals_mixed": lambda: A.track(
            "ur5", None, 1.0, controller="computed_torque", model_error=0.2,
            sensing=A.Sensing(q_noise=1e-4, delay=2, loss=0.05, seed=3),
            actuation=A.Actuation(delay=1, rate_limit=500.0, drop=0.05, seed=4),
        ),
    }  # fmt: skip
    for name in ("bafc", "computed_torque", "pd_gravity"):
        cases[f"ur5_{name}"] = lambda name=name: A.track(
            "ur5", None, 1.5, controller=name, model_error=0.2, disturbance=0.5
        )
    try:
        import mujoco  # noqa: F401
    except ImportError:  # pragma: no cover - the dev extra has it
        pass
    else:
        cases["ur5_mujoco"] = lambda: A.track(
            "ur5", None, 1.2, model_error=0.3, engine="mujoco", t_settle=0.5
        )
    return cases


def _result_arrays(prefix: str, result: Any, out: dict[str, np.ndarray]) -> None:
    for name in ("t", "q", "dq", "q_d", "dq_d", "tau", "theta_norm", "saturated", "q_measured",
                 "dq_measured", "tau_commanded"):  # fmt: skip
        value = getattr(result, name, None)
        if value is not None:
            out[f"{prefix}/{name}"] = np.asarray(value)
    for key, value in result.metrics.items():
        out[f"{prefix}/metrics/{key}"] = np.asarray(value)


def _table_arrays(prefix: str, table: Any, out: dict[str, np.ndarray]) -> None:
    for column in table.columns:
        if column == "wall_time_s" or column.startswith(("datetime", "duration")):
            continue  # clocks, not numbers of the runs
        values = table[column].to_numpy()
        if values.dtype.kind in "biuf":
            out[f"{prefix}/{column}"] = values
        else:
            out[f"{prefix}/{column}"] = np.asarray([str(v) for v in values])


def snapshot() -> dict[str, np.ndarray]:
    """Every number of the fixed cases, under ``case/array`` keys."""
    out: dict[str, np.ndarray] = {}
    for name, call in _track_cases().items():
        print(f"track {name}", file=sys.stderr, flush=True)
        _result_arrays(f"track/{name}", call(), out)
    print("sweep", file=sys.stderr, flush=True)
    study = A.sweep(
        "two_link", None, 1.5, runs=8, seed=3, uncertainty=STUDY,
        controllers=("afbdsc", "bafc", "computed_torque", "pd_gravity"),
        workers=1, progress=False,
    )  # fmt: skip
    _table_arrays("sweep/two_link", study.table, out)
    study = A.sweep(
        "panda", None, 1.2, runs=6, seed=1, uncertainty=STUDY, torque_limit="urdf",
        workers=1, progress=False, t_settle=0.5,
    )  # fmt: skip
    _table_arrays("sweep/panda", study.table, out)
    study = A.sweep(
        "two_link", None, 1.0, runs=6, seed=2, workers=1, progress=False, t_settle=0.5,
        uncertainty=A.Uncertainty(inertia_scale=(0.8, 1.3), q_noise=(0.0, 1e-4),
                                  sensing_delay=(0, 2), actuation_delay=(0, 2)),
        sensing=A.Sensing(loss=0.05), actuation=A.Actuation(drop=0.05, rate_limit=500.0),
        controllers=("afbdsc", "computed_torque"),
    )  # fmt: skip
    _table_arrays("sweep/two_link_signals", study.table, out)
    print("tune", file=sys.stderr, flush=True)
    tuning = A.tune(
        "two_link", None, 1.2, uncertainty=STUDY, runs=4, trials=4, torque_limit=None,
        workers=1, progress=False, seed=5,
    )  # fmt: skip
    table = tuning.table
    keep = [c for c in table.columns if c in ("number", "state", "paper") or c.startswith(
        ("param_", "error_", "tv_", "value"))]  # fmt: skip
    _table_arrays("tune/two_link", table[keep], out)
    return out


def compare(old: Path, new: Path) -> int:
    """Print every key whose array differs (or is missing); 0 if all are identical."""
    a, b = np.load(old), np.load(new)
    bad = 0
    for key in sorted(set(a.files) | set(b.files)):
        if key not in a.files or key not in b.files:
            print(f"only in {'new' if key in b.files else 'old'}: {key}")
            bad += 1
            continue
        x, y = a[key], b[key]
        same = x.shape == y.shape and x.dtype == y.dtype
        if same and x.dtype.kind == "f":
            same = bool(np.array_equal(x, y, equal_nan=True))
        elif same:
            same = bool(np.array_equal(x, y))
        if not same:
            bad += 1
            print(f"differs: {key}")
    total = len(set(a.files) | set(b.files))
    print(f"{total - bad} of {total} arrays identical to the last bit")
    return 1 if bad else 0


def main(argv: list[str] | None = None) -> int:
    """The command line: ``write FILE`` or ``compare OLD NEW``."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("write").add_argument("file", type=Path)
    both = sub.add_parser("compare")
    both.add_argument("old", type=Path)
    both.add_argument("new", type=Path)
    args = parser.parse_args(argv)
    if args.command == "compare":
        return compare(args.old, args.new)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        arrays = snapshot()
    np.savez(args.file, **arrays)  # type: ignore[arg-type]
    print(f"{len(arrays)} arrays in {args.file}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
