"""Weight drift over 600 s on the paper's printed two-link model, with and without safeguards.

Run: python examples/long_run_drift.py   (600 s simulated per case; it writes nothing, each case
prints its own wall time)

Each run shows a progress bar on stderr and ends with a one-line summary; the table of the
weight norms ``||theta||`` at a few times comes at the end.
"""

import time

import numpy as np

import afbdsc_nlink as A
from afbdsc_nlink.progress import progress_bar

CASES = {
    "paper law (no safeguard)": A.AfbdscSettings(),
    "sigma-modification 0.01/s": A.AfbdscSettings(leakage=0.01),
    "projection ||theta_i|| <= 5": A.AfbdscSettings(theta_max=5.0),
}
TIMES = (30, 60, 150, 300, 450, 600)

rows = []
for i, (name, settings) in enumerate(CASES.items(), start=1):
    start = time.perf_counter()
    res = A.track(A.PrintedTwoLink(), A.SineReference([0.3, 0.5], 1.0), 600.0, q0=[0, 0],
                  dq0=[0, 0], model_error=0.2, disturbance=0.5, settings=settings,
                  log_every=100, progress=progress_bar(f"{i}/{len(CASES)} {name:>28}"))  # fmt: skip
    norms = [res.theta_norm[np.searchsorted(res.t, t) - 1] for t in TIMES]
    late = np.abs(res.e[res.t >= 300]).max()
    print(
        f"{i}/{len(CASES)} {name}: done in {time.perf_counter() - start:.0f} s; "
        f"||theta|| {norms[0]:.2f} at {TIMES[0]} s -> {norms[-1]:.2f} at {TIMES[-1]} s, "
        f"max|e| after 300 s {late:.2e} rad",
        flush=True,
    )
    rows.append((name, norms, late))

print()
print(f"{'case':>30} " + " ".join(f"{t:>6d}s" for t in TIMES) + "   max|e| after 300 s [rad]")
for name, norms, late in rows:
    print(f"{name:>30} " + " ".join(f"{v:7.2f}" for v in norms) + f"   {late:.2e}")
