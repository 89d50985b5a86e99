"""Path metrics exactly as the contract defines them (section 3).

* length: the sum of segment lengths;
* clearance: the exact minimum, over every point of the polyline, of the
  distance to the nearest obstacle surface (|x - c_k| - r_k) or to the
  boundary wall (R - |x - C| for a ball; for a box the nearest face,
  min over the axes of x - min and max - x).  The rim is not subtracted, so a valid path has
  clearance >= rim.
"""

from __future__ import annotations

import numpy as np

from spherebench.geometry import segment_point_distances
from spherebench.world import Box, World


def wall_distances(world: World, points: np.ndarray) -> np.ndarray:
    """Each point's distance to the boundary wall (n,): R - |x - C|, or the nearest face of a box.

    Negative outside the arena; the rim is not subtracted.
    """
    if isinstance(world.boundary, Box):
        low = points - np.asarray(world.boundary.min, dtype=float)
        high = np.asarray(world.boundary.max, dtype=float) - points
        return np.minimum(low, high).min(axis=1)
    centre = np.asarray(world.boundary.center, dtype=float)
    return world.boundary.radius - np.linalg.norm(points - centre, axis=1)


def path_length(path) -> float:
    """Sum of segment lengths of ``path`` (n, 3); 0 for a single point."""
    points = np.asarray(path, dtype=float).reshape(-1, 3)
    if len(points) < 2:
        return 0.0
    return float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())


def path_clearance(world: World, path) -> float:
    """Exact minimum clearance of the polyline ``path`` (n, 3) in ``world``.

    The wall term is smallest at a segment's endpoint (|x - C| is convex along
    a segment; a box's face distance is a minimum of linear functions, so
    concave), the obstacle term at the segment's closest point to each centre.
    """
    points = np.asarray(path, dtype=float).reshape(-1, 3)
    best = float(wall_distances(world, points).min())
    if world.obstacles:
        centers, radii = world.obstacle_centers, world.obstacle_radii
        if len(points) == 1:
            best = min(best, float((np.linalg.norm(centers - points[0], axis=1) - radii).min()))
        for p, q in zip(points[:-1], points[1:]):
            best = min(best, float((segment_point_distances(p, q, centers) - radii).min()))
    return best


def mean_state_clearance(world: World, path) -> float:
    """The mean, over the waypoints of ``path`` (n, 3), of each one's clearance.

    What OMPL's ``PathGeometric::clearance`` reports (and its benchmark logs
    call "solution clearance"): the average of the state validity checker's
    clearance over the path's states, here the distance of each waypoint to
    the nearest obstacle surface or the wall, as the shared checker answers
    OMPL.  Not a bound on the path: ``path_clearance`` is the exact minimum.
    """
    points = np.asarray(path, dtype=float).reshape(-1, 3)
    each = wall_distances(world, points)
    if world.obstacles:
        gaps = np.linalg.norm(points[:, None, :] - world.obstacle_centers[None, :, :], axis=2) - world.obstacle_radii
        each = np.minimum(each, gaps.min(axis=1))
    return float(each.mean())


def goal_distance(world: World, path) -> float:
    """Distance from the last point of ``path`` to the world's goal."""
    points = np.asarray(path, dtype=float).reshape(-1, 3)
    return float(np.linalg.norm(points[-1] - np.asarray(world.goal, dtype=float)))
