"""`bench run` end to end, through the real console entry point in a subprocess."""

from __future__ import annotations

import csv
import json
import math

import oracle
import pytest
from conftest import WORLDS, bench, refusal

from spherebench.world import world_from_dict

CROWDED = str(WORLDS / "crowded.json")


@pytest.fixture(scope="module")
def crowded_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    done = bench(
        "run",
        CROWDED,
        "--runs",
        "2",
        "--time-limit",
        "0.2",
        "--seed",
        "3",
        "--json",
        str(out / "r.json"),
        "--csv",
        str(out / "r.csv"),
    )
    return done, json.loads((out / "r.json").read_text()), (out / "r.csv").read_text()


def test_exit_status_and_table(crowded_run):
    done, _, _ = crowded_run
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0].split()[:3] == ["world", "config", "solved"]
    for planner in ("astar", "astar-w1", "rrtstar", "prm", "rrtconnect"):
        assert any(line.split()[:2] == ["crowded", planner] for line in lines), planner


def test_results_file_has_the_contract_fields(crowded_run):
    _, document, _ = crowded_run
    assert document["format"] == "spherebench-results/1"
    assert document["settings"]["runs"] == 2
    assert document["settings"]["time_limit_s"] == 0.2
    assert document["settings"]["seed"] == 3
    assert document["settings"]["planners"] == ["astar", "astar-w1", "rrtstar", "prm", "rrtconnect"]
    for key in ("python", "ompl", "numpy", "python-fcl", "host", "cpu"):
        assert document["environment"][key]
    assert document["environment"]["ompl"] == "2.0.1"
    [world_entry] = document["worlds"]
    assert world_entry["name"] == "crowded" and world_entry["file"] == CROWDED
    world = world_from_dict(world_entry["data"])
    runs = document["runs"]
    assert len(runs) == 5 * 2
    required = {
        "world",
        "planner",
        "params",
        "run",
        "seed",
        "status",
        "solved",
        "time_s",
        "first_solution_s",
        "path_length",
        "min_clearance",
        "expanded",
        "graph_states",
        "collision_checks",
        "path",
    }
    for record in runs:
        assert required <= set(record)
        assert record["seed"] == 3 + record["run"]
        assert record["status"] in {
            "exact",
            "approximate",
            "timeout",
            "infeasible",
            "invalid_start",
            "invalid_goal",
            "error",
        }
        if record["solved"]:
            # the recorded metrics agree with an independent recomputation from the recorded path: the
            # exact rational oracle of tests/oracle.py, which shares no code with the product
            assert oracle.path_violation(world, record["path"]) is None
            assert record["path_length"] == pytest.approx(oracle.path_length(record["path"]), rel=1e-12)
            assert record["min_clearance"] == pytest.approx(oracle.path_clearance(world, record["path"]), abs=1e-9)
            assert record["min_clearance"] >= world.safety_rim
            assert record["first_solution_s"] <= record["time_s"] + 1e-9
            # OMPL's time (inside solve()) is part of the whole; OMPL's mean state clearance is >= the minimum
            assert 0 < record["solve_time_s"] <= record["time_s"]
            expected = oracle.mean_state_clearance(world, record["path"])
            assert record["mean_state_clearance"] == pytest.approx(expected, abs=1e-9)
            assert record["mean_state_clearance"] >= record["min_clearance"] - 1e-12
        else:
            assert record["path"] is None and record["path_length"] is None
    astar = [r for r in runs if r["planner"] == "astar"]
    assert all(r["solved"] and r["expanded"] > 0 and r["graph_states"] is None for r in astar)
    assert astar[0]["params"] == {
        "step": 0.5,
        "weight": 2.0,
        "threshold": 1.0,
        "tolerance": 0.02,
        "accurate_convergence": True,
        "shortcut": False,
        "memory_limit_mb": 2048,
    }
    assert all(r["graph_states"] > 0 and r["expanded"] is None for r in runs if r["planner"] == "rrtstar")


def test_csv_has_one_row_per_run(crowded_run):
    _, document, text = crowded_run
    rows = list(csv.DictReader(text.splitlines()))
    assert len(rows) == len(document["runs"])
    assert {row["planner"] for row in rows} == {"astar", "astar-w1", "rrtstar", "prm", "rrtconnect"}
    for row, record in zip(rows, document["runs"]):
        if record["solved"]:
            assert math.isclose(float(row["path_length"]), record["path_length"])


def test_several_worlds_in_one_call(tmp_path):
    done = bench(
        "run",
        str(WORLDS / "single.json"),
        str(WORLDS / "multi.json"),
        "--planners",
        "astar,rrtconnect",
        "--runs",
        "1",
        "--json",
        str(tmp_path / "r.json"),
    )
    assert done.returncode == 0, done.stderr
    document = json.loads((tmp_path / "r.json").read_text())
    assert [w["name"] for w in document["worlds"]] == ["single", "multi"]
    assert {(r["world"], r["planner"]) for r in document["runs"]} == {
        ("single", "astar"),
        ("single", "rrtconnect"),
        ("multi", "astar"),
        ("multi", "rrtconnect"),
    }


