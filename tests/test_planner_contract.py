"""One conformance suite over every registered planner, as scikit-learn's check_estimator (no copy per planner).

Each planner must: solve a free world, report an invalid start and goal as
statuses, respect its time limit, give the same path for the same seed, and
return only paths that pass the exact, independent re-check.
"""

from __future__ import annotations

import time

import numpy as np
import oracle
import pytest
from conftest import WORLDS, make_box_world, make_world, sealed_world

from spherebench.geometry import check_path
from spherebench.isolation import hard_limit_s
from spherebench.planner import Budget, Problem, Status, make_planner, planner_names
from spherebench.world import load_world

ALL = planner_names()
# How far past its limit a planner may report finishing (its last iteration, the
# path extraction, the planner's tear-down); documented in the README.
OVERRUN_S = 0.25


def budget_for(planner) -> Budget:
    # anytime planners use their whole budget, so keep it short; the others stop when
    # done, so give them room on a loaded machine (this suite asserts no speed)
    return Budget(0.3 if planner.anytime else 30.0)


def assert_valid(world, result):
    assert result.status is Status.EXACT, result.message
    verdict = check_path(world, result.path)
    assert verdict.valid, verdict.reason


# OMPL 2.0.1's AORRTC cannot solve a world whose straight start-goal line is free: it collapses its
# path to [goal, goal] and answers "invalid goal" (reported as error). Strict: if OMPL fixes it,
# this test starts passing and the marker must go.
FREE_WORLD_BROKEN = {"aorrtc": "OMPL 2.0.1 AORRTC answers 'invalid goal' when the straight line is free"}


@pytest.mark.parametrize(
    "name",
    [
        pytest.param(n, marks=pytest.mark.xfail(reason=FREE_WORLD_BROKEN[n], strict=True))
        if n in FREE_WORLD_BROKEN
        else n
        for n in ALL
    ],
)
def test_solves_a_free_world(name):
    world = make_world(start=(-4.0, 1.0, 0.0), goal=(4.0, -1.0, 2.0))
    planner = make_planner(name)
    result = planner.plan(Problem(world), budget_for(planner), seed=1)
    assert_valid(world, result)
    assert result.first_solution_s is not None and 0 < result.first_solution_s <= result.time_s
    assert result.collision_checks > 0
    # recorded: every parameter with the value the planner was given, except those left for the planner to
    # choose (None, or OMPL's 0 for "work it out"), which are recorded as resolved
    given = planner.get_params()
    assert set(given) <= set(result.params)
    for key, value in given.items():
        assert result.params[key] == value or (value in (None, 0) and result.params[key] is not None), (key, value)


@pytest.mark.parametrize("name", ALL)
def test_solves_single_with_a_valid_path(name):
    world = load_world(WORLDS / "single.json")
    planner = make_planner(name)
    assert_valid(world, planner.plan(Problem(world), budget_for(planner), seed=2))


def box_single():
    """A box arena (20 x 12 x 6, rim 0.3) with one sphere across the straight line, which also blocks the middle
    of the box's height, so the path goes round it close to the walls."""
    return make_box_world([((10.0, 6.0, 3.0), 2.5)], rim=0.3, start=(2.0, 6.0, 3.0), goal=(18.0, 6.5, 2.5))


@pytest.mark.parametrize("name", ALL)
def test_solves_a_box_world_with_a_valid_path(name):
    world = box_single()
    planner = make_planner(name)
    result = planner.plan(Problem(world), budget_for(planner), seed=2)
    assert_valid(world, result)
    assert oracle.path_violation(world, result.path) is None  # and exactly, in rationals
    low, high = np.array(world.boundary.min) + 0.3, np.array(world.boundary.max) - 0.3
    assert np.all(result.path >= low) and np.all(result.path <= high)


@pytest.mark.parametrize("name", ALL)
def test_reports_invalid_start_and_goal_in_a_box(name):
    planner = make_planner(name)
    outside = make_box_world(start=(0.1, 2.0, 2.0), rim=0.3, check_points=False)  # in the box, not the shrunk one
    result = planner.plan(Problem(outside), Budget(0.5), seed=1)
    assert result.status is Status.INVALID_START and result.path is None
    beyond = make_box_world(goal=(18.0, 10.0, 6.5), check_points=False)
    result = planner.plan(Problem(beyond), Budget(0.5), seed=1)
    assert result.status is Status.INVALID_GOAL and result.path is None


