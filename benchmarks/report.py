"""Turn benchmark records into the comparison table, the results JSON and CSV."""

from __future__ import annotations

import csv
import io
import json
import platform
import statistics
import sys
from collections.abc import Iterable
from importlib import metadata
from typing import Any

import toolkit
from benchmarks.runner import WorldEntry
from toolkit.validity import COMPILED

RESULTS_FORMAT = "spherebench-results/1"

# CSV columns: every scalar field of a run record (paths and histories stay in the JSON)
CSV_FIELDS = (
    "world",
    "planner",
    "run",
    "seed",
    "status",
    "solved",
    "time_s",
    "solve_time_s",
    "first_solution_s",
    "path_length",
    "min_clearance",
    "mean_state_clearance",
    "goal_distance",
    "expanded",
    "graph_states",
    "collision_checks",
    "waypoints",
    "params",
    "message",
)


def environment() -> dict[str, Any]:
    """Versions and machine, recorded with every results file.

    When the runs went to a Dask cluster (``bench run --scheduler``), ``cluster``
    holds its scheduler and its workers (address, host, nthreads).
    """
    from benchmarks.cluster import environment_entry  # imports no Dask

    def version(package: str) -> str:
        try:
            return metadata.version(package)
        except metadata.PackageNotFoundError:
            return "not installed"

    found: dict[str, Any] = {
        "python": platform.python_version(),
        "ompl": version("ompl"),
        "numpy": version("numpy"),
        "python-fcl": version("python-fcl"),
        "trimesh": version("trimesh"),
        "spherebench": toolkit.__version__,
        "core": "compiled" if COMPILED else "pure Python",
        "platform": platform.platform(),
        "host": platform.node(),
        "cpu": _cpu_name(),
    }
    cluster = environment_entry()
    if cluster is not None:
        found["cluster"] = cluster
    return found


def _cpu_name() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as info:
            for line in info:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def results_document(
    records: list[dict[str, Any]],
    worlds: list[WorldEntry],
    settings: dict[str, Any],
    *,
    interrupted: bool = False,
    not_run: int = 0,
) -> dict[str, Any]:
    """The contract's results document (section 6)."""
    document = {
        "format": RESULTS_FORMAT,
        "settings": settings,
        "environment": environment(),
        "worlds": [{"name": e.world.name, "file": e.file, "data": e.world.to_dict()} for e in worlds],
        "runs": records,
    }
    if interrupted:
        document["interrupted"] = {"runs_not_finished": not_run}
    return document


def results_json(document: dict[str, Any]) -> str:
    return json.dumps(document, indent=1, allow_nan=False) + "\n"


def results_csv(records: Iterable[dict[str, Any]]) -> str:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=CSV_FIELDS, extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    for record in records:
        row = {k: ("" if record.get(k) is None else record.get(k)) for k in CSV_FIELDS}
        row["params"] = json.dumps(record.get("params") or {}, sort_keys=True)
        writer.writerow(row)
    return buffer.getvalue()


# --------------------------------------------------------------------------- the table


def _median(values: list[float | None]) -> float | None:
    """The median of the values that are there (a planner may leave a field None)."""
    present = [v for v in values if v is not None]
    return statistics.median(present) if present else None


def summarize(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """One summary row per (world, planner), in first-seen order."""
    groups: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for record in records:
        groups.setdefault((record["world"], record["planner"]), []).append(record)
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
                "time_s": _median([r["time_s"] for r in group]),
                "first_solution_s": _median([r["first_solution_s"] for r in solved]),
                "length_median": _median([r["path_length"] for r in solved]),
                "length_best": min((r["path_length"] for r in solved), default=None),
                "clearance_median": _median([r["min_clearance"] for r in solved]),
                "expanded": _median([r["expanded"] for r in group]),
                "graph_states": _median([r["graph_states"] for r in group]),
                "collision_checks": _median([r["collision_checks"] for r in group]),
            }
        )
    return rows


def _fmt(value: float | None, digits: int = 3) -> str:
    if value is None:
        return "-"
    if abs(value) >= 1000:
        return f"{value:.0f}"
    return f"{value:.{digits}g}" if abs(value) < 1 else f"{value:.{digits + 1}g}"


def _ms(value: float | None) -> str:
    return "-" if value is None else f"{value * 1000:.1f}"


def comparison_table(records: list[dict[str, Any]], references: dict[str, float] | None = None) -> str:
    """The side-by-side table ``bench run`` prints: one row per world and planner.

    Times are medians over all runs (time) or over solved runs (first
    solution); lengths and clearance over solved runs; "-" where nothing applies.
    ``references`` (world -> reference length, from the world files): when
    given, a column of each median length over its world's reference.
    Sensing runs (``bench run --sensing``) get ``benchmarks.sensing_runs.sensing_table``.
    """
    if any(r.get("sensing_radius") is not None for r in records):
        from benchmarks.sensing_runs import sensing_table  # bench run --sensing: its own columns (docs/sensing.md)

        return sensing_table(records, references)
    references = references or {}
    header = (
        "world",
        "planner",
        "solved",
        "time ms",
        "first sol ms",
        "length med",
        "length best",
        "clearance med",
        "expanded/states",
        "checks",
    )
    lines = [header]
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
                _ms(row["time_s"]),
                _ms(row["first_solution_s"]),
                _fmt(row["length_median"]),
                _fmt(row["length_best"]),
                _fmt(row["clearance_median"]),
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
    sys.stdout.write(text if text.endswith("\n") else text + "\n")
    sys.stdout.flush()


def unsolved_notes(records: list[dict[str, Any]]) -> list[str]:
    """Plain sentences for every planner that solved nothing on a world (errors have ``error_lines``)."""
    notes = []
    for row in summarize(records):
        statuses = ", ".join(f"{n} {k}" for k, n in sorted(row["statuses"].items()))
        if row["solved"] == 0 and not row["statuses"].get("error"):
            notes.append(f"note: {row['planner']} found no path on {row['world']} in {row['runs']} runs ({statuses})")
    return notes


def error_lines(records: list[dict[str, Any]]) -> list[str]:
    """One line per planner with runs that ended in ``error``: how many, and the first message."""
    by_planner: dict[str, list[dict[str, Any]]] = {}
    for record in records:
        by_planner.setdefault(record["planner"], []).append(record)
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