def test_same_seed_same_astar_and_rrtconnect_paths(tmp_path):
    paths = []
    for n in (1, 2):
        done = bench(
            "run",
            CROWDED,
            "--planners",
            "astar,rrtconnect",
            "--runs",
            "2",
            "--seed",
            "5",
            "--json",
            str(tmp_path / f"{n}.json"),
        )
        assert done.returncode == 0
        paths.append([r["path"] for r in json.loads((tmp_path / f"{n}.json").read_text())["runs"]])
    assert paths[0] == paths[1]


def test_world_file_planner_parameters_are_used(tmp_path):
    data = json.loads((WORLDS / "single.json").read_text())
    data["planners"] = {"astar": {"step": 0.25}}
    world_file = tmp_path / "w.json"
    world_file.write_text(json.dumps(data))
    done = bench("run", str(world_file), "--planners", "astar", "--runs", "1", "--json", str(tmp_path / "r.json"))
    assert done.returncode == 0, done.stderr
    [record] = json.loads((tmp_path / "r.json").read_text())["runs"]
    assert record["params"]["step"] == 0.25


BAD_WORLDS = {
    "malformed.json": ('{"boundary": {', "not valid JSON"),
    "nan.json": (None, "NaN is not a number JSON allows"),
    "negative.json": (None, "obstacles[0].radius: must be > 0"),
    "inside.json": (None, "start: [0.0, 0.0, 0.0] is inside obstacles[0]"),
    "typo.json": (None, "obstacle: unknown key"),
    "string.json": (None, "boundary.radius: must be a number"),
}


def bad_world(tmp_path, name):
    text, _ = BAD_WORLDS[name]
    if text is None:
        data = json.loads((WORLDS / "single.json").read_text())
        if name == "nan.json":
            text = json.dumps(data).replace('"radius": 10.0', '"radius": NaN')
        elif name == "negative.json":
            data["obstacles"][0]["radius"] = -1
        elif name == "inside.json":
            data["start"] = [0.0, 0.0, 0.0]
            data["obstacles"][0]["center"] = [0.0, 0.0, 0.0]
        elif name == "typo.json":
            data["obstacle"] = data.pop("obstacles")
        elif name == "string.json":
            data["boundary"]["radius"] = "10"
        text = text or json.dumps(data)
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.parametrize("name", sorted(BAD_WORLDS))
def test_bad_world_one_line_exit_2_nothing_written(tmp_path, name):
    path = bad_world(tmp_path, name)
    results = tmp_path / "results.json"
    results.write_text("previous results")
    done = bench("run", str(path), "--runs", "1", "--json", str(results))
    assert done.returncode == 2
    line = refusal(done.stderr)
    assert str(path) in line and BAD_WORLDS[name][1] in line
    assert results.read_text() == "previous results"  # untouched, not truncated
    assert done.stdout == ""


@pytest.mark.parametrize(
    "args, expected",
    [
        (["--planners", "astar,nosuch"], "unknown planner 'nosuch'"),
        (["--time-limit", "0"], "must be a finite number > 0"),
        (["--time-limit", "-1"], "must be a finite number > 0"),
        (["--time-limit", "nan"], "must be a finite number > 0"),
        (["--runs", "0"], "must be >= 1"),
        (["--param", "astar.step=-1"], "parameter step must be > 0"),
        (["--param", "astar.stride=1"], "unknown parameter 'stride'"),
        (["--param", "astar"], "expected PLANNER.NAME=VALUE"),
        (["--json", "/nonexistent-folder/r.json"], "does not exist"),
        # parameters that cannot serve this world, and parameters of a planner that is not run
        (["--param", "astar.tolerance=0.5"], "tolerance 0.5 exceeds the world's goal_tolerance 0.02"),
        (["--param", "astar.step=1e-9"], "step 1e-09 is too small for this arena"),
        (["--planners", "astar", "--param", "rrt.range=-1"], "rrt: parameter range must be >= 0.0"),
    ],
)
def test_bad_options_one_line_exit_2(tmp_path, args, expected):
    done = bench("run", CROWDED, *args)
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and "Traceback" not in done.stderr
    assert expected in done.stderr


def test_missing_world_file(tmp_path):
    done = bench("run", str(tmp_path / "nope.json"))
    assert done.returncode == 2 and "nope.json: no such file, and no bundled world of that name" in done.stderr


def test_iterations_make_anytime_planners_reproducible_end_to_end(tmp_path):
    paths = []
    for n in (1, 2):
        done = bench(
            "run",
            str(WORLDS / "single.json"),
            "--planners",
            "rrtstar,bitstar",
            "--runs",
            "2",
            "--iterations",
            "200",
            "--time-limit",
            "20",
            "--jobs",
            str(n),
            "--json",
            str(tmp_path / f"{n}.json"),
        )
        assert done.returncode == 0, done.stderr
        runs = json.loads((tmp_path / f"{n}.json").read_text())["runs"]
        assert all(r["stopped_by"] == "iterations" for r in runs)
        paths.append([r["path"] for r in runs])
    assert paths[0] == paths[1]
    done = bench("run", CROWDED, "--iterations", "0")
    assert done.returncode == 2 and "--iterations" in done.stderr
