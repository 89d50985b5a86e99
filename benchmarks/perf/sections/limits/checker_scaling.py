"""The compiled checker's cost per obstacle count, from 100 to 100,000 spheres.

Two kinds of world, each at 100, 1,000, 10,000 and 100,000 spheres (seeded):

* ``uniform``: random spheres (radii 1.5-4) in a ball whose radius grows with
  the count so that the density stays that of the radius-100, 2000-sphere
  arena (R = 100 * (n / 2000) ** (1/3): 37 at 100 spheres, 368 at 100,000);
* ``surface``: one fixed scene, six hollow shells (radii 5-12) in a ball of
  radius 50, covered ever more finely as an imported mesh cover would be:
  ``n`` spheres centred on the shells' surfaces (a Fibonacci lattice per
  shell, the count split by area), each of radius 0.75 times the spacing
  sqrt(area / n), so finer covers have more and smaller spheres hugging the
  same surfaces, and most of the arena stays empty.

Per world it measures the checker's build (``ValidityChecker(world)``, and
the resident memory it added), and the motion checks of the compiled core:

* ``short``: lattice edges, the 26 motions of step 1 from a valid origin in
  one ``motions_valid_from`` call (what an A* expansion asks), per motion;
* ``long``: motions of length 10 in random directions, one
  ``motion_valid_xyz`` call each (the Python call included), per motion;

from origins anywhere in the arena, and for ``surface`` also from origins
within 3 of a shell (where the checks meet obstacles).  The growth is the
per-motion time at 100,000 spheres over that at 1,000; the verdict asks it
to be at most ln(100,000) / ln(1,000) = 1.67, the growth of a logarithmic
cost (the criterion target 3 uses from 10 to 10,000 spheres).
"""

from __future__ import annotations

import math
import statistics
import time

import numpy as np

from spherebench.benchmarks.perf.arenas import sphere_arena
from spherebench.geometry import segment_point_distances
from spherebench.validity import ValidityChecker
from spherebench.world import World, world_from_dict

COUNTS = (100, 1_000, 10_000, 100_000)
SURFACE_ARENA = 50.0
SHELLS = 6
LONG_MOTION = 10.0
NEAR_SURFACE = 3.0


def growth_limit(low: int, high: int) -> float:
    """The growth of a logarithmic cost from ``low`` to ``high`` obstacles: ln(high) / ln(low)."""
    return math.log(high) / math.log(low)


def growth_verdict(times: dict[int, float], low: int = 1_000, high: int = 100_000) -> dict:
    """times: obstacle count -> seconds per check.  Met when times[high] / times[low] <= growth_limit(low, high)."""
    if low not in times or high not in times or not times[low]:
        return {"growth": None, "limit": growth_limit(low, high), "met": False}
    growth = times[high] / times[low]
    limit = growth_limit(low, high)
    return {"growth": growth, "limit": limit, "met": growth <= limit}


# ------------------------------------------------------------------ the worlds


def uniform_world(count: int, seed: int = 11) -> World:
    """``count`` random spheres at the big arena's density (the ball grows with the count)."""
    radius = 100.0 * (count / 2000.0) ** (1.0 / 3.0)
    return sphere_arena(radius, count, seed=seed, sphere_radii=(1.5, 4.0), name=f"uniform-n{count}")


def shells(seed: int = 5) -> list[tuple[np.ndarray, float]]:
    """The surface scene: (centre, radius) of each hollow shell, the same for every count."""
    rng = np.random.default_rng(seed)
    found: list[tuple[np.ndarray, float]] = []
    while len(found) < SHELLS:
        centre = rng.uniform(-0.5, 0.5, 3) * SURFACE_ARENA
        radius = float(rng.uniform(5.0, 12.0))
        if all(np.linalg.norm(centre - c) > radius + r + 2.0 for c, r in found):
            found.append((centre, radius))
    return found


def fibonacci_sphere(count: int) -> np.ndarray:
    """``count`` nearly evenly spaced unit vectors."""
    i = np.arange(count) + 0.5
    z = 1.0 - 2.0 * i / count
    phi = math.pi * (3.0 - math.sqrt(5.0)) * i
    r = np.sqrt(1.0 - z * z)
    return np.column_stack([r * np.cos(phi), r * np.sin(phi), z])


