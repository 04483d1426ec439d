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
    """`value` as HTML text: ``str(value)`` escaped (quotes too)."""
    return html.escape(str(value), quote=True)


def facts(rows: Sequence[tuple[str, object]]) -> str:
    """A table of ``(label, value)`` rows, both escaped."""
    body = "".join(
        f'<tr><th style="text-align: left; padding-right: 1em">{text(k)}</th>'
        f'<td style="text-align: left">{text(v)}</td></tr>'
        for k, v in rows
    )
    return f"<table>{body}</table>"


def block(
    kind: str, name: str, status: str | None, ok: bool, parts: Sequence[str], sections: Sequence[tuple[str, str]] = ()
) -> str:
    """One object's display: ``kind name — status`` as the heading, then `parts`
    (HTML made here: :func:`facts`, a :class:`ftsc.Table`'s ``_repr_html_``), then
    each ``(title, html)`` of `sections` folded under a ``<details>`` heading."""
    head = f"<strong>{text(kind)}</strong> <code>{text(name)}</code>"
    if status is not None:
        head += f' — <span style="color: {_OK if ok else _BAD}; font-weight: bold">{text(status)}</span>'
    folded = "".join(f"<details><summary>{text(title)}</summary>{content}</details>" for title, content in sections)
    return f'<div class="ftsc-repr"><p>{head}</p>{"".join(parts)}{folded}</div>'
