"""Keeping the C++ stderr of Pinocchio and urdfdom off the terminal: capture or silence it.

:func:`captured_stderr` redirects file descriptor 2 for a block and hands back what was
written (the URDF parser's reasons go into our errors); :func:`quiet_stderr` drops it.
"""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Iterator

__all__ = ["CapturedStderr", "captured_stderr", "quiet_stderr"]


class CapturedStderr:
    """What the C/C++ code wrote to file descriptor 2 inside a :func:`captured_stderr` block.

    Attributes
    ----------
    text : str
        The captured text (at most the last 64 KiB); empty until the block has ended, and
        empty if file descriptor 2 could not be redirected.
    """

    def __init__(self) -> None:
        self.text = ""


#: Most bytes of captured C++ stderr kept (the end, where the parser's last reason is).
_MAX_CAPTURED_BYTES = 65536


@contextlib.contextmanager
def captured_stderr() -> Iterator[CapturedStderr]:
    """Capture file descriptor 2 (the C++ stderr of Pinocchio/urdfdom) instead of printing it.

    fd 2 is ``dup2``-ed onto a temporary file for the duration of the block and restored
    afterwards, also on error; read ``.text`` of the yielded object after the block. Nothing
    captured is printed. The redirection is process-wide: whatever another thread writes to
    fd 2 during the block is captured too, so keep the block short.

    Yields
    ------
    CapturedStderr
    """
    import tempfile

    captured = CapturedStderr()
    with contextlib.suppress(AttributeError, OSError, ValueError):
        sys.stderr.flush()  # Python's pending output goes where it was meant to go
    try:
        saved = os.dup(2)
    except OSError:  # no fd 2 at all: nothing to capture
        yield captured
        return
    try:
        with tempfile.TemporaryFile() as tmp:
            os.dup2(tmp.fileno(), 2)
            try:
                yield captured
            finally:
                os.dup2(saved, 2)
                size = tmp.seek(0, os.SEEK_END)
                tmp.seek(max(0, size - _MAX_CAPTURED_BYTES))
                captured.text = tmp.read().decode("utf-8", errors="replace")
    finally:
        os.close(saved)


@contextlib.contextmanager
def quiet_stderr() -> Iterator[None]:
    """Silence the C++ parser's stderr; our own error says what went wrong."""
    with captured_stderr():
        yield