def surface_world(count: int, seed: int = 5) -> World:
    """The fixed shells covered by ``count`` spheres of radius 0.75 * sqrt(area / count)."""
    scene = shells(seed)
    areas = np.array([4.0 * math.pi * r * r for _, r in scene])
    spacing = math.sqrt(areas.sum() / count)
    sphere_radius = 0.75 * spacing
    per_shell = np.maximum(1, np.round(count * areas / areas.sum()).astype(int))
    per_shell[-1] = max(1, count - int(per_shell[:-1].sum()))
    centres = np.concatenate([c + r * fibonacci_sphere(int(m)) for (c, r), m in zip(scene, per_shell)])
    corner = np.array([0.8, 0.5, 0.2])
    corner *= SURFACE_ARENA * 0.9 / np.linalg.norm(corner)
    data = {
        "name": f"surface-n{count}",
        "boundary": {"center": [0.0, 0.0, 0.0], "radius": SURFACE_ARENA},
        "start": (-corner).round(6).tolist(),
        "goal": corner.round(6).tolist(),
        "obstacles": [{"center": c.round(6).tolist(), "radius": round(sphere_radius, 6)} for c in centres],
    }
    return world_from_dict(data)


# ------------------------------------------------------------------ the measurements


def resident_bytes() -> int:
    """This process's resident memory (Linux /proc; 0 where it is not readable)."""
    try:
        with open("/proc/self/statm") as handle:
            return int(handle.read().split()[1]) * 4096
    except (OSError, ValueError, IndexError):
        return 0


def valid_points(checker: ValidityChecker, candidates: np.ndarray, wanted: int) -> np.ndarray:
    return candidates[checker.points_valid(candidates)][:wanted]


