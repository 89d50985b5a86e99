"""The report's tables as text: aligned columns for the terminal, pipe tables for Markdown."""

from __future__ import annotations

from typing import Any

from spherebench.benchmarks.present.formats import columns
from spherebench.errors import did_you_mean

GROUP_HEADER = (
    "family",
    "config",
    "worlds",
    "runs",
    "success [95% CI]",
    "time ms [CI]",
    "first sol ms [CI]",
    "length ratio [CI]",
    "clearance med",
)
WORLD_HEADER = (
    "world",
    "config",
    "solved",
    "success [95% CI]",
    "time ms",
    "first sol ms",
    "length ratio",
    "clearance med",
)
COMPARISON_HEADER = (
    "family",
    "config",
    "against",
    "metric",
    "test",
    "n",
    "median ratio [CI]",
    "p",
    "p (Holm)",
    "note",
)
# the terminal prints the per-world table up to this many rows (the files always hold it)
TERMINAL_WORLD_ROWS = 60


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
    if row["success_ci"] is None:
        return f"{row['success_rate']:.0%} (one observation)"
    low, high = row["success_ci"]
    text = f"{row['success_rate']:.0%} [{_number(low, 100, 3)}, {_number(high, 100, 3)}]%"
    return text + (" of worlds" if row.get("success_unit") == "worlds" else "")


def group_cells(row: dict[str, Any]) -> tuple:
    return (
        row["family"],
        row["config"],
        row["worlds"],
        row["runs"],
        _success(row),
        _block(row["time_s"], 1000),
        _block(row["first_solution_s"], 1000),
        _block(row["length_ratio"], 1, 4),
        _number(row["clearance"]["median"]),
    )


def world_cells(row: dict[str, Any]) -> tuple:
    unsolved = {k: v for k, v in row["statuses"].items() if k != "exact"}
    solved = f"{row['solved']}/{row['runs']}"
    if unsolved:
        solved += " (" + ", ".join(f"{n} {k}" for k, n in sorted(unsolved.items())) + ")"
    return (
        row["world"],
        row["config"],
        solved,
        _success(row),
        _number(row["time_s"], 1000),
        _number(row["first_solution_s"], 1000),
        _number(row["length_ratio"], 1, 4),
        _number(row["clearance"]),
    )


def comparison_cells(row: dict[str, Any]) -> tuple:
    ratio = _number(row["median_ratio"], 1, 4)
    if row.get("ratio_ci") is not None:
        ratio += f" [{_number(row['ratio_ci'][0], 1, 4)}, {_number(row['ratio_ci'][1], 1, 4)}]"
    n = row["n"] if row.get("unit") != "runs" else f"{row['n']} vs {row['n_against']} runs"
    return (
        row["family"],
        row["config"],
        row["against"],
        row["metric"],
        row.get("test") or "-",
        n if row.get("unit") == "runs" else f"{n} worlds",
        ratio,
        _number(row["p_value"]),
        _number(row["p_holm"]),
        row.get("note") or "",
    )


def deterministic_lines(document: dict[str, Any]) -> list[str]:
    """One line naming the deterministic configurations and what that means for their intervals."""
    fixed = list(dict.fromkeys(r["config"] for r in document["groups"] if r.get("deterministic")))
    if not fixed:
        return []
    return [
        f"{', '.join(fixed)}: deterministic: the runs of one world are one observation, so success and length "
        "carry no interval over runs (over worlds they do); times vary and keep theirs"
    ]


def terminal_tables(document: dict[str, Any]) -> str:
    """What ``bench report`` prints: the groups, the worlds, then the comparisons."""
    text = columns([GROUP_HEADER] + [group_cells(r) for r in document["groups"]], left=2)
    rows = document.get("worlds") or []
    if rows and len(rows) <= TERMINAL_WORLD_ROWS:
        text += "\n\n" + columns([WORLD_HEADER] + [world_cells(r) for r in rows], left=3)
    elif rows:
        text += f"\n\nper world: {len(rows)} rows, in the --markdown, --json and --html reports"
    if document["comparisons"]:
        text += "\n\n" + columns([COMPARISON_HEADER] + [comparison_cells(r) for r in document["comparisons"]], left=5)
    else:
        against = document["against"]
        hint = did_you_mean(against, dict.fromkeys(r["config"] for r in document["groups"]))
        text += f"\n\nno comparisons: no family has runs of the reference configuration {against!r}{hint}"
    lines = deterministic_lines(document)
    if lines:
        text += "\n\n" + "\n".join(lines)
    return text


def _markdown_table(header: tuple, rows: list[tuple], numeric_from: int) -> str:
    lines = [
        "| " + " | ".join(header) + " |",
        "|" + "|".join("---" if i < numeric_from else "---:" for i in range(len(header))) + "|",
    ]
    lines += ["| " + " | ".join(str(cell).replace("|", "\\|") for cell in row) + " |" for row in rows]
    return "\n".join(lines)


def markdown(document: dict[str, Any]) -> str:
    """The report as Markdown: what was aggregated, the groups, the worlds and the comparisons."""
    sources = ", ".join(f"`{source}`" for source in document["sources"])
    parts = [
        "# Spherebench report",
        f"From {sources}. Intervals are {document['confidence']:.0%}: Wilson score intervals for success rates, "
        "percentile-bootstrap intervals for medians. Length ratio: a run's path length over its world's reference "
        "length (or the best length any planner found there).",
        *(f"> {note}" for note in document.get("notes") or []),
        "## Configurations by family",
        _markdown_table(GROUP_HEADER, [group_cells(r) for r in document["groups"]], numeric_from=2),
        *deterministic_lines(document),
        "## Per world",
        _markdown_table(WORLD_HEADER, [world_cells(r) for r in document.get("worlds") or []], numeric_from=2),
        f"## Comparisons against `{document['against']}`",
        COMPARISON_TEXT,
        _markdown_table(COMPARISON_HEADER, [comparison_cells(r) for r in document["comparisons"]], numeric_from=5)
        if document["comparisons"]
        else "No family has runs of the reference configuration.",
    ]
    return "\n\n".join(parts) + "\n"


COMPARISON_TEXT = (
    "A family of two or more worlds: Wilcoxon's signed-rank test on the per-world medians of the worlds both "
    "solved (6 worlds at least); median ratio = median over those worlds of this configuration's median over the "
    "reference's. A single world: Mann-Whitney's U over the solved runs (4 runs each at least; a deterministic "
    "configuration's lengths are one observation); median ratio = ratio of the two medians, with a bootstrap "
    "interval. Below those sizes no p-value is given. p (Holm) corrects for every comparison of the report."
)
