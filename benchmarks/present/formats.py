"""Number formats and aligned text columns, shared by every table Spherebench prints."""

from __future__ import annotations

import statistics
import sys


def median(values: list[float | None]) -> float | None:
    """The median of the values that are there (a planner may leave a field None)."""
    present = [v for v in values if v is not None]
    return statistics.median(present) if present else None


def number(value: float | None, digits: int = 3) -> str:
    """A table cell: "-" for None, whole numbers from 1000, else ``digits`` significant digits (one more from 1)."""
    if value is None:
        return "-"
    if abs(value) >= 1000:
        return f"{value:.0f}"
    return f"{value:.{digits}g}" if abs(value) < 1 else f"{value:.{digits + 1}g}"


def milliseconds(value: float | None) -> str:
    """Seconds as a table cell in milliseconds, one decimal; "-" for None."""
    return "-" if value is None else f"{value * 1000:.1f}"


def columns(rows: list[tuple], *, left: int | None = None) -> str:
    """Rows as aligned text columns, the first row a header underlined with dashes.

    The first ``left`` columns are left-aligned (all of them when None), the
    rest right-aligned, as numbers read best.

    >>> print(columns([("name", "n"), ("a", 10)], left=1))
    name   n
    ----  --
    a     10
    """
    left = len(rows[0]) if left is None else left
    widths = [max(len(str(row[i])) for row in rows) for i in range(len(rows[0]))]
    out = []
    for n, row in enumerate(rows):
        cells = [str(c).ljust(w) if i < left else str(c).rjust(w) for i, (c, w) in enumerate(zip(row, widths))]
        out.append("  ".join(cells).rstrip())
        if n == 0:
            out.append("  ".join("-" * w for w in widths))
    return "\n".join(out)


def write_stdout(text: str) -> None:
    """``text`` on stdout with one final newline, flushed (tables appear before slow work goes on)."""
    sys.stdout.write(text if text.endswith("\n") else text + "\n")
    sys.stdout.flush()
