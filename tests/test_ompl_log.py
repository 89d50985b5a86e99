"""spherebench.benchmarks.results.ompl_log: ompl_benchmark_statistics reads our logs into Planner Arena's database."""

from __future__ import annotations

import shutil
import sqlite3
import subprocess
import sys
from datetime import datetime
from pathlib import Path

import pytest

from spherebench.benchmarks.results import ompl_log
from spherebench.benchmarks.results.write import results_document
from spherebench.benchmarks.running.runner import run_benchmark
from spherebench.benchmarks.running.specs import WorldEntry
from spherebench.geometry import check_path
from spherebench.world import load_world, world_from_dict

REPO = Path(__file__).resolve().parents[1]


def statistics_script() -> str:
    """The ompl_benchmark_statistics the ompl package installed (next to this Python, else on PATH)."""
    beside = Path(sys.executable).with_name("ompl_benchmark_statistics")
    found = str(beside) if beside.exists() else shutil.which("ompl_benchmark_statistics")
    assert found, "ompl_benchmark_statistics is installed with the ompl package; it is missing"
    return found


def to_database(log_text: str, folder: Path) -> sqlite3.Connection:
    log, database = folder / "bench.log", folder / "bench.db"
    log.write_text(log_text, encoding="utf-8")
    done = subprocess.run(
        [statistics_script(), str(log), "-d", str(database)], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    connection = sqlite3.connect(database)
    connection.row_factory = sqlite3.Row
    return connection


WORLD = world_from_dict(
    {
        "name": "ball world",
        "boundary": {"center": [0, 0, 0], "radius": 10},
        "safety_rim": 0.3,
        "obstacles": [{"center": [0, 0, 0], "radius": 2}],
        "start": [-5, 0, 0],
        "goal": [5, 0, 0],
    }
)
OVER = [[-5.0, 0.0, 0.0], [0.0, 3.0, 0.0], [5.0, 0.0, 0.0]]


def _record(planner, run, **fields):
    record = {
        "world": WORLD.name,
        "planner": planner,
        "run": run,
        "seed": 1 + run,
        "status": "exact",
        "solved": True,
        "time_s": 0.01,
        "solve_time_s": 0.008,
        "first_solution_s": 0.01,
        "path_length": 11.66,
        "min_clearance": 0.9,
        "mean_state_clearance": 1.7,
        "goal_distance": 0.0,
        "expanded": None,
        "graph_states": None,
        "collision_checks": 100,
        "waypoints": 3,
        "message": None,
        "cost_history": None,
        "path": OVER,
        "params": {},
    }
    record.update(fields)
    return record


@pytest.fixture(scope="module")
def document():
    assert check_path(WORLD, OVER).valid
    records = [
        _record("astar", 0, params={"step": 0.5, "weight": 2.0}, expanded=30, time_s=0.004),
        _record("astar", 1, params={"step": 0.5, "weight": 2.0}, expanded=31, time_s=0.005),
        _record(
            "rrtstar",
            0,
            params={"range": 2.0},
            graph_states=900,
            time_s=1.0,
            setup_s=0.0003,  # this run built the set-up the next one kept
            cost_history=[[0.1, 13.0], [0.5, 12.0], [0.5, 12.0], [1.0, 11.7]],
        ),
        _record(
            "rrtstar",
            1,
            params={"range": 2.0},
            status="timeout",
            solved=False,
            time_s=1.0,
            first_solution_s=None,
            path_length=None,
            min_clearance=None,
            mean_state_clearance=None,
            solve_time_s=None,
            goal_distance=None,
            waypoints=None,
            graph_states=1200,
            path=None,
        ),
    ]
    settings = {"runs": 2, "time_limit_s": 1.0, "seed": 1, "planners": ["astar", "rrtstar"]}
    return results_document(records, [WorldEntry(WORLD, "worlds/ball.json")], settings)


def test_header_follows_ompls_layout(document):
    lines = ompl_log.benchmark_log(document, WORLD.name, started=datetime(2024, 5, 6, 7, 8, 9)).splitlines()
    assert lines[0].startswith("Spherebench version ")
    assert lines[1] == "Experiment ball_world"  # OMPL's reader keeps only the last word of the name
    assert "Starting at 2024-05-06 07:08:09" in lines
    for expected in ("1 is the random seed", "1.0 seconds per run", "2 runs per planner", "2 planners"):
        assert expected in lines


def test_statistics_script_reads_every_value_back(tmp_path, document):
    text = ompl_log.benchmark_log(document, WORLD.name, started=datetime(2024, 5, 6, 7, 8, 9), total_time_s=2.5)
    db = to_database(text, tmp_path)
    experiment = db.execute("SELECT * FROM experiments").fetchone()
    assert (
        experiment["name"],
        experiment["timelimit"],
        experiment["runcount"],
        experiment["seed"],
        experiment["totaltime"],
        experiment["date"],
    ) == ("ball_world", 1.0, 2, "1", 2.5, "2024-05-06 07:08:09")
    assert experiment["version"].startswith("Spherebench ")
    assert (experiment["obstacles"], experiment["safety_rim"], experiment["world_file"]) == (1, 0.3, "worlds/ball.json")

    configs = db.execute("SELECT id, name, settings FROM plannerConfigs ORDER BY id").fetchall()
    assert [c["name"] for c in configs] == ["astar", "rrtstar"]
    assert configs[0]["settings"] == "step = 0.5\n;weight = 2.0\n;"

    rows = db.execute(
        "SELECT plannerConfigs.name AS planner, runs.* FROM runs JOIN plannerConfigs "
        "ON runs.plannerid = plannerConfigs.id ORDER BY runs.id"
    ).fetchall()
    records = document["runs"]
    assert len(rows) == len(records)
    for row, record in zip(rows, records):
        assert row["planner"] == record["planner"]
        # OMPL's meanings under OMPL's names, Spherebench's under its own
        assert row["time"] == (record["solve_time_s"] if record["solve_time_s"] is not None else record["time_s"])
        assert row["run_time"] == record["time_s"]
        assert row["setup_time"] == record.get("setup_s")
        assert row["solved"] == int(record["solved"])
        assert row["solution_length"] == record["path_length"]
        assert row["solution_clearance"] == record["mean_state_clearance"]
        assert row["minimum_clearance"] == record["min_clearance"]
        assert row["graph_states"] == record["graph_states"]
        assert row["expanded_states"] == record["expanded"]
        assert row["seed"] == record["seed"]
    assert [row["setup_time"] for row in rows] == [None, None, 0.0003, None]
    assert [r["status"] for r in rows] == [6, 6, 6, 4]
    statuses = dict(db.execute("SELECT value, description FROM enums WHERE name = 'status'").fetchall())
    assert (statuses[6], statuses[4]) == ("Exact solution", "Timeout")
    assert rows[3]["solution_length"] is None and rows[3]["correct_solution"] is None  # unsolved: NULL

    progress = db.execute("SELECT runid, time, best_cost FROM progress ORDER BY runid, time").fetchall()
    rrtstar_run = rows[2]["id"]
    assert [tuple(p) for p in progress] == [
        (rrtstar_run, 0.1, 13.0),
        (rrtstar_run, 0.5, 12.0),
        (rrtstar_run, 1.0, 11.7),
    ]  # the repeated 0.5 s sample once
    best = db.execute("SELECT plannerid FROM bestPlannerConfigs").fetchall()
    assert len(best) == 2  # the views Planner Arena reads were built


def test_text_that_would_break_the_format_is_flattened(tmp_path, document):
    odd = dict(document)
    odd["runs"] = [dict(r, params={"note": "a; b = c\nd"}) for r in document["runs"]]
    db = to_database(ompl_log.benchmark_log(odd, WORLD.name), tmp_path)
    assert db.execute("SELECT settings FROM plannerConfigs").fetchone()[0] == "note = a, b: c d\n;"
    assert db.execute("SELECT COUNT(*) FROM runs").fetchone()[0] == 4


def test_a_world_not_in_the_results_is_refused(document):
    from spherebench.errors import UsageError

    with pytest.raises(UsageError, match="no world named 'nowhere'.*'ball world'"):
        ompl_log.benchmark_log(document, "nowhere")


def test_real_benchmark_log_becomes_a_planner_arena_database(tmp_path):
    """A real run of A*, RRT* (anytime) and RRT-Connect, through OMPL's own script."""
    world = load_world(REPO / "worlds" / "single.json")
    planners = ["astar", "rrtstar", "rrtconnect"]
    result = run_benchmark([WorldEntry(world, "worlds/single.json")], planners, runs=2, time_limit_s=0.2, seed=3)
    for record in result.records:
        if record["path"] is not None:
            assert check_path(world, record["path"]).valid
    settings = {"runs": 2, "time_limit_s": 0.2, "seed": 3, "planners": planners}
    document = results_document(result.records, [WorldEntry(world, "worlds/single.json")], settings)
    target = tmp_path / "single.log"
    ompl_log.write_benchmark_log(target, document, world.name)
    db = to_database(target.read_text(encoding="utf-8"), tmp_path)

    counts = dict(
        db.execute(
            "SELECT plannerConfigs.name, COUNT(*) FROM runs JOIN plannerConfigs "
            "ON runs.plannerid = plannerConfigs.id GROUP BY plannerConfigs.name"
        ).fetchall()
    )
    assert counts == {"astar": 2, "rrtstar": 2, "rrtconnect": 2}
    lengths = [row[0] for row in db.execute("SELECT solution_length FROM runs ORDER BY id")]
    assert lengths == [r["path_length"] for r in result.records]
    times = db.execute("SELECT time, run_time, setup_time, solution_clearance, minimum_clearance FROM runs ORDER BY id")
    for (solve_time, total, setup, mean_clearance, minimum), r in zip(times, result.records):
        assert solve_time == pytest.approx(r["solve_time_s"]) and 0 < solve_time <= total == pytest.approx(r["time_s"])
        # the OMPL planners' first run of the world built the set-up the second kept; the A* has none
        assert (setup is not None) == (r["planner"] != "astar" and r["run"] == 0)
        assert minimum == pytest.approx(r["min_clearance"]) and mean_clearance >= minimum
    anytime = [r for r in result.records if r["cost_history"]]
    assert anytime, "RRT* should have recorded its best cost over time"
    progress_rows = db.execute("SELECT COUNT(*) FROM progress").fetchone()[0]
    assert progress_rows == sum(len({t for t, _ in r["cost_history"]}) for r in anytime)
    assert db.execute("SELECT COUNT(*) FROM bestPlannerConfigsPerExperiment").fetchone()[0] == 3
