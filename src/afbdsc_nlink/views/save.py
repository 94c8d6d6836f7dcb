"""Writing a figure to a file: the one way every figure of the view layer is saved.

:func:`save_figure` creates the folder and writes the file atomically (a temporary file
next to it, then ``os.replace``), so that a reader never sees half a figure and an
interrupted write leaves the previous file in place.
"""

from __future__ import annotations

import os
import secrets
from pathlib import Path

from matplotlib import rcParams
from matplotlib.figure import Figure

__all__ = ["save_figure"]


def save_figure(fig: Figure, path: str | os.PathLike[str], *, dpi: float) -> Path:
    """Write ``fig`` to ``path`` (creating its folder), atomically; return ``Path(path)``.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure, titled and laid out.
    path : path
        The file; its extension is the format (``.png``, ``.pdf``, ``.svg``, ...). Without
        one, matplotlib's ``savefig.format`` is used and its extension appended, as
        ``Figure.savefig`` does.
    dpi : float
        Resolution [dots per inch].

    Returns
    -------
    Path
        ``path``.
    """
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fmt = out.suffix[1:].lower() or str(rcParams["savefig.format"])
    target = out if out.suffix else out.with_name(f"{out.name}.{fmt}")
    tmp = target.with_name(f".{target.name}.{secrets.token_hex(4)}.tmp")
    try:
        fig.savefig(tmp, dpi=dpi, format=fmt)
        os.replace(tmp, target)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return out
