"""Reading a results file (``bench run --json``, spherebench-results/1) back in.

``load_results`` checks what ``bench export`` and ``bench plot`` rely on and
names the file and the field when something is off; it does not re-check
every metric (the file is the toolkit's own output).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from spherebench.benchmarks.results.write import RESULTS_FORMAT
from spherebench.errors import UsageError
from spherebench.files import read_json
from spherebench.world import World, world_from_dict


@dataclass(frozen=True)
class Results:
    """A loaded results file: the document as read, and its worlds built."""

    document: dict[str, Any]
    worlds: list[World]
    source: str

    @property
    def runs(self) -> list[dict[str, Any]]:
        return self.document["runs"]

    def runs_of(self, world: str) -> list[dict[str, Any]]:
        return [r for r in self.runs if r["world"] == world]


def load_results(path: str | Path) -> Results:
    """Read and check ``path``; UsageError naming the file and field otherwise."""
    source = str(path)
    document = read_json(path, UsageError, "results file")
    if not isinstance(document, dict):
        raise UsageError(f"{source}: not a results file (the top level must be a JSON object)")
    if document.get("format") != RESULTS_FORMAT:
        raise UsageError(
            f"{source}: format: expected {RESULTS_FORMAT!r}, got {document.get('format')!r} "
            "(write one with bench run --json FILE)"
        )
    worlds_data = document.get("worlds")
    if not isinstance(worlds_data, list):
        raise UsageError(f"{source}: worlds: must be a list")
    worlds = []
    for i, entry in enumerate(worlds_data):
        if not isinstance(entry, dict) or "data" not in entry:
            raise UsageError(f"{source}: worlds[{i}]: must be an object with name, file and data")
        # check_points=False: the world is drawn as it was run, even one a planner answered invalid_start for
        worlds.append(world_from_dict(entry["data"], source=f"{source}: worlds[{i}].data", check_points=False))
    runs = document.get("runs")
    if not isinstance(runs, list):
        raise UsageError(f"{source}: runs: must be a list")
    for i, record in enumerate(runs):
        _check_record(record, f"{source}: runs[{i}]")
    return Results(document=document, worlds=worlds, source=source)


def _check_record(record: Any, where: str) -> None:
    if not isinstance(record, dict):
        raise UsageError(f"{where}: must be an object")
    for key, kind in (("world", str), ("planner", str), ("run", int)):
        if not isinstance(record.get(key), kind) or isinstance(record.get(key), bool):
            raise UsageError(f"{where}.{key}: must be a {kind.__name__}, got {record.get(key)!r}")
    path = record.get("path")
    if path is not None:
        if (
            not isinstance(path, list)
            or not path
            or not all(isinstance(p, list) and len(p) == 3 and all(_is_finite_number(v) for v in p) for p in path)
        ):
            raise UsageError(f"{where}.path: must be null or a non-empty list of [x, y, z] numbers")
    history = record.get("cost_history")
    if history is not None:
        # a cost is null where no solution existed yet (or the cost is infinite)
        if not isinstance(history, list) or not all(
            isinstance(s, list)
            and len(s) == 2
            and _is_finite_number(s[0])
            and (s[1] is None or isinstance(s[1], (int, float)) and not isinstance(s[1], bool))
            for s in history
        ):
            raise UsageError(f"{where}.cost_history: must be null or a list of [seconds, cost or null] pairs")


def _is_finite_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
