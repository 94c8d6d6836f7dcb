"""The results layer: a run's logged time series and its metrics (``docs/protocol.md``)."""

from .metric_set import Metrics
from .metrics import METRIC_NAMES, MetricsStream, compute_metrics, metric_names
from .result import TrackingResult
from .task_metrics import TASK_METRICS, frame_errors, task_metrics, task_metrics_of_log

__all__ = [
    "METRIC_NAMES", "Metrics", "MetricsStream", "TrackingResult", "compute_metrics", "metric_names",
    "TASK_METRICS", "frame_errors", "task_metrics", "task_metrics_of_log",
]  # fmt: skip
