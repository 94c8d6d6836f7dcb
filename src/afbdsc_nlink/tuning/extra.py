"""The ``tune`` extra: Optuna, imported only when a tune runs."""

from __future__ import annotations

from typing import Any

from ..errors import MissingExtraError

__all__ = ["require_tune_extra"]


def require_tune_extra() -> Any:
    """``optuna``, or a :class:`MissingExtraError` naming the extra to install."""
    try:
        import optuna
    except ImportError as exc:
        raise MissingExtraError(
            f"tuning needs the 'tune' extra ({exc.name or 'optuna'} is missing): "
            'pip install "afbdsc-nlink[tune]"'
        ) from exc
    return optuna
