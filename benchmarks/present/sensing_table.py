"""The table of a sensing benchmark (``bench run --sensing``, docs/sensing.md)."""

from __future__ import annotations

from typing import Any

from spherebench.benchmarks.present.formats import columns, median, milliseconds, number


def sensing_table(records: list[dict[str, Any]], references: dict[str, float] | None = None) -> str:
    """The table of a sensing benchmark: one row per world and planner.

    ``reached`` counts the runs that reached the goal; replans and the planning times
    are medians over all runs; the travelled length and its ratio to the same
    planner's path on the whole world (``travelled / full``) are medians over the
    runs that reached the goal; ``length / ref`` divides the median by the world's
    ``reference`` when the world file has one.
    """
    references = references or {}
    groups: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for record in records:
        groups.setdefault((record["world"], record.get("config") or record["planner"]), []).append(record)
    header = [
        "world",
        "config",
        "reached",
        "time ms",
        "replans",
        "plan ms total",
        "plan ms max",
        "travelled med",
        "travelled / full",
        "clearance med",
        "checks",
    ]
    if references:
        header.insert(9, "length / ref")
    lines: list[tuple] = [tuple(header)]
    for (world, planner), group in groups.items():
        solved = [r for r in group if r["solved"]]
        statuses: dict[str, int] = {}
        for r in group:
            statuses[r["status"]] = statuses.get(r["status"], 0) + 1
        unsolved = {k: v for k, v in statuses.items() if k != "exact"}
        reached = f"{len(solved)}/{len(group)}"
        if unsolved:
            reached += " (" + ", ".join(f"{n} {k}" for k, n in sorted(unsolved.items())) + ")"
        length = median([r["path_length"] for r in solved])
        ratios = [
            # a world whose start is at its goal has full-knowledge length 0: no ratio
            r["path_length"] / r["full_knowledge_length"]
            for r in solved
            if r.get("full_knowledge_length")
        ]
        replans = median([r.get("replans") for r in group])
        checks = median([r["collision_checks"] for r in group])
        row = [
            world,
            planner,
            reached,
            milliseconds(median([r["time_s"] for r in group])),
            "-" if replans is None else f"{replans:g}",
            milliseconds(median([r.get("planning_time_total_s") for r in group])),
            milliseconds(median([r.get("planning_time_max_s") for r in group])),
            number(length),
            "-" if not ratios else f"{median(list(ratios)):.4f}",
            number(median([r["min_clearance"] for r in solved])),
            "-" if checks is None else f"{checks:.0f}",
        ]
        if references:
            reference = references.get(world)
            row.insert(9, "-" if reference is None or length is None else f"{length / reference:.4f}")
        lines.append(tuple(row))
    return columns(lines, left=3)
