"""The speed suite's checker-scaling section: its worlds are what it says, and its verdict can fail.

No speed is asserted: the measurements run on a small world only to see that they answer.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from spherebench.benchmarks.perf.sections.limits import checker_scaling as cs
from spherebench.validity import COMPILED


def test_the_growth_limit_is_the_ratio_of_logarithms():
    assert cs.growth_limit(1_000, 100_000) == pytest.approx(5.0 / 3.0)
    assert cs.growth_verdict({1_000: 100e-9, 100_000: 166e-9})["met"]
    got = cs.growth_verdict({1_000: 100e-9, 100_000: 170e-9})
    assert not got["met"] and got["growth"] == pytest.approx(1.7)
    assert not cs.growth_verdict({100_000: 1e-9})["met"]  # nothing to compare with


@pytest.mark.parametrize("count", [100, 1_000])
def test_the_surface_cover_hugs_the_same_shells_ever_finer(count):
    world = cs.surface_world(count)
    assert len(world.obstacles) == count
    scene = cs.shells()
    centres = world.obstacle_centers
    # every sphere's centre lies on one of the shells (to the file's 6 decimals)
    gaps = np.min([np.abs(np.linalg.norm(centres - c, axis=1) - r) for c, r in scene], axis=0)
    assert float(gaps.max()) < 1e-5
    area = sum(4 * math.pi * r * r for _, r in scene)
    assert world.obstacle_radii == pytest.approx(0.75 * math.sqrt(area / count), abs=1e-6)
    assert world.boundary.radius == cs.SURFACE_ARENA


def test_the_uniform_worlds_keep_the_big_arenas_density():
    for count in (100, 1_000):
        world = cs.uniform_world(count)
        density = count / world.boundary.radius**3
        assert density == pytest.approx(2000 / 100.0**3)
        assert len(world.obstacles) <= count  # the spheres covering the start or the goal are dropped


@pytest.mark.skipif(not COMPILED, reason="the section measures the compiled checker")
def test_a_measurement_answers_and_the_report_names_every_verdict():
    row = cs.measure(cs.surface_world(100), near_surface=True, origins=20, repeats=1)
    assert row["cells_per_axis"] >= 1 and row["build_s"] > 0
    for place in ("anywhere", "near_surface"):
        assert row[place]["short_s"] > 0 and row[place]["long_s"] > 0
    rows = [{"count": n, **row} for n in cs.COUNTS]
    result = {"families": {"surface": rows}}
    result["verdicts"] = cs.verdicts(result)
    assert set(result["verdicts"]) == {
        f"surface/{p}/{k}" for p in ("anywhere", "near_surface") for k in ("short", "long")
    }
    assert all(v["growth"] == pytest.approx(1.0) and v["met"] for v in result["verdicts"].values())
    text = "\n".join(cs.report_lines(result))
    assert "surface/near_surface/long: 100k/1k x1.00" in text and "in 4 of 4 cases" in text


@pytest.mark.skipif(not COMPILED, reason="the section measures the compiled checker")
def test_the_broad_phase_load_tells_tested_from_touched_spheres():
    from spherebench.validity import ValidityChecker
    from spherebench.world import world_from_dict

    # origin (0, 0, 0): the sphere at x = 1.2 (radius 0.5) touches the edge along +x (it reaches
    # x = 0.7 < 1), the one at (30, 30, 30) no motion from the origin
    world = world_from_dict(
        {
            "boundary": {"center": [0, 0, 0], "radius": 40},
            "obstacles": [{"center": [1.2, 0, 0], "radius": 0.5}, {"center": [30, 30, 30], "radius": 0.5}],
            "start": [0, 0, 0],
            "goal": [-5, -5, -5],
        }
    )
    checker = ValidityChecker(world)
    load = cs.broad_phase_load(checker, world, np.zeros((1, 3)), np.random.default_rng(0))
    assert load["short_needed"] == 1.0 and load["short_candidates"] >= 1.0
    assert load["long_needed"] <= load["long_candidates"]
