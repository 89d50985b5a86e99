"""``random`` and ``clutter``: spheres scattered through the arena, by count or by filled volume."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from spherebench.benchmarks.worlds.families.base import ARENA_RADIUS, ENDPOINT_CLEARANCE, Draw, DrawFailed, Family
from spherebench.benchmarks.worlds.families.params import Param, rim_param
from spherebench.benchmarks.worlds.families.shapes import SCALE, direction, in_unit_ball, rounded
from spherebench.errors import UsageError
from spherebench.geometry import norms
from spherebench.world import MAX_OBSTACLES

# start and goal lie on opposite sides, this fraction of the way from the centre to the shrunk wall
ENDPOINT_REACH = 0.8
# candidate centres tried for one sphere before the draw is given up
PLACEMENT_TRIES = 20_000
# the largest clutter fraction accepted: random sequential placement of non-overlapping spheres jams
# near 0.38 of the volume in open space, and in this bounded arena already needs thousands of tries per
# sphere at 0.3 (equal spheres); 0.25 places in a fraction of a second
MAX_FRACTION = 0.25
# the largest sphere, as a fraction of the arena radius: random's leave room for a start and goal,
# clutter's keep the arena's wall from spoiling the packing
RANDOM_RADIUS_SHARE = 4
CLUTTER_RADIUS_SHARE = 8


def _arena() -> Param:
    return Param(
        "arena", ARENA_RADIUS, "radius of the boundary (centred at the origin)", low=5.0, high=100.0, length=True
    )


def _radii(low: float, high: float, share: int) -> tuple[Param, Param]:
    return (
        Param("radius_min", low, "smallest sphere radius", low=0.01, length=True),
        Param("radius_max", high, f"largest sphere radius (at most arena / {share})", low=0.01, length=True),
    )


def _check_radii(family: str, p: dict[str, Any], share: int) -> None:
    if p["radius_min"] > p["radius_max"]:
        raise UsageError(f"{family}: radius_min {p['radius_min']:g} is larger than radius_max {p['radius_max']:g}")
    if p["radius_max"] > p["arena"] / share:
        raise UsageError(
            f"{family}: radius_max {p['radius_max']:g} is more than arena / {share} = {p['arena'] / share:g}"
        )


def endpoints(rng: np.random.Generator, arena: float, rim: float) -> tuple[np.ndarray, np.ndarray]:
    """Start and goal (3,) on opposite sides of the centre, along a random direction."""
    reach = ENDPOINT_REACH * (arena - rim)
    axis = direction(rng)
    return rounded(-reach * axis), rounded(reach * axis)


def _radius(rng: np.random.Generator, low: float, high: float) -> float:
    return round(low + (high - low) * float(rng.random()), 3)


def _clear_of(point: np.ndarray, center: np.ndarray, radius: float, rim: float) -> bool:
    return float(norms(center - point)[0]) > radius + rim + ENDPOINT_CLEARANCE


# --------------------------------------------------------------------------- random


def check_random(p: dict[str, Any]) -> None:
    _check_radii("random", p, RANDOM_RADIUS_SHARE)


def draw_random(rng: np.random.Generator, p: dict[str, Any]) -> Draw:
    """``spheres`` spheres, centres uniform in the arena ball, radii uniform in the range; they may overlap."""
    arena, rim = p["arena"], p["rim"]
    start, goal = endpoints(rng, arena, rim)
    centers: list[np.ndarray] = []
    radii: list[float] = []
    seen: set[tuple] = set()
    for _ in range(p["spheres"]):
        for _ in range(PLACEMENT_TRIES):
            radius = _radius(rng, p["radius_min"], p["radius_max"])
            center = rounded(arena * in_unit_ball(rng))
            key = (*center.tolist(), radius)
            if key not in seen and _clear_of(start, center, radius, rim) and _clear_of(goal, center, radius, rim):
                break
        else:
            raise DrawFailed(f"no room for sphere {len(radii)} clear of the start and goal")
        seen.add(key)
        centers.append(center)
        radii.append(radius)
    description = (
        f"random: {p['spheres']} spheres of radius {p['radius_min']:g} to {p['radius_max']:g}, "
        f"placed uniformly in an arena of radius {arena:g}"
    )
    return Draw(_stack(centers), np.array(radii, dtype=float), start, goal, arena, rim, description)


RANDOM = Family(
    name="random",
    summary="uniformly placed spheres (they may overlap); start and goal on opposite sides",
    params=(
        Param("spheres", 30, "number of spheres", kind=int, low=0, high=MAX_OBSTACLES),
        *_radii(0.5, 1.5, RANDOM_RADIUS_SHARE),
        _arena(),
        rim_param(),
    ),
    check=check_random,
    draw=draw_random,
)


# --------------------------------------------------------------------------- clutter


def expected_spheres(p: dict[str, Any]) -> float:
    """About how many spheres fill ``fraction`` of the arena: the volume over a sphere's mean volume."""
    low, high = p["radius_min"], p["radius_max"]
    mean_cube = low**3 if high == low else (high**4 - low**4) / (4 * (high - low))
    return p["fraction"] * p["arena"] ** 3 / mean_cube


