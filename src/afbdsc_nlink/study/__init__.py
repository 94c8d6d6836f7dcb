"""Robustness studies: :func:`sweep` over an :class:`Uncertainty`, a :class:`Study` table.

The simulation is the one loop of :mod:`afbdsc_nlink.sim.loop` (a run is a batch of one); this
layer samples the plants, cuts the runs into batches, runs them here, in processes or on Dask,
and gathers the table. The
table needs the ``sweep`` extra (pandas, pyarrow, tqdm; dask[distributed] for a cluster).
"""

from ..sim.uncertainty import Uncertainty
from .batches import BatchTask, run_batch
from .study import Study
from .summary_text import summary_markdown
from .sweep import sweep

__all__ = ["BatchTask", "Study", "Uncertainty", "run_batch", "summary_markdown", "sweep"]
