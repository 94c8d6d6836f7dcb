"""Writing a figure to a file: the one way every figure of the view layer is saved.

:func:`save_figure` creates the folder and writes the file atomically (a temporary file
next to it, then ``os.replace``), so that a reader never sees half a figure and an
interrupted write leaves the previous file in place. The format is the path's suffix:
``.png`` (raster, at ``dpi``), ``.pdf`` or ``.svg`` (vector: ``dpi`` only sets the
resolution of any embedded image). The figure's title, on one line, is written into the
file's metadata (``Title``), so that a figure in a report says what it was drawn under
even when cropped, and a test can read it.
"""

from __future__ import annotations

import os
import secrets
from pathlib import Path

from matplotlib import rcParams
from matplotlib.figure import Figure

from .._validate import number
from ..errors import InvalidInputError
from .conditions import one_line

__all__ = ["DEFAULT_DPI", "FORMATS", "save_figure"]

#: Resolution of every written figure unless a ``dpi`` is given [dots per inch].
DEFAULT_DPI = 150.0
#: The formats a figure is written in, by the path's suffix.
FORMATS = ("png", "pdf", "svg")


def save_figure(fig: Figure, path: str | os.PathLike[str], *, dpi: float = DEFAULT_DPI) -> Path:
    """Write ``fig`` to ``path`` (creating its folder), atomically; return the file written.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure, titled and laid out.
    path : path
        The file; its suffix is the format, one of :data:`FORMATS` (``.png``, ``.pdf``,
        ``.svg``, any case). Without a suffix, matplotlib's ``savefig.format`` is used and
        its suffix appended, as ``Figure.savefig`` does.
    dpi : float
        Resolution [dots per inch], > 0 (default :data:`DEFAULT_DPI`).

    Returns
    -------
    Path
        The file written (``path``, with the suffix appended if it had none).

    Raises
    ------
    InvalidInputError
        A suffix that is not one of :data:`FORMATS`, or a ``dpi`` that is not a number > 0.
    """
    dpi = number("dpi", dpi, minimum=0.0)
    out = Path(path)
    fmt = out.suffix[1:].lower() or str(rcParams["savefig.format"])
    if fmt not in FORMATS:
        raise InvalidInputError(
            f"{out}: cannot write a figure as {fmt!r}; the suffix must be one of "
            f"{', '.join('.' + f for f in FORMATS)}"
        )
    target = out if out.suffix else out.with_name(f"{out.name}.{fmt}")
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = target.with_name(f".{target.name}.{secrets.token_hex(4)}.tmp")
    try:
        title = one_line(fig.get_suptitle())
        fig.savefig(tmp, dpi=dpi, format=fmt, metadata={"Title": title} if title else None)
        os.replace(tmp, target)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return target
