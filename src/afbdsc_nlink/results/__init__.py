"""The results layer: a run's logged time series and its metrics (``docs/protocol.md``)."""

from .metrics import MetricsStream, compute_metrics, metric_names
from .result import TrackingResult

__all__ = ["MetricsStream", "TrackingResult", "compute_metrics", "metric_names"]
