"""bench report's statistics: known values of each interval and test, grouping, yardsticks, bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import WORLDS, bench

from spherebench.benchmarks.present import report_tables as report_text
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


def test_worlds_that_differ_under_one_name_are_kept_apart():
    # identity is the world's hash, not its name: two worlds called "w" are two worlds
    a = results([world("w")], [record("w", "p", 0)], source="a.json")
    changed = world("w")
    changed["goal"] = [1.0, 2.0, 3.0]
    b = results([changed], [record("w", "p", 0, length=40.0)], source="b.json")
    document = aggregate.report_document([a, b])
    names = [row["world"] for row in document["worlds"]]
    assert len(names) == 2 and all(name.startswith("w@") for name in names) and names[0] != names[1]
    # each keeps its own yardstick: both ratios are 1, not 40/20
    assert [row["length_ratio"] for row in document["worlds"]] == [1.0, 1.0]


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
    assert set(document) == {
        "format",
        "sources",
        "against",
        "confidence",
        "min_runs",
        "min_pairs",
        "notes",
        "groups",
        "worlds",
        "comparisons",
    }
    assert set(document["groups"][0]) == {
        "family",
        "config",
        "config_name",
        "planner",
        "params",
        "time_limit_s",
        "iterations",
        "objective",
        "deterministic",
        "worlds",
        "runs",
        "success_rate",
        "success_ci",
        "success_unit",
        "time_s",
        "first_solution_s",
        "length_ratio",
        "clearance",
        "note",
    }
    assert set(document["worlds"][0]) == {
        "world",
        "family",
        "config",
        "planner",
        "runs",
        "solved",
        "statuses",
        "success_rate",
        "success_ci",
        "time_s",
        "first_solution_s",
        "length_ratio",
        "clearance",
    }
    assert set(document["comparisons"][0]) == {
        "family",
        "config",
        "planner",
        "against",
        "metric",
        "test",
        "unit",
        "n",
        "n_against",
        "median_ratio",
        "ratio_ci",
        "p_value",
        "p_holm",
        "note",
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


# --------------------------------------------------------------------------- never pooling unlike runs


def run(world_name, planner, seed, *, config=None, limit=1.0, params=None, **kwargs):
    return {
        **record(world_name, planner, seed, **kwargs),
        "seed": seed,
        "config": config or planner,
        "time_limit_s": limit,
        "iterations": None,
        "params": params or {},
        "objective": None,
    }


def test_the_same_run_twice_is_refused_naming_both_files_unless_deduped():
    runs = [run("w", "rrtconnect", s) for s in range(3)]
    a = results([world("w")], runs, source="a.json")
    again = results([world("w")], runs, source="b.json")
    with pytest.raises(UsageError, match=r"^a.json and b.json: both hold the run of rrtconnect on w with seed 0"):
        aggregate.report_document([a, again])
    prepared = aggregate.prepare([a, again], dedupe=True)
    assert len(prepared.records) == 3
    assert prepared.notes == ["--dedupe: dropped 3 duplicate runs (same world, configuration, seed and time limit)"]
    document = aggregate.report_document([a, again], dedupe=True)
    assert document["groups"][0]["runs"] == 3
    # other seeds are other runs: pooled, not refused
    more = results([world("w")], [run("w", "rrtconnect", s) for s in range(3, 6)], source="c.json")
    assert aggregate.report_document([a, more])["groups"][0]["runs"] == 6


def test_different_limits_and_parameters_under_one_name_are_separate_groups():
    fast = [run("w", "rrtconnect", s, limit=0.1, time_s=0.1) for s in range(3)]
    slow = [run("w", "rrtconnect", s, limit=1.0, time_s=1.0) for s in range(3)]
    coarse = [run("w", "astar", 0, params={"step": 0.5})]
    fine = [run("w", "astar", 0, params={"step": 0.25}, length=19.0)]
    document = aggregate.report_document(
        [results([world("w")], fast + coarse, "a.json"), results([world("w")], slow + fine, "b.json")]
    )
    labels = [row["config"] for row in document["groups"]]
    assert labels == [
        "rrtconnect (time limit 0.1 s)",
        "astar (step=0.5)",
        "rrtconnect (time limit 1 s)",
        "astar (step=0.25)",
    ]
    medians = {row["config"]: row["time_s"]["median"] for row in document["groups"]}
    assert medians["rrtconnect (time limit 0.1 s)"] == 0.1 and medians["rrtconnect (time limit 1 s)"] == 1.0
    assert any(
        "rrtconnect: runs with different settings are reported as separate groups" in n for n in document["notes"]
    )


def test_an_old_results_file_without_the_new_fields_still_loads(tmp_path):
    from spherebench.benchmarks.results.load import load_results
    from spherebench.benchmarks.running.specs import world_sha256

    document = {
        "format": "spherebench-results/1",
        "settings": {"time_limit_s": 0.5, "iterations": None},
        "worlds": [{"name": "single", "file": None, "data": SINGLE}],
        "runs": [{**record("single", "rrtconnect", r), "seed": r + 1, "params": {}} for r in range(2)],
    }
    path = tmp_path / "old.json"
    path.write_text(json.dumps(document))
    [first, _] = aggregate.prepare([load_results(path)]).records
    assert first["config"] == "rrtconnect" and first["time_limit_s"] == 0.5
    assert first["world_sha256"] == world_sha256(SINGLE)


# --------------------------------------------------------------------------- one world and many


def test_on_one_world_configurations_are_compared_over_runs():
    fast = [run("w", "rrtconnect", s, time_s=t) for s, t in enumerate([1.0, 2.0, 3.0, 4.0, 5.0])]
    slow = [run("w", "rrtstar", s, time_s=t) for s, t in enumerate([6.0, 7.0, 8.0, 9.0, 10.0])]
    document = aggregate.report_document([results([world("w")], fast + slow)], against="rrtconnect")
    [time, length] = document["comparisons"]
    assert time["test"] == "mann-whitney" and time["n"] == 5 and time["n_against"] == 5
    assert time["p_value"] == pytest.approx(2 / 252)  # exact: every slow run slower, 2 / C(10, 5)
    assert time["median_ratio"] == pytest.approx(8.0 / 3.0)
    low, high = time["ratio_ci"]
    assert 1.0 < low < 8.0 / 3.0 < high
    assert length["p_value"] is None and length["note"] == "no differences to test"  # equal lengths


def test_too_few_runs_or_worlds_give_no_p_value():
    few = [run("w", "rrtconnect", s, time_s=t) for s, t in enumerate([1.0, 2.0, 3.0])]
    other = [run("w", "rrtstar", s, time_s=t) for s, t in enumerate([6.0, 7.0, 8.0])]
    [time, _] = aggregate.report_document([results([world("w")], few + other)], against="rrtconnect")["comparisons"]
    assert time["p_value"] is None and time["note"] == "too few runs (n = 3) for a test"
    names = [f"g{i}" for i in range(3)]
    runs = [run(n, "rrtconnect", 0, time_s=1.0 + i) for i, n in enumerate(names)]
    runs += [run(n, "rrtstar", 0, time_s=2.0 + i) for i, n in enumerate(names)]
    worlds = [world(n, family="f") for n in names]
    [time, _] = aggregate.report_document([results(worlds, runs)], against="rrtconnect")["comparisons"]
    assert (
        time["test"] == "wilcoxon" and time["p_value"] is None and time["note"] == "too few worlds (n = 3) for a test"
    )
    assert "too few runs (n = 3) for a test" in report_text.terminal_tables(
        aggregate.report_document([results([world("w")], few + other)], against="rrtconnect")
    )


def test_a_deterministic_configuration_is_one_observation_per_world():
    astar = [run("w", "astar", s, time_s=0.01 * (s + 1), length=21.0) for s in range(6)]
    document = aggregate.report_document([results([world("w")], astar)])
    [group] = document["groups"]
    assert group["deterministic"] and group["success_ci"] is None and group["length_ratio"]["ci"] is None
    assert group["time_s"]["ci"] is not None  # its times vary: they keep their interval
    assert document["worlds"][0]["success_ci"] is None
    assert "one observation" in report_text.terminal_tables(document)
    # against a random planner on one world: its length is one value, too few for a test
    rrt = [run("w", "rrtconnect", s, time_s=0.02, length=20.0 + s) for s in range(6)]
    document = aggregate.report_document([results([world("w")], astar + rrt)])
    rows = {row["metric"]: row for row in document["comparisons"]}
    assert rows["length_ratio"]["n_against"] == 1 and rows["length_ratio"]["note"] == "too few runs (n = 1) for a test"
    assert rows["time_s"]["n_against"] == 6 and rows["time_s"]["p_value"] is not None


def test_holm_covers_every_comparison_of_the_report():
    runs = []
    for family, shift in (("one", 0.0), ("two", 100.0)):
        names = [f"{family}{i}" for i in range(8)]
        for i, name in enumerate(names):
            runs += [run(name, "rrtconnect", 0, time_s=shift + 1 + i), run(name, "rrtstar", 0, time_s=shift + 3 + i)]
    worlds = [world(f"{f}{i}", family=f) for f in ("one", "two") for i in range(8)]
    document = aggregate.report_document([results(worlds, runs)], against="rrtconnect")
    times = [row for row in document["comparisons"] if row["metric"] == "time_s"]
    assert len(times) == 2 and all(row["p_value"] == pytest.approx(2 / 2**8) for row in times)
    # two tests across two families: both corrected together (equal p: each doubled)
    assert all(row["p_holm"] == pytest.approx(2 * 2 / 2**8) for row in times)


def test_the_per_world_table_shows_where_a_configuration_failed():
    runs = [run("a", "rrtconnect", s) for s in range(4)] + [run("b", "rrtconnect", s, solved=s < 1) for s in range(4)]
    rows = aggregate.report_document([results([world("a", family="f"), world("b", family="f")], runs)])["worlds"]
    assert [(r["world"], r["solved"], r["runs"]) for r in rows] == [("a", 4, 4), ("b", 1, 4)]
    assert rows[1]["statuses"] == {"exact": 1, "timeout": 3}
    assert rows[1]["success_ci"] == aggregate.wilson_interval(1, 4)


def test_bench_report_of_one_file_twice(tmp_path):
    out = tmp_path / "a.json"
    done = bench(
        "run",
        str(WORLDS / "single.json"),
        "--planners",
        "rrtconnect",
        "--runs",
        "3",
        "--json",
        str(out),
        "--quiet",
        cwd=tmp_path,
    )
    assert done.returncode == 0, done.stderr
    done = bench("report", str(out), str(out), cwd=tmp_path)
    assert done.returncode == 2 and done.stderr.count("\n") == 1
    assert f"{out} and {out}: both hold the run of rrtconnect on single" in done.stderr
    done = bench("report", str(out), str(out), "--dedupe", cwd=tmp_path)
    assert done.returncode == 0 and "--dedupe: dropped 3 duplicate runs" in done.stderr
