"""The compiled checker's fast decisions, and the lattice searches that lean on them, at their edges.

csrc/sphere_checker.c decides a motion against an obstacle from a squared distance computed without
a division or a root, and runs the exact tests only when that distance falls within a band round the
grown radius (sigma = margin + 2^-18 S, see the comment there); a node's wall clearance proves every
short motion inside the wall.  Those shortcuts must never change an answer.  Here the answers are
compared with the closed form (spherebench.geometry) exactly where the shortcuts decide: obstacles at,
a few ulps either side of, and just inside and beyond the band's edges from lattice edges; motions
that end within rounding of the wall, their start's clearance equal to their length up to rounding.
Then whole searches in worlds built that way are compared with their specifications run over FCL's
broad phase and the numpy closed form, which share no code with the compiled checker.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from spherebench import geometry
from spherebench.planner import Budget, Problem, make_planner
from spherebench.planners.lattice.constants import DIRECTIONS
from spherebench.planners.spec.astar import ReferenceSearch
from spherebench.planners.spec.thetastar import ReferenceThetaSearch
from spherebench.validity import COMPILED, ValidityChecker
from spherebench.world import world_from_dict

needs_core = pytest.mark.skipif(not COMPILED, reason="needs the compiled core (spherebench._core)")

STEP = 0.5
START = np.array([-3.1, 0.7, 1.3])


def one_obstacle_world(centre, radius, *, rim=0.3, boundary=10.0):
    return world_from_dict(
        {
            "boundary": {"center": [0, 0, 0], "radius": boundary},
            "safety_rim": rim,
            "obstacles": [{"center": [float(x) for x in centre], "radius": float(radius)}],
            "start": START.tolist(),
            "goal": [3, 1, 0],
        },
        check_points=False,
    )


def lattice_node(index):
    return START + STEP * np.asarray(index, dtype=float)  # start + step * index, as the searches place nodes


def band_sigma(p, c, reach, grown, margin):
    """The band's half-width as csrc/sphere_checker.c's band() computes it (for choosing test distances)."""
    size = np.abs(p).sum() + np.abs(c).sum() + reach + grown
    return margin + 2.0**-18 * size


def unit_across(direction, rng):
    across = np.cross(direction, rng.normal(size=3))
    return across / np.linalg.norm(across)


def offsets_round(grown, sigma):
    """Distances from the segment: the grown radius itself, a few ulps either side, the band's edges and
    just either side of them, and well inside and outside."""
    ulp = grown * 2.0**-52
    near = [grown + k * ulp for k in range(-3, 4)]
    edges = [grown + s * sigma * f for s in (-1, 1) for f in (0.999, 1.0, 1.001)]
    return near + edges + [grown - 3 * sigma, grown + 3 * sigma, grown * 0.5, grown * 1.5]


@needs_core
@pytest.mark.parametrize("seed", range(3))
def test_lattice_motions_near_the_band_edges_match_the_closed_form(seed):
    rng = np.random.default_rng(seed)
    rim, radius = 0.3, float(rng.uniform(0.2, 0.9))
    grown = radius + rim
    index = rng.integers(-3, 4, 3)
    p = lattice_node(index)
    targets = lattice_node(index + DIRECTIONS)
    asked = 0
    for n in rng.choice(26, 9, replace=False):
        q = targets[n]
        d = q - p
        across = unit_across(d / np.linalg.norm(d), rng)
        # the closest point inside the segment, at its end q, and beyond p (the segment's start)
        for where, base, push in ((0.5, p + 0.5 * d, across), (1.0, q, across), (0.0, p, across)):
            if where == 0.0:
                continue  # p must be a valid node: an obstacle this close to p makes every motion invalid
            for distance in offsets_round(grown, band_sigma(p, base, math.sqrt(3) * STEP, grown, 1e-5)):
                centre = base + push * distance
                world = one_obstacle_world(centre, radius, rim=rim)
                checker = ValidityChecker(world)
                if not geometry.point_valid(world, p):
                    continue
                expected = [geometry.motion_valid(world, p, t) for t in targets]
                assert checker.motions_valid_from(p, targets).tolist() == expected
                assert [checker.motion_valid(p, t) for t in targets] == expected
                asked += 1
    assert asked > 100


@needs_core
def test_the_band_cases_cross_the_boundary_both_ways():
    # the distances above straddle the exact boundary: some answers flip within a few ulps of it
    rim, radius = 0.3, 0.5
    grown = radius + rim
    p, q = lattice_node((0, 0, 0)), lattice_node((1, 1, 0))
    across = unit_across(q - p, np.random.default_rng(7))
    answers = set()
    for k in range(-40, 41):
        world = one_obstacle_world(p + 0.5 * (q - p) + across * grown * (1 + k * 2.0**-52), radius, rim=rim)
        expected = geometry.motion_valid(world, p, q)
        assert ValidityChecker(world).motions_valid_from(p, [q]).tolist() == [expected]
        answers.add(expected)
    assert answers == {True, False}


@needs_core
@pytest.mark.parametrize("seed", range(2))
def test_motions_ending_within_rounding_of_the_wall_match_the_closed_form(seed):
    # q on the shrunk wall (give or take ulps), p on the ray from the centre through q, so that p's wall
    # clearance equals |q - p| up to rounding: where the wall's shortcut would decide if its slack were 0
    rng = np.random.default_rng(seed)
    radius, rim = 10.0, 0.3
    world = world_from_dict(
        {
            "boundary": {"center": [0.25, -0.5, 0.125], "radius": radius},
            "safety_rim": rim,
            "obstacles": [],
            "start": [0, 0, 0],
            "goal": [1, 0, 0],
        },
        check_points=False,
    )
    checker = ValidityChecker(world)
    centre = np.asarray(world.boundary.center)
    answers = []
    for _ in range(3000):
        u = rng.normal(size=3)
        u /= np.linalg.norm(u)
        q = centre + u * (radius - rim) * (1 + int(rng.integers(-3, 4)) * 2.0**-52)
        p = q - u * float(rng.choice([STEP, STEP * math.sqrt(2), STEP * math.sqrt(3), 0.3]))
        expected = geometry.motion_valid(world, p, q)
        assert checker.motions_valid_from(p, [q]).tolist() == [expected]
        assert checker.motion_valid(p, q) is expected
        answers.append(expected)
    assert 0.05 < np.mean(answers) < 0.95


def edge_stress_world(seed):
    """Spheres placed at the grown radius (give or take ulps) from lattice edges round the straight line."""
    rng = np.random.default_rng(seed)
    rim = 0.3
    obstacles = []
    for _ in range(40):
        index = rng.integers(-1, 14, 3) * np.array([1, 0, 0]) + rng.integers(-2, 3, 3)
        n = int(rng.integers(0, 26))
        p, q = lattice_node(index), lattice_node(index + DIRECTIONS[n])
        radius = float(rng.uniform(0.15, 0.6))
        across = unit_across(q - p, rng)
        where = float(rng.choice([0.25, 0.5, 1.0]))
        distance = (radius + rim) * (1 + int(rng.integers(-2, 3)) * 2.0**-52)
        centre = p + where * (q - p) + across * distance
        obstacles.append({"center": centre.tolist(), "radius": radius})
    goal = (lattice_node((13, 0, 0)) + np.array([0.11, -0.07, 0.05])).tolist()
    return world_from_dict(
        {
            "boundary": {"center": [2, 0.5, 1], "radius": 12.0},
            "safety_rim": rim,
            "obstacles": obstacles,
            "start": START.tolist(),
            "goal": goal,
        },
        check_points=False,
    )


def spec_over_fcl(search_type, world, weight):
    """The specification's search over FCL's broad phase and the closed form: no compiled check at all."""
    checker = ValidityChecker(world, broad_phase="fcl")
    search = search_type(
        world.start, world.goal, checker, step=STEP, weight=weight, threshold=1.0,
        tolerance=world.goal_tolerance, accurate_convergence=True, deadline=math.inf,
    )  # fmt: skip
    for point in (world.start, world.goal):
        if not checker.point_valid(point):
            return None
    status, path = search.run()
    return status, path, search.expanded, search.generated, checker.counts.total


@needs_core
@pytest.mark.parametrize("planner, search_type", [("astar", ReferenceSearch), ("thetastar", ReferenceThetaSearch)])
@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("weight", [1.0, 2.0])
def test_searches_among_spheres_tangent_to_lattice_edges_match_the_specification_over_fcl(
    planner, search_type, seed, weight
):
    world = edge_stress_world(seed)
    expected = spec_over_fcl(search_type, world, weight)
    if expected is None:
        pytest.skip("this seed's start or goal is inside a sphere")
    core = make_planner(planner, step=STEP, weight=weight).plan(Problem(world), Budget(60.0))
    status, path, expanded, generated, checks = expected
    assert core.status.value == status
    assert (core.expanded, core.generated) == (expanded, generated)
    assert core.collision_checks == checks  # both count the start and goal checks and every motion asked
    if path is None:
        assert core.path is None
    else:
        assert np.array_equal(core.path, path)
        assert geometry.check_path(world, core.path).valid


@needs_core
@pytest.mark.parametrize("order", [1.0, -1.0])
def test_shortcutting_between_mirrored_spheres_breaks_ties_as_the_specification(order):
    # two spheres mirrored across the straight segment: it goes equally deep into both (an exact tie,
    # the gaps computed by mirrored operations), and the first in the world's order must be the one
    # the apex is built over, whichever side it lies on
    from spherebench.planners.lattice.shortcut import shortcut_path
    from spherebench.planners.spec.shortcut import reference_shortcut

    world = world_from_dict(
        {"boundary": {"center": [0, 0, 0], "radius": 10}, "safety_rim": 0.3,
         "obstacles": [{"center": [0, 0.5 * order, 0], "radius": 0.5}, {"center": [0, -0.5 * order, 0], "radius": 0.5}],
         "start": [-5, 0, 0], "goal": [5, 0, 0]},
    )  # fmt: skip
    path = np.array([[-5, 0, 0], [-1, 0.2, 2.0], [1, -0.1, 2.2], [5, 0, 0]], dtype=float)
    assert geometry.check_path(world, path, goal_tolerance=0.1).valid
    compiled = shortcut_path(world, ValidityChecker(world), path)
    specified = np.array(reference_shortcut(world, ValidityChecker(world), path.tolist()))
    assert np.array_equal(compiled, specified)
    assert geometry.check_path(world, compiled, goal_tolerance=0.1).valid
