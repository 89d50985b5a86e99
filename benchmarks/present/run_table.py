"""The comparison table ``bench run`` prints, and its notes on unsolved and failed runs."""

from __future__ import annotations

from typing import Any

from spherebench.benchmarks.present.formats import columns, median, milliseconds, number
from spherebench.benchmarks.present.sensing_table import sensing_table
from spherebench.benchmarks.running.journal import config_of


def summarize(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """One summary row per (world, configuration), in first-seen order (``planner`` holds the configuration's name)."""
    groups: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for record in records:
        groups.setdefault((record["world"], config_of(record)), []).append(record)
    rows = []
    for (world, planner), group in groups.items():
        solved = [r for r in group if r["solved"]]
        statuses: dict[str, int] = {}
        for r in group:
            statuses[r["status"]] = statuses.get(r["status"], 0) + 1
        rows.append(
            {
                "world": world,
                "planner": planner,
                "runs": len(group),
                "solved": len(solved),
                "statuses": statuses,
                "time_s": median([r["time_s"] for r in group]),
                "first_solution_s": median([r["first_solution_s"] for r in solved]),
                "length_median": median([r["path_length"] for r in solved]),
                "length_best": min((r["path_length"] for r in solved), default=None),
                "clearance_median": median([r["min_clearance"] for r in solved]),
                "expanded": median([r["expanded"] for r in group]),
                "graph_states": median([r["graph_states"] for r in group]),
                "collision_checks": median([r["collision_checks"] for r in group]),
            }
        )
    return rows


def comparison_table(records: list[dict[str, Any]], references: dict[str, float] | None = None) -> str:
    """The side-by-side table ``bench run`` prints: one row per world and configuration (a plain planner's
    configuration is named as the planner).

    Times are medians over all runs (time) or over solved runs (first
    solution); lengths and clearance over solved runs; "-" where nothing applies.
    ``references`` (world -> reference length, from the world files): when
    given, a column of each median length over its world's reference.
    Sensing runs (``bench run --sensing``) get ``sensing_table``, with its own columns (docs/sensing.md).
    """
    if any(r.get("sensing_radius") is not None for r in records):
        return sensing_table(records, references)
    references = references or {}
    header = (
        "world",
        "config",
        "solved",
        "time ms",
        "first sol ms",
        "length med",
        "length best",
        "clearance med",
        "expanded/states",
        "checks",
    )
    lines: list[tuple[str, ...]] = [header]
    for row in summarize(records):
        unsolved = {k: v for k, v in row["statuses"].items() if k != "exact"}
        solved = f"{row['solved']}/{row['runs']}"
        if unsolved:
            solved += " (" + ", ".join(f"{n} {k}" for k, n in sorted(unsolved.items())) + ")"
        work = row["expanded"] if row["expanded"] is not None else row["graph_states"]
        lines.append(
            (
                row["world"],
                row["planner"],
                solved,
                milliseconds(row["time_s"]),
                milliseconds(row["first_solution_s"]),
                number(row["length_median"]),
                number(row["length_best"]),
                number(row["clearance_median"]),
                "-" if work is None else f"{work:.0f}",
                f"{row['collision_checks']:.0f}",
            )
        )
    if references:
        lines[0] = lines[0][:7] + ("length / ref",) + lines[0][7:]
        for n, row in enumerate(summarize(records), start=1):
            reference, median = references.get(row["world"]), row["length_median"]
            ratio = "-" if reference is None or median is None else f"{median / reference:.4f}"
            lines[n] = lines[n][:7] + (ratio,) + lines[n][7:]
    return columns(lines, left=3)


def unsolved_notes(records: list[dict[str, Any]]) -> list[str]:
    """Plain sentences for every planner that solved nothing on a world (errors have ``error_lines``)."""
    notes = []
    for row in summarize(records):
        statuses = ", ".join(f"{n} {k}" for k, n in sorted(row["statuses"].items()))
        if row["solved"] == 0 and not row["statuses"].get("error"):
            notes.append(f"note: {row['planner']} found no path on {row['world']} in {row['runs']} runs ({statuses})")
    return notes


def error_lines(records: list[dict[str, Any]]) -> list[str]:
    """One line per configuration with runs that ended in ``error``: how many, and the first message."""
    by_planner: dict[str, list[dict[str, Any]]] = {}
    for record in records:
        by_planner.setdefault(config_of(record), []).append(record)
    lines = []
    for planner, group in by_planner.items():
        errors = [r for r in group if r["status"] == "error"]
        if errors:
            first = (errors[0].get("message") or "no message").replace("\r", "\\r").replace("\n", "\\n")
            lines.append(
                f"error: {planner}: {len(errors)} of {len(group)} runs ended in error; "
                f"first ({errors[0]['world']}, run {errors[0]['run']}): {first}"
            )
    return lines
