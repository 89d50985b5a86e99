"""The record's metrics (spherebench.metrics) against the exact rational oracle and cases known by hand."""

from __future__ import annotations

import math

import numpy as np
import oracle
import pytest
from conftest import make_world

from spherebench.metrics import goal_distance, mean_state_clearance, path_clearance, path_length


def test_length_of_known_paths():
    assert path_length([(0.0, 0.0, 0.0)]) == 0.0
    assert path_length([(0.0, 0.0, 0.0), (3.0, 4.0, 0.0)]) == 5.0
    assert path_length([(0.0, 0.0, 0.0), (3.0, 4.0, 0.0), (3.0, 4.0, 12.0)]) == 17.0


def test_clearance_is_the_closest_approach_inside_a_segment_not_only_at_its_ends():
    world = make_world([((0.0, 2.0, 0.0), 1.0)], radius=10.0)
    path = [(-4.0, 0.0, 0.0), (4.0, 0.0, 0.0)]  # passes 2 from the centre at x = 0, the ends are farther
    assert path_clearance(world, path) == pytest.approx(1.0, abs=1e-12)
    assert mean_state_clearance(world, path) == pytest.approx(math.sqrt(20.0) - 1.0, abs=1e-12)


def test_the_wall_counts_and_the_rim_is_not_subtracted():
    world = make_world([], radius=5.0, rim=0.5, start=(0.0, 0.0, 0.0), goal=(4.0, 0.0, 0.0))
    assert path_clearance(world, [(0.0, 0.0, 0.0), (4.0, 0.0, 0.0)]) == pytest.approx(1.0, abs=1e-12)
    assert goal_distance(world, [(0.0, 0.0, 0.0), (4.0, 0.0, 0.01)]) == pytest.approx(0.01, abs=1e-12)


@pytest.mark.parametrize("seed", range(5))
def test_metrics_agree_with_the_exact_oracle_on_random_paths(seed):
    rng = np.random.default_rng(seed)
    obstacles = [(tuple(rng.uniform(-6, 6, 3)), float(rng.uniform(0.2, 2.0))) for _ in range(12)]
    world = make_world(obstacles, radius=10.0, rim=0.1, check_points=False)
    for _ in range(20):
        path = rng.uniform(-6, 6, (int(rng.integers(1, 7)), 3))
        assert path_length(path) == pytest.approx(oracle.path_length(path), rel=1e-12, abs=1e-12)
        assert path_clearance(world, path) == pytest.approx(oracle.path_clearance(world, path), abs=1e-9)
        assert mean_state_clearance(world, path) == pytest.approx(oracle.mean_state_clearance(world, path), abs=1e-9)
