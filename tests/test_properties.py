"""Property-based tests (hypothesis) on random small worlds.

The reference for every property is the closed-form rule in spherebench.geometry,
which shares no code with the shared checker or the A*.
"""

from __future__ import annotations

import heapq
import json
import math

import numpy as np
from conftest import make_world
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from spherebench import geometry
from spherebench.errors import WorldError
from spherebench.metrics import path_length
from spherebench.planner import Budget, Problem, Status, make_planner
from spherebench.planners.lattice.astar import DIRECTIONS, ModifiedAStar
from spherebench.validity import ValidityChecker
from spherebench.world import world_from_dict

coordinate = st.floats(-3.0, 3.0, allow_nan=False)
point = st.tuples(coordinate, coordinate, coordinate)
obstacle = st.tuples(point, st.floats(0.1, 1.2))
rim = st.sampled_from([0.0, 0.1, 0.25])

SLOW = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@given(
    obstacles=st.lists(obstacle, max_size=8, unique=True),
    rim=rim,
    queries=st.lists(st.tuples(point, point), min_size=1, max_size=20),
)
@settings(max_examples=60, deadline=None)
def test_checker_agrees_with_closed_form(obstacles, rim, queries):
    world = make_world(obstacles, radius=4.0, rim=rim, start=(0, 0, 0), goal=(1, 0, 0), check_points=False)
    for checker in (ValidityChecker(world), ValidityChecker(world, broad_phase="fcl")):
        for p, q in queries:
            assert checker.point_valid(p) == geometry.point_valid(world, p)
            assert checker.motion_valid(p, q) == geometry.motion_valid(world, p, q)


@given(center=point, radius=st.floats(0.2, 1.5), rim=rim, direction=point, sign=st.sampled_from([-1, 1]))
@settings(max_examples=100, deadline=None)
def test_checker_agrees_near_the_rim(center, radius, rim, direction, sign):
    # points a hair inside or outside the grown sphere, where a tolerance would show
    direction = np.asarray(direction)
    assume(np.linalg.norm(direction) > 1e-3)
    unit = direction / np.linalg.norm(direction)
    world = make_world([(center, radius)], radius=8.0, rim=rim, start=(7, 0, 0), goal=(-7, 0, 0), check_points=False)
    p = np.asarray(center) + unit * (radius + rim + sign * 1e-7)
    checker = ValidityChecker(world)
    assert checker.point_valid(p) == geometry.point_valid(world, p) == (sign > 0)


# ---------------------------------------------------------------- world loading never escapes

json_values = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(-5, 5)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=4),
    lambda children: st.lists(children, max_size=4) | st.dictionaries(st.text(max_size=8), children, max_size=4),
    max_leaves=12,
)

VALID = {
    "boundary": {"center": [0, 0, 0], "radius": 10},
    "obstacles": [{"center": [0, 0, 0], "radius": 1}],
    "start": [-5, 0, 0],
    "goal": [5, 0, 0],
}


@given(data=json_values)
@settings(max_examples=200, deadline=None)
def test_loading_arbitrary_json_returns_a_world_or_raises_world_error(data):
    try:
        world_from_dict(data)
    except WorldError as error:
        assert str(error) and "\n" not in str(error)


@given(
    path=st.lists(
        st.sampled_from(
            ["boundary", "center", "radius", "obstacles", 0, "start", "goal", "safety_rim", "goal_tolerance", "name"]
        ),
        min_size=1,
        max_size=3,
    ),
    value=json_values,
)
@settings(max_examples=300, deadline=None)
def test_loading_mutated_worlds_returns_a_world_or_raises_world_error(path, value):
    data = json.loads(json.dumps(VALID))
    target = data
    for key in path[:-1]:
        try:
            target = target[key]
        except (KeyError, IndexError, TypeError):
            return
    try:
        target[path[-1]] = value
    except (TypeError, IndexError):
        return
    try:
        world = world_from_dict(data)
    except WorldError:
        return
    assert geometry.point_valid(world, world.start) and geometry.point_valid(world, world.goal)


# ---------------------------------------------------------------- A* against brute-force Dijkstra


