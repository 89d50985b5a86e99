"""What the HTML report's modules share: escaping for HTML, plotly strings and inline JSON; colours; figures as data."""

from __future__ import annotations

import html
import json
from typing import Any

import plotly.graph_objects as go

# --------------------------------------------------------------------------- escaping


def text(value: Any) -> str:
    """A value as HTML text (and attribute value): every ``<``, ``>``, ``&`` and quote escaped."""
    return html.escape(str(value), quote=True)


def plotly_text(value: Any) -> str:
    """A value for one of plotly's strings (titles, names, ticks, hover), which read pseudo-HTML.

    plotly turns ``&lt;``, ``&gt;`` and ``&amp;`` back into characters once, so
    the string is shown as written, tags and all.
    """
    return html.escape(str(value), quote=False)


def data_json(data: Any) -> str:
    """``data`` as JSON safe inside a ``<script>`` element: no ``<``, ``>`` or ``&`` (``\\u`` escapes).

    ``json.loads`` (or the page's ``JSON.parse``) of the result gives ``data`` back.
    """
    encoded = json.dumps(data, ensure_ascii=True, allow_nan=False, separators=(",", ":"))
    return encoded.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


def hex_color(color: tuple[float, ...]) -> str:
    return "#" + "".join(f"{round(c * 255):02x}" for c in color[:3])


def rgba(color: tuple[float, ...]) -> str:
    r, g, b = (round(c * 255) for c in color[:3])
    return f"rgba({r},{g},{b},{color[3] if len(color) > 3 else 1})"


def figure_json(figure: go.Figure) -> dict[str, Any]:
    """A figure as plain JSON data; the default template is left to plotly.js (it is the same every time)."""
    data = json.loads(figure.to_json())
    data["layout"].pop("template", None)
    return data
