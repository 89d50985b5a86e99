"""``random`` and ``clutter``: spheres scattered through the arena, by count or by filled volume.

``random-box`` and ``clutter-box`` are the same in an axis-aligned box arena (a room), the start
and the goal near its two ends along x.
"""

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


def _radii(low: float, high: float, share: int, limit: str = "arena") -> tuple[Param, Param]:
    return (
        Param("radius_min", low, "smallest sphere radius", low=0.01, length=True),
        Param("radius_max", high, f"largest sphere radius (at most {limit} / {share})", low=0.01, length=True),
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


# --------------------------------------------------------------------------- box arenas

# a room: longer than wide, wider than high (the box's side lengths along x, y and z)
BOX_SIDES = (24.0, 16.0, 8.0)


def _box_sides() -> tuple[Param, Param, Param]:
    return tuple(  # type: ignore[return-value]
        Param(
            name, side, f"side of the box arena along {axis} (centred at the origin)", low=4.0, high=200.0, length=True
        )
        for name, side, axis in zip(("length", "width", "height"), BOX_SIDES, "xyz")
    )


def _sides(p: dict[str, Any]) -> tuple[float, float, float]:
    return float(p["length"]), float(p["width"]), float(p["height"])


def _check_box_radii(family: str, p: dict[str, Any], share: int) -> None:
    """As ``_check_radii``, with the box's shortest side in place of the arena radius."""
    if p["radius_min"] > p["radius_max"]:
        raise UsageError(f"{family}: radius_min {p['radius_min']:g} is larger than radius_max {p['radius_max']:g}")
    shortest = min(_sides(p))
    if p["radius_max"] > shortest / share:
        raise UsageError(
            f"{family}: radius_max {p['radius_max']:g} is more than the shortest side / {share} = {shortest / share:g}"
        )


def box_endpoints(rng: np.random.Generator, sides, rim: float) -> tuple[np.ndarray, np.ndarray]:
    """Start and goal (3,) near the box's two ends along x: x = -/+ 0.8 of the shrunk half length, y and z random
    within 0.8 of the shrunk half sides."""
    reach = [ENDPOINT_REACH * (side / 2 - rim) for side in sides]
    ends = []
    for sign in (-1.0, 1.0):
        y, z = (rng.random(2) * 2.0 - 1.0).tolist()
        ends.append(rounded([sign * reach[0], y * reach[1], z * reach[2]]))
    return ends[0], ends[1]


def in_box(rng: np.random.Generator, half) -> np.ndarray:
    """A point drawn uniformly from the box [-half, half] (3,)."""
    return (rng.random(3) * 2.0 - 1.0) * np.asarray(half, dtype=float)


# --------------------------------------------------------------------------- random


def check_random(p: dict[str, Any]) -> None:
    _check_radii("random", p, RANDOM_RADIUS_SHARE)


def draw_random(rng: np.random.Generator, p: dict[str, Any]) -> Draw:
    """``spheres`` spheres, centres uniform in the arena ball, radii uniform in the range; they may overlap."""
    arena, rim = p["arena"], p["rim"]
    start, goal = endpoints(rng, arena, rim)
    centers, radii = _scatter(rng, p, start, goal, rim, lambda: rounded(arena * in_unit_ball(rng)))
    description = (
        f"random: {p['spheres']} spheres of radius {p['radius_min']:g} to {p['radius_max']:g}, "
        f"placed uniformly in an arena of radius {arena:g}"
    )
    return Draw(_stack(centers), np.array(radii, dtype=float), start, goal, arena, rim, description)


def check_random_box(p: dict[str, Any]) -> None:
    _check_box_radii("random-box", p, RANDOM_RADIUS_SHARE)


def draw_random_box(rng: np.random.Generator, p: dict[str, Any]) -> Draw:
    """``spheres`` spheres, centres uniform in the box, radii uniform in the range; they may overlap."""
    sides, rim = _sides(p), p["rim"]
    start, goal = box_endpoints(rng, sides, rim)
    half = [side / 2 for side in sides]
    centers, radii = _scatter(rng, p, start, goal, rim, lambda: rounded(in_box(rng, half)))
    description = (
        f"random-box: {p['spheres']} spheres of radius {p['radius_min']:g} to {p['radius_max']:g}, "
        f"placed uniformly in a box arena of {sides[0]:g} x {sides[1]:g} x {sides[2]:g}"
    )
    return Draw(_stack(centers), np.array(radii, dtype=float), start, goal, 0.0, rim, description, box=sides)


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


RANDOM_BOX = Family(
    name="random-box",
    summary="random in a box arena (a room): uniformly placed spheres; start and goal near its two ends",
    params=(
        Param("spheres", 40, "number of spheres", kind=int, low=0, high=MAX_OBSTACLES),
        *_radii(0.5, 1.5, RANDOM_RADIUS_SHARE, "the shortest side"),
        *_box_sides(),
        rim_param(),
    ),
    check=check_random_box,
    draw=draw_random_box,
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


def _box_cubes(p: dict[str, Any]) -> float:
    """The box's volume over 4/3 pi: the sum of radius cubes that fills it (4/3 pi cancels as in the ball)."""
    length, width, height = _sides(p)
    return (length * width * height) / (4.0 * math.pi / 3.0)


def _clutter_radii(rng: np.random.Generator, p: dict[str, Any]) -> list[float]:
    """Radii whose cubes sum to ``fraction * arena**3``, short of it by less than (radius_min + 0.001) ** 3.

    In a box, ``fraction`` of the box's volume over 4/3 pi.
    """
    low, high = p["radius_min"], p["radius_max"]
    if "arena" in p:
        arena = p["arena"]
        target = p["fraction"] * (arena * arena * arena)
    else:
        target = p["fraction"] * _box_cubes(p)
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


def check_clutter_box(p: dict[str, Any]) -> None:
    _check_box_radii("clutter-box", p, CLUTTER_RADIUS_SHARE)
    low, high = p["radius_min"], p["radius_max"]
    mean_cube = low**3 if high == low else (high**4 - low**4) / (4 * (high - low))
    spheres = p["fraction"] * _box_cubes(p) / mean_cube
    if spheres > MAX_OBSTACLES:
        raise UsageError(
            f"clutter-box: fraction {p['fraction']:g} with radii {p['radius_min']:g} to {p['radius_max']:g} needs "
            f"about {spheres:.0f} spheres; a world holds at most {MAX_OBSTACLES}"
        )


def draw_clutter_box(rng: np.random.Generator, p: dict[str, Any]) -> Draw:
    """As ``draw_clutter``, in the box: each sphere wholly inside it, clear of the others and of start and goal."""
    sides, rim = _sides(p), p["rim"]
    start, goal = box_endpoints(rng, sides, rim)
    radii = sorted(_clutter_radii(rng, p), reverse=True)
    grid = _Grid(2 * p["radius_max"])
    for radius in radii:
        room = [side / 2 - radius for side in sides]
        for _ in range(PLACEMENT_TRIES):
            center = rounded(in_box(rng, room))
            if (
                bool(np.all(np.abs(center) + radius <= np.asarray(sides) / 2))
                and _clear_of(start, center, radius, rim)
                and _clear_of(goal, center, radius, rim)
                and grid.clear(center, radius)
            ):
                break
        else:
            raise DrawFailed(f"no room for sphere {len(grid.radii)} (radius {radius:g}) in {PLACEMENT_TRIES} tries")
        grid.add(center, radius)
    description = (
        f"clutter-box: {len(radii)} non-overlapping spheres of radius {p['radius_min']:g} to {p['radius_max']:g} "
        f"filling {p['fraction']:g} of a box arena of {sides[0]:g} x {sides[1]:g} x {sides[2]:g}"
    )
    return Draw(_stack(grid.centers), np.array(grid.radii, dtype=float), start, goal, 0.0, rim, description, box=sides)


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


CLUTTER_BOX = Family(
    name="clutter-box",
    summary="clutter in a box arena (a room): non-overlapping spheres filling a fraction of its volume",
    params=(
        Param(
            "fraction",
            0.1,
            f"fraction of the box's volume inside spheres (rim not counted; at most {MAX_FRACTION:g})",
            low=0.0,
            high=MAX_FRACTION,
        ),
        *_radii(0.5, 1.0, CLUTTER_RADIUS_SHARE, "the shortest side"),
        *_box_sides(),
        rim_param(),
    ),
    check=check_clutter_box,
    draw=draw_clutter_box,
)


def _scatter(rng, p, start, goal, rim, draw_center) -> tuple[list[np.ndarray], list[float]]:
    """``p["spheres"]`` distinct spheres clear of the start and the goal: a radius, then a centre, per try."""
    centers: list[np.ndarray] = []
    radii: list[float] = []
    seen: set[tuple] = set()
    for _ in range(p["spheres"]):
        for _ in range(PLACEMENT_TRIES):
            radius = _radius(rng, p["radius_min"], p["radius_max"])
            center = draw_center()
            key = (*center.tolist(), radius)
            if key not in seen and _clear_of(start, center, radius, rim) and _clear_of(goal, center, radius, rim):
                break
        else:
            raise DrawFailed(f"no room for sphere {len(radii)} clear of the start and goal")
        seen.add(key)
        centers.append(center)
        radii.append(radius)
    return centers, radii
