"""The rich display of results and scenarios in Jupyter (``_repr_html_``): a
heading, a two-column table of facts and optional sections, every piece of text
escaped, so a name such as ``<script>`` shows as text and never runs."""

from __future__ import annotations

import html
from collections.abc import Sequence

__all__ = ["block", "facts", "text"]

#: The colour of a status word: finished, or not.
_OK, _BAD = "#1a7f37", "#cf222e"


def text(value: object) -> str:
    """`value` as HTML text.

    Parameters
    ----------
    value : object
        Anything; its ``str``.

    Returns
    -------
    str
        Escaped, quotes too.
    """
    return html.escape(str(value), quote=True)


def facts(rows: Sequence[tuple[str, object]]) -> str:
    """A two-column table.

    Parameters
    ----------
    rows : sequence of (str, object)
        ``(label, value)`` rows, both escaped.

    Returns
    -------
    str
        The ``<table>``.
    """
    body = "".join(
        f'<tr><th style="text-align: left; padding-right: 1em">{text(k)}</th>'
        f'<td style="text-align: left">{text(v)}</td></tr>'
        for k, v in rows
    )
    return f"<table>{body}</table>"


def block(
    kind: str, name: str, status: str | None, ok: bool, parts: Sequence[str], sections: Sequence[tuple[str, str]] = ()
) -> str:
    """One object's display.

    Parameters
    ----------
    kind, name : str
        The heading: the class and the object's name (escaped).
    status : str or None
        A status word after the name (escaped), green if `ok`, else red.
    ok : bool
        Whether `status` is good news.
    parts : sequence of str
        HTML shown in turn, made here or by a :class:`ftsc.Table`'s ``_repr_html_``
        (so already escaped).
    sections : sequence of (str, str)
        ``(title, html)``, each folded under a ``<details>`` heading.

    Returns
    -------
    str
        A ``<div class="ftsc-repr">``.
    """
    head = f"<strong>{text(kind)}</strong> <code>{text(name)}</code>"
    if status is not None:
        head += f' — <span style="color: {_OK if ok else _BAD}; font-weight: bold">{text(status)}</span>'
    folded = "".join(f"<details><summary>{text(title)}</summary>{content}</details>" for title, content in sections)
    return f'<div class="ftsc-repr"><p>{head}</p>{"".join(parts)}{folded}</div>'
