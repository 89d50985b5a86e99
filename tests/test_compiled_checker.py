"""The checker (spherebench._core's grid behind ValidityChecker, or FCL without the core) against the closed form.

Every answer must be spherebench.geometry's: strict > for obstacles, <= for the
wall, exact segment distances; counted one per point, one per motion, the
same through every entry point.
"""

from __future__ import annotations

import numpy as np
import pytest

from spherebench import geometry
from spherebench.validity import COMPILED, ValidityChecker
from spherebench.world import world_from_dict


def make_world(obstacles, *, radius=10.0, rim=0.5, centre=(0.0, 0.0, 0.0)):
    return world_from_dict(
        {
            "boundary": {"center": list(centre), "radius": radius},
            "safety_rim": rim,
            "obstacles": obstacles,
            "start": [0, 0, 0],
            "goal": [1, 0, 0],
        },
        check_points=False,
    )


def random_world(rng, count, radius=10.0):
    centre = rng.uniform(-3, 3, 3)
    obstacles = [
        {
            "center": (centre + rng.uniform(-1.2 * radius, 1.2 * radius, 3)).tolist(),
            "radius": float(rng.choice([rng.uniform(0.1, 0.8), rng.uniform(0.8, 4.0)])),
        }
        for _ in range(count)
    ]
    return make_world(obstacles, radius=radius, rim=float(rng.choice([0.0, 0.3])), centre=tuple(centre))


# ------------------------------------------------------------------ exact boundaries

ONE = make_world([{"center": [0, 0, 0], "radius": 1.0}], rim=0.5)


@pytest.mark.parametrize(
    "point, valid",
    [
        ((1.5, 0, 0), False),  # exactly on the grown sphere: strict >, so invalid
        ((0, -1.5, 0), False),
        ((1.5000001, 0, 0), True),
        ((9.5, 0, 0), True),  # exactly on the shrunk wall: <=, so valid
        ((0, 0, -9.5), True),
        ((9.5000001, 0, 0), False),
        ((float("nan"), 0, 0), False),
        ((float("inf"), 0, 0), False),
    ],
)
def test_point_boundaries_match_the_closed_form(point, valid):
    checker = ValidityChecker(ONE)
    assert geometry.point_valid(ONE, point) is valid
    assert checker.point_valid(point) is valid
    assert checker.point_valid_xyz(*point) is valid
    assert checker.state_valid(point) is valid
    assert bool(checker.points_valid([point])[0]) is valid


@pytest.mark.parametrize(
    "p, q, valid",
    [
        ((-5, 1.5, 0), (5, 1.5, 0), False),  # tangent to the grown sphere at exactly 1.5
        ((-5, 0, -1.5), (5, 0, -1.5), False),
        ((-5, 1.5000001, 0), (5, 1.5000001, 0), True),
        ((-5, 0, 0), (-1.5, 0, 0), False),  # ends exactly on the grown sphere
        ((-5, 0, 0), (-1.5000001, 0, 0), True),
        ((-9.5, 0, 0), (-2, 2, 0), True),  # starts exactly on the wall
        ((3, 3, 3), (3, 3, 3), True),  # zero length: the point rule
        ((1.5, 0, 0), (1.5, 0, 0), False),
        ((-5, 0, 0), (12, 0, 0), False),  # leaves the boundary
    ],
)
def test_motion_boundaries_match_the_closed_form(p, q, valid):
    checker = ValidityChecker(ONE)
    assert geometry.motion_valid(ONE, p, q) is valid
    assert checker.motion_valid(p, q) is valid
    assert checker.motion_valid_xyz(*p, *q) is valid
    assert checker.motion_valid_states(p, q) is valid
    assert checker.motion_valid_states(p, q, None) is valid  # OMPL's overload with a last-valid slot
    assert bool(checker.motions_valid_from(p, [q])[0]) is valid


def test_an_endpoint_on_a_grown_sphere_is_invalid_even_when_the_segment_rounds_clear():
    # p + 1.0 * (q - p) is not always q in floating point: find cases where the segment distance
    # rounds above the grown radius while q itself sits exactly on the sphere (geometry: invalid)
    rng = np.random.default_rng(0)
    cases = []
    while len(cases) < 5:
        p, q = rng.uniform(-5, 5, 3), rng.uniform(-5, 5, 3)
        c = q + rng.normal(size=3)
        radius = float(np.linalg.norm((c - q)[None], axis=1)[0])  # exactly as geometry computes it
        if geometry.segment_point_distances(p, q, c[None])[0] > radius:
            cases.append((p, q, c, radius))
    for p, q, c, radius in cases:
        world = make_world([{"center": c.tolist(), "radius": radius}], rim=0.0)
        checker = ValidityChecker(world)
        assert geometry.motion_valid(world, p, q) is False
        assert checker.motion_valid(p, q) is False
        assert not checker.motions_valid_from(p, [q])[0]