def origins_anywhere(checker: ValidityChecker, world: World, rng, wanted: int) -> np.ndarray:
    radius = world.boundary.radius - LONG_MOTION
    directions = rng.normal(size=(4 * wanted, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    points = np.asarray(world.boundary.center) + directions * (radius * rng.uniform(0, 1, (4 * wanted, 1)) ** (1 / 3))
    return valid_points(checker, points, wanted)


def origins_near_surface(checker: ValidityChecker, rng, wanted: int, seed: int = 5) -> np.ndarray:
    scene = shells(seed)
    picks = rng.integers(0, len(scene), 6 * wanted)
    directions = rng.normal(size=(6 * wanted, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    offsets = rng.uniform(-NEAR_SURFACE, NEAR_SURFACE, 6 * wanted)
    centres = np.array([scene[k][0] for k in picks])
    radii = np.array([scene[k][1] for k in picks])
    return valid_points(checker, centres + directions * (radii + offsets)[:, None], wanted)


def time_short(checker: ValidityChecker, origins: np.ndarray, repeats: int) -> float:
    """Seconds per lattice motion: the 26 step-1 edges of each origin in one compiled call."""
    from spherebench.planners.lattice.astar import DIRECTIONS

    offsets = DIRECTIONS.astype(float)
    batches = [np.ascontiguousarray(o + offsets) for o in origins]
    out = np.empty(len(offsets), dtype=bool)
    core = checker.core
    runs = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for origin, targets in zip(origins, batches):
            core.motions_valid_from(origin, targets, out, True)
        runs.append((time.perf_counter() - t0) / (len(offsets) * len(origins)))
    return statistics.median(runs)


def time_long(checker: ValidityChecker, origins: np.ndarray, rng, repeats: int) -> float:
    """Seconds per motion of length LONG_MOTION (random directions), one compiled call each."""
    directions = rng.normal(size=(len(origins), 3))
    directions *= LONG_MOTION / np.linalg.norm(directions, axis=1, keepdims=True)
    pairs = [tuple(map(float, (*p, *(p + d)))) for p, d in zip(origins, directions)]
    check = checker.core.motion_valid_xyz
    runs = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for pair in pairs:
            check(*pair)
        runs.append((time.perf_counter() - t0) / len(pairs))
    return statistics.median(runs)


def broad_phase_load(checker: ValidityChecker, world: World, origins: np.ndarray, rng, sample: int = 200) -> dict:
    """Spheres the broad phase hands the narrow phase per call (its box's candidates) against those that matter.

    ``short``: the union box of the 26 step-1 edges of an origin (what ``motions_valid_from``
    gathers); ``long``: the box of one length-10 motion (what ``motion_valid_xyz`` gathers).
    Needed: the spheres whose grown ball the motion(s) actually touch (exact segment distance),
    which any exact checker must test; the rest is the broad phase's overhead.
    """
    from spherebench.planners.lattice.astar import DIRECTIONS

    offsets = DIRECTIONS.astype(float)
    grown = world.obstacle_radii + world.safety_rim
    centres = world.obstacle_centers
    found = {"short_candidates": [], "short_needed": [], "long_candidates": [], "long_needed": []}
    for p in origins[:sample]:
        targets = p + offsets
        boxes = {"short": (targets.min(axis=0), targets.max(axis=0), targets)}
        direction = rng.normal(size=3)
        q = p + direction * LONG_MOTION / np.linalg.norm(direction)
        boxes["long"] = (np.minimum(p, q), np.maximum(p, q), q[None, :])
        for kind, (lo, hi, ends) in boxes.items():
            near = np.asarray(checker.candidates(lo, hi), dtype=int)
            found[f"{kind}_candidates"].append(len(near))
            if len(near) == 0:
                found[f"{kind}_needed"].append(0)
                continue
            touched = np.zeros(len(near), dtype=bool)
            for end in ends:
                touched |= segment_point_distances(p, end, centres[near]) <= grown[near]
            found[f"{kind}_needed"].append(int(touched.sum()))
    return {key: float(np.mean(values)) if values else 0.0 for key, values in found.items()}


def measure(world: World, *, near_surface: bool, origins: int, repeats: int, seed: int = 3) -> dict:
    """Build time and memory, and per-motion times, of the compiled checker on ``world``."""
    before = resident_bytes()
    t0 = time.perf_counter()
    checker = ValidityChecker(world)
    builds = [time.perf_counter() - t0]
    added = resident_bytes() - before
    for _ in range(2):
        t0 = time.perf_counter()
        ValidityChecker(world)
        builds.append(time.perf_counter() - t0)
    rng = np.random.default_rng(seed)
    row: dict = {
        "world": world.name,
        "obstacles": len(world.obstacles),
        "arena_radius": world.boundary.radius,
        "sphere_radius_mean": float(np.mean(world.obstacle_radii)),
        "build_s": statistics.median(builds),
        "build_resident_mb": added / 2**20,
        "cells_per_axis": checker.core.cells_per_axis,
    }
    places = {"anywhere": origins_anywhere(checker, world, rng, origins)}
    if near_surface:
        places["near_surface"] = origins_near_surface(checker, rng, origins)
    for place, points in places.items():
        row[place] = {
            "origins": len(points),
            "short_s": time_short(checker, points, repeats),
            "long_s": time_long(checker, points, rng, repeats),
            **broad_phase_load(checker, world, points, rng),
        }
    return row


def section(settings) -> dict:
    """Both kinds of world at every count, and the growth verdicts."""
    from spherebench.benchmarks.perf.options import say

    origins = 300 if settings.quick else 1500
    repeats = 3 if settings.quick else 5
    result: dict = {"counts": list(COUNTS), "families": {}}
    for family, make in (("uniform", uniform_world), ("surface", surface_world)):
        rows = []
        for count in COUNTS:
            say(f"  checker scaling: {family}, {count} spheres")
            world = make(count)
            row = measure(world, near_surface=family == "surface", origins=origins, repeats=repeats)
            rows.append({"count": count, **row})
            del world
        result["families"][family] = rows
    result["verdicts"] = verdicts(result)
    return result


def verdicts(result: dict) -> dict:
    """growth_verdict for every (family, place, motion kind) measured."""
    found: dict = {}
    for family, rows in result["families"].items():
        places = [p for p in ("anywhere", "near_surface") if p in rows[0]]
        for place in places:
            for kind in ("short_s", "long_s"):
                times = {r["count"]: r[place][kind] for r in rows}
                found[f"{family}/{place}/{kind[:-2]}"] = growth_verdict(times)
    return found


def _ns(seconds) -> str:
    return "-" if seconds is None else f"{seconds * 1e9:.0f}"


def report_lines(result: dict) -> list[str]:
    lines = [
        "6. Checker cost per obstacle count (compiled checker; ns per motion: short = 26 step-1 edges "
        f"per call, long = length {LONG_MOTION:g}, one call each)"
    ]
    lines.append(
        "| world | spheres | arena R | sphere r | cells/axis | build | build memory | where | short | long "
        "| spheres tested / touched: short (26 edges) | long |"
    )
    lines.append("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for rows in result["families"].values():
        for r in rows:
            for place in ("anywhere", "near_surface"):
                if place not in r:
                    continue
                m = r[place]
                lines.append(
                    f"| {r['world']} | {r['obstacles']} | {r['arena_radius']:.0f} | {r['sphere_radius_mean']:.2f} "
                    f"| {r['cells_per_axis']} | {r['build_s'] * 1e3:.1f} ms | {r['build_resident_mb']:.1f} MB "
                    f"| {place} | {_ns(m['short_s'])} | {_ns(m['long_s'])} "
                    f"| {m['short_candidates']:.1f} / {m['short_needed']:.1f} "
                    f"| {m['long_candidates']:.1f} / {m['long_needed']:.1f} |"
                )
    met = [k for k, v in result["verdicts"].items() if v["met"]]
    for key, v in result["verdicts"].items():
        growth = "-" if v["growth"] is None else f"x{v['growth']:.2f}"
        lines.append(f"{key}: 100k/1k {growth} (logarithmic: x{v['limit']:.2f}) {'met' if v['met'] else 'NOT met'}")
    lines.append(
        f"Target 6: per-check cost grows at most logarithmically in {len(met)} of {len(result['verdicts'])} cases"
    )
    return [*lines, ""]
