"""Weight drift over 600 s on the paper's printed two-link model, with and without safeguards.

Run: python examples/long_run_drift.py   (about a minute per case on a 2-core machine)
"""

import numpy as np

import afbdsc_nlink as A

CASES = {
    "paper law (no safeguard)": A.AfbdscSettings(),
    "sigma-modification 0.01/s": A.AfbdscSettings(leakage=0.01),
    "projection ||theta_i|| <= 5": A.AfbdscSettings(theta_max=5.0),
}
TIMES = (30, 60, 150, 300, 450, 600)

print(f"{'case':>30} " + " ".join(f"{t:>6d}s" for t in TIMES) + "   max|e| after 300 s [rad]")
for name, settings in CASES.items():
    res = A.track(A.PrintedTwoLink(), A.SineReference([0.3, 0.5], 1.0), 600.0, q0=[0, 0],
                  dq0=[0, 0], model_error=0.2, disturbance=0.5, settings=settings,
                  log_every=100)  # fmt: skip
    norms = [res.theta_norm[np.searchsorted(res.t, t) - 1] for t in TIMES]
    late = np.abs(res.e[res.t >= 300]).max()
    print(f"{name:>30} " + " ".join(f"{v:7.2f}" for v in norms) + f"   {late:.2e}")
