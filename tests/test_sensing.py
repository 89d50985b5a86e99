"""``bench run --sensing R``: the robot that discovers the world as it moves (benchmarks/running/sensing/robot.py).

Every travelled path is re-proven against the true world here too, and the
model itself is checked from the records: every move is at most R / 2, every
known obstacle came within R of a place the robot stood, and no other did.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from conftest import WORLDS, bench, make_world, sealed_world

from spherebench.benchmarks.running.runner import run_benchmark
from spherebench.benchmarks.running.sensing.robot import SensingOptions, replan_seed, run_sensing
from spherebench.benchmarks.running.specs import WorldEntry
from spherebench.geometry import check_path, norms
from spherebench.metrics import path_length
from spherebench.planner import Budget, Problem, Status, make_planner
from spherebench.world import load_world

PLANNERS = ["astar", "astar-w1", "dstarlite", "rrtconnect"]
TRAP_WORLDS = ["crowded", "cup", "wall", "pocket"]


def sensing_runs(world, planners, radius, *, time_limit_s=10.0, runs=1, seed=1):
    result = run_benchmark(
        [WorldEntry(world)],
        planners,
        runs=runs,
        time_limit_s=time_limit_s,
        seed=seed,
        jobs=2,
        sensing=SensingOptions(radius),
    )
    assert not result.interrupted and len(result.records) == runs * len(planners)
    return result.records


def gaps(world, points):
    """(points, obstacles): distance from each point to each obstacle's grown surface."""
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    grown = world.obstacle_radii + world.safety_rim
    return np.stack([norms(world.obstacle_centers - p) - grown for p in points])


def assert_follows_the_model(world, record, radius):
    """The travelled path is valid, its moves are at most R / 2, and the robot knew what it came near."""
    assert record["status"] == "exact", record["message"]
    assert record["reached_goal"] is True and record["sensing_radius"] == radius
    path = np.array(record["path"])
    verdict = check_path(world, path)
    assert verdict.valid, verdict.reason
    assert np.all(np.linalg.norm(np.diff(path, axis=0), axis=1) <= radius / 2 * (1 + 1e-12))
    assert record["travelled_length"] == pytest.approx(path_length(path)) == pytest.approx(record["path_length"])
    nearest = gaps(world, path).min(axis=0)  # per obstacle: how close the robot came
    assert record["known_obstacles"] == [int(k) for k in np.flatnonzero(nearest <= radius)]
    assert 0 <= record["planning_time_max_s"] <= record["planning_time_total_s"] <= record["time_s"]
    # a replan needs a newly known obstacle: never more replans than obstacles learned
    assert 0 <= record["replans"] <= len(record["known_obstacles"]) and record["collision_checks"] > 0


@pytest.mark.parametrize("radius", [1.0, 2.0, 5.0])
@pytest.mark.parametrize("name", TRAP_WORLDS)
def test_every_travelled_path_is_valid_on_the_trap_worlds(name, radius):
    world = load_world(WORLDS / f"{name}.json")
    for record in sensing_runs(world, PLANNERS, radius):
        assert_follows_the_model(world, record, radius)
        assert record["full_knowledge_length"] is not None


def test_a_small_radius_makes_the_robot_replan_and_a_large_one_sees_more():
    world = load_world(WORLDS / "cup.json")
    small, large = (sensing_runs(world, ["astar"], radius)[0] for radius in (1.0, 5.0))
    assert small["replans"] >= 1
    assert len(large["known_obstacles"]) > len(small["known_obstacles"])


def test_obstacles_out_of_range_of_the_straight_line_give_the_straight_path_and_no_replans():
    # the lattice planners' free-space path from (-5, 0, 0) to (5, 0, 0) is the x axis
    far = [((0.0, 4.0, 0.0), 1.0), ((2.0, 0.0, -4.5), 0.5), ((-3.0, -3.0, 3.0), 1.0)]
    world = make_world(far, rim=0.2)
    radius = 2.0
    assert gaps(world, [(x, 0.0, 0.0) for x in np.linspace(-5, 5, 101)]).min() > radius
    for record in sensing_runs(world, ["astar", "astar-w1", "thetastar", "dstarlite"], radius):
        assert_follows_the_model(world, record, radius)
        assert record["replans"] == 0 and record["known_obstacles"] == []
        path = np.array(record["path"])
        assert np.all(path[:, 1:] == 0.0)
        assert record["path_length"] == pytest.approx(10.0, abs=0.02)
        assert record["path_length"] == pytest.approx(record["full_knowledge_length"], abs=1e-12)


