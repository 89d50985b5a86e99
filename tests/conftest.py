"""Shared test helpers: small worlds whose geometry is known by hand."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from spherebench.world import world_from_dict

REPO = Path(__file__).resolve().parent.parent
WORLDS = REPO / "worlds"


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
