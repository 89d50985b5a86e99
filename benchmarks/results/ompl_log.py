"""Benchmark results as an OMPL benchmark log, for OMPL's tools and Planner Arena.

The format is the one ``ompl::tools::Benchmark::saveResultsToStream`` writes
(OMPL 2.0.1) and ``ompl_benchmark_statistics`` (installed with the ompl
package) reads into the SQLite database Planner Arena opens::

    ompl_benchmark_statistics out.log -d out.db

One log holds one *experiment* (OMPL's word for one problem), so a log is
one world: a header (library and version, experiment name and properties,
host, date, the set-up text, the CPU, seed, time limit, runs per planner,
total time, the ``status`` enum), then one block per configuration (planner), A* included:
its parameters as "common properties", the run properties and one line per
run, and for anytime planners a progress block (best cost over time).

Every planner gets the same run properties (``RUN_PROPERTIES``); a value that
does not apply is left empty, which the reader stores as NULL.  Statuses use
OMPL's ``PlannerStatus`` numbering, so databases built from these logs and
from OMPL's own agree.  Planner names are the toolkit's (``astar``,
``rrtstar``, ...), not OMPL's ``geometric_RRTstar``, so they match the
results file.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from datetime import datetime
from pathlib import Path
from typing import Any

from spherebench.errors import UsageError
from spherebench.files import write_atomic

LIBRARY = "Spherebench"

# OMPL's PlannerStatus values, in order (index = stored value).  OMPL 2.0.1's
# own log names the last two "Unknown status"; these are their real meanings.
STATUS_NAMES = (
    "Unknown status",
    "Invalid start",
    "Invalid goal",
    "Unrecognized goal type",
    "Timeout",
    "Approximate solution",
    "Exact solution",
    "Crash",
    "Abort",
    "Infeasible",
)
STATUS_CODES = {
    "invalid_start": 1,
    "invalid_goal": 2,
    "timeout": 4,
    "approximate": 5,
    "exact": 6,
    "error": 7,
    "infeasible": 9,
}


def _status_code(record: dict[str, Any]) -> int:
    return STATUS_CODES.get(str(record.get("status")), 0)


def _solved(record: dict[str, Any], value: Any) -> Any:
    return value if record.get("solved") else None


def _segments(record: dict[str, Any]) -> int | None:
    waypoints = record.get("waypoints")
    return waypoints - 1 if record.get("solved") and waypoints else None


def _solve_time(record: dict[str, Any]) -> Any:
    """OMPL's "time": the seconds inside solve(); a run that never reached its search has none of its own."""
    solve_time = record.get("solve_time_s")
    return solve_time if solve_time is not None else record.get("time_s")


# (name, SQL type, value from a contract record); names as OMPL spells the
# ones it shares ("time", "solved", "solution length", "graph states", ...),
# with OMPL's meaning: "time" is the time inside solve() and "solution
# clearance" the mean clearance of the path's states, as ompl.tools.Benchmark
# writes them, so a Planner Arena database mixing both compares like with
# like.  Spherebench's own measures go under their own names.
RUN_PROPERTIES: tuple[tuple[str, str, Callable[[dict[str, Any]], Any]], ...] = (
    ("time", "REAL", _solve_time),
    ("run time", "REAL", lambda r: r.get("time_s")),
    # the seconds of the set-up kept between runs, on the run that built it (empty on the others)
    ("setup time", "REAL", lambda r: r.get("setup_s")),
    ("solved", "BOOLEAN", lambda r: bool(r.get("solved"))),
    ("status", "ENUM", _status_code),
    ("approximate solution", "BOOLEAN", lambda r: r.get("status") == "approximate"),
    # every recorded solution was re-proven with the exact closed-form rule
    ("correct solution", "BOOLEAN", lambda r: True if r.get("solved") else None),
    ("solution length", "REAL", lambda r: _solved(r, r.get("path_length"))),
    ("solution clearance", "REAL", lambda r: _solved(r, r.get("mean_state_clearance"))),
    ("minimum clearance", "REAL", lambda r: _solved(r, r.get("min_clearance"))),
    ("solution segments", "INTEGER", _segments),
    ("best cost", "REAL", lambda r: _solved(r, r.get("path_length"))),  # the objective is path length
    ("first solution time", "REAL", lambda r: r.get("first_solution_s")),
    ("goal distance", "REAL", lambda r: _solved(r, r.get("goal_distance"))),
    ("graph states", "INTEGER", lambda r: r.get("graph_states")),
    ("expanded states", "INTEGER", lambda r: r.get("expanded")),
    ("collision checks", "INTEGER", lambda r: r.get("collision_checks")),
    ("seed", "INTEGER", lambda r: r.get("seed")),
)
# progress samples are "best cost,time," in this order (OMPL sorts them by name)
PROGRESS_PROPERTIES = (("best cost", "REAL"), ("time", "REAL"))


