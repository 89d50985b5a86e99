"""The compiled A* core against the plain-Python reference search.

``planners/spec/astar.py`` is the specification; the core must give the
same status, the same path bit for bit, the same expansion, generation,
convergence-step and collision-check counts, on the paper's worlds and on
many random ones.  Every returned path is re-proven with the closed form.
The specification computes its own convergence radius, edge costs and goal
test from the parameters, so these comparisons also check what the planner
hands the core.  Without the compiled core the planner is the specification
and the comparisons are skipped.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import CONVERGENCE_RADII, convergence_edge_world, random_world, sealed_shell

from spherebench.geometry import check_path
from spherebench.planner import Budget, Problem, Status, make_planner
from spherebench.planners.lattice.astar import reference_plan
from spherebench.validity import COMPILED
from spherebench.world import load_world, world_from_dict

WORLDS = Path(__file__).resolve().parent.parent / "worlds"

needs_core = pytest.mark.skipif(
    not COMPILED, reason="needs the compiled core (spherebench._core): compares it with its specification"
)


def same_search(world, **params):
    """Plan with the core and the reference; assert they agree in everything; return the core's result."""
    core = make_planner("astar", **params).plan(Problem(world), Budget(30.0))
    reference = reference_plan(Problem(world), time_limit_s=30.0, **params)
    assert core.status is reference.status, (core.message, reference.message)
    assert core.expanded == reference.expanded
    assert core.collision_checks == reference.collision_checks
    assert (core.generated, core.convergence_steps) == (reference.generated, reference.convergence_steps)
    if reference.path is None:
        assert core.path is None
    else:
        assert core.path.shape == reference.path.shape
        assert np.array_equal(core.path, reference.path)  # bit for bit, not approximately
        verdict = check_path(world, core.path)
        assert verdict.valid, verdict.reason
    return core


@pytest.mark.parametrize("name", ["single", "multi", "crowded"])
@pytest.mark.parametrize("weight", [2.0, 1.0])
@needs_core
def test_paper_worlds_match_the_reference(name, weight):
    result = same_search(load_world(WORLDS / f"{name}.json"), weight=weight)
    assert result.status is Status.EXACT


RANDOM_CASES = 40


def random_case(seed: int):
    """World and A* parameters of random case ``seed``."""
    rng = np.random.default_rng(1000 + seed)
    params = {
        "step": float(rng.choice([0.5, 0.7, 1.0])),
        "weight": float(rng.choice([1.0, 1.5, 2.0])),
        "threshold": float(rng.choice([0.5, 1.0, 2.0])),
        "accurate_convergence": bool(rng.random() < 0.8),
    }
    return random_world(seed), params


@pytest.mark.parametrize("seed", range(RANDOM_CASES))
@needs_core
def test_random_worlds_match_the_reference(seed):
    world, params = random_case(seed)
    same_search(world, **params)


def test_random_cases_include_solved_and_unsolved_searches():
    # the comparison above proves less than it claims unless both kinds of outcome occur
    statuses = {
        make_planner("astar", **params).plan(Problem(world), Budget(5.0)).status
        for world, params in map(random_case, range(RANDOM_CASES))
    }
    assert Status.EXACT in statuses
    assert statuses & {Status.INFEASIBLE, Status.INVALID_START, Status.INVALID_GOAL}


@needs_core
def test_enclosed_start_is_infeasible_with_the_same_counts():
    # a shell of spheres around the start: the reachable lattice runs out
    shell = sealed_shell(3.0, 200, 0.6)
    world = world_from_dict(
        {"boundary": {"center": [0, 0, 0], "radius": 10}, "obstacles": shell, "start": [0, 0, 0], "goal": [7, 0, 0]}
    )
    result = same_search(world, step=0.5)
    assert result.status is Status.INFEASIBLE
    assert result.expanded > 100


@needs_core
def test_no_convergence_phase_matches_the_reference():
    world = world_from_dict(
        {
            "boundary": {"center": [0, 0, 0], "radius": 6},
            "obstacles": [],
            "start": [0, 0, 0],
            "goal": [2.0, 1.0, -0.5],
            "goal_tolerance": 0.02,
        }
    )
    result = same_search(world, step=0.5, accurate_convergence=False)
    assert result.status is Status.EXACT
    assert np.array_equal(result.path[-1], [2.0, 1.0, -0.5])  # a lattice node lies on the goal


