"""The library's logger: ``logging.getLogger("afbdsc_nlink")``, and one per module under it.

The library reports progress and what it did through these loggers (INFO: a tune's trials,
where an animation is served; DEBUG: details), never by printing. It installs no handler but
a :class:`logging.NullHandler`: an application shows the messages by configuring logging
(``logging.basicConfig(level=logging.INFO)``), and the command line does so itself (``-v``
for DEBUG, ``--quiet`` for warnings only).
"""

from __future__ import annotations

import logging

__all__ = ["LOGGER_NAME", "get_logger"]

#: The name of the library's logger; every module's logger is a child of it.
LOGGER_NAME = "afbdsc_nlink"

logging.getLogger(LOGGER_NAME).addHandler(logging.NullHandler())


def get_logger(module: str) -> logging.Logger:
    """The logger of ``module`` (its ``__name__``, e.g. ``"afbdsc_nlink.tuning.search"``)."""
    if module != LOGGER_NAME and not module.startswith(LOGGER_NAME + "."):
        module = f"{LOGGER_NAME}.{module}"
    return logging.getLogger(module)
