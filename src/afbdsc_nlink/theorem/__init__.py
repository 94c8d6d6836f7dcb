"""Theorem 1 (eqs. 27–37) checked along a run: what it guarantees for the run's gains.

``certify(result)`` replays the DSC filter from the log (:mod:`.replay`), evaluates each
condition of the proof as a margin over time (:mod:`.conditions`) and returns a
:class:`Certificate`: ``holds_from``, ``r``, the ``bound`` on ``‖e‖``, ``table``, ``plot()``
and ``report()``. The layer sits above the views (its figure) and below the paper's report.
"""

from .certificate import Certificate, ErrorBound, certify
from .conditions import CONDITIONS, Condition

__all__ = ["CONDITIONS", "Certificate", "Condition", "ErrorBound", "certify"]