def _value(value: Any, kind: str) -> str:
    """A value as the log spells it: booleans 0/1, full-precision reals, empty for none."""
    if value is None:
        return ""
    if kind == "BOOLEAN":
        return "1" if value else "0"
    if kind in ("INTEGER", "ENUM"):
        return str(int(value))
    number = float(value)
    return repr(number) if math.isfinite(number) else ""


def _one_line(text: Any) -> str:
    """Text safe inside one line of the log (the reader splits on newlines, "; " and " = ")."""
    return " ".join(str(text).split()).replace("; ", ", ").replace(" = ", ": ")


def _progress_line(history: list[list[float]] | None) -> str:
    samples = []
    seen: set[float] = set()
    for time_s, cost in history or []:
        # the reader keys samples by (run, time): a repeated time would be dropped with a warning
        if time_s in seen:
            continue
        seen.add(time_s)
        samples.append(f"{_value(cost, 'REAL')},{_value(time_s, 'REAL')},")
    return "".join(sample + ";" for sample in samples)


def _world_entry(document: dict[str, Any], world: str) -> dict[str, Any]:
    for entry in document.get("worlds", []):
        if entry.get("name") == world:
            return entry
    names = ", ".join(repr(e.get("name")) for e in document.get("worlds", []))
    raise UsageError(f"the results hold no world named {world!r} (they hold {names or 'none'})")


