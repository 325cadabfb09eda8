"""Notebook displays: compact HTML tables of icrgraph's results (``_repr_html_``)."""

from __future__ import annotations

import html
from collections.abc import Sequence

__all__ = ["html_table"]


def html_table(title: str, rows: Sequence[Sequence[str]],
               header: Sequence[str] | None = None) -> str:
    """Return an HTML table with a caption, every cell escaped.

    Parameters
    ----------
    title : str
        The caption.
    rows : sequence of sequence of str
        The cells.
    header : sequence of str, optional
        The column heads.

    Returns
    -------
    str
        An HTML table, its text escaped.

    Examples
    --------
    >>> html_table("a <b>", [("x", "1")])
    '<table><caption>a &lt;b&gt;</caption><tr><td>x</td><td>1</td></tr></table>'
    """
    cells = "".join("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in row)
                    + "</tr>" for row in rows)
    head = ("<tr>" + "".join(f"<th>{html.escape(str(h))}</th>" for h in header) + "</tr>"
            if header else "")
    return f"<table><caption>{html.escape(title)}</caption>{head}{cells}</table>"