def dijkstra_lattice(world, step, goal_index=None):
    """Shortest lattice costs from the start by exhaustive Dijkstra, edges judged by geometry.motion_valid."""
    start = np.asarray(world.start)
    reach = int(math.ceil(2 * world.boundary.radius / step)) + 1
    costs = {(0, 0, 0): 0.0}
    heap = [(0.0, (0, 0, 0))]
    done = set()
    while heap:
        cost, node = heapq.heappop(heap)
        if node in done:
            continue
        done.add(node)
        if node == goal_index:
            break
        here = start + step * np.asarray(node, dtype=float)
        for direction in DIRECTIONS:
            nxt = tuple(int(a) for a in np.asarray(node) + direction)
            if nxt in done or max(map(abs, nxt)) > reach:
                continue
            there = start + step * np.asarray(nxt, dtype=float)
            if not geometry.motion_valid(world, here, there):
                continue
            new = cost + step * float(np.linalg.norm(direction))
            if new < costs.get(nxt, math.inf):
                costs[nxt] = new
                heapq.heappush(heap, (new, nxt))
    return {n: costs[n] for n in done}


small_obstacle = st.tuples(
    st.tuples(st.floats(-1.5, 1.5), st.floats(-1.5, 1.5), st.floats(-1.5, 1.5)), st.floats(0.1, 0.6)
)


@given(
    obstacles=st.lists(small_obstacle, max_size=4, unique=True),
    goal_index=st.tuples(*[st.integers(-4, 4)] * 3),
    rim=st.sampled_from([0.0, 0.1]),
)
@SLOW
def test_original_astar_cost_equals_dijkstra_on_the_same_lattice(obstacles, goal_index, rim):
    step = 0.5
    start = (0.0, 0.0, 0.0)
    goal = tuple(step * np.asarray(goal_index, dtype=float))
    world = make_world(obstacles, radius=2.2, rim=rim, start=start, goal=goal, check_points=False)
    assume(geometry.point_valid(world, start) and geometry.point_valid(world, goal))
    result = ModifiedAStar(weight=1.0, step=step, accurate_convergence=False).plan(Problem(world), Budget(30))
    costs = dijkstra_lattice(world, step, tuple(goal_index))
    if tuple(goal_index) in costs:
        assert result.status is Status.EXACT
        assert geometry.check_path(world, result.path).valid
        assert math.isclose(path_length(result.path), costs[tuple(goal_index)], rel_tol=0, abs_tol=1e-9)
    else:
        assert result.status is Status.INFEASIBLE


@given(obstacles=st.lists(small_obstacle, max_size=4, unique=True), goal=point, rim=st.sampled_from([0.0, 0.1]))
@SLOW
def test_original_astar_lattice_prefix_is_optimal_up_to_the_convergence_tail(obstacles, goal, rim):
    step = 0.5
    goal = tuple(0.6 * np.asarray(goal))
    world = make_world(obstacles, radius=2.2, rim=rim, start=(0.0, 0.0, 0.0), goal=goal, check_points=False)
    assume(geometry.point_valid(world, world.start) and geometry.point_valid(world, goal))
    result = ModifiedAStar(weight=1.0, step=step).plan(Problem(world), Budget(30))
    assume(result.status is Status.EXACT)
    assert geometry.check_path(world, result.path).valid
    # a goal within the tolerance of the start is answered by [start] without searching (no convergence steps)
    lattice_part = result.path[: len(result.path) - (result.convergence_steps or 0)]
    last_index = tuple(int(round(v)) for v in (lattice_part[-1] - np.asarray(world.start)) / step)
    costs = dijkstra_lattice(world, step, last_index)
    assert math.isclose(path_length(lattice_part), costs[last_index], abs_tol=1e-9)


@given(
    obstacles=st.lists(obstacle, max_size=6, unique=True),
    rim=rim,
    start=point,
    goal=point,
    planner=st.sampled_from(["astar", "astar-w1", "rrtconnect"]),
    seed=st.integers(1, 1000),
)
@SLOW
def test_every_returned_path_is_valid(obstacles, rim, start, goal, planner, seed):
    world = make_world(obstacles, radius=4.0, rim=rim, start=start, goal=goal, check_points=False)
    result = make_planner(planner).plan(Problem(world), Budget(0.5), seed=seed)
    if not geometry.point_valid(world, start):
        assert result.status is Status.INVALID_START
    elif not geometry.point_valid(world, goal):
        assert result.status is Status.INVALID_GOAL
    if result.path is not None:
        verdict = geometry.check_path(world, result.path)
        assert verdict.valid, verdict.reason