def benchmark_log(
    document: dict[str, Any], world: str, *, started: datetime | None = None, total_time_s: float | None = None
) -> str:
    """The OMPL benchmark log of one world of a results ``document`` (spherebench-results/1).

    started : when the benchmark began (default: now); total_time_s : its wall
    time (default: the sum of the runs' times).
    """
    entry = _world_entry(document, world)
    data = entry.get("data", {})
    settings = document.get("settings", {})
    environment = document.get("environment", {})
    records = [r for r in document.get("runs", []) if r.get("world") == world]
    # one block per configuration (a plain planner's is named as the planner), as OMPL names one per planner
    planners = list(dict.fromkeys(settings.get("planners") or []))
    planners += [p for p in dict.fromkeys(_config(r) for r in records) if p not in planners]
    planners = [p for p in planners if any(_config(r) == p for r in records)]
    if total_time_s is None:
        total_time_s = sum(r.get("time_s") or 0.0 for r in records)
    started = started or datetime.now()

    properties = [
        ("obstacles", "INTEGER", len(data.get("obstacles", []))),
        ("boundary_radius", "REAL", data.get("boundary", {}).get("radius")),
        # a box arena's corners instead of a radius (a ball world's log has neither)
        ("boundary_min", "TEXT", data.get("boundary", {}).get("min")),
        ("boundary_max", "TEXT", data.get("boundary", {}).get("max")),
        ("safety_rim", "REAL", data.get("safety_rim")),
        ("goal_tolerance", "REAL", data.get("goal_tolerance")),
        ("start", "TEXT", data.get("start")),
        ("goal", "TEXT", data.get("goal")),
        ("world_file", "TEXT", entry.get("file")),
        ("ompl_version", "TEXT", environment.get("ompl")),
    ]
    properties = [p for p in properties if p[2] is not None]

    version = environment.get("spherebench") or "0.0.0"
    lines = [
        f"{LIBRARY} version {_one_line(version).replace(' ', '_')}",
        f"Experiment {_one_line(world).replace(' ', '_')}",  # the reader keeps only the last word
        f"{len(properties)} experiment properties",
    ]
    for name, kind, value in properties:
        text = (
            _value(value, kind) if kind != "TEXT" else _one_line(value if isinstance(value, str) else json.dumps(value))
        )
        lines.append(f"{name} {kind} = {text}")
    lines += [
        f"Running on {_one_line(environment.get('host') or 'unknown').replace(' ', '_')}",
        f"Starting at {started.strftime('%Y-%m-%d %H:%M:%S')}",
        "<<<|",
        *_setup_text(data, settings),
        "|>>>",
        "<<<|",
        _one_line(environment.get("cpu") or "unknown"),
        _one_line(environment.get("platform") or ""),
        "|>>>",
        f"{int(settings.get('seed') or 0)} is the random seed",
        f"{_value(settings.get('time_limit_s') or 0.0, 'REAL')} seconds per run",
        "0 MB per run",  # no memory limit is set; OMPL's reader requires the line
        f"{int(settings.get('runs') or 0)} runs per planner",
        f"{_value(total_time_s, 'REAL')} seconds spent to collect the data",
        "1 enum type",
        "|".join(("status",) + STATUS_NAMES),
        f"{len(planners)} planners",
    ]
    for planner in planners:
        lines += _planner_block(planner, [r for r in records if _config(r) == planner])
    return "\n".join(lines) + "\n"


def _config(record: dict[str, Any]) -> str:
    return record.get("config") or record["planner"]


def _setup_text(data: dict[str, Any], settings: dict[str, Any]) -> list[str]:
    description = _one_line(data.get("description") or "")
    text = [
        f"Spherebench world {data.get('name', '')}" + (f": {description}" if description else ""),
        f"Planners: {', '.join(settings.get('planners') or [])}",
        "Validity: one closed-form rule for every planner (obstacles grown and boundary shrunk by the "
        "safety rim; motions checked exactly); every solution re-proven before it is recorded.",
        "World:",
    ]
    # one JSON value per line keeps the text readable; no line can start with the "|>>>" terminator
    text += ["  " + line for line in json.dumps(data, indent=1).splitlines()]
    return text


def _planner_block(planner: str, records: list[dict[str, Any]]) -> list[str]:
    params = records[0].get("params") or {}
    lines = [planner, f"{len(params)} common properties"]
    lines += [f"{_one_line(name)} = {_one_line(value)}" for name, value in sorted(params.items())]
    lines.append(f"{len(RUN_PROPERTIES)} properties for each run")
    lines += [f"{name} {kind}" for name, kind, _ in RUN_PROPERTIES]
    lines.append(f"{len(records)} runs")
    for record in records:
        lines.append("".join(f"{_value(get(record), kind)}; " for _, kind, get in RUN_PROPERTIES))
    if any(r.get("cost_history") for r in records):
        lines.append(f"{len(PROGRESS_PROPERTIES)} progress properties for each run")
        lines += [f"{name} {kind}" for name, kind in PROGRESS_PROPERTIES]
        lines.append(f"{len(records)} runs")
        lines += [_progress_line(r.get("cost_history")) for r in records]
    lines.append(".")
    return lines


def write_benchmark_log(
    path: str | Path,
    document: dict[str, Any],
    world: str,
    *,
    started: datetime | None = None,
    total_time_s: float | None = None,
) -> None:
    """``benchmark_log`` written to ``path`` atomically."""
    write_atomic(path, benchmark_log(document, world, started=started, total_time_s=total_time_s))
