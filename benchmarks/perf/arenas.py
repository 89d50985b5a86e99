"""The worlds the speed suites run on: the paper's three, and seeded random arenas.

Every generated world is a plain ``spherebench.world.World`` (and can be written as
a contract JSON file), so the alternatives, the A* and OMPL all plan on exactly
the same spheres.  Obstacles that would cover the start or the goal are
dropped, so every world is a valid problem; whether it is solvable is the
planners' business.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from spherebench.files import write_atomic
from spherebench.world import World, load_world, world_from_dict

WORLDS_DIR = Path(__file__).resolve().parents[2] / "worlds"
PAPER_WORLDS = ("single", "multi", "crowded")


def paper_world(name: str) -> World:
    return load_world(WORLDS_DIR / f"{name}.json")


def sphere_arena(
    radius: float,
    count: int,
    *,
    seed: int,
    sphere_radii: tuple[float, float],
    rim: float = 0.0,
    name: str | None = None,
) -> World:
    """``count`` random spheres in a ball of ``radius``; start and goal near opposite sides.

    Start (-0.7R, -0.5R, -0.2R) and goal (0.7R, 0.5R, 0.3R) scale the paper's
    crowded world (R = 10) to any arena.
    """
    rng = np.random.default_rng(seed)
    start = np.array([-0.7, -0.5, -0.2]) * radius
    goal = np.array([0.7, 0.5, 0.3]) * radius
    # uniform in the ball: direction times radius * u^(1/3)
    directions = rng.normal(size=(count, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    centres = directions * (radius * rng.uniform(0, 1, (count, 1)) ** (1 / 3))
    radii = rng.uniform(*sphere_radii, count)
    keep = (np.linalg.norm(centres - start, axis=1) > radii + rim + 0.05 * radius / 10) & (
        np.linalg.norm(centres - goal, axis=1) > radii + rim + 0.05 * radius / 10
    )
    data = {
        "name": name or f"arena-r{radius:g}-n{count}-s{seed}",
        "boundary": {"center": [0.0, 0.0, 0.0], "radius": float(radius)},
        "safety_rim": float(rim),
        "start": start.round(6).tolist(),
        "goal": goal.round(6).tolist(),
        "obstacles": [
            {"center": c.round(4).tolist(), "radius": round(float(r), 4)} for c, r in zip(centres[keep], radii[keep])
        ],
    }
    return world_from_dict(data)


def paper_sized(count: int, seed: int) -> World:
    """A radius-10 world like crowded.json (rim 0.3, same start and goal) with ``count`` spheres."""
    return sphere_arena(10.0, count, seed=seed, sphere_radii=(0.4, 1.0), rim=0.3, name=f"r10-n{count}")


def big_arena(count: int = 2000, radius: float = 100.0, seed: int = 7) -> World:
    """The issue's big arena: radius 100, 2000 spheres; at step 1 a 4-million-node lattice."""
    return sphere_arena(radius, count, seed=seed, sphere_radii=(1.5, 4.0), rim=0.0, name=f"r{radius:g}-n{count}")


def write_world(world: World, directory: Path) -> Path:
    """The world as a contract JSON file in ``directory`` (what a user would load)."""
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / f"{world.name}.json"
    write_atomic(path, json.dumps(world.to_dict()))
    return path
