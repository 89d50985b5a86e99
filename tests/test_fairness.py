"""The same rules for every planner: objective, simplification, parameters, records, --jobs.

These go through ``spherebench.benchmarks.running.runner.run_benchmark`` and the ``bench`` command
line, as a user would.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import oracle
import pytest

from spherebench.benchmarks.cli import main as bench
from spherebench.benchmarks.running.records import make_record
from spherebench.benchmarks.running.runner import run_benchmark
from spherebench.benchmarks.running.simplify import SimplifyOptions
from spherebench.benchmarks.running.specs import WorldEntry, plan_runs, with_objective
from spherebench.errors import UsageError
from spherebench.geometry import check_path
from spherebench.metrics import path_length
from spherebench.planner import PlanResult, Simplification, Status, planner_names
from spherebench.planners.ompl.adapter import FIRST_SOLUTION_REPRODUCIBLE, REPRODUCIBLE
from spherebench.world import load_world

ROOT = Path(__file__).resolve().parents[1]
SINGLE = WorldEntry(load_world(ROOT / "worlds" / "single.json"), "worlds/single.json")
CROWDED = WorldEntry(load_world(ROOT / "worlds" / "crowded.json"), "worlds/crowded.json")

# fields that may differ between two runs of the same seed: times, and what timing decides
# (setup_s too: which runs built a set-up depends on how the runs were spread over the workers)
TIMES = {"time_s", "setup_s", "solve_time_s", "first_solution_s", "simplify_time_s"}


def comparable(record: dict) -> dict:
    return {k: v for k, v in record.items() if k not in TIMES}


# --------------------------------------------------------------------------- objective


def test_objective_goes_to_every_planner_that_can_optimize_it_and_is_recorded():
    names = ["astar", "rrtconnect", "rrtstar", "bitstar", "prm"]
    records = run_benchmark([SINGLE], names, runs=1, time_limit_s=0.3, seed=2, objective="clearance").records
    objective = {r["planner"]: r["objective"] for r in records}
    assert objective == {
        "astar": None,
        "rrtconnect": None,
        "rrtstar": "clearance",
        "bitstar": "clearance",
        "prm": "length",
    }  # the A* and RRT-Connect optimize nothing; PRM length only
    for record in records:
        assert record["solved"] and check_path(SINGLE.world, record["path"]).valid
    rrtstar = next(r for r in records if r["planner"] == "rrtstar")
    assert rrtstar["params"]["objective"] == "clearance"
    assert rrtstar["cost_history"][-1][1] == pytest.approx(rrtstar["min_clearance"])
    assert rrtstar["first_solution_cost"] <= rrtstar["min_clearance"] + 1e-12


def test_an_explicit_objective_that_contradicts_the_option_is_refused():
    assert with_objective("rrtstar", {}, "clearance") == {"objective": "clearance"}
    assert with_objective("astar", {"step": 0.5}, "clearance") == {"step": 0.5}
    assert with_objective("rrtstar", {"objective": "length"}, None) == {"objective": "length"}
    with pytest.raises(UsageError, match="contradicts --objective clearance"):
        with_objective("rrtstar", {"objective": "length"}, "clearance")
    assert (
        bench(
            [
                "run",
                str(ROOT / "worlds/single.json"),
                "--planners",
                "rrtstar",
                "--objective",
                "clearance",
                "--param",
                "rrtstar.objective=length",
                "--runs",
                "1",
            ]
        )
        == 2
    )


# --------------------------------------------------------------------------- simplification


def test_simplify_treats_every_planner_the_same_and_rechecks_every_path():
    names = ["astar", "rrt", "rrtstar", "fmt", "kpiece1"]
    records = run_benchmark([CROWDED], names, runs=1, time_limit_s=1.5, seed=5, simplify=SimplifyOptions()).records
    assert [r["planner"] for r in records] == names
    for record in records:
        assert record["solved"], record
        simplified = record["simplified_path"]
        assert simplified is not None, record["simplify_message"]
        assert oracle.path_violation(CROWDED.world, simplified) is None
        assert record["simplified_path_length"] == pytest.approx(oracle.path_length(simplified), rel=1e-12)
        clearance = oracle.path_clearance(CROWDED.world, simplified)
        assert record["simplified_min_clearance"] == pytest.approx(clearance, abs=1e-9)
        assert record["simplified_path_length"] <= record["path_length"] + 1e-9
        assert record["simplify_time_s"] > 0 and record["simplify_checks"] > 0
        assert record["path_length"] == pytest.approx(oracle.path_length(record["path"]), rel=1e-12)  # raw stays raw


def test_a_simplified_path_that_fails_the_recheck_is_left_out():
    world = SINGLE.world
    good = np.array([world.start, [0.0, -5.0, 5.0], world.goal], dtype=float)
    through = np.array([world.start, world.goal], dtype=float)  # straight through the sphere
    assert check_path(world, good).valid and not check_path(world, through).valid
    spec = plan_runs([SINGLE], ["rrt"], runs=1, seed=1, simplify=SimplifyOptions())[0]
    result = PlanResult(
        Status.EXACT, path=good, simplified=Simplification(through, time_s=0.01, collision_checks=3, rounds=1)
    )
    record = make_record(spec, result)
    assert record["solved"] and record["path_length"] == pytest.approx(path_length(good))
    assert record["simplified_path"] is None and record["simplified_path_length"] is None
    assert "failed the exact re-check" in record["simplify_message"]


# --------------------------------------------------------------------------- parameters


def test_world_file_and_command_line_parameters_reach_the_planner_and_the_record(tmp_path):
    data = json.loads((ROOT / "worlds" / "single.json").read_text())
    data["planners"] = {"rrt": {"range": 0.8}, "astar": {"step": 0.4}}
    world_file = tmp_path / "w.json"
    world_file.write_text(json.dumps(data))
    out = tmp_path / "r.json"
    assert (
        bench(
            [
                "run",
                str(world_file),
                "--planners",
                "rrt,astar,rrtconnect",
                "--runs",
                "1",
                "--time-limit",
                "0.5",
                "--param",
                "rrtconnect.range=1.5",
                "--param",
                "astar.weight=1.5",
                "--json",
                str(out),
            ]
        )
        == 0
    )
    params = {r["planner"]: r["params"] for r in json.loads(out.read_text())["runs"]}
    assert params["rrt"]["range"] == 0.8 and params["rrtconnect"]["range"] == 1.5
    assert params["astar"]["step"] == 0.4 and params["astar"]["weight"] == 1.5
    assert params["rrt"]["goal_bias"] == 0.05  # defaults are recorded too


def test_bad_parameters_anywhere_are_refused_before_any_run(tmp_path, capsys):
    out = tmp_path / "r.json"
    assert (
        bench(
            [
                "run",
                str(ROOT / "worlds/single.json"),
                "--planners",
                "bitstar",
                "--param",
                "bitstar.samples_per_batch=0",
                "--json",
                str(out),
            ]
        )
        == 2
    )
    assert "samples_per_batch" in capsys.readouterr().err and not out.exists()
    assert bench(["run", str(ROOT / "worlds/single.json"), "--smooth"]) == 2


# --------------------------------------------------------------------------- bench planners


def test_bench_planners_lists_every_planner_with_its_capabilities(capsys):
    assert bench(["planners", "--json"]) == 0
    listed = json.loads(capsys.readouterr().out)
    assert [p["name"] for p in listed] == planner_names()
    by_name = {p["name"]: p for p in listed}
    assert by_name["rrtstar"]["asymptotically_optimal"] and by_name["rrtstar"]["anytime"]
    assert not by_name["rrtconnect"]["asymptotically_optimal"] and not by_name["rrtconnect"]["anytime"]
    assert by_name["fmt"]["asymptotically_optimal"] and not by_name["fmt"]["anytime"]
    assert by_name["astar"]["reproducible"] == "yes" and by_name["prm"]["reproducible"] == "no"
    step = next(p for p in by_name["astar"]["params"] if p["name"] == "step")
    assert step["default"] == 0.5 and step["range"] == "(0, inf)"
    objective = next(p for p in by_name["rrtstar"]["params"] if p["name"] == "objective")
    assert objective["range"] == "length|clearance"
    assert bench(["planners", "rrt"]) == 0
    text = capsys.readouterr().out
    assert "goal_bias" in text and "[0, 1]" in text
    assert bench(["planners", "nosuch"]) == 2


# --------------------------------------------------------------------------- --jobs


def test_jobs_2_gives_the_records_of_jobs_1_apart_from_times():
    names = ["astar"] + sorted(REPRODUCIBLE)
    # a generous limit: these stop at their first path, and a timeout under load would hide the point
    one = run_benchmark([CROWDED], names, runs=2, time_limit_s=5.0, seed=9, jobs=1, simplify=SimplifyOptions()).records
    two = run_benchmark([CROWDED], names, runs=2, time_limit_s=5.0, seed=9, jobs=2, simplify=SimplifyOptions()).records
    assert [comparable(r) for r in one] == [comparable(r) for r in two]
    assert all(r["solved"] and r["simplified_path"] is not None for r in one)
    assert len({json.dumps(r["path"]) for r in one}) > 1  # the records differ between planners and seeds


def test_jobs_2_keeps_the_first_solution_of_anytime_planners():
    names = sorted(FIRST_SOLUTION_REPRODUCIBLE)
    one = run_benchmark([CROWDED], names, runs=1, time_limit_s=0.2, seed=9, jobs=1).records
    two = run_benchmark([CROWDED], names, runs=1, time_limit_s=0.2, seed=9, jobs=2).records
    assert [r["first_solution_cost"] for r in one] == [r["first_solution_cost"] for r in two]
    assert all(r["first_solution_cost"] is not None for r in one)
    for record in one:  # the convergence record is kept, on the fixed grid
        if record["planner"] != "aorrtc":  # AORRTC cannot be resumed, so it has none
            assert [t for t, _ in record["cost_history"]] == [0.05, 0.1, 0.15, 0.2]
            assert record["cost_interval_s"] == 0.05


def test_the_results_file_keeps_the_cost_history_and_the_settings(tmp_path):
    out = tmp_path / "r.json"
    assert (
        bench(
            [
                "run",
                str(ROOT / "worlds/single.json"),
                "--planners",
                "astar,rrtstar",
                "--runs",
                "1",
                "--time-limit",
                "0.2",
                "--objective",
                "clearance",
                "--simplify",
                "--json",
                str(out),
            ]
        )
        == 0
    )
    document = json.loads(out.read_text())
    assert document["settings"]["objective"] == "clearance" and document["settings"]["simplify"] == {"smooth": False}
    rrtstar = next(r for r in document["runs"] if r["planner"] == "rrtstar")
    assert len(rrtstar["cost_history"]) == 4 and rrtstar["objective"] == "clearance"
    astar = next(r for r in document["runs"] if r["planner"] == "astar")
    assert astar["simplified_path"] is not None and astar["objective"] is None
