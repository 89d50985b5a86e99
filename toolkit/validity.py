"""The shared validity checker: FCL broad phase, closed-form decisions.

This is the only module that imports ``fcl``.  Every planner (the A* and every
OMPL planner) asks one ``ValidityChecker`` per run, so they all answer to the
same rule and their collision checks are counted the same way.

How a query is answered: the obstacles, grown by the safety rim (plus a
hair-thin margin so that a touching sphere is never missed), sit in an FCL
dynamic AABB tree.  A query asks the tree which grown spheres meet the query's
axis-aligned box (FCL's exact box-sphere test), and only those candidates are
decided, in closed form, with the contract's strict inequalities.  FCL keeps
the work near-logarithmic in the obstacle count; the closed form keeps the
answer exact (no sampling resolution, no tolerance).
"""

from __future__ import annotations

from dataclasses import dataclass

import fcl
import numpy as np

from toolkit.world import World


@dataclass
class CheckCounts:
    """How many questions the checker answered (one per point, one per motion)."""

    points: int = 0
    motions: int = 0
    clearances: int = 0

    @property
    def total(self) -> int:
        """Point plus motion checks: the number reported as ``collision_checks``."""
        return self.points + self.motions


class ValidityChecker:
    """Point, motion and clearance queries for one world.

    >>> from toolkit.world import world_from_dict
    >>> w = world_from_dict({"boundary": {"center": [0, 0, 0], "radius": 10},
    ...     "obstacles": [{"center": [0, 0, 0], "radius": 1}], "safety_rim": 0.5,
    ...     "start": [-5, 0, 0], "goal": [5, 0, 0]})
    >>> c = ValidityChecker(w)
    >>> c.point_valid([1.5, 0, 0]), c.point_valid([1.5001, 0, 0])
    (False, True)
    >>> c.motion_valid([-5, 0, 0], [5, 0, 0])
    False
    """

    def __init__(self, world: World):
        self.world = world
        self.counts = CheckCounts()
        self._centre = np.asarray(world.boundary.center, dtype=float)
        self._wall = world.boundary.radius - world.safety_rim
        self._centers = world.obstacle_centers
        self._grown = world.obstacle_radii + world.safety_rim
        self._radii = world.obstacle_radii
        self._margin = 1e-6 * max(1.0, world.boundary.radius)
        self._manager = None
        self._index_of_geometry: dict[int, int] = {}
        if len(self._centers):
            self._build_tree()

    def _build_tree(self) -> None:
        geometries = [fcl.Sphere(float(r) + self._margin) for r in self._grown]
        objects = [fcl.CollisionObject(g, fcl.Transform(c)) for g, c in zip(geometries, self._centers)]
        self._manager = fcl.DynamicAABBTreeCollisionManager()
        self._manager.registerObjects(objects)
        self._manager.setup()
        # keep the Python geometry objects alive: contacts are mapped back through them
        self._geometries, self._objects = geometries, objects
        self._index_of_geometry = {id(g): i for i, g in enumerate(geometries)}
        self._probe = fcl.CollisionObject(fcl.Box(1.0, 1.0, 1.0), fcl.Transform())
        self._request = fcl.CollisionRequest(num_max_contacts=len(geometries) + 1, enable_contact=True)

    # ------------------------------------------------------------------ candidates
    def candidates(self, lo, hi) -> np.ndarray:
        """Indices of obstacles whose rim-grown sphere may meet the box [lo, hi].

        A superset of the obstacles that matter for any point or segment inside
        the box; (m,) int array, sorted.
        """
        if self._manager is None:
            return np.empty(0, dtype=np.intp)
        lo = np.asarray(lo, dtype=float)
        hi = np.asarray(hi, dtype=float)
        size = np.maximum(hi - lo, 0.0) + 2 * self._margin
        self._probe = fcl.CollisionObject(fcl.Box(*size), fcl.Transform((lo + hi) / 2))
        data = fcl.CollisionData(request=self._request)
        self._manager.collide(self._probe, data, fcl.defaultCollisionCallback)
        found = {self._index_of_geometry.get(id(c.o1), self._index_of_geometry.get(id(c.o2)))
                 for c in data.result.contacts}
        found.discard(None)
        return np.array(sorted(found), dtype=np.intp)

    # ------------------------------------------------------------------ points
    def point_valid(self, p) -> bool:
        """Is ``p`` (3,) a valid point?  Counts one point check."""
        return bool(self.points_valid(np.asarray(p, dtype=float).reshape(1, 3))[0])

    def points_valid(self, points) -> np.ndarray:
        """Validity of each row of ``points`` (n, 3): (n,) bool.  Counts n checks."""
        points = np.asarray(points, dtype=float).reshape(-1, 3)
        self.counts.points += len(points)
        inside = np.linalg.norm(points - self._centre, axis=1) <= self._wall
        if not len(points) or self._manager is None:
            return inside
        near = self.candidates(points.min(axis=0), points.max(axis=0))
        if near.size:
            gaps = np.linalg.norm(points[:, None, :] - self._centers[near][None, :, :], axis=2)
            inside &= np.all(gaps > self._grown[near][None, :], axis=1)
        return inside

    # ------------------------------------------------------------------ motions
    def motion_valid(self, p, q) -> bool:
        """Is the straight motion p -> q valid (both endpoints and the exact segment)?

        Counts one motion check (its endpoint tests are part of it).
        """
        p = np.asarray(p, dtype=float).reshape(3)
        return bool(self.motions_valid_from(p, np.asarray(q, dtype=float).reshape(1, 3), count_points=False)[0])

    def motions_valid_from(self, p, targets, *, count_points: bool = True) -> np.ndarray:
        """For one valid origin ``p`` (3,), which motions p -> targets[i] are valid?

        targets : (n, 3) float.  Returns (n,) bool: target i is a valid point and
        the segment to it clears every grown obstacle.  One FCL query covers all
        n segments; this is the batch form the A* uses for its 26 successors.
        Counts n motion checks (and n point checks when ``count_points``).
        """
        p = np.asarray(p, dtype=float).reshape(3)
        targets = np.asarray(targets, dtype=float).reshape(-1, 3)
        n = len(targets)
        self.counts.motions += n
        if count_points:
            self.counts.points += n
        ok = np.linalg.norm(targets - self._centre, axis=1) <= self._wall
        ok &= np.linalg.norm(p - self._centre) <= self._wall
        if not n or self._manager is None:
            return ok
        near = self.candidates(np.minimum(targets.min(axis=0), p), np.maximum(targets.max(axis=0), p))
        if not near.size:
            return ok
        centers = self._centers[near]                     # (m, 3)
        grown = self._grown[near]                         # (m,)
        d = targets - p                                   # (n, 3)
        dd = np.einsum("ij,ij->i", d, d)                  # (n,)
        rel = centers - p                                 # (m, 3)
        with np.errstate(invalid="ignore", divide="ignore"):
            t = np.where(dd[:, None] > 0, (d @ rel.T) / dd[:, None], 0.0)   # (n, m)
        t = np.clip(t, 0.0, 1.0)
        closest = p + t[:, :, None] * d[:, None, :]       # (n, m, 3)
        distances = np.linalg.norm(closest - centers[None, :, :], axis=2)
        ok &= np.all(distances > grown[None, :], axis=1)
        return ok

    # ------------------------------------------------------------------ clearance
    def clearance(self, p) -> float:
        """Distance from ``p`` to the nearest obstacle surface or the wall (rim not subtracted).

        Negative inside an obstacle or outside the boundary.
        """
        p = np.asarray(p, dtype=float).reshape(3)
        self.counts.clearances += 1
        best = float(self.world.boundary.radius - np.linalg.norm(p - self._centre))
        if self._manager is None:
            return best
        # FCL finds the nearest grown sphere (sphere-sphere distance is exact in FCL);
        # every sphere is grown by the same rim + margin, so the nearest grown sphere
        # is also the nearest surface.
        point = fcl.CollisionObject(fcl.Sphere(1e-12), fcl.Transform(p))
        data = fcl.DistanceData(request=fcl.DistanceRequest())
        self._manager.distance(point, data, fcl.defaultDistanceCallback)
        if data.result.min_distance > 0:
            surface = data.result.min_distance + 1e-12 + self._margin + self.world.safety_rim
        else:
            # inside a grown sphere: decide among the spheres that contain p, in closed form
            near = self.candidates(p, p)
            surface = float((np.linalg.norm(self._centers[near] - p, axis=1) - self._radii[near]).min())
        return min(best, float(surface))
