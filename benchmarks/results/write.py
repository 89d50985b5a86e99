"""The results file (JSON) and its CSV, from the run records."""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Iterable
from typing import Any

from spherebench.benchmarks.results.machine import environment
from spherebench.benchmarks.running.specs import WorldEntry

RESULTS_FORMAT = "spherebench-results/1"

# CSV columns: every scalar field of a run record (paths and histories stay in the JSON)
CSV_FIELDS = (
    "world",
    "world_sha256",
    "config",
    "planner",
    "time_limit_s",
    "iterations",
    "objective",
    "run",
    "seed",
    "status",
    "solved",
    "time_s",
    "setup_s",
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


def results_document(
    records: list[dict[str, Any]],
    worlds: list[WorldEntry],
    settings: dict[str, Any],
    *,
    interrupted: bool = False,
    not_run: int = 0,
    experiment: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """The contract's results document (section 6); ``experiment``: the experiment as run (``bench run`` on
    the results file runs it again)."""
    document: dict[str, Any] = {
        "format": RESULTS_FORMAT,
        "settings": settings,
        "environment": environment(),
        "worlds": [{"name": e.world.name, "file": e.file, "data": e.world.to_dict()} for e in worlds],
        "runs": records,
    }
    if experiment is not None:
        document["experiment"] = experiment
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
