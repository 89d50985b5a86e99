"""A sphere world from a mesh or a point cloud: the cover, the arena, the start and goal, the ``source`` record.

``import_world`` does it all and returns the world as a dictionary (the world file's contents) and an
``ImportReport`` of what was measured; ``bench import`` writes the one and prints the other.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from spherebench.errors import InfrastructureError, UsageError, WorldError
from spherebench.importing import cover as covering
from spherebench.importing.sources import Source, read_source
from spherebench.world import world_from_dict

ARENAS = ("box", "ball")
DEFAULT_MARGIN_FRACTION = 0.1  # the default --margin: of the geometry's largest side
DEFAULT_RESOLUTION_FRACTION = 0.02  # the default --resolution: of the geometry's largest side
# Badoiu-Clarkson steps towards the smallest enclosing ball: within about 1/sqrt(steps) = 1% of its radius
BALL_STEPS = 10_000


@dataclass(frozen=True)
class ImportReport:
    """What the import measured (printed by ``bench import``, kept in the world's ``source``)."""

    source: Source
    cover: covering.Cover
    verdict: covering.Verdict
    arena: str
    start_distance: float
    goal_distance: float
    seconds: float

    def lines(self) -> list[str]:
        s, c, v = self.source, self.cover, self.verdict
        size = f"{len(s.triangles)} triangles" if s.triangles is not None else f"{len(s.points)} points"
        noise = f", each grown by --noise {c.noise:g}" if s.kind == "cloud" and c.noise > 0 else ""
        return [
            f"{s.path.name}: {s.kind}, {size}{noise}, bounds {_short(s.low)} to {_short(s.high)}",
            f"spheres: {c.count} (one per occupied voxel of side {c.voxel * covering.FINE:.4g} would be {c.baseline}: "
            f"ratio {c.ratio:.3f}), merged from {len(c.fine_keys)} voxel balls of side {c.voxel:.4g}",
            f"conservative: checked: every voxel ball inside its sphere, and all {v.points_checked} "
            + ("vertices, edge midpoints and centroids" if s.kind == "mesh" else "points")
            + " inside the sphere of their voxel",
            f"tight: every point of every sphere is within {v.bound:.6g} of the geometry (a bound from the "
            f"construction, --resolution {c.resolution:g})",
            f"start is {self.start_distance:.6g} and goal {self.goal_distance:.6g} from the nearest geometry; "
            f"arena: {self.arena}; {self.seconds:.2f} s",
        ]


def _short(point) -> str:
    return "[" + ", ".join(f"{x:.4g}" for x in point) + "]"


def import_world(
    path: str | Path,
    *,
    start,
    goal,
    resolution: float | None = None,
    safety_rim: float = 0.0,
    arena: str = "box",
    margin: float | None = None,
    noise: float = 0.0,
    name: str | None = None,
) -> tuple[dict[str, Any], ImportReport]:
    """The world covering the geometry in ``path`` (a dictionary in the world format) and the report."""
    began = time.perf_counter()
    if arena not in ARENAS:
        raise UsageError(f"--arena {arena!r}: choose from {', '.join(ARENAS)}")
    if not (safety_rim >= 0 and math.isfinite(safety_rim)):
        raise UsageError(f"--safety-rim must be a finite number >= 0, got {safety_rim!r}")
    if margin is not None and not (margin >= 0 and math.isfinite(margin)):
        raise UsageError(f"--margin must be a finite number >= 0, got {margin!r}")
    start, goal = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
    source = read_source(path)
    if source.kind == "mesh" and noise:
        raise UsageError("--noise is for point clouds (a mesh's surface is taken as exact)")
    side = float(np.max(source.high - source.low))
    if resolution is None:
        resolution = DEFAULT_RESOLUTION_FRACTION * side if side > 0 else 1.0
    if source.triangles is not None:
        cover = covering.cover_triangles(source.triangles, resolution)
        verdict = covering.verify(cover, covering.check_points_of(source.triangles))
    else:
        cover = covering.cover_points(source.points, resolution, noise)
        verdict = covering.verify(cover, source.points, noise)
    if verdict.problem:
        raise InfrastructureError(f"{source.path}: the cover failed its own check: {verdict.problem} (a bug)")
    if cover.count > covering.MAX_SPHERES:
        fits = resolution * math.sqrt(cover.count / covering.MAX_SPHERES)
        raise UsageError(
            f"--resolution {resolution:g}: the cover of {source.path} needs {cover.count} spheres, "
            f"more than the cap of {covering.MAX_SPHERES} (a world file's limit); a resolution of about {fits:.3g} fits"
        )
    centers, radii = _distinct(cover.centers, cover.radii)
    if margin is None:
        margin = DEFAULT_MARGIN_FRACTION * side
    boundary = _boundary(source, arena, margin, noise)

    distances = {}
    for label, point in (("start", start), ("goal", goal)):
        distance = _geometry_distance(source, point, noise)
        where = _outside(boundary, point, safety_rim)
        if where:
            raise UsageError(f"--{label} {point.tolist()}: {where}; it is {distance:.6g} from the nearest geometry")
        gaps = np.sqrt(np.sum((centers - point) ** 2, axis=1)) - (radii + safety_rim)
        inside = np.flatnonzero(~(gaps > 0))
        if inside.size:
            k = int(inside[np.argmin(gaps[inside])])
            raise UsageError(
                f"--{label} {point.tolist()}: inside the sphere cover grown by the safety rim (sphere {k}, radius "
                f"{radii[k]:.4g} + rim {safety_rim:g}); it is {distance:.6g} from the nearest geometry of "
                f"{source.path.name}"
            )
        distances[label] = distance

    world = {
        "name": name or source.path.stem,
        "description": (
            f"{source.path.name} covered by {len(radii)} spheres (bench import, --resolution {resolution:g}): every "
            f"point of the {source.kind} is inside a sphere, every point of a sphere within {verdict.bound:.4g} of it"
        ),
        "boundary": boundary,
        "safety_rim": safety_rim,
        "start": start.tolist(),
        "goal": goal.tolist(),
        "obstacles": [{"center": c.tolist(), "radius": float(r)} for c, r in zip(centers, radii)],
        "source": {
            "file": source.path.name,
            "sha256": source.sha256,
            "kind": source.kind,
            "resolution": float(resolution),
            "noise": float(noise),
            "bounds": {"min": source.low.tolist(), "max": source.high.tolist()},
            "counts": {
                "triangles": 0 if source.triangles is None else len(source.triangles),
                "points": len(source.points),
                "voxel_balls": len(cover.fine_keys),
                "baseline_spheres": cover.baseline,
                "spheres": len(radii),
            },
            "bound": verdict.bound,
        },
    }
    check_world_format(world)
    report = ImportReport(
        source, cover, verdict, arena, distances["start"], distances["goal"], time.perf_counter() - began
    )
    return world, report


def check_world_format(world: dict[str, Any]) -> None:
    """Run the world format's checks on ``world`` (InfrastructureError if it fails: a bug here)."""
    try:
        world_from_dict(world, source=str(world["name"]))
    except WorldError as error:
        raise InfrastructureError(f"the imported world breaks the world format: {error} (a bug)") from None


def _distinct(centers: np.ndarray, radii: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    # the world format refuses the same sphere twice; two merges can (rarely) make the same ball
    rows = np.concatenate([centers, radii[:, None]], axis=1)
    _, first = np.unique(rows, axis=0, return_index=True)
    first.sort()
    return centers[first], radii[first]


def _boundary(source: Source, arena: str, margin: float, noise: float) -> dict[str, Any]:
    if arena == "box":
        return {"min": (source.low - noise - margin).tolist(), "max": (source.high + noise + margin).tolist()}
    center, radius = enclosing_ball(source.points)
    return {"center": center.tolist(), "radius": float(radius + noise + margin) or 1.0}


def enclosing_ball(points: np.ndarray) -> tuple[np.ndarray, float]:
    """A ball holding every point, within about 1/sqrt(BALL_STEPS) of the smallest (Badoiu and Clarkson).

    Each step moves the centre a shrinking fraction towards the farthest point; the radius returned is the
    exact distance to the farthest point from the last centre, so every point is inside.
    """
    points = np.asarray(points, dtype=float)
    if len(points) > 4:
        try:
            from scipy.spatial import ConvexHull, QhullError  # scipy, heavy: only here

            points = points[ConvexHull(points).vertices]
        except (QhullError, ValueError):  # flat or degenerate: every point stays a candidate
            pass
    center = points.mean(axis=0)
    for step in range(1, BALL_STEPS + 1):
        far = points[np.argmax(np.sum((points - center) ** 2, axis=1))]
        center = center + (far - center) / (step + 1)
    return center, float(np.sqrt(np.max(np.sum((points - center) ** 2, axis=1))))


def _outside(boundary: dict[str, Any], point: np.ndarray, rim: float) -> str:
    if "min" in boundary:
        low, high = np.asarray(boundary["min"]) + rim, np.asarray(boundary["max"]) - rim
        if np.all(point >= low) and np.all(point <= high):
            return ""
        return (
            f"outside the arena box {_short(boundary['min'])} to {_short(boundary['max'])} shrunk by the safety rim "
            f"{rim:g} (widen it with --margin)"
        )
    reach = float(np.linalg.norm(point - np.asarray(boundary["center"])))
    if reach <= boundary["radius"] - rim:
        return ""
    return (
        f"outside the arena ball: {reach:.6g} from its centre, more than radius {boundary['radius']:.6g} - safety rim "
        f"{rim:g} (widen it with --margin)"
    )


def _geometry_distance(source: Source, point: np.ndarray, noise: float) -> float:
    if source.triangles is not None:
        return covering.distance_to_triangles(source.triangles, point)
    return covering.distance_to_points(source.points, point, noise)
