"""The report's tables as text: aligned columns for the terminal, pipe tables for Markdown."""

from __future__ import annotations

from typing import Any

from spherebench.benchmarks.present.formats import columns
from spherebench.errors import did_you_mean

GROUP_HEADER = (
    "family",
    "planner",
    "worlds",
    "runs",
    "success [95% CI]",
    "time ms [CI]",
    "first sol ms [CI]",
    "length ratio [CI]",
    "clearance med",
)
COMPARISON_HEADER = ("family", "planner", "against", "metric", "n", "median ratio", "p", "p (Holm)")


def _number(value: float | None, scale: float = 1.0, digits: int = 3) -> str:
    """``digits`` significant digits, but never an exponent for a large number (1002, not 1e+03)."""
    if value is None:
        return "-"
    scaled = value * scale
    return f"{scaled:.0f}" if abs(scaled) >= 10**digits else f"{scaled:.{digits}g}"


def _block(block: dict[str, Any], scale: float = 1.0, digits: int = 3) -> str:
    """``median [low, high]`` of a median block."""
    if block["median"] is None:
        return "-"
    text = _number(block["median"], scale, digits)
    if block["ci"] is not None:
        text += f" [{_number(block['ci'][0], scale, digits)}, {_number(block['ci'][1], scale, digits)}]"
    return text


def _success(row: dict[str, Any]) -> str:
    low, high = row["success_ci"] or (None, None)
    return f"{row['success_rate']:.0%} [{_number(low, 100, 3)}, {_number(high, 100, 3)}]%"


def group_cells(row: dict[str, Any]) -> tuple:
    return (
        row["family"],
        row["planner"],
        row["worlds"],
        row["runs"],
        _success(row),
        _block(row["time_s"], 1000),
        _block(row["first_solution_s"], 1000),
        _block(row["length_ratio"], 1, 4),
        _number(row["clearance"]["median"]),
    )


def comparison_cells(row: dict[str, Any]) -> tuple:
    return (
        row["family"],
        row["planner"],
        row["against"],
        row["metric"],
        row["n"],
        _number(row["median_ratio"], 1, 4),
        _number(row["p_value"]),
        _number(row["p_holm"]),
    )


def terminal_tables(document: dict[str, Any]) -> str:
    """What ``bench report`` prints: the groups, then the paired comparisons."""
    text = columns([GROUP_HEADER] + [group_cells(r) for r in document["groups"]], left=2)
    if document["comparisons"]:
        text += "\n\n" + columns([COMPARISON_HEADER] + [comparison_cells(r) for r in document["comparisons"]], left=4)
    else:
        against = document["against"]
        hint = did_you_mean(against, dict.fromkeys(r["planner"] for r in document["groups"]))
        text += f"\n\nno paired comparisons: no family has runs of the reference planner {against!r}{hint}"
    return text


def _markdown_table(header: tuple, rows: list[tuple], numeric_from: int) -> str:
    lines = [
        "| " + " | ".join(header) + " |",
        "|" + "|".join("---" if i < numeric_from else "---:" for i in range(len(header))) + "|",
    ]
    lines += ["| " + " | ".join(str(cell).replace("|", "\\|") for cell in row) + " |" for row in rows]
    return "\n".join(lines)


def markdown(document: dict[str, Any]) -> str:
    """The report as Markdown: what was aggregated, the groups and the comparisons."""
    sources = ", ".join(f"`{source}`" for source in document["sources"])
    parts = [
        "# Spherebench report",
        f"From {sources}. Intervals are {document['confidence']:.0%}: Wilson score intervals for success rates, "
        "percentile-bootstrap intervals for medians. Length ratio: a run's path length over its world's reference "
        "length (or the best length any planner found there).",
        "## Planners by family",
        _markdown_table(GROUP_HEADER, [group_cells(r) for r in document["groups"]], numeric_from=2),
        f"## Paired comparisons against `{document['against']}`",
        "On the worlds both planners solved: Wilcoxon's signed-rank test on the per-world medians; "
        "median ratio = median over those worlds of this planner's median over the reference's; "
        "p (Holm) corrects for testing every planner of a family on the same metric.",
        _markdown_table(COMPARISON_HEADER, [comparison_cells(r) for r in document["comparisons"]], numeric_from=4)
        if document["comparisons"]
        else "No family has runs of the reference planner.",
    ]
    return "\n\n".join(parts) + "\n"