# ------------------------------------------------------------------ random agreement


@pytest.mark.parametrize("seed", range(12))
def test_random_queries_agree_with_the_closed_form(seed):
    rng = np.random.default_rng(seed)
    world = random_world(rng, int(rng.choice([0, 1, 5, 40, 300])))
    checker = ValidityChecker(world)
    centre, reach = np.array(world.boundary.center), 1.05 * world.boundary.radius
    points = centre + rng.uniform(-reach, reach, (400, 3))
    expected_points = [geometry.point_valid(world, p) for p in points]
    assert checker.points_valid(points).tolist() == expected_points
    assert [checker.point_valid_xyz(*p) for p in points.tolist()] == expected_points

    origins = points[:60]
    for origin in origins:
        length = float(rng.choice([0.5, 2.0, 8.0]))
        targets = origin + rng.normal(size=(20, 3)) * length
        expected = [geometry.motion_valid(world, origin, q) for q in targets]
        assert checker.motions_valid_from(origin, targets).tolist() == expected
        assert [checker.motion_valid_xyz(*origin, *q) for q in targets.tolist()] == expected
    assert any(expected_points) and not all(expected_points)


def test_obstacles_outside_the_boundary_and_larger_than_cells():
    # one giant sphere poking in from outside, one far outside (never matters), many small ones
    rng = np.random.default_rng(5)
    obstacles = [{"center": [14, 0, 0], "radius": 6.0}, {"center": [40, 40, 40], "radius": 1.0}]
    obstacles += [{"center": rng.uniform(-9, 9, 3).tolist(), "radius": 0.2} for _ in range(500)]
    world = make_world(obstacles, rim=0.1)
    checker = ValidityChecker(world)
    points = rng.uniform(-10, 10, (3000, 3))
    assert checker.points_valid(points).tolist() == [geometry.point_valid(world, p) for p in points]
    # the giant sphere's grown surface crosses the axis at x = 14 - 6.1 = 7.9
    assert checker.point_valid([7.8, 0, 0]) and not checker.point_valid([7.95, 0, 0])


# ------------------------------------------------------------------ broad phase


def spheres_meeting_box(centres, radii, lo, hi) -> set[int]:
    nearest = np.clip(centres, lo, hi)
    return set(np.flatnonzero(np.linalg.norm(nearest - centres, axis=1) <= radii).tolist())


@pytest.mark.parametrize("count", [1, 30, 2000])
def test_candidates_are_a_superset_of_what_can_matter(count):
    rng = np.random.default_rng(count)
    world = random_world(rng, count, radius=50.0)
    checker = ValidityChecker(world)
    centres, grown = world.obstacle_centers, world.obstacle_radii + world.safety_rim
    centre = np.array(world.boundary.center)
    for _ in range(100):
        lo = centre + rng.uniform(-20, 20, 3)  # boxes inside the boundary, where the promise holds
        hi = lo + rng.uniform(0, 6, 3)
        found = set(checker.candidates(lo, hi).tolist())
        assert spheres_meeting_box(centres, grown, lo, hi) <= found


def test_candidates_per_query_do_not_grow_with_the_obstacle_count():
    # the same density of small spheres in ever larger arenas: a small query sees a handful
    seen = []
    for count, radius in [(100, 20.0), (10_000, 93.0)]:
        rng = np.random.default_rng(count)
        obstacles = [{"center": rng.uniform(-radius, radius, 3).tolist(), "radius": 1.0} for _ in range(count)]
        checker = ValidityChecker(make_world(obstacles, radius=radius, rim=0.0))
        boxes = rng.uniform(-0.5 * radius, 0.5 * radius, (300, 3))
        seen.append(np.mean([len(checker.candidates(b, b + 1.0)) for b in boxes]))
    assert seen[1] < 3 * seen[0] + 2  # 100 times the obstacles, not 100 times the candidates


# ------------------------------------------------------------------ counting


def test_every_entry_point_counts_like_the_python_methods():
    checker = ValidityChecker(ONE)
    checker.point_valid([3, 0, 0])
    checker.point_valid_xyz(3, 0, 0)
    checker.state_valid((3, 0, 0))
    checker.points_valid(np.zeros((4, 3)))
    assert (checker.counts.points, checker.counts.motions) == (7, 0)
    checker.motion_valid([3, 0, 0], [4, 0, 0])
    checker.motion_valid_xyz(3, 0, 0, 4, 0, 0)
    checker.motion_valid_states((3, 0, 0), (4, 0, 0))
    assert (checker.counts.points, checker.counts.motions) == (7, 3)
    checker.motions_valid_from([3, 0, 0], np.ones((5, 3)))
    checker.motions_valid_from([3, 0, 0], np.ones((2, 3)), count_points=False)
    assert (checker.counts.points, checker.counts.motions, checker.counts.total) == (12, 10, 22)
    checker.clearance([3, 0, 0])
    assert checker.counts.clearances == 1 and checker.counts.total == 22


