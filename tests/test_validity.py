"""The shared checker (both broad phases) and the closed-form reference against hand-computed geometry."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import make_world

from spherebench import geometry
from spherebench.metrics import path_clearance, path_length
from spherebench.validity import COMPILED, ValidityChecker

# One obstacle of radius 1 at the origin, rim 0.5: grown radius exactly 1.5.
ONE = make_world([((0.0, 0.0, 0.0), 1.0)], rim=0.5)


@pytest.fixture
def checker():
    return ValidityChecker(ONE)


def both_points(world, p):
    """The checker's answer (each broad phase there is) and the closed form's."""
    tree = ValidityChecker(world, broad_phase="fcl")
    if COMPILED:
        assert ValidityChecker(world, broad_phase="grid").point_valid(p) == tree.point_valid(p)
    return tree.point_valid(p), geometry.point_valid(world, p)


def both_motions(world, p, q):
    tree = ValidityChecker(world, broad_phase="fcl")
    if COMPILED:
        assert ValidityChecker(world, broad_phase="grid").motion_valid(p, q) == tree.motion_valid(p, q)
    return tree.motion_valid(p, q), geometry.motion_valid(world, p, q)


@pytest.mark.parametrize(
    "point, expected",
    [
        ((1.5, 0.0, 0.0), False),  # exactly on the rim: the rule is strict
        ((1.5 + 1e-9, 0.0, 0.0), True),  # a hair outside
        ((1.5 - 1e-9, 0.0, 0.0), False),
        ((0.0, 0.0, 1.0), False),  # on the real surface, inside the rim
        ((0.0, 0.9, 1.2), False),  # |p| = 1.5 exactly (0.81 + 1.44 = 2.25)
        ((9.5, 0.0, 0.0), True),  # exactly on the shrunk wall: the wall rule is <=
        ((9.5 + 1e-9, 0.0, 0.0), False),
        ((-6.0, 6.0, 5.0), False),  # |p| = sqrt(97) = 9.85 > 10 - 0.5
    ],
)
def test_points_on_and_near_the_rim_and_wall(point, expected):
    assert both_points(ONE, point) == (expected, expected)


@pytest.mark.parametrize(
    "p, q, expected",
    [
        ((-3, 1.5, 0), (3, 1.5, 0), False),  # tangent to the grown sphere: distance exactly 1.5
        ((-3, 1.5 + 1e-9, 0), (3, 1.5 + 1e-9, 0), True),  # grazing it from outside
        ((-3, 1.5 - 1e-9, 0), (3, 1.5 - 1e-9, 0), False),  # grazing it from inside
        ((-3, 1.0, 0), (3, 1.0, 0), False),  # both ends valid, the middle is not
        ((-3, 0, 0), (3, 0, 0), False),  # straight through the centre
        ((2, 2, 0), (3, 3, 0), True),  # moving away: closest point is the start
        ((2, 0, 0), (5, 0, 0), True),  # radial, outside
        ((-3, 3, 0), (3, -3, 0), False),  # through the centre diagonally
        ((-2, 0.0, 1.2), (2, 0.0, 1.2), False),  # distance 1.2 < 1.5
        ((1.2, 0.9, 0), (0.9, 1.2, 0), False),  # starts inside the rim (|p| = 1.5)
    ],
)
def test_motions_against_closed_form(p, q, expected):
    assert both_motions(ONE, p, q) == (expected, expected)


def test_motion_whose_endpoint_leaves_the_wall():
    assert both_motions(ONE, (5, 5, 0), (9, 9, 0)) == (False, False)


def test_checker_matches_reference_on_random_queries():
    rng = np.random.default_rng(4)
    centers = rng.uniform(-6, 6, (40, 3))
    radii = rng.uniform(0.3, 1.5, 40)
    world = make_world(list(zip(map(tuple, centers), radii)), rim=0.2, check_points=False)
    checker = ValidityChecker(world)
    points = rng.uniform(-10, 10, (400, 3))
    fast = checker.points_valid(points)
    slow = np.array([geometry.point_valid(world, p) for p in points])
    assert np.array_equal(fast, slow)
    assert fast.any() and not fast.all()
    origin = points[np.flatnonzero(fast)[0]]
    targets = origin + rng.uniform(-4, 4, (300, 3))
    batch = checker.motions_valid_from(origin, targets)
    single = np.array([geometry.motion_valid(world, origin, t) for t in targets])
    assert np.array_equal(batch, single)
    assert batch.any() and not batch.all()


def test_clearance_is_exact_and_ignores_the_rim(checker):
    assert checker.clearance((3.0, 0.0, 0.0)) == pytest.approx(2.0, abs=1e-9)  # to the surface, not the rim
    assert checker.clearance((0.0, 0.0, 8.0)) == pytest.approx(2.0, abs=1e-9)  # to the wall (10 - 8)
    assert checker.clearance((0.0, 0.5, 0.0)) == pytest.approx(-0.5, abs=1e-9)  # inside the obstacle
    assert checker.clearance((0.0, 0.0, 6.0)) == pytest.approx(4.0, abs=1e-9)  # equidistant: 5 to obstacle, 4 to wall


def test_checker_counts_the_checks_it_answers(checker):
    checker.point_valid((3, 0, 0))
    checker.points_valid(np.zeros((5, 3)) + 3)
    checker.motion_valid((3, 0, 0), (4, 0, 0))
    checker.motions_valid_from((3, 0, 0), np.full((26, 3), 4.0))
    assert checker.counts.points == 1 + 5 + 26
    assert checker.counts.motions == 1 + 26
    assert checker.counts.total == 59


def test_candidates_are_a_superset_of_what_matters():
    rng = np.random.default_rng(1)
    centers = rng.uniform(-8, 8, (300, 3))
    world = make_world([(tuple(c), 0.4) for c in centers], rim=0.1, check_points=False)
    checker = ValidityChecker(world)
    lo, hi = np.array([-1.0, -1.0, -1.0]), np.array([1.0, 2.0, 0.5])
    found = set(checker.candidates(lo, hi).tolist())
    # exact sphere-box test by hand: distance from the centre to the box
    nearest = np.clip(centers, lo, hi)
    must = set(np.flatnonzero(np.linalg.norm(centers - nearest, axis=1) <= 0.5).tolist())
    assert must <= found
    assert len(found) < len(centers) / 4  # and the broad phase actually prunes


def test_empty_world_checker():
    world = make_world()
    checker = ValidityChecker(world)
    assert checker.point_valid((0, 0, 0)) and not checker.point_valid((11, 0, 0))
    assert checker.motion_valid((-9, 0, 0), (9, 0, 0))
    assert checker.clearance((0, 0, 0)) == pytest.approx(10.0)


def test_path_metrics_by_hand():
    path = [(-5.0, 3.0, 0.0), (5.0, 3.0, 0.0), (5.0, 3.0, 4.0)]
    assert path_length(path) == pytest.approx(14.0)
    # nearest approach to the obstacle: (0, 3, 0) at distance 3 -> clearance 3 - 1 = 2;
    # to the wall: |(5, 3, 4)| = sqrt(50) -> 10 - 7.071 = 2.929
    assert path_clearance(ONE, path) == pytest.approx(2.0, abs=1e-12)
    assert path_clearance(ONE, [(0.0, 0.0, 9.0)]) == pytest.approx(1.0)


def test_check_path_reasons():
    world = make_world([((0.0, 0.0, 0.0), 1.0)], rim=0.5, start=(-5, 0, 0), goal=(5, 0, 0))
    assert geometry.check_path(world, [(-5, 0, 0), (-5, 3, 0), (5, 3, 0), (5, 0, 0)]).valid
    assert "not exactly at the start" in geometry.check_path(world, [(-5, 0, 1e-9), (-5, 3, 0)]).reason
    assert "from the goal" in geometry.check_path(world, [(-5, 0, 0), (-5, 3, 0)]).reason
    assert "segment 0" in geometry.check_path(world, [(-5, 0, 0), (5, 0, 0)]).reason
    assert geometry.check_path(world, [(-5, 0, 0), (-5, 3, 0), (5, 3, 0), (5, 0, 0.0199)]).valid
    assert not geometry.check_path(world, [(-5, 0, 0), (-5, 3, 0), (5, 3, 0), (5, 0, 0.0201)]).valid


@pytest.mark.skipif(not COMPILED, reason="compares the compiled core's grid broad phase with FCL's: needs the core")
@pytest.mark.parametrize("world_name", ["crowded", "wall", "cup", "pocket"])
def test_fcl_and_grid_broad_phases_give_the_same_answers_and_counts(world_name):
    from conftest import WORLDS

    from spherebench.world import load_world

    world = load_world(WORLDS / f"{world_name}.json")
    grid, tree = ValidityChecker(world, broad_phase="grid"), ValidityChecker(world, broad_phase="fcl")
    rng = np.random.default_rng(8)
    points = rng.uniform(-10, 10, (1500, 3))
    valid = grid.points_valid(points)
    assert np.array_equal(valid, tree.points_valid(points)) and valid.any() and not valid.all()
    for origin in points[np.flatnonzero(valid)[:5]]:
        targets = origin + rng.uniform(-3, 3, (200, 3))
        assert np.array_equal(grid.motions_valid_from(origin, targets), tree.motions_valid_from(origin, targets))
        assert all(grid.motion_valid(origin, t) == tree.motion_valid(origin, t) for t in targets[:40])
    assert grid.counts == tree.counts
    assert tree.state_valid(points[0]) == grid.state_valid(points[0])
    # FCL's candidates are exactly the grown spheres meeting the box (up to the hair-thin margin)
    lo, hi = points[0] - 1.0, points[0] + 1.0
    found = set(tree.fcl_candidates(lo, hi).tolist())
    gap = np.linalg.norm(world.obstacle_centers - np.clip(world.obstacle_centers, lo, hi), axis=1)
    grown = world.obstacle_radii + world.safety_rim
    assert set(np.flatnonzero(gap <= grown).tolist()) <= found <= set(np.flatnonzero(gap <= grown + 1e-4).tolist())


def test_unknown_broad_phase_is_refused():
    with pytest.raises(ValueError, match="broad_phase"):
        ValidityChecker(ONE, broad_phase="octree")
