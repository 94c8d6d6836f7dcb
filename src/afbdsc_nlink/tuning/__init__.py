"""Tuning the AFBDSC's gains for an arm: :func:`tune` (Optuna) and its :class:`Tuning`.

A trial is a batched sweep of the same seeded plants; the objectives are the 95th percentile
of ``max |e|`` after ``t_settle`` over the feasible plants and the median ``TV(τ)``. Needs
the ``tune`` extra (optuna, imported only when a tune runs) beside the ``sweep`` extra. The
gains file (:mod:`~afbdsc_nlink.tuning.gains_file`) needs neither.
"""

from .gains_file import read_gains_file, write_gains_file
from .result import Tuning
from .search import tune

__all__ = ["Tuning", "read_gains_file", "tune", "write_gains_file"]
