"""The test oracle (tests/oracle.py) on cases whose answers are known by hand, so that it can be trusted."""

from __future__ import annotations

import math

import oracle
import pytest
from conftest import make_world


def test_a_segment_exactly_tangent_to_a_grown_obstacle_is_invalid_and_one_just_clear_is_valid():
    # obstacle at the origin, radius 1 + rim 0.5: the line y = 1.5 touches the grown sphere
    world = make_world([((0.0, 0.0, 0.0), 1.0)], rim=0.5, start=(-3.0, 1.5, 0.0), goal=(3.0, 1.5, 0.0))
    assert "meets obstacle 0" in oracle.path_violation(world, [(-3.0, 1.5, 0.0), (3.0, 1.5, 0.0)])
    clear = make_world([((0.0, 0.0, 0.0), 1.0)], rim=0.5, start=(-3.0, 1.5000001, 0.0), goal=(3.0, 1.5000001, 0.0))
    assert oracle.path_violation(clear, [(-3.0, 1.5000001, 0.0), (3.0, 1.5000001, 0.0)]) is None


def test_the_nearest_point_of_a_segment_is_clamped_to_its_ends():
    p, q, c = (oracle._exact(v) for v in ((0, 0, 0), (1, 0, 0), (3, 4, 0)))
    assert oracle.segment_distance_squared(p, q, c) == 4 + 16  # nearest is q: (3-1)^2 + 4^2
    assert oracle.segment_distance_squared(q, p, c) == 20


def test_start_goal_and_boundary_rules():
    world = make_world([], radius=10.0, rim=1.0, start=(-5.0, 0.0, 0.0), goal=(5.0, 0.0, 0.0))
    assert oracle.path_violation(world, [(-5.0, 0.0, 0.0), (5.0, 0.0, 0.0)]) is None
    assert "start" in oracle.path_violation(world, [(-5.0, 1e-12, 0.0), (5.0, 0.0, 0.0)])
    assert "goal" in oracle.path_violation(world, [(-5.0, 0.0, 0.0), (4.9, 0.0, 0.0)])
    assert "boundary" in oracle.path_violation(world, [(-5.0, 0.0, 0.0), (0.0, 9.5, 0.0), (5.0, 0.0, 0.0)])


def test_length_and_clearance_known_by_hand():
    world = make_world([((0.0, 3.0, 0.0), 1.0)], radius=10.0, start=(-4.0, 0.0, 0.0), goal=(4.0, 0.0, 0.0))
    path = [(-4.0, 0.0, 0.0), (0.0, 0.0, 0.0), (4.0, 0.0, 0.0)]
    assert oracle.path_length(path) == 8.0
    assert oracle.path_clearance(world, path) == pytest.approx(2.0)  # 3 - 1, at the origin
    assert oracle.mean_state_clearance(world, path) == pytest.approx(
        (4.0 + 2.0 + 4.0) / 3
    )  # sqrt(4^2 + 3^2) - 1 at the ends
    corner = [(-4.0, 0.0, 0.0), (-4.0, 3.0, 4.0)]
    assert oracle.path_length(corner) == 5.0
    # wall: the farthest point from the centre is an end: sqrt(16 + 9 + 16)
    assert oracle.path_clearance(make_world([], radius=10.0), corner) == pytest.approx(10.0 - math.sqrt(41.0))
