"""Reference lengths: the shortest valid path found for a world, kept in its file.

``find_reference`` runs strong planners on a world (the shortcut lattice
planners, and Informed RRT* and BIT* followed by OMPL's simplifier) through
``run_benchmark``, so every path is re-proven exactly, and keeps the shortest.
It is an upper bound on the world's true shortest length, not that length.
``with_reference`` writes it into the file's text as the key ``reference``,
replacing only that key's value (or adding the key at the end), so the rest
of the file stays byte for byte as it was.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from datetime import date

from spherebench.benchmarks.running.runner import run_benchmark
from spherebench.benchmarks.running.simplify import SimplifyOptions
from spherebench.benchmarks.running.specs import WorldEntry
from spherebench.errors import WorldError

# the strongest planners Spherebench has for length: the exact-shortcut lattice planners, and
# the asymptotically optimal sampling planners with OMPL's simplifier after them
REFERENCE_PLANNERS = ("thetastar-sc", "astar-sc", "informedrrtstar", "bitstar")


@dataclass(frozen=True)
class Reference:
    """The shortest re-proven path length found, and how."""

    length: float
    planner: str
    time_limit_s: float
    date: str

    def as_dict(self) -> dict:
        return {"length": self.length, "planner": self.planner, "time_limit_s": self.time_limit_s, "date": self.date}


def find_reference(entry: WorldEntry, *, time_limit_s: float, seed: int = 1) -> Reference | None:
    """The shortest valid path any reference planner finds on ``entry``'s world, or None if none does."""
    result = run_benchmark(
        [entry], REFERENCE_PLANNERS, runs=1, time_limit_s=time_limit_s, seed=seed, simplify=SimplifyOptions()
    )
    best: tuple[float, str] | None = None
    for record in result.records:
        candidates = [
            (record.get("path_length"), record["planner"]),
            (record.get("simplified_path_length"), f"{record['planner']} + OMPL's simplifier"),
        ]
        for length, how in candidates:
            if record["solved"] and length is not None and (best is None or length < best[0]):
                best = (float(length), how)
    if best is None:
        return None
    return Reference(length=best[0], planner=best[1], time_limit_s=time_limit_s, date=date.today().isoformat())


def _top_level_values(text: str, source: str) -> dict[str, tuple[int, int]]:
    """Each top-level key of a JSON object -> the (start, end) offsets of its value in ``text``."""
    decoder = json.JSONDecoder()
    index = _skip_space(text, 0)
    if text[index : index + 1] != "{":
        raise WorldError(f"{source}: the top level must be a JSON object")
    index = _skip_space(text, index + 1)
    spans: dict[str, tuple[int, int]] = {}
    while text[index : index + 1] != "}":
        key, index = decoder.raw_decode(text, index)
        index = _skip_space(text, index)
        if text[index : index + 1] != ":":
            raise WorldError(f"{source}: not valid JSON (expected ':' after key {key!r})")
        start = _skip_space(text, index + 1)
        _, end = decoder.raw_decode(text, start)
        spans[key] = (start, end)
        index = _skip_space(text, end)
        if text[index : index + 1] == ",":
            index = _skip_space(text, index + 1)
    return spans


def _skip_space(text: str, index: int) -> int:
    while index < len(text) and text[index] in " \t\r\n":
        index += 1
    return index


def with_reference(text: str, reference: Reference, source: str = "<world>") -> str:
    """``text`` (a world file) with its ``reference`` set, every other byte unchanged.

    >>> print(with_reference('{"name": "w",\\n  "obstacles": []\\n}\\n', Reference(12.5, "bitstar", 5.0, "2026-01-02")))
    {"name": "w",
      "obstacles": [],
      "reference": {"length": 12.5, "planner": "bitstar", "time_limit_s": 5.0, "date": "2026-01-02"}
    }
    <BLANKLINE>
    """
    value = json.dumps(reference.as_dict())
    spans = _top_level_values(text, source)
    if "reference" in spans:
        start, end = spans["reference"]
        return text[:start] + value + text[end:]
    close = text.rindex("}")
    if not spans:
        return text[:close] + f'"reference": {value}' + text[close:]
    last_end = max(end for _, end in spans.values())
    indent = _indent_of_last_key(text, last_end)
    return text[:last_end] + f',\n{indent}"reference": {value}' + text[last_end:]


def _indent_of_last_key(text: str, last_end: int) -> str:
    """The indentation of the line the last top-level value is on (two spaces when it cannot tell)."""
    line_start = text.rfind("\n", 0, last_end) + 1
    line = text[line_start:last_end]
    indent = line[: len(line) - len(line.lstrip(" \t"))]
    return indent if indent else "  "
