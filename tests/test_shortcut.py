"""Exact shortcutting (``planners/lattice/shortcut.py``) and the lattice planners' lengths, against known optima.

Oracles: the free-space bound of 26-connected lattice paths (1.12809, reached in
the direction (0.886, 0.367, 0.282)); the straight segment in an empty world; the
closed-form shortest path round one sphere; the tangent construction for one
vertex; the exact re-check of every path; the same path for the same input; and
the compiled shortcutting against its plain-Python specification
(``planners/spec/shortcut.py``): the same path bit for bit, the same checks.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import WORLDS, make_world

from spherebench.geometry import check_path
from spherebench.planner import Budget, Problem, Status, make_planner
from spherebench.planners.lattice.shortcut import shortcut_path
from spherebench.planners.spec.shortcut import Shortcut, reference_shortcut
from spherebench.validity import COMPILED, ValidityChecker
from spherebench.world import load_world

# the cost of the cheapest lattice path per unit of straight distance is w . u for a unit u with
# sorted components, w = (1, sqrt 2 - 1, sqrt 3 - sqrt 2); its maximum is |w|, at u = w / |w|
W = np.array([1.0, math.sqrt(2) - 1, math.sqrt(3) - math.sqrt(2)])
LATTICE_BOUND = float(np.linalg.norm(W))
WORST = W / LATTICE_BOUND
SHORTCUT_PLANNERS = ("astar-sc", "thetastar-sc")


def length(path) -> float:
    return float(np.sum(np.linalg.norm(np.diff(np.asarray(path), axis=0), axis=1)))


def plan(name, world, **params):
    result = make_planner(name, **params).plan(Problem(world), Budget(30.0))
    assert result.status is Status.EXACT, result.message
    verdict = check_path(world, result.path)
    assert verdict.valid, verdict.reason
    return result


def lattice_part(result) -> np.ndarray:
    """The path without its convergence tail."""
    return result.path[: len(result.path) - result.convergence_steps]


def test_the_bound_and_its_direction():
    assert LATTICE_BOUND == pytest.approx(1.128093, abs=1e-6)
    assert np.allclose(WORST, [0.886452, 0.367180, 0.281747], atol=1e-6)


# --------------------------------------------------------------------------- an empty world


def empty_world(direction, distance, *, offset=(0.0, 0.0, 0.0)):
    u = np.asarray(direction, dtype=float) / np.linalg.norm(direction)
    centre = np.asarray(offset)
    return make_world(
        start=tuple((centre - u * distance / 2).round(6)), goal=tuple((centre + u * distance / 2).round(6))
    )


def test_the_optimal_lattice_path_never_beats_the_bound_and_reaches_it_in_the_worst_direction():
    rng = np.random.default_rng(7)
    for _ in range(40):
        world = empty_world(rng.normal(size=3), rng.uniform(3.0, 18.0))
        lattice = lattice_part(plan("astar-w1", world))  # weight 1: a cheapest lattice path
        straight = np.linalg.norm(lattice[-1] - lattice[0])
        assert length(lattice) <= LATTICE_BOUND * straight * (1 + 1e-12)
    world = empty_world(WORST, 18.0)
    for name in ("astar", "astar-w1"):
        lattice = lattice_part(plan(name, world))
        ratio = length(lattice) / np.linalg.norm(lattice[-1] - lattice[0])
        assert 1.127 < ratio <= 1.1281, name


def test_astar_in_the_worst_direction_is_about_128_percent_of_the_straight_line():
    world = empty_world(WORST, 18.0)
    result = plan("astar", world)
    straight = float(np.linalg.norm(np.subtract(world.goal, world.start)))
    lattice = lattice_part(result)
    tail = length(result.path[len(lattice) - 1 :])
    assert length(lattice) <= 1.1281 * straight
    assert 1.12 * straight < length(result.path) <= 1.1281 * straight + tail
    # and along an axis the lattice is exact: no detour at all
    axis = plan("astar", empty_world((1.0, 0.0, 0.0), 18.0))
    assert length(lattice_part(axis)) == pytest.approx(np.linalg.norm(lattice_part(axis)[-1] - axis.path[0]))


@pytest.mark.parametrize("name", ["thetastar", *SHORTCUT_PLANNERS])
@pytest.mark.parametrize("direction", [WORST, (1.0, 0.0, 0.0), (0.3, -0.8, 0.52), (-1.0, -1.0, -1.0)])
def test_the_any_angle_and_shortcut_planners_return_the_straight_segment_in_an_empty_world(name, direction):
    world = empty_world(direction, 17.0, offset=(0.4, -0.3, 0.2))
    result = plan(name, world)
    assert len(result.path) == 2
    assert np.array_equal(result.path[0], world.start)
    end = result.path[-1]
    assert np.linalg.norm(end - world.goal) <= world.goal_tolerance
    assert length(result.path) == pytest.approx(np.linalg.norm(end - np.asarray(world.start)), rel=1e-9)
    assert length(result.path) <= np.linalg.norm(np.subtract(world.goal, world.start)) + world.goal_tolerance


# --------------------------------------------------------------------------- one sphere


def shortest_round_one_sphere(start, end, centre, grown) -> float:
    """The length of the shortest path from start to end outside the ball (centre, grown)."""
    a, b = np.asarray(start) - centre, np.asarray(end) - centre
    d1, d2 = float(np.linalg.norm(a)), float(np.linalg.norm(b))
    phi = math.acos(float(np.clip(a @ b / (d1 * d2), -1.0, 1.0)))
    if phi <= math.acos(grown / d1) + math.acos(grown / d2):
        return float(np.linalg.norm(b - a))  # the straight segment misses the ball
    return (
        math.sqrt(d1 * d1 - grown * grown)
        + math.sqrt(d2 * d2 - grown * grown)
        + grown * (phi - math.acos(grown / d1) - math.acos(grown / d2))
    )


def one_sphere_case(seed: int):
    """A ball across the straight line between a start and a goal, with the rim drawn at random."""
    rng = np.random.default_rng(300 + seed)
    radius, rim = float(rng.uniform(1.0, 3.0)), float(rng.choice([0.0, 0.1, 0.3]))
    centre = rng.uniform(-1.0, 1.0, 3)
    u = rng.normal(size=3)
    u /= np.linalg.norm(u)
    side = rng.normal(size=3)
    side -= (side @ u) * u
    side /= np.linalg.norm(side)
    # the line passes the centre closer than the grown radius, so it is blocked
    miss = float(rng.uniform(0.0, 0.8)) * (radius + rim)
    start = centre + miss * side - float(rng.uniform(5.0, 7.0)) * u
    goal = centre + miss * side + float(rng.uniform(5.0, 7.0)) * u
    return make_world(
        [(tuple(centre.round(6)), round(radius, 6))], rim=rim, start=tuple(start.round(6)), goal=tuple(goal.round(6))
    )


ONE_SPHERE = [load_world(WORLDS / "single.json"), *(one_sphere_case(seed) for seed in range(16))]


@pytest.mark.parametrize("name", SHORTCUT_PLANNERS)
@pytest.mark.parametrize("world", ONE_SPHERE, ids=lambda w: w.name if w.name != "test" else None)
def test_shortcut_paths_round_one_sphere_are_within_half_a_percent_of_the_shortest(name, world):
    result = plan(name, world)
    centre, grown = world.obstacle_centers[0], float(world.obstacle_radii[0] + world.safety_rim)
    # the shortest path to where this path ends (within the goal tolerance of the goal)
    best = shortest_round_one_sphere(world.start, result.path[-1], centre, grown)
    assert best > float(np.linalg.norm(result.path[-1] - np.asarray(world.start)))  # the sphere is in the way
    assert best * (1 - 1e-12) <= length(result.path) <= 1.005 * best
    raw = plan(name.removesuffix("-sc"), world)
    assert length(result.path) <= length(raw.path)


def test_shortcutting_round_one_sphere_gets_far_closer_than_the_search():
    # the numbers behind docs/smoothing.md: the lattice pays for its directions, the shortcut does not
    world = load_world(WORLDS / "single.json")
    excess = {}
    for name in ("astar", "astar-sc", "thetastar", "thetastar-sc"):
        result = plan(name, world)
        best = shortest_round_one_sphere(world.start, result.path[-1], world.obstacle_centers[0], 3.3)
        excess[name] = length(result.path) / best - 1
    assert excess["astar"] > 0.05 and excess["thetastar"] > 0.003
    assert excess["astar-sc"] < 0.001 and excess["thetastar-sc"] < 0.001


def test_one_vertex_relaxes_to_where_the_two_tangents_meet():
    # a -> x -> b round a ball of grown radius 2 in the plane z = 0: the best single vertex is where
    # the tangents from a and b meet, (0, 5 tan(asin(2/5)), 0), and the path is 10 / cos(asin(2/5)) long
    world = make_world([((0.0, 0.0, 0.0), 1.7)], rim=0.3)
    shortcut = Shortcut(world, ValidityChecker(world))
    angle = math.asin(2 / 5)
    for x in [(1.0, 4.0, 0.0), (0.5, 6.0, 0.0), (-2.0, 3.5, 0.0), (0.0, -2.5, 0.0)]:
        points = [(-5.0, 0.0, 0.0), x, (5.0, 0.0, 0.0)]
        shortcut.relax(points, 20)
        assert points[1][2] == 0.0
        assert math.dist(points[1], (0.0, math.copysign(5 * math.tan(angle), x[1]), 0.0)) < 1e-6
        assert 10 / math.cos(angle) < math.dist(points[0], points[1]) + math.dist(points[1], points[2])
        assert math.dist(points[0], points[1]) + math.dist(points[1], points[2]) < 10 / math.cos(angle) + 1e-7


def test_a_path_round_the_longer_side_of_a_ball_is_moved_to_the_shorter():
    # the search may pass a ball on its longer side (here below it); one ball has no way round that
    # is a local minimum but the shortest, and the relaxation jumps to the other side when that is
    # shorter and valid
    world = make_world([((0.0, 0.0, 0.0), 2.0)], start=(-5.0, 0.5, 0.0), goal=(5.0, 0.5, 0.0))
    below = np.array([world.start, (0.0, -3.0, 0.0), world.goal])
    assert check_path(world, below).valid
    shortened = shortcut_path(world, ValidityChecker(world), below)
    assert check_path(world, shortened).valid and np.all(shortened[1:-1, 1] > 0)  # over the top now
    best = shortest_round_one_sphere(world.start, world.goal, np.zeros(3), 2.0)
    assert best <= length(shortened) <= 1.005 * best


def test_string_pulling_jumps_to_the_farthest_vertex_in_sight():
    world = make_world([((0.0, 0.0, 0.0), 1.0)])
    checker = ValidityChecker(world)
    # round the ball: from the start, (-1, 2) and (0, 2) are in sight, (1, 1.1) is not (its segment
    # clips the ball) but (2, 2) is again: the farthest in sight wins, not the last of a run
    points = [(-5.0, 0.0, 0.0), (-1.0, 2.0, 0.0), (0.0, 2.0, 0.0), (1.0, 1.1, 0.0), (2.0, 2.0, 0.0), (5.0, 0.0, 0.0)]
    assert not checker.motion_valid(points[0], points[3]) and checker.motion_valid(points[0], points[4])
    assert Shortcut(world, checker).pull(points, None) == [points[0], points[4], points[5]]
    assert Shortcut(world, checker).pull(points, 2) == [points[0], points[2], points[4], points[5]]


# --------------------------------------------------------------------------- every path, every world


@pytest.mark.parametrize("name", ["single", "multi", "crowded", "cup", "wall", "pocket"])
def test_shortcut_paths_are_valid_shorter_deterministic_and_keep_their_ends(name):
    world = load_world(WORLDS / f"{name}.json")
    for planner in ("astar", "thetastar"):
        raw = plan(planner, world)
        shortened = plan(f"{planner}-sc", world)
        assert np.array_equal(shortened.path[0], world.start)
        assert np.array_equal(shortened.path[-1], raw.path[-1])  # the last point is not moved
        assert length(shortened.path) < length(raw.path)
        # its checks are the planner's: the same search, plus the shortcutting's
        assert shortened.collision_checks > raw.collision_checks and shortened.expanded == raw.expanded
        again = plan(f"{planner}-sc", world)
        assert np.array_equal(again.path, shortened.path)  # bit for bit
        assert again.collision_checks == shortened.collision_checks
        # the function itself, on the same input, twice
        first = shortcut_path(world, ValidityChecker(world), raw.path)
        second = shortcut_path(world, ValidityChecker(world), raw.path.copy())
        assert np.array_equal(first, second) and np.array_equal(first, shortened.path)


def test_the_compiled_shortcutting_matches_its_specification_on_the_paper_worlds():
    if not COMPILED:
        pytest.skip("needs the compiled core (spherebench._core): compares it with its specification")
    for name in ("single", "multi", "crowded", "cup", "wall", "pocket"):
        world = load_world(WORLDS / f"{name}.json")
        for planner, params in (("astar", {}), ("astar-w1", {}), ("thetastar", {}), ("astar", {"step": 0.3})):
            same_shortcut(world, plan(planner, world, **params).path)


def same_shortcut(world, path) -> np.ndarray:
    """Shortcut ``path`` with the core and the specification; assert the same path and counts; the path."""
    compiled, specified = ValidityChecker(world), ValidityChecker(world)
    ours = shortcut_path(world, compiled, path)
    theirs = np.array(reference_shortcut(world, specified, path.tolist()), dtype=float).reshape(-1, 3)
    assert ours.shape == theirs.shape and np.array_equal(ours, theirs)  # bit for bit
    assert compiled.counts == specified.counts
    verdict = check_path(world, ours)
    assert verdict.valid, verdict.reason
    return ours


def random_world(seed: int):
    rng = np.random.default_rng(900 + seed)
    rim = float(rng.choice([0.0, 0.1, 0.3]))
    obstacles = [
        (tuple(rng.uniform(-6, 6, 3).round(3)), round(float(rng.uniform(0.3, 2.0)), 3))
        for _ in range(int(rng.integers(1, 40)))
    ]

    def free_point():
        while True:
            p = rng.uniform(-7.5, 7.5, 3).round(3)
            if np.linalg.norm(p) < 9.5 - rim and all(np.linalg.norm(p - c) > r + rim + 0.05 for c, r in obstacles):
                return tuple(p)

    return make_world(obstacles, rim=rim, start=free_point(), goal=free_point(), check_points=False)


@pytest.mark.parametrize("seed", range(30))
def test_shortcut_paths_in_random_worlds_are_valid_never_longer_and_match_the_specification(seed):
    world = random_world(seed)
    for planner in ("astar", "thetastar"):
        raw = make_planner(planner).plan(Problem(world), Budget(30.0))
        shortened = make_planner(f"{planner}-sc").plan(Problem(world), Budget(30.0))
        assert raw.status is shortened.status is Status.EXACT
        verdict = check_path(world, shortened.path)
        assert verdict.valid, verdict.reason
        assert length(shortened.path) <= length(raw.path)
        assert np.array_equal(shortened.path[0], world.start)
        assert np.array_equal(shortened.path[-1], raw.path[-1])
        if COMPILED:
            assert np.array_equal(same_shortcut(world, raw.path), shortened.path)


def test_short_paths_are_returned_as_they_are():
    world = make_world()
    checker = ValidityChecker(world)
    for path in (np.array([world.start]), np.array([world.start, (4.99, 0.0, 0.0)])):
        assert np.array_equal(shortcut_path(world, checker, path), path)
    assert checker.counts.total == 0


def test_the_shortcut_parameter_is_off_for_the_papers_planners_and_on_for_the_variants():
    defaults = {name: make_planner(name).get_params()["shortcut"] for name in ("astar", "astar-w1", "thetastar")}
    assert defaults == {"astar": False, "astar-w1": False, "thetastar": False}
    assert make_planner("astar-sc").get_params()["shortcut"] is True
    assert make_planner("thetastar-sc").get_params()["shortcut"] is True
    assert make_planner("astar-sc").get_params()["weight"] == 2.0
    world = load_world(WORLDS / "crowded.json")
    on = plan("astar", world, shortcut=True)
    assert np.array_equal(on.path, plan("astar-sc", world).path)
