"""The shared validity checker: a compiled broad phase, closed-form decisions.

This is the only module that imports ``fcl``.  Every planner (the A* and every
OMPL planner) asks one ``ValidityChecker`` per run, so they all answer to the
same rule and their collision checks are counted the same way.

How a query is answered: point and motion questions go to the compiled core
(``spherebench._core``, C sources in ``csrc/``).  Its broad phase is a uniform grid
over the boundary's bounding cube, cells about one obstacle across and at most
~8 per obstacle, listing each obstacle (grown by the safety rim plus a
hair-thin margin) in every cell its box touches; the obstacles listed in the
cells a query touches are then decided in closed form, with the contract's
strict inequalities, in the same order of floating-point operations as
``spherebench.geometry`` (no sampling resolution, no tolerance).  For obstacles
spread through the arena a query looks at O(1) obstacles whatever their
number.  The wall test is |p - C| <= R - rim for a ball; for a box arena it
is min + rim <= p <= max - rim on every axis, exactly: the shrunk faces are
rounded inward once (``shrunk_box``), so comparing a float with them is the
rational rule.  Clearance (a nearest-surface distance, rarely asked) uses FCL's
dynamic AABB tree, built on the first such question.

Fast entry points for per-call callers (OMPL's callbacks): ``point_valid_xyz(x,
y, z)``, ``motion_valid_xyz(ax, ay, az, bx, by, bz)``, ``state_valid(state)`` and
``motion_valid_states(a, b)`` (any object indexable by 0, 1, 2) are C functions:
no numpy, no Python frame per call.  They count exactly like ``point_valid`` and
``motion_valid``.

Without the compiled core (an install without a C compiler, or
``SPHEREBENCH_PURE_PYTHON=1``) the same class answers through FCL's AABB tree
and the numpy closed form of ``spherebench.geometry`` (the same operations in the
same order as the C code, so the same answers), and the entry points are
Python functions: everything works, slower.
"""

from __future__ import annotations

import math
import os
from fractions import Fraction
from typing import Any

import fcl
import numpy as np

from spherebench.world import Box, Sphere, World, arena_radius


def _compiled_core() -> Any:
    """``spherebench._core``, or None without it (or when ``SPHEREBENCH_PURE_PYTHON`` asks for the fallback)."""
    if os.environ.get("SPHEREBENCH_PURE_PYTHON", "") not in ("", "0"):
        return None
    try:
        from spherebench import _core  # type: ignore[attr-defined]  # a C extension: no type information
    except ImportError:  # an install without a C compiler: the pure-Python fallback
        return None
    return _core


CORE: Any = _compiled_core()
"""The compiled core module (``spherebench._core``), or None: the checker and the A* core in C."""
COMPILED = CORE is not None
"""Whether the compiled core is in use."""
CORE_NAME = "compiled core" if COMPILED else "pure-Python core"
"""Which core is in use, in the words of ``bench --version`` and ``bench run``."""
MISSING_CORE_NOTE = (
    "note: the compiled core (spherebench._core) is not installed, so the checker runs on FCL's broad "
    "phase with numpy and the lattice planners in plain Python: the same paths and counts for every "
    "deterministic planner, slower (the A* 35-95x, OMPL's planners 4-13x), so runs stopped by the clock "
    "differ; install with a C compiler to get it"
)

# "grid": the compiled uniform grid (the default, fast); "fcl": FCL's dynamic AABB tree (the reference)
BROAD_PHASES = ("grid", "fcl")


class _Counters:
    """The check counters, where there is no compiled checker to hold them."""

    __slots__ = ("points", "motions", "clearances")

    def __init__(self):
        self.points = self.motions = self.clearances = 0


def _triple(p):
    """``p`` itself when it is a flat sequence of three (read directly by the core), else reshaped."""
    if (type(p) is tuple or type(p) is list or (type(p) is np.ndarray and p.ndim == 1)) and len(p) == 3:
        return p
    return np.asarray(p, dtype=float).reshape(3)


