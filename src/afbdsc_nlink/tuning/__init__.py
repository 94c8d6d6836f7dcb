"""Tuning a controller's gains for an arm: :func:`tune` (Optuna) and its :class:`Tuning`.

The AFBDSC's and BAFC's ``AfbdscGains`` and settings, or the gains class of Slotine–Li and
sliding mode (:mod:`~afbdsc_nlink.tuning.space`).

A trial is a batched sweep of the same seeded plants; the objectives are the 95th percentile
of ``max |e|`` after ``t_settle`` over the feasible plants and the median ``TV(τ)``. Needs
the ``tune`` extra (optuna, imported only when a tune runs) beside the ``sweep`` extra. The
gains file (:mod:`~afbdsc_nlink.tuning.gains_file`) needs neither.
"""

from .gains_file import read_gains_file, spec_of_gains, write_gains_file
from .result import Tuning
from .search import tune

__all__ = ["Tuning", "read_gains_file", "spec_of_gains", "tune", "write_gains_file"]
