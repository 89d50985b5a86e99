"""A start within the goal tolerance of the goal: answered by the one-point path [start], without planning."""

import json
import warnings

import numpy as np
import pytest
from conftest import WORLDS
from test_cli import bench

from spherebench.errors import ParameterError, WorldWarning
from spherebench.geometry import check_path
from spherebench.planner import Budget, Planner, PlanResult, Problem, Status, make_planner, planner_names
from spherebench.world import load_world, world_from_dict


def world(goal, start=(-5.0, 0.0, 0.0), **extra):
    return world_from_dict(
        {
            "boundary": {"center": [0, 0, 0], "radius": 10},
            "safety_rim": 0.3,
            "obstacles": [{"center": [0, 0, 0], "radius": 2, "name": "pillar"}],
            "start": list(start),
            "goal": list(goal),
            **extra,
        },
        check_points=False,
    )


def test_check_path_accepts_one_point_within_the_tolerance_only():
    near = world([-5.0, 0.015, 0.0])
    assert check_path(near, [near.start]).valid
    far = world([-5.0, 0.025, 0.0])
    assert not check_path(far, [far.start]).valid


@pytest.mark.parametrize("name", planner_names())
def test_every_planner_answers_with_the_start_alone(name):
    problem = Problem(world([-5.0, 0.0, 0.01]))
    result = make_planner(name).plan(problem, Budget(1.0), seed=1)
    assert result.status is Status.EXACT
    assert np.array_equal(result.path, [problem.world.start])
    assert check_path(problem.world, result.path).valid
    assert result.collision_checks == 0 and result.expanded is None and result.graph_states is None
    assert "within goal_tolerance 0.02" in result.message and "not called" in result.message
    assert result.params == make_planner(name).check_problem(problem)  # what a real run records


class Wanderer(Planner):
    """A planner that would fail the test if it were called."""

    name = "wanderer"

    def plan(self, problem, budget, *, seed=None):
        raise AssertionError("called")


class Child(Wanderer):
    def plan(self, problem, budget, *, seed=None):
        return super().plan(problem, budget, seed=seed)


def test_any_subclass_is_answered_without_being_called():
    trivial, real = Problem(world([-5.0, 0.0, 0.0])), Problem(world([5.0, 0.0, 0.0]))
    for planner in (Wanderer(), Child()):
        assert planner.plan(trivial, Budget(1.0)).status is Status.EXACT
        with pytest.raises(AssertionError, match="called"):
            planner.plan(real, Budget(1.0))


def test_bad_parameters_are_still_refused_and_bad_points_still_answered():
    trivial = Problem(world([-5.0, 0.0, 0.0]))
    with pytest.raises(ParameterError):
        make_planner("astar", step=-1).plan(trivial, Budget(1.0))
    inside = Problem(world([0.0, 0.0, 0.01], start=(0.0, 0.0, 0.0)))
    result: PlanResult = make_planner("astar").plan(inside, Budget(1.0))
    assert result.status is Status.INVALID_START


def test_loading_warns_once(tmp_path):
    data = json.loads((WORLDS / "single.json").read_text())
    data["goal"] = list(data["start"])
    path = tmp_path / "same.json"
    path.write_text(json.dumps(data))
    with pytest.warns(WorldWarning, match="within goal_tolerance") as caught:
        load_world(path)
    assert len(caught) == 1
    with warnings.catch_warnings():
        warnings.simplefilter("error", WorldWarning)
        load_world(WORLDS / "single.json")


def test_bench_run_one_warning_and_records_that_say_why(tmp_path):
    data = json.loads((WORLDS / "single.json").read_text())
    data["goal"] = list(data["start"])
    path = tmp_path / "same.json"
    path.write_text(json.dumps(data))
    out = tmp_path / "r.json"
    done = bench("run", str(path), "--planners", "astar,rrtconnect,prm", "--runs", "2", "--json", str(out), "--quiet")
    assert done.returncode == 0, done.stderr
    lines = [line for line in done.stderr.splitlines() if line.startswith("warning: ")]
    assert len(lines) == 1 and str(path) in lines[0] and "one-point path" in lines[0]
    runs = json.loads(out.read_text())["runs"]
    assert len(runs) == 6
    for run in runs:
        assert run["status"] == "exact" and run["path"] == [data["start"]] and run["path_length"] == 0
        assert "not called" in run["message"]
    # the tables and the report divide by lengths: a length of 0 must not break them
    assert bench("report", str(out)).returncode == 0
