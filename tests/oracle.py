"""An independent oracle for recorded paths: exact rational geometry, sharing no code with Spherebench.

Every coordinate of a recorded path and of a world is a binary float, so as a ``Fraction`` it is exact;
squared distances from a segment to a point are then computed exactly (no rounding at all), and only
the final square roots round.  The validity rule, the length and the clearance are written here from the
contract's definitions, not taken from ``spherebench.geometry`` or ``spherebench.metrics``:

* a point is valid iff |p - C| <= R - rim (for a box arena: min + rim <= p <= max - rim on every
  axis) and |p - c_k| > r_k + rim for every obstacle;
* a segment is valid iff its ends are and its exact distance to every c_k is > r_k + rim;
* the length is the sum of the segments' lengths;
* the clearance is the minimum over the polyline of the distance to the nearest obstacle surface
  (|x - c_k| - r_k) or to the wall (R - |x - C|; a box's nearest face, min over the axes of
  x - min and max - x), the rim not subtracted.

A box arena is recognised by its ``min`` and ``max`` attributes (duck typing: nothing is imported).

Decisions that are exactly on a boundary (a squared distance equal to a squared radius) are decided
exactly too, so where the product's floats and these rationals disagree the oracle is the truth.
"""

from __future__ import annotations

import math
from fractions import Fraction
from typing import Any

Point = tuple[Fraction, Fraction, Fraction]


def _exact(point: Any) -> Point:
    x, y, z = (Fraction(float(v)) for v in point)
    return (x, y, z)


def _dot(a: Point, b: Point) -> Fraction:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _minus(a: Point, b: Point) -> Point:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def segment_distance_squared(p: Point, q: Point, c: Point) -> Fraction:
    """The exact squared distance from the segment p-q to the point c (the nearest point's parameter clamped)."""
    d = _minus(q, p)
    length_squared = _dot(d, d)
    t = (
        Fraction(0)
        if length_squared == 0
        else min(Fraction(1), max(Fraction(0), _dot(_minus(c, p), d) / length_squared))
    )
    nearest = (p[0] + t * d[0], p[1] + t * d[1], p[2] + t * d[2])
    offset = _minus(c, nearest)
    return _dot(offset, offset)


def _box(world: Any) -> tuple[Point, Point] | None:
    """A box arena's exact corners (min, max), or None for the ball."""
    boundary = world.boundary
    if hasattr(boundary, "min") and hasattr(boundary, "max"):
        return _exact(boundary.min), _exact(boundary.max)
    return None


def inside_wall(world: Any, p: Point) -> bool:
    """p inside the boundary shrunk by the rim, exactly."""
    rim = Fraction(float(world.safety_rim))
    box = _box(world)
    if box is not None:
        low, high = box
        return all(low[a] + rim <= p[a] <= high[a] - rim for a in range(3))
    center, radius = _exact(world.boundary.center), Fraction(float(world.boundary.radius))
    inner = radius - rim
    offset = _minus(p, center)
    return inner >= 0 and _dot(offset, offset) <= inner * inner


def point_valid(world: Any, point: Any) -> bool:
    """The point rule, exactly."""
    p = _exact(point)
    rim = Fraction(float(world.safety_rim))
    if not inside_wall(world, p):
        return False
    for o in world.obstacles:
        grown = Fraction(float(o.radius)) + rim
        offset = _minus(p, _exact(o.center))
        if _dot(offset, offset) <= grown * grown:
            return False
    return True


def motion_valid(world: Any, a: Any, b: Any) -> bool:
    """The motion rule, exactly: both ends valid and the segment clear of every grown obstacle."""
    if not (point_valid(world, a) and point_valid(world, b)):
        return False
    p, q = _exact(a), _exact(b)
    rim = Fraction(float(world.safety_rim))
    for o in world.obstacles:
        grown = Fraction(float(o.radius)) + rim
        if segment_distance_squared(p, q, _exact(o.center)) <= grown * grown:
            return False
    return True


def _wall_distance(world: Any, p: Point) -> float:
    box = _box(world)
    if box is not None:
        low, high = box
        return float(min(min(p[a] - low[a], high[a] - p[a]) for a in range(3)))
    center = _exact(world.boundary.center)
    return float(world.boundary.radius) - math.sqrt(_dot(_minus(p, center), _minus(p, center)))


def path_violation(world: Any, path: Any) -> str | None:
    """Why ``path`` breaks the contract's path rule in ``world``, exactly; None if it is valid."""
    points = [_exact(p) for p in path]
    if not points:
        return "empty path"
    if points[0] != _exact(world.start):
        return "does not start exactly at the start"
    goal = _exact(world.goal)
    miss = _minus(points[-1], goal)
    tolerance = Fraction(float(world.goal_tolerance))
    if _dot(miss, miss) > tolerance * tolerance:
        return "ends farther than the goal tolerance from the goal"
    rim = Fraction(float(world.safety_rim))
    obstacles = [(_exact(o.center), Fraction(float(o.radius))) for o in world.obstacles]
    for i, p in enumerate(points):
        if not inside_wall(world, p):
            return f"waypoint {i} is outside the boundary shrunk by the rim"
    for i in range(len(points) - 1):
        for k, (c, r) in enumerate(obstacles):
            grown = r + rim
            if segment_distance_squared(points[i], points[i + 1], c) <= grown * grown:
                return f"segment {i} meets obstacle {k} grown by the rim"
    return None


def path_length(path: Any) -> float:
    """The sum of the segments' lengths (each rounded once, summed without further rounding error)."""
    points = [_exact(p) for p in path]
    return math.fsum(
        math.sqrt(_dot(_minus(points[i + 1], points[i]), _minus(points[i + 1], points[i])))
        for i in range(len(points) - 1)
    )


def path_clearance(world: Any, path: Any) -> float:
    """The minimum over the polyline of the distance to the nearest obstacle surface or to the wall."""
    points = [_exact(p) for p in path]
    obstacles = [(_exact(o.center), Fraction(float(o.radius))) for o in world.obstacles]
    segments = [(points[i], points[i + 1]) for i in range(len(points) - 1)] or [(points[0], points[0])]
    # the farthest point of a segment from the boundary's centre is one of its ends (distance is convex);
    # a box's face distance is a minimum of linear functions along a segment, so least at an end too
    wall = min(_wall_distance(world, p) for p in points)
    nearest_obstacle = min(
        (math.sqrt(segment_distance_squared(p, q, c)) - float(r) for p, q in segments for c, r in obstacles),
        default=math.inf,
    )
    return min(wall, nearest_obstacle)


def mean_state_clearance(world: Any, path: Any) -> float:
    """The mean over the waypoints of each one's distance to the nearest obstacle surface or the wall."""
    obstacles = [(_exact(o.center), Fraction(float(o.radius))) for o in world.obstacles]
    each = []
    for p in (_exact(point) for point in path):
        wall = _wall_distance(world, p)
        gaps = [math.sqrt(_dot(_minus(p, c), _minus(p, c))) - float(r) for c, r in obstacles]
        each.append(min([wall, *gaps]))
    return math.fsum(each) / len(each)
