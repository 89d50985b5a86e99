"""Statistics over results files: success with Wilson intervals, bootstrapped medians, paired tests.

``report_document`` turns one or more loaded results files into the
``spherebench-report/1`` document that ``bench report`` prints, writes as
JSON or Markdown, and draws in its HTML report.  Runs are grouped by family
(a generated world's ``generator.family``; any other world is a family of its
own) and planner.  Every interval and test comes from scipy.stats (Wilson
score intervals, percentile bootstrap of the median, Wilcoxon's signed-rank
test) and statsmodels (Holm's correction); nothing statistical is written
here by hand.  What each number means, and what it does not, is in
docs/statistics.md.
"""

from __future__ import annotations

import json
import math
import warnings
from collections import defaultdict
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
from scipy import stats
from statsmodels.stats.multitest import multipletests

from spherebench.benchmarks.results.load import Results
from spherebench.errors import UsageError

REPORT_FORMAT = "spherebench-report/1"
CONFIDENCE = 0.95
BOOTSTRAP_RESAMPLES = 1000
# values resampled at once (resamples x values): bounds the bootstrap's memory to ~16 MB
BOOTSTRAP_VALUES_AT_ONCE = 2_000_000
# the bootstrap's own seed: the same results files always give the same intervals
BOOTSTRAP_SEED = 0
METRICS = ("time_s", "length_ratio")


def world_data(results: Sequence[Results]) -> dict[str, dict[str, Any]]:
    """Every world of the results files by name; UsageError when two files disagree on one."""
    worlds: dict[str, dict[str, Any]] = {}
    seen_in: dict[str, str] = {}
    for result in results:
        for entry in result.document["worlds"]:
            name, data = entry["name"], entry["data"]
            if name in worlds and worlds[name] != data:
                raise UsageError(
                    f"{result.source}: world {name!r} differs from the world of that name in "
                    f"{seen_in[name]}; a report compares runs on the same worlds only"
                )
            worlds.setdefault(name, data)
            seen_in.setdefault(name, result.source)
    return worlds


def family_of(data: dict[str, Any]) -> str:
    """A generated world's family; any other world is a family of its own (its name)."""
    generator = data.get("generator")
    return generator["family"] if isinstance(generator, dict) and "family" in generator else data["name"]


def reference_lengths(records: Iterable[dict[str, Any]], worlds: dict[str, dict[str, Any]]) -> dict[str, float]:
    """Each world's yardstick: its stored ``reference`` length, else the best length any planner found."""
    best: dict[str, float] = {}
    for record in records:
        if record.get("solved") and record.get("path_length") is not None:
            best[record["world"]] = min(best.get(record["world"], math.inf), float(record["path_length"]))
    for name, data in worlds.items():
        reference = data.get("reference")
        if isinstance(reference, dict) and isinstance(reference.get("length"), (int, float)):
            best[name] = float(reference["length"])
    return best


def wilson_interval(successes: int, trials: int) -> list[float] | None:
    """The 95% Wilson score interval of a success rate, or None without trials."""
    if trials == 0:
        return None
    interval = stats.binomtest(successes, trials).proportion_ci(confidence_level=CONFIDENCE, method="wilson")
    return [float(interval.low), float(interval.high)]