def check_clutter(p: dict[str, Any]) -> None:
    _check_radii("clutter", p, CLUTTER_RADIUS_SHARE)
    spheres = expected_spheres(p)
    if spheres > MAX_OBSTACLES:
        raise UsageError(
            f"clutter: fraction {p['fraction']:g} with radii {p['radius_min']:g} to {p['radius_max']:g} needs about "
            f"{spheres:.0f} spheres; a world holds at most {MAX_OBSTACLES}"
        )


class _Grid:
    """Placed spheres bucketed in cubes of side ``cell`` (at least the largest sum of two radii)."""

    def __init__(self, cell: float):
        self.cell = cell
        self.buckets: dict[tuple[int, int, int], list[int]] = {}
        self.centers: list[np.ndarray] = []
        self.radii: list[float] = []

    def _key(self, center: np.ndarray) -> tuple[int, int, int]:
        i, j, k = (math.floor(v / self.cell) for v in center.tolist())
        return i, j, k

    def clear(self, center: np.ndarray, radius: float) -> bool:
        """True if a sphere at ``center`` would overlap (or touch) none placed so far."""
        i, j, k = self._key(center)
        near = [
            n
            for a in (-1, 0, 1)
            for b in (-1, 0, 1)
            for c in (-1, 0, 1)
            for n in self.buckets.get((i + a, j + b, k + c), ())
        ]
        if not near:
            return True
        gaps = norms(np.array([self.centers[n] for n in near]) - center) - np.array([self.radii[n] for n in near])
        return bool(np.all(gaps > radius))

    def add(self, center: np.ndarray, radius: float) -> None:
        self.buckets.setdefault(self._key(center), []).append(len(self.radii))
        self.centers.append(center)
        self.radii.append(radius)


def _last_radius(room: float) -> float:
    """The largest multiple of 0.001 whose cube is at most ``room`` (products only, no pow, so every machine agrees)."""
    k = int(max(room, 0.0) ** (1 / 3) * SCALE)
    while k > 0 and (k / SCALE) * (k / SCALE) * (k / SCALE) > room:
        k -= 1
    while ((k + 1) / SCALE) * ((k + 1) / SCALE) * ((k + 1) / SCALE) <= room:
        k += 1
    return k / SCALE


def draw_clutter(rng: np.random.Generator, p: dict[str, Any]) -> Draw:
    """Random sequential placement of non-overlapping spheres wholly inside the arena, largest first.

    The radii are drawn first, until they hold ``fraction`` of the arena's
    volume (volumes compared as sums of radius cubes: 4/3 pi cancels); the one
    that would overfill is shrunk to what is left (to 0.001), or dropped when
    that is below ``radius_min``.  Placing the largest first packs far denser
    than drawing sizes as they come.
    """
    arena, rim = p["arena"], p["rim"]
    start, goal = endpoints(rng, arena, rim)
    radii = sorted(_clutter_radii(rng, p), reverse=True)
    grid = _Grid(2 * p["radius_max"])
    for radius in radii:
        grid.add(_free_spot(rng, grid, radius, start, goal, arena, rim), radius)
    description = (
        f"clutter: {len(radii)} non-overlapping spheres of radius {p['radius_min']:g} to {p['radius_max']:g} "
        f"filling {p['fraction']:g} of an arena of radius {arena:g}"
    )
    return Draw(_stack(grid.centers), np.array(grid.radii, dtype=float), start, goal, arena, rim, description)


def _clutter_radii(rng: np.random.Generator, p: dict[str, Any]) -> list[float]:
    """Radii whose cubes sum to ``fraction * arena**3``, short of it by less than (radius_min + 0.001) ** 3."""
    low, high, arena = p["radius_min"], p["radius_max"], p["arena"]
    target = p["fraction"] * (arena * arena * arena)
    radii: list[float] = []
    filled = 0.0
    while True:
        radius = _radius(rng, low, high)
        if filled + radius * radius * radius > target:
            radius = _last_radius(target - filled)
            if radius < low:
                return radii
        radii.append(radius)
        filled += radius * radius * radius


def _free_spot(rng, grid: _Grid, radius: float, start, goal, arena: float, rim: float) -> np.ndarray:
    """A centre (3,) for a sphere of ``radius``: inside the arena, clear of the others and of start and goal."""
    for _ in range(PLACEMENT_TRIES):
        center = rounded((arena - radius) * in_unit_ball(rng))
        if (
            float(norms(center)[0]) + radius <= arena
            and _clear_of(start, center, radius, rim)
            and _clear_of(goal, center, radius, rim)
            and grid.clear(center, radius)
        ):
            return center
    raise DrawFailed(f"no room for sphere {len(grid.radii)} (radius {radius:g}) in {PLACEMENT_TRIES} tries")


CLUTTER = Family(
    name="clutter",
    summary="non-overlapping spheres filling a given fraction of the arena's volume",
    params=(
        Param(
            "fraction",
            0.1,
            f"fraction of the arena's volume inside spheres (rim not counted; at most {MAX_FRACTION:g})",
            low=0.0,
            high=MAX_FRACTION,
        ),
        *_radii(0.5, 1.0, CLUTTER_RADIUS_SHARE),
        _arena(),
        rim_param(),
    ),
    check=check_clutter,
    draw=draw_clutter,
)


def _stack(centers: list[np.ndarray]) -> np.ndarray:
    return np.array(centers, dtype=float).reshape(-1, 3)