@pytest.mark.parametrize("name", ALL)
def test_every_returned_path_is_valid_in_the_warehouse(name):
    world = load_world("warehouse")
    planner = make_planner(name)
    for seed in (1, 2):
        result = planner.plan(Problem(world), Budget(0.3), seed=seed)
        if result.path is not None:
            assert check_path(world, result.path).valid
            assert oracle.path_violation(world, result.path) is None
        assert result.status in (Status.EXACT, Status.TIMEOUT, Status.APPROXIMATE)


@pytest.mark.parametrize("name", ALL)
def test_reports_invalid_start_and_goal(name):
    planner = make_planner(name)
    obstacle = [((0.0, 0.0, 0.0), 1.0)]
    inside = make_world(obstacle, start=(0.2, 0.0, 0.0), check_points=False)
    result = planner.plan(Problem(inside), Budget(0.5), seed=1)
    assert result.status is Status.INVALID_START and result.path is None
    outside = make_world(obstacle, goal=(12.0, 0.0, 0.0), check_points=False)
    result = planner.plan(Problem(outside), Budget(0.5), seed=1)
    assert result.status is Status.INVALID_GOAL and result.path is None


@pytest.mark.parametrize("name", ALL)
def test_respects_the_time_limit(name):
    planner = make_planner(name, **({"step": 0.2, "weight": 1.0} if name.startswith("astar") else {}))
    budget = Budget(0.3)
    began = time.monotonic()
    result = planner.plan(Problem(sealed_world()), budget, seed=1)
    waited = time.monotonic() - began
    assert result.status in (Status.TIMEOUT, Status.INFEASIBLE, Status.APPROXIMATE), result.status
    assert result.path is None
    assert result.time_s <= budget.time_limit_s + OVERRUN_S
    assert waited <= hard_limit_s(budget) + 1.0


def reproducibility(name):
    return getattr(make_planner(name), "reproducible", "yes")


@pytest.mark.parametrize("name", [n for n in ALL if reproducibility(n) == "yes"])
def test_same_seed_same_path(name):
    world = load_world(WORLDS / "multi.json")
    planner = make_planner(name)
    first, second = (planner.plan(Problem(world), budget_for(planner), seed=11) for _ in range(2))
    assert_valid(world, first)
    assert np.array_equal(first.path, second.path)


@pytest.mark.parametrize("name", [n for n in ALL if reproducibility(n) == "first solution"])
def test_same_seed_same_path_under_an_iteration_budget(name):
    # anytime planners: a work budget instead of the clock ends the improvement, so the
    # whole path (not only the first solution) is the same for the same seed
    world = load_world(WORLDS / "multi.json")
    planner = make_planner(name)
    budget = Budget(20.0, iterations=300)
    first, second = (planner.plan(Problem(world), budget, seed=11) for _ in range(2))
    assert_valid(world, first)
    assert first.stopped_by == "iterations"
    assert np.array_equal(first.path, second.path)
    assert [c for _, c in first.cost_history or []] == [c for _, c in second.cost_history or []]


def test_only_the_multi_threaded_planners_are_declared_not_reproducible():
    assert [n for n in ALL if reproducibility(n) == "no"] == ["prm", "prmstar"]


def test_different_seeds_explore_differently():
    world = load_world(WORLDS / "multi.json")
    paths = [make_planner("rrtconnect").plan(Problem(world), Budget(1.0), seed=s).path for s in (1, 2, 3)]
    assert not all(np.array_equal(paths[0], p) for p in paths[1:])


@pytest.mark.parametrize("name", ALL)
def test_every_returned_path_is_valid_on_crowded(name):
    world = load_world(WORLDS / "crowded.json")
    planner = make_planner(name)
    for seed in (1, 2):
        result = planner.plan(Problem(world), Budget(0.3), seed=seed)
        if result.path is not None:
            assert check_path(world, result.path).valid
        assert result.status in (Status.EXACT, Status.TIMEOUT, Status.APPROXIMATE)


@pytest.mark.parametrize("name", [n for n in ALL if reproducibility(n) != "no" and make_planner(n).uses_seed])
def test_a_reused_worker_gives_the_path_a_fresh_one_gives(name):
    # workers are reused across runs: a run's path must depend on its seed only
    from spherebench import isolation

    world = load_world(WORLDS / "multi.json")
    planner = make_planner(name)
    budget = Budget(20.0, iterations=200 if planner.anytime else None)
    isolation.shutdown()  # the next run gets a fresh worker
    fresh = planner.plan(Problem(world), budget, seed=5)
    other = planner.plan(Problem(world), budget, seed=9)  # the same worker, another seed
    again = planner.plan(Problem(world), budget, seed=5)  # the same worker again
    assert_valid(world, fresh)
    assert np.array_equal(fresh.path, again.path)
    assert not np.array_equal(fresh.path, other.path)  # and the seed does matter