def test_an_obstacle_found_on_the_way_makes_the_robot_replan():
    world = make_world([((0.0, 0.0, 0.0), 1.5)], rim=0.2)
    result = run_sensing(make_planner("astar"), Problem(world), Budget(10.0), 1, 1.0)
    assert result.status is Status.EXACT
    assert result.replans == 1 and result.known_obstacles == [0]
    assert check_path(world, result.path).valid
    assert result.planning_time_max_s <= result.planning_time_total_s <= result.time_s


@pytest.mark.parametrize("planner", ["astar", "dstarlite"])
def test_a_sealed_goal_is_infeasible_on_what_is_known(planner):
    world = sealed_world()
    [record] = sensing_runs(world, [planner], 5.0, time_limit_s=20.0)
    assert record["status"] == "infeasible", record["message"]
    assert record["reached_goal"] is False and record["path"] is None
    assert "no path on what is known" in record["message"]
    assert f"of {len(world.obstacles)} obstacles known" in record["message"]
    assert len(record["known_obstacles"]) > 0 and record["travelled_length"] > 0


def test_the_full_knowledge_length_is_the_planner_on_the_whole_world():
    world = load_world(WORLDS / "crowded.json")
    [record] = sensing_runs(world, ["astar-w1"], 2.0)
    whole = make_planner("astar-w1").plan(Problem(world), Budget(10.0))
    assert record["full_knowledge_length"] == pytest.approx(path_length(whole.path), abs=1e-12)


def test_seeded_runs_are_reproducible_and_replans_get_their_own_seeds():
    world = load_world(WORLDS / "wall.json")
    first, again = (sensing_runs(world, ["rrtconnect", "astar"], 1.0, seed=4) for _ in range(2))
    for a, b in zip(first, again):
        assert a["planner"] == b["planner"] and a["path"] == b["path"] and a["replans"] == b["replans"]
    assert replan_seed(4, 0) == 4
    seeds = {replan_seed(4, k) for k in range(1, 50)} | {replan_seed(5, k) for k in range(1, 50)}
    assert len(seeds) == 98 and all(0 <= s < 2**32 for s in seeds)


def test_anytime_and_threaded_planners_work_in_sensing_mode():
    world = load_world(WORLDS / "crowded.json")
    for record in sensing_runs(world, ["rrtstar", "prm"], 2.0, time_limit_s=5.0):
        assert_follows_the_model(world, record, 2.0)


@pytest.mark.parametrize("value", ["nan", "inf", -1.0, 0.0, True])
def test_the_options_refuse_a_radius_that_is_not_a_finite_number_above_zero(value):
    with pytest.raises(Exception, match="finite number > 0"):
        SensingOptions(float(value) if isinstance(value, str) else value)


# --------------------------------------------------------------------------- the command line


@pytest.mark.parametrize("value", ["0", "-1", "nan", "inf", "-inf", "two", ""])
def test_a_bad_radius_is_one_line_and_exit_2(value):
    done = bench("run", "crowded", "--sensing", value, "--runs", "1")
    assert done.returncode == 2 and done.stdout == ""
    assert len(done.stderr.splitlines()) == 1 and "--sensing" in done.stderr


@pytest.mark.parametrize(
    "extra, word",
    [
        (["--simplify"], "--simplify"),
        (["--simplify", "--smooth"], "--simplify"),
        (["--scheduler", "local:1"], "--scheduler"),
    ],
)
def test_options_it_cannot_honour_are_refused(extra, word, tmp_path):
    out = tmp_path / "r.json"
    done = bench("run", "crowded", "--sensing", "2", "--runs", "1", "--json", str(out), *extra)
    assert done.returncode == 2 and done.stdout == "" and not out.exists()
    assert len(done.stderr.splitlines()) == 1 and word in done.stderr and "--sensing" in done.stderr