def test_bad_arguments_raise_instead_of_guessing():
    checker = ValidityChecker(ONE)
    with pytest.raises(TypeError):
        checker.point_valid_xyz(1.0, 2.0)
    with pytest.raises(TypeError):
        checker.state_valid(object())


@pytest.mark.skipif(not COMPILED, reason="an argument check of the compiled core's own entry point: needs the core")
def test_the_core_refuses_an_output_buffer_of_the_wrong_size():
    checker = ValidityChecker(ONE)
    with pytest.raises(ValueError):
        checker.core.motions_valid_from(np.zeros(3), np.zeros((2, 3)), np.empty(3, dtype=bool), True)


# ------------------------------------------------------------------ clearance


def test_clearance_is_the_nearest_surface():
    rng = np.random.default_rng(3)
    world = random_world(rng, 50)
    checker = ValidityChecker(world)
    centre = np.array(world.boundary.center)
    for p in centre + rng.uniform(-8, 8, (50, 3)):
        surfaces = np.linalg.norm(world.obstacle_centers - p, axis=1) - world.obstacle_radii
        expected = min(world.boundary.radius - np.linalg.norm(p - centre), surfaces.min())
        assert checker.clearance(p) == pytest.approx(expected, abs=1e-6 * world.boundary.radius + 1e-9)


def test_ompl_callbacks_answer_through_the_compiled_checker():
    # planners/ompl/adapter.py hands OMPL the checker's C entry points; the run must still solve,
    # count its checks, and return a path the closed form accepts
    from pathlib import Path

    from spherebench.planner import Budget, Problem, make_planner
    from spherebench.world import load_world

    world = load_world(Path(__file__).resolve().parent.parent / "worlds" / "crowded.json")
    result = make_planner("rrtconnect").plan(Problem(world), Budget(2.0), seed=3)
    assert result.solved
    assert result.collision_checks > 2  # start and goal, then OMPL's own state and motion checks
    verdict = geometry.check_path(world, result.path)
    assert verdict.valid, verdict.reason


# ------------------------------------------------------------------ rounding-level agreement


def near_tangent_cases(seed: int, count: int):
    """Segments that pass within rounding of a grown sphere, and points on grown spheres and on the wall.

    Returns (world, motions (n, 2, 3), points (m, 3)).  Built so that the exact
    answer depends on the last bits of the distances: where two evaluation
    orders round differently, they disagree here.
    """
    rng = np.random.default_rng(seed)
    centres = rng.uniform(-6, 6, (12, 3))
    radii = rng.uniform(0.3, 2.0, 12)
    rim = 0.25
    world = make_world([{"center": c.tolist(), "radius": float(r)} for c, r in zip(centres, radii)], rim=rim)
    k = rng.integers(0, len(centres), count)
    grown = radii[k] + rim
    normal = rng.normal(size=(count, 3))
    normal /= np.linalg.norm(normal, axis=1)[:, None]
    along = np.cross(normal, rng.normal(size=(count, 3)))
    along /= np.linalg.norm(along, axis=1)[:, None]
    # the segment's closest point to the centre sits at the grown radius, give or take a few ulps
    closest = centres[k] + normal * (grown * (1 + rng.integers(-4, 5, count) * 2.0**-52))[:, None]
    half = rng.uniform(0.2, 3.0, (count, 1))
    shift = rng.uniform(-0.9, 0.9, (count, 1)) * half
    motions = np.stack([closest - along * (half + shift), closest + along * (half - shift)], axis=1)
    on_spheres = centres[k] + normal * grown[:, None]
    on_wall = normal * (world.boundary.radius - rim)
    return world, motions, np.concatenate([on_spheres, on_wall])


@pytest.mark.parametrize("seed", [0, 1])
def test_checker_and_re_check_agree_exactly_near_tangency(seed):
    world, motions, points = near_tangent_cases(seed, 20000)
    checkers = [ValidityChecker(world, broad_phase="fcl")]
    if COMPILED:  # without the core there is only FCL's broad phase
        checkers.append(ValidityChecker(world, broad_phase="grid"))
    reference = [geometry.motion_valid(world, p, q) for p, q in motions]
    assert 0.1 < np.mean(reference) < 0.9  # both answers occur: the cases sit on the boundary
    for checker in checkers:
        answers = [checker.motion_valid(p, q) for p, q in motions]
        disagreements = sum(a != b for a, b in zip(answers, reference))
        assert disagreements == 0, f"{checker.broad_phase}: {disagreements} of {len(motions)} motions disagree"
        batch = np.concatenate([checker.motions_valid_from(p, q[None, :]) for p, q in motions[:2000]])
        assert batch.tolist() == reference[:2000]
        point_reference = [geometry.point_valid(world, p) for p in points]
        assert checker.points_valid(points).tolist() == point_reference
        assert [checker.point_valid(p) for p in points[:2000]] == point_reference[:2000]
