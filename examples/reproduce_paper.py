"""Reproduce Figs. 4, 5 and 6 of the AFBDSC paper (IEEE Access, 2022) and print the verdicts.

Run ``python examples/reproduce_paper.py [out_dir]`` (default
``afbdsc-out/examples/reproduce_paper``); the report is ``<out_dir>/report.md``.
"""

import sys

from afbdsc_nlink.paper import reproduce

out = sys.argv[1] if len(sys.argv) > 1 else "afbdsc-out/examples/reproduce_paper"
report = reproduce(out)  # both models, all cases, 20 s each; figures, metrics.json, report.md
for v in report.verdicts:
    print(f"{v.claim} on {v.model:8s}: {'holds' if v.holds else 'does not hold'} ({v.evidence})")
print(f"{report.out_dir}/report.md written in {report.run_time_s:.1f} s")
