"""The contract's validity rule and distances, in closed form with numpy.

This module is the reference: it shares no broad phase with the checker in
``spherebench.validity`` (the compiled grid or FCL's tree), so the two check each
other, and every path a planner returns is re-proven here before it is
recorded.  Its arithmetic is the checker's, operation for operation (see
``norms``), so they agree to the last bit.

With boundary centre C, radius R (or, for a box arena, corners min and max),
rim rho and obstacles (c_k, r_k):

* a point p is valid iff |p - C| <= R - rho (for a box: min + rho <= p <= max - rho
  on every axis, decided in exact rational arithmetic) and |p - c_k| > r_k + rho
  for all k;
* a motion p->q is valid iff p and q are valid and the exact distance from the
  segment to every c_k is > r_k + rho (the ball and the box are convex, so both
  endpoints inside the shrunk boundary means the whole segment is);
* a path is valid iff it starts exactly at the start, ends within the goal
  tolerance of the goal, and every segment is a valid motion.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from spherebench.world import Box, World


def norms(vectors) -> np.ndarray:
    """Euclidean norm of each row of ``vectors`` (n, 3): (n,) float.

    Computed as sqrt((x*x + y*y) + z*z), elementwise, in exactly the order of
    the compiled checker (``csrc/sphere_checker.c``): numpy's ``norm`` and
    ``@`` may hand the sums to BLAS, whose order (and fused multiply-adds)
    differ at the last bit, and near-tangent motions sit exactly there.
    """
    v = np.asarray(vectors, dtype=float).reshape(-1, 3)
    x, y, z = v[:, 0], v[:, 1], v[:, 2]
    return np.sqrt((x * x + y * y) + z * z)


def segment_point_distances(p, q, centers) -> np.ndarray:
    """Exact distance from segment p->q to each of ``centers``.

    p, q : (3,) float; centers : (k, 3) float.  Returns (k,) float.
    A zero-length segment is the point p.  The same operations, in the same
    order, as the compiled checker's segment test.
    """
    p = np.asarray(p, dtype=float).reshape(3)
    q = np.asarray(q, dtype=float).reshape(3)
    centers = np.asarray(centers, dtype=float).reshape(-1, 3)
    d = q - p
    dd = (d[0] * d[0] + d[1] * d[1]) + d[2] * d[2]
    if dd == 0.0:
        return norms(centers - p)
    r = centers - p
    t = np.clip(((r[:, 0] * d[0] + r[:, 1] * d[1]) + r[:, 2] * d[2]) / dd, 0.0, 1.0)
    closest = p + t[:, None] * d
    return norms(centers - closest)


def inside_box(box: Box, rim: float, p) -> bool:
    """min + rim <= p <= max - rim on every axis, exactly (the floats as the rationals they are)."""
    rho = Fraction(rim)
    for v, lo, hi in zip(p, box.min, box.max):
        v = float(v)
        if not math.isfinite(v) or not Fraction(lo) + rho <= Fraction(v) <= Fraction(hi) - rho:
            return False
    return True


def point_valid(world: World, p) -> bool:
    """The contract's point rule, evaluated directly over every obstacle."""
    p = np.asarray(p, dtype=float).reshape(3)
    if isinstance(world.boundary, Box):
        if not inside_box(world.boundary, world.safety_rim, p.tolist()):
            return False
    elif not norms(p - np.asarray(world.boundary.center, dtype=float))[0] <= world.boundary.radius - world.safety_rim:
        return False
    if not world.obstacles:
        return True
    gaps = norms(world.obstacle_centers - p)
    return bool(np.all(gaps > world.obstacle_radii + world.safety_rim))


def motion_valid(world: World, p, q) -> bool:
    """The contract's motion rule: endpoints valid and exact segment distances clear."""
    if not (point_valid(world, p) and point_valid(world, q)):
        return False
    if not world.obstacles:
        return True
    distances = segment_point_distances(p, q, world.obstacle_centers)
    return bool(np.all(distances > world.obstacle_radii + world.safety_rim))


@dataclass(frozen=True)
class PathCheck:
    """Outcome of ``check_path``: ``valid`` and, when not, the first reason."""

    valid: bool
    reason: str = ""


def check_path(world: World, path, *, goal_tolerance: float | None = None) -> PathCheck:
    """Prove or refute a path against the contract's path rule.

    path : (n, 3) float, n >= 1.  ``goal_tolerance`` defaults to the world's.
    """
    tolerance = world.goal_tolerance if goal_tolerance is None else goal_tolerance
    points = np.asarray(path, dtype=float)
    if points.ndim != 2 or points.shape[1] != 3 or len(points) == 0:
        return PathCheck(False, f"path must be an (n, 3) array with n >= 1, got shape {points.shape}")
    if not np.all(np.isfinite(points)):
        return PathCheck(False, "path holds a non-finite coordinate")
    if not np.array_equal(points[0], np.asarray(world.start, dtype=float)):
        return PathCheck(False, f"path starts at {points[0].tolist()}, not exactly at the start {list(world.start)}")
    miss = float(np.linalg.norm(points[-1] - np.asarray(world.goal, dtype=float)))
    if not miss <= tolerance:
        return PathCheck(False, f"path ends {miss:.6g} from the goal, more than the tolerance {tolerance:g}")
    for i, p in enumerate(points):
        if not point_valid(world, p):
            return PathCheck(False, f"waypoint {i} {p.tolist()} is not a valid point")
    for i in range(len(points) - 1):
        if not motion_valid(world, points[i], points[i + 1]):
            return PathCheck(
                False,
                f"segment {i} ({points[i].tolist()} -> {points[i + 1].tolist()}) "
                f"passes through an obstacle grown by the rim",
            )
    return PathCheck(True)
