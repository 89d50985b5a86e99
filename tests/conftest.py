"""Shared test helpers: small worlds whose geometry is known by hand."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from spherebench.world import world_from_dict

REPO = Path(__file__).resolve().parent.parent
WORLDS = REPO / "worlds"


def bench(*args: str, cwd: str | Path = REPO, timeout: float = 300) -> subprocess.CompletedProcess:
    """``bench ARGS`` as a user runs it (``python -m spherebench.benchmarks``), in ``cwd``, output captured."""
    return subprocess.run(
        [sys.executable, "-m", "spherebench.benchmarks", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def installed_copy(root: Path) -> Path:
    """The package copied as a non-editable install lays it out, in ``root / "site"`` (compiled core included).

    toolkit/ becomes spherebench/, with planners/ and benchmarks/ inside it (the bundled worlds as files).
    An editable install answers imports through its own finder, ahead of sys.path, so it never shows what
    an installed package meets; run with ``python -S`` and this folder on PYTHONPATH, a process sees only
    the copy.
    """
    site = root / "site"
    ignore = shutil.ignore_patterns("__pycache__")
    shutil.copytree(REPO / "toolkit", site / "spherebench", ignore=ignore)  # follows the worlds/ link
    shutil.copytree(REPO / "planners", site / "spherebench" / "planners", ignore=ignore)
    shutil.copytree(REPO / "benchmarks", site / "spherebench" / "benchmarks", ignore=ignore)
    return site


def make_world(
    obstacles=(),
    *,
    radius=10.0,
    center=(0.0, 0.0, 0.0),
    rim=0.0,
    start=(-5.0, 0.0, 0.0),
    goal=(5.0, 0.0, 0.0),
    tolerance=0.02,
    check_points=True,
    name="test",
):
    """A world from plain values; obstacles are (center, radius) pairs."""
    data = {
        "name": name,
        "boundary": {"center": list(center), "radius": radius},
        "safety_rim": rim,
        "start": list(start),
        "goal": list(goal),
        "goal_tolerance": tolerance,
        "obstacles": [{"center": list(c), "radius": r} for c, r in obstacles],
    }
    return world_from_dict(data, check_points=check_points)


def make_box_world(
    obstacles=(),
    *,
    low=(0.0, 0.0, 0.0),
    high=(20.0, 12.0, 6.0),
    rim=0.0,
    start=(2.0, 2.0, 2.0),
    goal=(18.0, 10.0, 4.0),
    tolerance=0.02,
    check_points=True,
    name="box",
):
    """A world in the box arena [low, high] from plain values; obstacles are (center, radius) pairs."""
    data = {
        "name": name,
        "boundary": {"min": list(low), "max": list(high)},
        "safety_rim": rim,
        "start": list(start),
        "goal": list(goal),
        "goal_tolerance": tolerance,
        "obstacles": [{"center": list(c), "radius": r} for c, r in obstacles],
    }
    return world_from_dict(data, check_points=check_points)


def box_world_with_a_wall(rim: float = 0.3):
    """A 20 x 12 x 6 box split at x = 10 by a wall of spheres with one opening (a planner must find it)."""
    obstacles = [
        ((10.0, y, z), 0.8)
        for y in np.arange(0.5, 12.0, 1.0).tolist()
        for z in np.arange(0.5, 6.0, 1.0).tolist()
        if not (7.0 <= y <= 10.0 and 2.0 <= z <= 4.0)  # the opening, round (10, 8.5, 3)
    ]
    return make_box_world(obstacles, rim=rim, start=(2.0, 2.0, 1.0), goal=(18.0, 3.0, 5.0), name="box-wall")


def sphere_points(count: int) -> np.ndarray:
    """``count`` nearly even directions (a Fibonacci lattice): (count, 3) unit vectors."""
    k = np.arange(count) + 0.5
    polar, azimuth = np.arccos(1 - 2 * k / count), np.pi * (1 + 5**0.5) * k
    return np.stack([np.cos(azimuth) * np.sin(polar), np.sin(azimuth) * np.sin(polar), np.cos(polar)], axis=1)


def sealed_shell(radius: float, count: int, sphere_radius: float) -> list[dict]:
    """``count`` overlapping spheres on a sphere of ``radius`` round the origin (as world obstacles): no way out."""
    return [{"center": c.round(6).tolist(), "radius": sphere_radius} for c in radius * sphere_points(count)]


def sealed_world():
    """The goal sits inside a closed shell of overlapping spheres: no path exists."""
    goal = np.array([5.0, 0.0, 0.0])
    shell = [(tuple(goal + (0.0, 0.0, 1.6)), 0.7), (tuple(goal - (0.0, 0.0, 1.6)), 0.7)]  # the poles
    # a shell of radius 1.6 around the goal, spheres of radius 0.7 every 30 degrees
    for theta in np.linspace(0, np.pi, 7)[1:-1]:
        for phi in np.linspace(0, 2 * np.pi, 12, endpoint=False):
            direction = np.array([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)])
            shell.append((tuple(goal + 1.6 * direction), 0.7))
    return make_world(shell, goal=tuple(goal), name="sealed")


@pytest.fixture
def free_world():
    return make_world(name="free")


def random_world(seed: int, *, radius: float = 5.0, obstacles: int = 25):
    """A world with up to ``obstacles`` random spheres and a free start and goal (the lattice searches' tests)."""
    rng = np.random.default_rng(seed)
    rim = float(rng.choice([0.0, 0.1, 0.25]))
    spheres = [
        {"center": rng.uniform(-radius, radius, 3).round(3).tolist(), "radius": round(float(rng.uniform(0.3, 1.5)), 3)}
        for _ in range(int(rng.integers(0, obstacles + 1)))
    ]

    centre = np.array([0.5, -0.25, 0.0])

    def free_point():
        while True:
            p = (centre + rng.uniform(-0.8 * radius, 0.8 * radius, 3)).round(3)
            if np.linalg.norm(p - centre) < radius - rim and all(
                np.linalg.norm(p - s["center"]) > s["radius"] + rim for s in spheres
            ):
                return p.tolist()

    return world_from_dict(
        {
            "name": f"random-{seed}",
            "boundary": {"center": centre.tolist(), "radius": radius},
            "safety_rim": rim,
            "start": free_point(),
            "goal": free_point(),
            "obstacles": spheres,
        }
    )


# (step, threshold, accurate_convergence, the goal distance at which the search's goal test starts):
# max(threshold, step) with the convergence phase, from either side, and the tolerance without it
CONVERGENCE_RADII = [(0.5, 0.3, True, 0.5), (0.7, 0.5, True, 0.7), (0.5, 1.0, True, 1.0), (0.5, 1.0, False, 0.02)]


def convergence_edge_world(step: float, radius: float, side: int):
    """A free world whose lattice node (2 step, 0, 0) lies 1e-9 (relative) inside (side -1) or outside
    (side +1) ``radius`` of the goal, and every other node farther from the goal before it is expanded.

    Inside, the goal test starts at that node; outside, the search must expand it and go on, so the
    path depends on the convergence radius to within 1e-9 of it.
    """
    goal = 2 * step + radius * (1 + side * 1e-9)
    return world_from_dict(
        {"boundary": {"center": [0, 0, 0], "radius": 3}, "obstacles": [], "start": [0, 0, 0], "goal": [goal, 0, 0]}
    )


def refusal(stderr: str) -> str:
    """The one line of a refusal on stderr (``XError: ...``, or argparse's ``bench run: error: ...``),
    checking the shape of what follows it.

    A file that is not valid JSON adds exactly three lines (the source line, a caret under the
    mistake, the hint); every other refusal is that one line alone.
    """
    assert "Traceback" not in stderr, stderr
    first, *rest = stderr.splitlines()
    assert stderr.endswith("\n") and (first.split(":")[0].endswith("Error") or ": error: " in first), stderr
    if "not valid JSON:" in first:
        assert len(rest) == 3 and rest[1].strip(" |") == "^" and rest[2].startswith("hint: "), stderr
    else:
        assert rest == [], stderr
    return first
