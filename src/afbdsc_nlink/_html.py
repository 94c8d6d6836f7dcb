"""The small HTML tables a notebook shows for a robot, a result and a study (``_repr_html_``)."""

from __future__ import annotations

import html
from collections.abc import Sequence

__all__ = ["html_table"]


def html_table(title: str, rows: Sequence[tuple[str, str]]) -> str:
    """A two-column table of ``(label, text)`` rows headed by ``title``, every text escaped."""
    body = "".join(
        f"<tr><th style='text-align:left'>{html.escape(k)}</th>"
        f"<td style='text-align:left'>{html.escape(v)}</td></tr>"
        for k, v in rows
    )
    caption = f"<caption style='text-align:left'><b>{html.escape(title)}</b></caption>"
    return f"<table>{caption}{body}</table>"
