"""The results layer: a run's logged time series and its metrics (``docs/protocol.md``)."""

from .metric_set import Metrics
from .metrics import METRIC_NAMES, MetricsStream, compute_metrics, metric_names
from .result import TrackingResult

__all__ = [
    "METRIC_NAMES", "Metrics", "MetricsStream", "TrackingResult", "compute_metrics", "metric_names",
]  # fmt: skip
