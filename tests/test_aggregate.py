"""bench report's statistics: known values of each interval and test, grouping, yardsticks, bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import WORLDS, bench

from spherebench.benchmarks.results import aggregate
from spherebench.benchmarks.results.load import Results
from spherebench.errors import UsageError

SINGLE = json.loads((WORLDS / "single.json").read_text())


def world(name, family=None, reference=None):
    data = {**SINGLE, "name": name}
    if family is not None:
        data["generator"] = {"family": family, "params": {}, "seed": 1, "index": 0, "solvable": True}
    if reference is not None:
        data["reference"] = {"length": reference, "planner": "x", "time_limit_s": 1.0, "date": "2026-01-01"}
    return data


def record(world_name, planner, run, *, solved=True, time_s=0.01, length=20.0, clearance=0.5):
    return {
        "world": world_name,
        "planner": planner,
        "run": run,
        "status": "exact" if solved else "timeout",
        "solved": solved,
        "time_s": time_s,
        "first_solution_s": time_s if solved else None,
        "path_length": length if solved else None,
        "min_clearance": clearance if solved else None,
    }


def results(worlds, runs, source="r.json"):
    document = {
        "format": "spherebench-results/1",
        "worlds": [{"name": w["name"], "file": None, "data": w} for w in worlds],
        "runs": runs,
    }
    return Results(document=document, worlds=[], source=source)


def test_wilson_interval_matches_the_published_value():
    low, high = aggregate.wilson_interval(7, 10)
    assert (round(low, 4), round(high, 4)) == (0.3968, 0.8922)  # Wilson (1927) score interval, z = 1.96
    assert aggregate.wilson_interval(0, 0) is None
    assert aggregate.wilson_interval(10, 10)[1] == pytest.approx(1.0)


def test_median_blocks_are_deterministic_and_bracket_the_median():
    values = list(np.random.default_rng(3).lognormal(size=200))
    first, second = aggregate.median_block(values), aggregate.median_block(values)
    assert first == second
    assert first["median"] == pytest.approx(float(np.median(values)))
    assert min(values) <= first["ci"][0] < first["median"] < first["ci"][1] <= max(values)
    assert aggregate.median_block([]) == {"median": None, "ci": None}
    assert aggregate.median_block([2.0]) == {"median": 2.0, "ci": None}
    assert aggregate.median_block([2.0, 2.0, None]) == {"median": 2.0, "ci": [2.0, 2.0]}


def test_groups_by_family_and_length_ratio_to_the_best_or_the_reference():
    worlds = [
        world("g1", family="narrow"),
        world("g2", family="narrow"),
        world("plain"),
        world("fixed", reference=10.0),
    ]
    runs = [
        record("g1", "a", 0, length=20.0),
        record("g1", "b", 0, length=30.0),
        record("g2", "a", 0, length=12.0),
        record("g2", "b", 0, solved=False),
        record("plain", "a", 0, length=5.0),
        record("fixed", "a", 0, length=11.0),
    ]
    groups = {(g["family"], g["planner"]): g for g in aggregate.report_document([results(worlds, runs)])["groups"]}
    assert set(groups) == {("narrow", "a"), ("narrow", "b"), ("plain", "a"), ("fixed", "a")}
    assert groups[("narrow", "a")]["worlds"] == 2 and groups[("narrow", "a")]["length_ratio"]["median"] == 1.0
    assert groups[("narrow", "b")]["length_ratio"]["median"] == pytest.approx(1.5)
    assert groups[("narrow", "b")]["success_rate"] == 0.5
    assert groups[("fixed", "a")]["length_ratio"]["median"] == pytest.approx(1.1)  # to the stored reference


def test_paired_comparison_values_and_holm():
    names = [f"w{i}" for i in range(10)]
    worlds = [world(n, family="f") for n in names]
    runs = []
    for i, name in enumerate(names):
        base = 0.01 * (i + 1)
        runs += [
            record(name, "astar", 0, time_s=base),
            record(name, "slow", 0, time_s=2 * base),
            record(name, "mixed", 0, time_s=base * (1.1 if i % 2 else 0.9)),
        ]
    document = aggregate.report_document([results(worlds, runs)], against="astar")
    rows = {(c["planner"], c["metric"]): c for c in document["comparisons"]}
    slow = rows[("slow", "time_s")]
    assert slow["n"] == 10 and slow["median_ratio"] == pytest.approx(2.0)
    assert slow["p_value"] == pytest.approx(2 / 2**10)  # exact: all ten differences positive
    mixed = rows[("mixed", "time_s")]
    assert mixed["p_value"] > 0.5
    # Holm over the two planners: the smaller p doubled, the larger kept (never below the first)
    assert slow["p_holm"] == pytest.approx(2 * slow["p_value"])
    assert mixed["p_holm"] == pytest.approx(max(mixed["p_value"], slow["p_holm"]))
    assert rows[("slow", "length_ratio")]["p_value"] is None  # equal lengths: nothing to test


def test_worlds_that_disagree_under_one_name_are_refused():
    a = results([world("w")], [record("w", "a", 0)], source="a.json")
    changed = world("w")
    changed["goal"] = [1.0, 2.0, 3.0]
    b = results([changed], [record("w", "a", 0)], source="b.json")
    with pytest.raises(UsageError, match=r"^b.json: world 'w' differs from the world of that name in a.json"):
        aggregate.report_document([a, b])


def test_bench_report_prints_and_writes_the_documented_fields(tmp_path):
    out = tmp_path / "r.json"
    done = bench(
        "run",
        str(WORLDS / "single.json"),
        str(WORLDS / "multi.json"),
        "--planners",
        "astar,astar-w1",
        "--runs",
        "2",
        "--json",
        str(out),
        "--quiet",
        cwd=tmp_path,
    )
    assert done.returncode == 0, done.stderr
    done = bench(
        "report", str(out), "--json", str(tmp_path / "rep.json"), "--markdown", str(tmp_path / "rep.md"), cwd=tmp_path
    )
    assert done.returncode == 0, done.stderr
    assert "length ratio" in done.stdout and "astar-w1" in done.stdout
    document = json.loads((tmp_path / "rep.json").read_text())
    assert document["format"] == "spherebench-report/1"
    assert set(document["groups"][0]) == {
        "family",
        "planner",
        "worlds",
        "runs",
        "success_rate",
        "success_ci",
        "time_s",
        "first_solution_s",
        "length_ratio",
        "clearance",
    }
    assert set(document["comparisons"][0]) == {
        "family",
        "planner",
        "against",
        "metric",
        "n",
        "median_ratio",
        "p_value",
        "p_holm",
    }
    assert "| single | astar |" in (tmp_path / "rep.md").read_text()


@pytest.mark.parametrize(
    "content, expected",
    [
        ({"format": "spherebench-results/2", "worlds": [], "runs": []}, "format: expected 'spherebench-results/1'"),
        ([1, 2], "not a results file"),
    ],
)
def test_bench_report_refuses_other_files_with_one_line(tmp_path, content, expected):
    path = tmp_path / "other.json"
    path.write_text(json.dumps(content))
    done = bench("report", str(path), "--json", str(tmp_path / "rep.json"), cwd=tmp_path)
    assert done.returncode == 2 and done.stderr.count("\n") == 1 and expected in done.stderr
    assert not (tmp_path / "rep.json").exists()


def test_on_several_worlds_the_world_is_the_unit():
    runs = [record("a", "p", r, time_s=t) for r, t in enumerate([1.0, 1.0, 1.0, 9.0])]
    runs += [record("b", "p", r, time_s=t) for r, t in enumerate([2.0, 2.0])]
    # per-world medians 1.0 and 2.0; pooled runs would give 1.0
    assert aggregate.units(runs, lambda r: r["time_s"]) == [1.0, 2.0]
    assert aggregate.units(runs[:4], lambda r: r["time_s"]) == [1.0, 1.0, 1.0, 9.0]  # one world: the runs


def test_a_cost_history_may_hold_null_before_the_first_solution(tmp_path):
    from spherebench.benchmarks.results.load import load_results

    document = {
        "format": "spherebench-results/1",
        "worlds": [{"name": "single", "file": None, "data": SINGLE}],
        "runs": [{**record("single", "rrtstar", 0), "cost_history": [[0.05, None], [0.1, 20.5]]}],
    }
    path = tmp_path / "r.json"
    path.write_text(json.dumps(document))
    assert load_results(path).runs[0]["cost_history"] == [[0.05, None], [0.1, 20.5]]
    document["runs"][0]["cost_history"] = [[0.05, "soon"]]
    path.write_text(json.dumps(document))
    with pytest.raises(UsageError, match=r"runs\[0\]\.cost_history: must be null or a list of"):
        load_results(path)
