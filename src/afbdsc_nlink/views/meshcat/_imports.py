"""meshcat and Pinocchio's meshcat visualiser, imported only when a view is asked for."""

from __future__ import annotations

import warnings
from types import ModuleType
from typing import Any

from ...errors import MissingExtraError

__all__ = ["ZMQ_WARNING", "import_meshcat"]

#: The one warning we silence: pyzmq's, raised when meshcat imports ``zmq.eventloop.ioloop``.
ZMQ_WARNING = "zmq.eventloop.ioloop is deprecated"


def import_meshcat() -> tuple[ModuleType, Any]:
    """Return ``(meshcat, pinocchio.visualize.MeshcatVisualizer)`` or raise MissingExtraError."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=ZMQ_WARNING, category=DeprecationWarning)
        try:
            import meshcat
            import meshcat.animation
            import meshcat.geometry
        except ImportError as exc:
            raise MissingExtraError(
                "The browser view needs meshcat, which is not installed (import failed: "
                f'{exc}); install the viz extra: pip install "afbdsc-nlink[viz]"'
            ) from exc
        from pinocchio.visualize import MeshcatVisualizer
    return meshcat, MeshcatVisualizer