class CheckCounts:
    """How many questions the checker answered (one per point, one per motion).

    A live view of the compiled core's counters, so the A* core, the OMPL
    callbacks and the Python methods all add to the same numbers.
    """

    __slots__ = ("_core",)

    def __init__(self, core):
        self._core = core

    points = property(lambda self: self._core.points, lambda self, value: setattr(self._core, "points", value))
    motions = property(lambda self: self._core.motions, lambda self, value: setattr(self._core, "motions", value))
    clearances = property(
        lambda self: self._core.clearances, lambda self, value: setattr(self._core, "clearances", value)
    )

    @property
    def total(self) -> int:
        """Point plus motion checks: the number reported as ``collision_checks``."""
        return self._core.points + self._core.motions

    def __repr__(self) -> str:
        return f"CheckCounts(points={self.points}, motions={self.motions}, clearances={self.clearances})"

    def __eq__(self, other) -> bool:
        if not isinstance(other, CheckCounts):
            return NotImplemented
        return (self.points, self.motions, self.clearances) == (other.points, other.motions, other.clearances)


def shrunk_box(box: Box, rim: float) -> tuple[np.ndarray, np.ndarray]:
    """The box's faces moved in by ``rim``, rounded inward: (lo, hi), each (3,) float.

    lo is the least float >= min + rim exactly, hi the greatest <= max - rim, so for a float p
    ``lo <= p <= hi`` is the exact rule min + rim <= p <= max - rim.  The compiled core rounds
    the same way (two-sum in ``csrc/sphere_checker.c``); this is written apart from it.
    """
    lo, hi = [], []
    for low, high in zip(box.min, box.max):
        exact = Fraction(low) + Fraction(rim)
        value = low + rim
        lo.append(value if Fraction(value) >= exact else math.nextafter(value, math.inf))
        exact = Fraction(high) - Fraction(rim)
        value = high - rim
        hi.append(value if Fraction(value) <= exact else math.nextafter(value, -math.inf))
    return np.array(lo, dtype=float), np.array(hi, dtype=float)


def _norms(vectors: np.ndarray) -> np.ndarray:
    """Each row's length (n, 3) -> (n,), summed as the compiled checker sums: sqrt((x*x + y*y) + z*z).

    Written here, not taken from ``spherebench.geometry``: the closed form there is the independent
    reference these answers are tested against.  numpy's ``norm`` may hand the sums to BLAS, whose
    order (and fused multiply-adds) differ at the last bit, where near-tangent motions sit.
    """
    v = vectors.reshape(-1, 3)
    return np.sqrt((v[:, 0] * v[:, 0] + v[:, 1] * v[:, 1]) + v[:, 2] * v[:, 2])