@needs_core
@pytest.mark.parametrize("step, threshold, accurate_convergence, radius", CONVERGENCE_RADII)
@pytest.mark.parametrize("side", [-1, 1])
def test_the_goal_test_starts_exactly_at_the_convergence_radius(step, threshold, accurate_convergence, radius, side):
    # a node 1e-9 inside the radius is where the goal test starts; 1e-9 outside, the search goes on
    # to the next node on the axis (or, without the convergence phase, finds no node within the tolerance)
    world = convergence_edge_world(step, radius, side)
    result = same_search(world, step=step, threshold=threshold, accurate_convergence=accurate_convergence)
    if side > 0 and not accurate_convergence:
        assert result.status is Status.INFEASIBLE
        return
    assert result.status is Status.EXACT
    lattice = result.path[: len(result.path) - result.convergence_steps]
    assert np.array_equal(lattice[-1], [(2 if side < 0 else 3) * step, 0.0, 0.0])
    assert result.convergence_steps > 0 or not (side < 0 and accurate_convergence)  # the tail starts there
    assert np.linalg.norm(result.path[-1] - world.goal) <= world.goal_tolerance


@needs_core
def test_convergence_ties_go_to_the_first_direction():
    # the straight move to the goal is blocked; four diagonal moves tie exactly, and the first
    # of them in direction order, (+1, -1, 0), must win
    world = world_from_dict(
        {
            "boundary": {"center": [0, 0, 0], "radius": 5},
            "obstacles": [{"center": [0.4, 0, 0], "radius": 0.1}],
            "start": [0, 0, 0],
            "goal": [0.8, 0, 0],
        }
    )
    result = same_search(world, step=0.5, threshold=1.0)
    assert result.status is Status.EXACT and result.expanded == 0
    assert np.array_equal(result.path[1], [0.4, -0.4, 0.0])


@needs_core
def test_convergence_ties_across_x_go_to_the_first_direction():
    # along y this time: the tied moves are (-1, +1, 0), (0, +1, -1), (0, +1, +1) and (+1, +1, 0), so
    # the order of dx itself decides, and (-1, +1, 0) comes first
    world = world_from_dict(
        {
            "boundary": {"center": [0, 0, 0], "radius": 5},
            "obstacles": [{"center": [0, 0.4, 0], "radius": 0.1}],
            "start": [0, 0, 0],
            "goal": [0, 0.8, 0],
        }
    )
    result = same_search(world, step=0.5, threshold=1.0)
    assert result.status is Status.EXACT and result.expanded == 0
    assert np.array_equal(result.path[1], [-0.4, 0.4, 0.0])


def test_timeout_when_the_budget_runs_out():
    # a sealed start with over a million lattice nodes inside to exhaust, and 10 ms to do it
    shell = sealed_shell(40.0, 2000, 3.0)
    world = world_from_dict(
        {"boundary": {"center": [0, 0, 0], "radius": 100}, "obstacles": shell, "start": [0, 0, 0], "goal": [90, 0, 0]}
    )
    # without the compiled core, building the checker over 2000 spheres takes some 10 ms before the search starts
    result = make_planner("astar-w1", step=0.5).plan(Problem(world), Budget(0.01 if COMPILED else 0.2))
    assert result.status is Status.TIMEOUT
    assert result.path is None and result.expanded > 0


def test_work_grows_with_the_search_not_the_arena():
    # the same short query in a small and in an enormous arena: the same search, node for node
    def query(radius):
        world = world_from_dict(
            {
                "boundary": {"center": [0, 0, 0], "radius": radius},
                "obstacles": [{"center": [1.5, 0.2, 0], "radius": 0.6}],
                "start": [0, 0, 0],
                "goal": [3.1, 0.4, 0.2],
            }
        )
        return make_planner("astar", step=0.5).plan(Problem(world), Budget(10.0))

    small, huge = query(5.0), query(50_000.0)  # 200,000 lattice steps per axis
    assert small.status is huge.status is Status.EXACT
    assert small.expanded == huge.expanded < 50
    assert np.array_equal(small.path, huge.path)


@needs_core
def test_invalid_start_and_goal_are_statuses_not_errors():
    base = {"boundary": {"center": [0, 0, 0], "radius": 5}, "obstacles": [{"center": [0, 0, 0], "radius": 1}]}
    inside = world_from_dict({**base, "start": [0, 0, 0.5], "goal": [3, 0, 0]}, check_points=False)
    outside = world_from_dict({**base, "start": [3, 0, 0], "goal": [9, 0, 0]}, check_points=False)
    assert same_search(inside).status is Status.INVALID_START
    assert same_search(outside).status is Status.INVALID_GOAL