def test_the_command_line_table_results_and_resume(tmp_path):
    out = tmp_path / "r.json"
    common = ["run", "cup", "--planners", "astar,rrtconnect", "--time-limit", "5", "--json", str(out), "--quiet"]
    done = bench(*common, "--runs", "1", "--sensing", "2")
    assert done.returncode == 0, done.stderr
    header = done.stdout.splitlines()[0]
    for column in ("reached", "replans", "plan ms total", "plan ms max", "travelled med", "travelled / full"):
        assert column in header
    document = json.loads(out.read_text())
    assert document["settings"]["sensing_radius"] == 2.0
    world = load_world(WORLDS / "cup.json")
    for record in document["runs"]:
        assert_follows_the_model(world, record, 2.0)
    # --resume: the same radius reuses the finished runs, another radius (or none) is refused
    again = bench(*common, "--runs", "2", "--sensing", "2", "--resume")
    assert again.returncode == 0, again.stderr
    assert "resumed: 2 runs reused" in again.stderr
    assert len(json.loads(out.read_text())["runs"]) == 4
    for other in (["--sensing", "3"], []):
        refused = bench(*common, "--runs", "2", "--resume", *other)
        assert refused.returncode == 2 and len(refused.stderr.splitlines()) == 1, refused.stderr
        assert "sensing_radius = 2.0" in refused.stderr


def test_the_normal_table_is_unchanged_without_sensing():
    done = bench("run", "single", "--planners", "astar", "--runs", "1", "--quiet")
    assert done.returncode == 0 and "replans" not in done.stdout and "solved" in done.stdout.splitlines()[0]


def test_increment_is_half_the_radius():
    assert SensingOptions(3.0).increment == 1.5
    assert math.isclose(SensingOptions(0.1).increment, 0.05)


def test_pictures_and_meshes_fade_the_obstacles_no_run_sensed():
    from spherebench import mesh, palette, plot

    world = load_world(WORLDS / "multi.json")
    records = [
        {"world": world.name, "planner": "astar", "run": 0, "solved": False, "path": None, "known_obstacles": [0, 2]},
        {"world": world.name, "planner": "astar", "run": 1, "solved": False, "path": None, "known_obstacles": [2, 3]},
    ]
    faint = palette.never_sensed(world.name, len(world.obstacles), records)
    assert faint == set(range(len(world.obstacles))) - {0, 2, 3}
    assert palette.never_sensed(world.name, len(world.obstacles), [{**records[0], "known_obstacles": None}]) == set()
    parts = {part.name: part for part in mesh.scene_parts(world, records)}
    for k in range(len(world.obstacles)):
        part = next(p for name, p in parts.items() if name.startswith(f"obstacle {k}"))
        expected = palette.UNSENSED_OBSTACLE_COLOR if k in faint else palette.OBSTACLE_COLOR
        assert tuple(part.color) == tuple(expected)
    figure = plot.world_figure(world, records)
    surfaces = [c for c in figure.axes[0].collections if c.__class__.__name__ == "Poly3DCollection"]
    alphas = [s.get_alpha() for s in surfaces[: len(world.obstacles)]]
    assert [a < 0.1 for a in alphas] == [k in faint for k in range(len(world.obstacles))]


def test_a_run_out_of_time_is_a_timeout():
    # a fine lattice on the sealed goal: planning calls that search long, and a short limit for the run
    world = sealed_world()
    [record] = run_benchmark(
        [WorldEntry(world)],
        ["astar-w1"],
        runs=1,
        time_limit_s=0.3,
        overrides={"astar-w1": {"step": 0.1}},
        sensing=SensingOptions(1.0),
    ).records
    assert record["status"] == "timeout", record["message"]
    assert record["path"] is None and record["reached_goal"] is False
    assert "time limit" in record["message"] and record["travelled_length"] is not None


def test_the_notices_say_how_anytime_planners_are_budgeted():
    from spherebench.benchmarks.running.sensing.robot import THREADED_PLAN_SHARE
    from spherebench.benchmarks.running.sensing.runs import notices

    lines = notices(["astar", "rrtstar", "prm"], SensingOptions(2.0), None, 1.0)
    assert "within 2 of their grown surface" in lines[0] and "at most 1 between looks" in lines[0]
    assert any("rrtstar" in line and "after 1 iteration " in line for line in lines)
    assert any("prm" in line and f"{THREADED_PLAN_SHARE:g} s" in line for line in lines)
    assert any("after 5 iterations" in line for line in notices(["rrtstar"], SensingOptions(2.0), 5, 1.0))
    assert len(notices(["astar", "dstarlite"], SensingOptions(2.0), None, 1.0)) == 1