class ValidityChecker:
    """Point, motion and clearance queries for one world.

    >>> from spherebench.world import world_from_dict
    >>> w = world_from_dict({"boundary": {"center": [0, 0, 0], "radius": 10},
    ...     "obstacles": [{"center": [0, 0, 0], "radius": 1}], "safety_rim": 0.5,
    ...     "start": [-5, 0, 0], "goal": [5, 0, 0]})
    >>> c = ValidityChecker(w)
    >>> c.point_valid([1.5, 0, 0]), c.point_valid([1.5001, 0, 0])
    (False, True)
    >>> c.motion_valid([-5, 0, 0], [5, 0, 0])
    False
    >>> c.point_valid_xyz(1.5001, 0.0, 0.0), c.counts.total
    (True, 4)
    """

    def __init__(self, world: World, *, broad_phase: str | None = None):
        # No numpy here: the core reads the Sphere objects itself.  A run in a freshly forked
        # process pays for every first touch of numpy's machinery, and set-up is on the clock.
        if broad_phase is None:
            broad_phase = "grid" if COMPILED else "fcl"
        if broad_phase not in BROAD_PHASES:
            raise ValueError(f"broad_phase must be one of {', '.join(BROAD_PHASES)}, got {broad_phase!r}")
        if broad_phase == "grid" and not COMPILED:
            raise ValueError("broad_phase 'grid' needs the compiled core (spherebench._core), which is not installed")
        self.world = world
        self.broad_phase = broad_phase
        self.box = isinstance(world.boundary, Box)
        self._margin = 1e-6 * max(1.0, arena_radius(world.boundary))
        if isinstance(world.boundary, Box):
            self._lo, self._hi = shrunk_box(world.boundary, world.safety_rim)
        else:
            self._wall = world.boundary.radius - world.safety_rim
        if COMPILED and isinstance(world.boundary, Box):
            low, high = world.boundary.min, world.boundary.max
            self._core: Any = CORE.Checker(
                world.obstacles,
                float(world.safety_rim),
                margin=self._margin,
                box=(tuple(float(v) for v in low), tuple(float(v) for v in high)),
            )
        elif COMPILED and isinstance(world.boundary, Sphere):
            centre = world.boundary.center
            self._core = CORE.Checker(
                world.obstacles,
                float(world.safety_rim),
                (float(centre[0]), float(centre[1]), float(centre[2])),
                float(world.boundary.radius),
                float(self._wall),
                self._margin,
            )
        else:
            self._core = _Counters()
        self.counts = CheckCounts(self._core)
        self._manager: Any = None  # FCL's tree: built at once for broad_phase="fcl", else on first clearance
        if broad_phase == "fcl":
            self._use_fcl_broad_phase()
        else:
            # the per-call entry points: bound C methods (see the module docstring)
            self.point_valid_xyz = self._core.point_valid_xyz
            self.motion_valid_xyz = self._core.motion_valid_xyz
            self.state_valid = self._core.state_valid
            self.motion_valid_states = self._core.motion_valid_states

    @property
    def core(self):
        """The compiled checker (``spherebench._core.Checker``) the A* core searches with; None without it."""
        return self._core if COMPILED else None

    def _build_tree(self) -> None:
        grown = self.world.obstacle_radii + self.world.safety_rim
        geometries = [fcl.Sphere(float(r) + self._margin) for r in grown]
        objects = [fcl.CollisionObject(g, fcl.Transform(c)) for g, c in zip(geometries, self.world.obstacle_centers)]
        self._manager = fcl.DynamicAABBTreeCollisionManager()
        self._manager.registerObjects(objects)
        self._manager.setup()
        # keep the Python geometry objects alive while the tree refers to them; contacts name
        # geometries, so box queries map them back to obstacle indices
        self._geometries, self._objects = geometries, objects
        self._index_of_geometry = {id(g): i for i, g in enumerate(geometries)}
        self._probe_request = fcl.CollisionRequest(num_max_contacts=len(geometries) + 1, enable_contact=True)

    # ------------------------------------------------------------------ FCL as the broad phase
    def _use_fcl_broad_phase(self) -> None:
        """Answer points and motions through FCL's AABB tree (numpy closed form on its candidates).

        The reference broad phase: slower than the compiled grid, same answers (tested).
        The per-call entry points become Python functions that count the same way.
        """
        if self.world.obstacles:
            self._build_tree()
        self._centers = self.world.obstacle_centers
        self._grown = self.world.obstacle_radii + self.world.safety_rim
        self._centre = np.asarray(self.world.boundary.center, dtype=float)
        self.point_valid_xyz = lambda x, y, z: self.point_valid((x, y, z))
        self.motion_valid_xyz = lambda ax, ay, az, bx, by, bz: self.motion_valid((ax, ay, az), (bx, by, bz))
        self.state_valid = lambda s: self.point_valid((s[0], s[1], s[2]))
        self.motion_valid_states = lambda a, b, *last: self.motion_valid((a[0], a[1], a[2]), (b[0], b[1], b[2]))

    def fcl_candidates(self, lo, hi) -> np.ndarray:
        """Indices of obstacles whose grown sphere meets the box [lo, hi], by FCL's exact box-sphere test."""
        if not self.world.obstacles:
            return np.empty(0, dtype=np.intp)
        if self._manager is None:
            self._build_tree()
        lo = np.asarray(lo, dtype=float).reshape(3)
        hi = np.asarray(hi, dtype=float).reshape(3)
        size = np.maximum(hi - lo, 0.0) + 2 * self._margin
        probe = fcl.CollisionObject(fcl.Box(*size), fcl.Transform((lo + hi) / 2))
        data = fcl.CollisionData(request=self._probe_request)
        self._manager.collide(probe, data, fcl.defaultCollisionCallback)
        found = {
            self._index_of_geometry.get(id(c.o1), self._index_of_geometry.get(id(c.o2))) for c in data.result.contacts
        }
        return np.array(sorted(k for k in found if k is not None), dtype=np.intp)

    def _inside_wall(self, points: np.ndarray) -> np.ndarray:
        """The wall half of the point rule for each row of ``points`` (n, 3), as the compiled checker decides it."""
        if self.box:
            return np.all((points >= self._lo) & (points <= self._hi), axis=1)
        return _norms(points - self._centre) <= self._wall

    def _fcl_motions_valid_from(self, p: np.ndarray, targets: np.ndarray) -> np.ndarray:
        # The compiled checker's tests, term for term (``_norms``: its order of sums): both
        # endpoints inside the wall and clear of every candidate, and the exact segment clear.
        ok = self._inside_wall(targets)
        ok &= bool(self._inside_wall(p.reshape(1, 3))[0])
        if not len(targets) or not self.world.obstacles:
            return ok
        near = self.fcl_candidates(np.minimum(targets.min(axis=0), p), np.maximum(targets.max(axis=0), p))
        if not near.size:
            return ok
        centers, grown = self._centers[near], self._grown[near]  # (m, 3), (m,)
        ok &= bool(np.all(_norms(centers - p) > grown))
        d = targets - p  # (n, 3)
        dd = (d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]) + d[:, 2] * d[:, 2]  # (n,)
        r = centers - p  # (m, 3)
        dot = (d[:, None, 0] * r[None, :, 0] + d[:, None, 1] * r[None, :, 1]) + d[:, None, 2] * r[None, :, 2]  # (n, m)
        with np.errstate(invalid="ignore", divide="ignore"):
            t = np.clip(np.where(dd[:, None] != 0.0, dot / dd[:, None], 0.0), 0.0, 1.0)
        closest = p + t[:, :, None] * d[:, None, :]  # (n, m, 3)
        shape = (len(targets), len(near))
        ok &= np.all(_norms(centers[None, :, :] - targets[:, None, :]).reshape(shape) > grown, axis=1)
        ok &= np.all(_norms(centers[None, :, :] - closest).reshape(shape) > grown, axis=1)
        return ok

    def _fcl_points_valid(self, points: np.ndarray) -> np.ndarray:
        inside = self._inside_wall(points)
        if not len(points) or not self.world.obstacles:
            return inside
        near = self.fcl_candidates(points.min(axis=0), points.max(axis=0))
        for k in near:
            inside &= _norms(self._centers[k] - points) > self._grown[k]
        return inside

    # ------------------------------------------------------------------ candidates
    def candidates(self, lo, hi) -> np.ndarray:
        """Indices of obstacles whose rim-grown sphere may meet the box [lo, hi].

        A superset of the obstacles that matter for any point or segment inside
        the box and inside the boundary; (m,) int array, sorted.
        """
        lo = np.asarray(lo, dtype=float).reshape(3)
        hi = np.asarray(hi, dtype=float).reshape(3)
        if not COMPILED:
            return self.fcl_candidates(lo, hi)
        found = self._core.candidates(*lo.tolist(), *hi.tolist())
        return np.array(sorted(found), dtype=np.intp)

    # ------------------------------------------------------------------ points
    def point_valid(self, p) -> bool:
        """Is ``p`` (3,) a valid point?  Counts one point check."""
        if self.broad_phase == "fcl":
            return bool(self.points_valid(np.asarray(p, dtype=float).reshape(1, 3))[0])
        return self._core.state_valid(_triple(p))

    def points_valid(self, points) -> np.ndarray:
        """Validity of each row of ``points`` (n, 3): (n,) bool.  Counts n checks."""
        points = np.ascontiguousarray(points, dtype=float).reshape(-1, 3)
        if self.broad_phase == "fcl":
            self._core.points += len(points)
            return self._fcl_points_valid(points)
        out = np.empty(len(points), dtype=bool)
        self._core.points_valid(points, out)
        return out

    # ------------------------------------------------------------------ motions
    def motion_valid(self, p, q) -> bool:
        """Is the straight motion p -> q valid (both endpoints and the exact segment)?

        Counts one motion check (its endpoint tests are part of it).
        """
        if self.broad_phase == "fcl":
            self._core.motions += 1
            p = np.asarray(p, dtype=float).reshape(3)
            return bool(self._fcl_motions_valid_from(p, np.asarray(q, dtype=float).reshape(1, 3))[0])
        return self._core.motion_valid_states(_triple(p), _triple(q))

    def motions_valid_from(self, p, targets, *, count_points: bool = True) -> np.ndarray:
        """For one origin ``p`` (3,), which motions p -> targets[i] are valid?

        targets : (n, 3) float.  Returns (n,) bool: p and target i are valid
        points and the segment between them clears every grown obstacle.  One
        broad-phase query covers all n segments; this is the batch form the
        Python reference A* uses for its 26 successors.  Counts n motion checks
        (and n point checks when ``count_points``).
        """
        p = np.ascontiguousarray(p, dtype=float).reshape(3)
        targets = np.ascontiguousarray(targets, dtype=float).reshape(-1, 3)
        if self.broad_phase == "fcl":
            self._core.motions += len(targets)
            self._core.points += len(targets) if count_points else 0
            return self._fcl_motions_valid_from(p, targets)
        out = np.empty(len(targets), dtype=bool)
        self._core.motions_valid_from(p, targets, out, count_points)
        return out

    # ------------------------------------------------------------------ clearance
    def wall_clearance(self, p) -> float:
        """How far ``p`` lies inside the wall shrunk by the rim (negative outside); counts nothing.

        R - rim - |p - C| for a ball; for a box, the least of p - (min + rim) and
        (max - rim) - p over the axes (the core's ``sc_wall_clearance``).
        """
        p = np.asarray(p, dtype=float).reshape(3)
        if COMPILED:
            return float(self._core.wall_clearance(_triple(p)))
        if self.box:
            return float(min((p - self._lo).min(), (self._hi - p).min()))
        return float(self._wall - _norms(p - np.asarray(self.world.boundary.center, dtype=float))[0])

    def clearance(self, p) -> float:
        """Distance from ``p`` to the nearest obstacle surface or the wall (rim not subtracted).

        The wall is R - |p - C| for a ball, the nearest face for a box.  Negative inside an
        obstacle or outside the boundary.
        """
        p = np.asarray(p, dtype=float).reshape(3)
        self._core.clearances += 1
        boundary = self.world.boundary
        if isinstance(boundary, Box):
            low, high = np.asarray(boundary.min, dtype=float), np.asarray(boundary.max, dtype=float)
            best = float(min((p - low).min(), (high - p).min()))
        else:
            best = float(boundary.radius - np.linalg.norm(p - np.asarray(boundary.center)))
        if not self.world.obstacles:
            return best
        if self._manager is None:
            self._build_tree()
        # FCL finds the nearest grown sphere (sphere-sphere distance is exact in FCL);
        # every sphere is grown by the same rim + margin, so the nearest grown sphere
        # is also the nearest surface.
        point = fcl.CollisionObject(fcl.Sphere(1e-12), fcl.Transform(p))
        data = fcl.DistanceData(request=fcl.DistanceRequest())
        self._manager.distance(point, data, fcl.defaultDistanceCallback)
        if data.result.min_distance > 0:
            surface = data.result.min_distance + 1e-12 + self._margin + self.world.safety_rim
        else:
            # inside a grown sphere (rare): the nearest surface in closed form, over all obstacles
            gaps = np.linalg.norm(self.world.obstacle_centers - p, axis=1) - self.world.obstacle_radii
            surface = float(gaps.min())
        return min(best, float(surface))
