"""The modified A* on tiny worlds whose optimal lattice cost is known by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import WORLDS, make_world, sealed_world

from spherebench.errors import ParameterError
from spherebench.geometry import check_path
from spherebench.metrics import path_length
from spherebench.planner import Budget, Problem, Status, make_planner
from spherebench.planners.lattice.astar import DIRECTIONS, ModifiedAStar, OriginalAStar, pack, unpack
from spherebench.world import load_world

BUDGET = Budget(30.0)


def plain(weight=1.0, **params):
    """A* without the convergence phase: success only on a lattice node within the tolerance."""
    return ModifiedAStar(weight=weight, accurate_convergence=False, **params)


def solve(planner, world):
    result = planner.plan(Problem(world), BUDGET)
    if result.path is not None:
        assert check_path(world, result.path).valid
    return result


@pytest.mark.parametrize(
    "goal_index, cost_in_steps",
    [
        ((3, 1, 0), 2 + math.sqrt(2)),  # one face diagonal and two straight moves
        ((2, 2, 2), 2 * math.sqrt(3)),  # two space diagonals
        ((-4, 0, 0), 4.0),
        ((1, 2, 3), math.sqrt(3) + math.sqrt(2) + 1),
    ],
)
def test_free_lattice_costs(goal_index, cost_in_steps):
    step = 0.5
    world = make_world(start=(0.0, 0.0, 0.0), goal=tuple(step * np.array(goal_index)))
    result = solve(plain(step=step), world)
    assert result.status is Status.EXACT
    assert path_length(result.path) == pytest.approx(step * cost_in_steps, abs=1e-12)


def test_detour_around_a_node_blocking_obstacle():
    # the node (1, 0, 0) is inside the obstacle; the cheapest way round is two face diagonals
    world = make_world([((1.0, 0.0, 0.0), 0.2)], start=(0.0, 0.0, 0.0), goal=(2.0, 0.0, 0.0))
    result = solve(plain(step=1.0), world)
    assert result.status is Status.EXACT
    assert path_length(result.path) == pytest.approx(2 * math.sqrt(2), abs=1e-12)


def test_edge_check_refuses_a_diagonal_through_an_obstacle_between_valid_nodes():
    # both lattice nodes are valid, but the diagonal (0,0,0)->(1,1,0) passes through the sphere:
    # the paper's point-only check would take it (cost sqrt 2); the exact edge check must not (cost 2)
    world = make_world([((0.5, 0.5, 0.0), 0.3)], start=(0.0, 0.0, 0.0), goal=(1.0, 1.0, 0.0))
    result = solve(plain(step=1.0), world)
    assert result.status is Status.EXACT
    assert path_length(result.path) == pytest.approx(2.0, abs=1e-12)


def test_rim_is_applied():
    # without the rim the node (1, 0, 0) is free (obstacle radius 0.5 at (1, 0.6, 0)); the rim covers it
    obstacle = [((1.0, 0.6, 0.0), 0.5)]
    free = solve(plain(step=1.0), make_world(obstacle, start=(0, 0, 0), goal=(2, 0, 0)))
    rimmed = solve(plain(step=1.0), make_world(obstacle, rim=0.2, start=(0, 0, 0), goal=(2, 0, 0)))
    assert path_length(free.path) == pytest.approx(2.0)
    assert path_length(rimmed.path) > 2.0


def test_accurate_convergence_lands_within_tolerance():
    world = make_world(start=(0.0, 0.0, 0.0), goal=(3.3, 0.2, -0.13))
    result = solve(ModifiedAStar(), world)
    assert result.status is Status.EXACT
    final = np.linalg.norm(result.path[-1] - world.goal)
    assert final <= 0.02
    steps = result.convergence_steps
    assert steps >= 2
    # each convergence move is one of the 26 directions scaled by half the distance before it
    tail = result.path[-steps - 1 :]
    for before, after in zip(tail[:-1], tail[1:]):
        distance = np.linalg.norm(before - world.goal)
        move = (after - before) / (distance / 2)
        assert np.min(np.abs(DIRECTIONS - move).max(axis=1)) < 1e-9
        assert np.linalg.norm(after - world.goal) < distance


def test_tighter_tolerance_parameter():
    world = make_world(start=(0.0, 0.0, 0.0), goal=(3.3, 0.2, -0.13))
    result = solve(ModifiedAStar(tolerance=1e-4), world)
    assert np.linalg.norm(result.path[-1] - world.goal) <= 1e-4
    with pytest.raises(ParameterError, match="exceeds the world's goal_tolerance"):
        ModifiedAStar(tolerance=0.5).plan(Problem(world), BUDGET)


def test_plain_lattice_search_without_convergence_exhausts_and_says_infeasible():
    world = make_world(radius=2.0, start=(0.0, 0.0, 0.0), goal=(0.77, 0.0, 0.0))
    result = solve(plain(step=0.5), world)
    assert result.status is Status.INFEASIBLE
    assert result.path is None
    assert result.expanded > 100


def test_sealed_goal_is_infeasible_after_exhausting_the_lattice():
    world = sealed_world()
    small = make_world(
        [(tuple(o.center), o.radius) for o in world.obstacles], radius=7.0, start=(1.0, 0.0, 0.0), goal=world.goal
    )
    result = solve(ModifiedAStar(step=1.0), small)
    assert result.status is Status.INFEASIBLE
    assert (
        result.message.startswith("no lattice path at step 1: all ") and "a smaller step may find one" in result.message
    )


def test_time_limit_gives_timeout():
    result = ModifiedAStar(step=0.25, weight=1.0).plan(Problem(sealed_world()), Budget(0.05))
    assert result.status is Status.TIMEOUT
    assert result.path is None


def test_invalid_start_and_goal_are_statuses():
    inside = make_world([((0.0, 0.0, 0.0), 1.0)], start=(0.0, 0.0, 0.5), check_points=False)
    assert ModifiedAStar().plan(Problem(inside), BUDGET).status is Status.INVALID_START
    outside = make_world(goal=(20.0, 0.0, 0.0), check_points=False)
    assert ModifiedAStar().plan(Problem(outside), BUDGET).status is Status.INVALID_GOAL


def test_weight_two_expands_fewer_nodes_on_the_crowded_world():
    world = load_world(WORLDS / "crowded.json")
    weighted = solve(make_planner("astar"), world)
    original = solve(make_planner("astar-w1"), world)
    assert weighted.status is original.status is Status.EXACT
    assert weighted.expanded < original.expanded

    def lattice_cost(result):
        # g + h where convergence began: the lattice part's length plus its last node's goal distance
        lattice = result.path[: len(result.path) - result.convergence_steps]
        return path_length(lattice) + float(np.linalg.norm(lattice[-1] - world.goal))

    # with a consistent heuristic, F = g + h stops at the least g + h of any lattice path into the
    # convergence radius; F* = g + 2h cannot do better (equal up to the sum's rounding)
    assert lattice_cost(weighted) >= lattice_cost(original) - 1e-9
    assert lattice_cost(weighted) > lattice_cost(original) + 0.1  # and on this world it does worse


@pytest.mark.parametrize("name", ["single", "multi", "crowded"])
@pytest.mark.parametrize("planner", ["astar", "astar-w1"])
def test_shipped_worlds_solved_with_valid_paths(name, planner):
    world = load_world(WORLDS / f"{name}.json")
    result = solve(make_planner(planner), world)
    assert result.status is Status.EXACT
    assert np.array_equal(result.path[0], world.start)
    assert result.collision_checks > 0 and result.expanded > 0


def test_deterministic():
    world = load_world(WORLDS / "multi.json")
    first, second = (make_planner("astar").plan(Problem(world), BUDGET) for _ in range(2))
    assert np.array_equal(first.path, second.path)
    assert first.expanded == second.expanded


@pytest.mark.parametrize("index", [(0, 0, 0), (-1, 2, -3), (1000, -1000, 7), (-(2**19), 2**19, 0)])
def test_lattice_keys_are_integers_that_round_trip(index):
    key = pack(*index)
    assert isinstance(key, int)
    assert unpack(key) == index


def test_parameters_are_validated_when_planning():
    world = make_world()
    for bad in ({"step": 0}, {"step": -1}, {"weight": 0.5}, {"threshold": -1}, {"stride": 1}):
        planner = ModifiedAStar(**bad)  # constructors only store
        with pytest.raises(ParameterError):
            planner.plan(Problem(world), BUDGET)
    with pytest.raises(ParameterError, match="too small"):
        ModifiedAStar(step=1e-6).plan(Problem(world), BUDGET)


def test_the_two_names_differ_only_in_weight():
    assert OriginalAStar().get_params()["weight"] == 1.0
    assert ModifiedAStar().get_params()["weight"] == 2.0
    assert OriginalAStar(weight=3).get_params()["weight"] == 3.0