def median_block(values: Sequence[float | None], *, interval: bool = True) -> dict[str, Any]:
    """``{"median", "ci"}``: the median and its 95% percentile-bootstrap interval.

    The interval is None below two values, and when ``interval`` is False (the
    report gives clearance as a median only: its bootstrap would be a quarter
    of the report's time on a large sweep).
    """
    data = np.asarray([v for v in values if v is not None], dtype=float)
    if data.size == 0:
        return {"median": None, "ci": None}
    median = float(np.median(data))
    if not interval:
        return {"median": median, "ci": None}
    if data.size < 2 or np.all(data == data[0]):
        return {"median": median, "ci": [median, median] if data.size >= 2 else None}
    result = stats.bootstrap(
        (data,),
        np.median,
        confidence_level=CONFIDENCE,
        n_resamples=BOOTSTRAP_RESAMPLES,
        batch=max(1, BOOTSTRAP_VALUES_AT_ONCE // data.size),
        method="percentile",
        rng=np.random.default_rng(BOOTSTRAP_SEED),
    )
    return {"median": median, "ci": [float(result.confidence_interval.low), float(result.confidence_interval.high)]}


def _length_ratio(record: dict[str, Any], yardstick: dict[str, float]) -> float | None:
    if not record.get("solved") or record.get("path_length") is None or record["world"] not in yardstick:
        return None
    if yardstick[record["world"]] == 0:  # a world whose start is at its goal: every solved run has length 0
        return 1.0 if record["path_length"] == 0 else None
    return float(record["path_length"]) / yardstick[record["world"]]


def units(records: Sequence[dict[str, Any]], value) -> list[float]:
    """The values a group's median and its bootstrap are taken over.

    With runs on two or more worlds the unit is the world: each world's median
    of ``value`` over its records, because the runs of one world are not
    independent draws from the family (the A*'s are identical).  On a single
    world the unit is the run.
    """
    by_world: dict[str, list[float]] = defaultdict(list)
    for record in records:
        number = value(record)
        if number is not None:
            by_world[record["world"]].append(float(number))
    if len(by_world) < 2:
        return [v for values in by_world.values() for v in values]
    return [float(np.median(values)) for values in by_world.values()]


def group_rows(records: Sequence[dict[str, Any]], worlds: dict[str, dict[str, Any]]) -> list[dict[str, Any]]:
    """One row per (family, planner), in the order they first appear."""
    yardstick = reference_lengths(records, worlds)
    groups: dict[tuple[str, str], list[dict[str, Any]]] = defaultdict(list)
    for record in records:
        groups[(family_of(worlds[record["world"]]), record["planner"])].append(record)
    rows = []
    for (family, planner), group in groups.items():
        solved = [r for r in group if r.get("solved")]
        rows.append(
            {
                "family": family,
                "planner": planner,
                "worlds": len({r["world"] for r in group}),
                "runs": len(group),
                "success_rate": len(solved) / len(group),
                "success_ci": wilson_interval(len(solved), len(group)),
                "time_s": median_block(units(group, lambda r: r.get("time_s"))),
                "first_solution_s": median_block(units(solved, lambda r: r.get("first_solution_s"))),
                "length_ratio": median_block(units(solved, lambda r: _length_ratio(r, yardstick))),
                "clearance": median_block(units(solved, lambda r: r.get("min_clearance")), interval=False),
            }
        )
    return rows


def _per_world_medians(records: Sequence[dict[str, Any]], yardstick: dict[str, float]) -> dict[str, dict[str, float]]:
    """For one planner: each world it solved -> median time and median length ratio over its solved runs."""
    by_world: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for record in records:
        if record.get("solved"):
            by_world[record["world"]].append(record)
    medians = {}
    for world, solved in by_world.items():
        ratios = [_length_ratio(r, yardstick) for r in solved]
        medians[world] = {
            "time_s": float(np.median([r["time_s"] for r in solved])),
            "length_ratio": float(np.median([x for x in ratios if x is not None])),
        }
    return medians


def paired_test(ours: Sequence[float], theirs: Sequence[float]) -> float | None:
    """Wilcoxon's signed-rank p-value (two-sided) for paired values, or None when it cannot say anything.

    None when there are fewer than two pairs or every pair is equal: the test
    has no differences to rank.
    """
    differences = np.asarray(ours, dtype=float) - np.asarray(theirs, dtype=float)
    if differences.size < 2 or np.all(differences == 0):
        return None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # scipy warns on ties with few pairs; the p-value stands
        return float(stats.wilcoxon(ours, theirs).pvalue)


def comparison_rows(
    records: Sequence[dict[str, Any]], worlds: dict[str, dict[str, Any]], against: str
) -> list[dict[str, Any]]:
    """Every planner against ``against``, per family and metric, on the worlds both solved."""
    yardstick = reference_lengths(records, worlds)
    by_group: dict[tuple[str, str], list[dict[str, Any]]] = defaultdict(list)
    for record in records:
        by_group[(family_of(worlds[record["world"]]), record["planner"])].append(record)
    rows = []
    for family in dict.fromkeys(f for f, _ in by_group):
        if (family, against) not in by_group:
            continue
        reference = _per_world_medians(by_group[(family, against)], yardstick)
        planners = [p for f, p in by_group if f == family and p != against]
        for metric in METRICS:
            block = []
            for planner in planners:
                ours = _per_world_medians(by_group[(family, planner)], yardstick)
                shared = [w for w in ours if w in reference]
                x = [ours[w][metric] for w in shared]
                y = [reference[w][metric] for w in shared]
                ratios = [a / b for a, b in zip(x, y) if b > 0]
                block.append(
                    {
                        "family": family,
                        "planner": planner,
                        "against": against,
                        "metric": metric,
                        "n": len(shared),
                        "median_ratio": float(np.median(ratios)) if ratios else None,
                        "p_value": paired_test(x, y),
                        "p_holm": None,
                    }
                )
            tested = [row for row in block if row["p_value"] is not None]
            if tested:
                corrected = multipletests([row["p_value"] for row in tested], method="holm")[1]
                for row, p in zip(tested, corrected):
                    row["p_holm"] = float(p)
            rows.extend(block)
    return rows


def report_document(results: Sequence[Results], *, against: str = "astar") -> dict[str, Any]:
    """The ``spherebench-report/1`` document of one or more loaded results files."""
    worlds = world_data(results)
    records = [record for result in results for record in result.runs]
    return {
        "format": REPORT_FORMAT,
        "sources": [result.source for result in results],
        "against": against,
        "confidence": CONFIDENCE,
        "groups": group_rows(records, worlds),
        "comparisons": comparison_rows(records, worlds, against),
    }


def report_json(document: dict[str, Any]) -> str:
    return json.dumps(document, indent=1, allow_nan=False) + "\n"
