"""Exact shortcutting in plain Python: the specification the compiled core must match.

``planners/lattice/shortcut.py`` runs the same steps in C (``csrc/shortcut.c``); this
module is what that port follows, operation for operation (every distance is
sqrt((x*x + y*y) + z*z), every sum runs left to right), so that
``tests/test_shortcut.py`` can demand the same path bit for bit and the same
check counts from both.  Without the compiled core the planners run it.  The
run's checker is passed in (``spherebench.planners.spec.queries.Checker``), so
its queries are counted with the planner's; of the package this module uses
only the world and the geometry.

What it does to a valid path (the points as tuples of floats), asking the
run's checker about every new segment:

1. ``pull``: from the start, jump to the farthest later vertex the straight
   segment reaches validly (one batched motion query per kept vertex).
2. ``relax``: sweeps over the interior vertices, first to last.  Each vertex x,
   between neighbours a and b, moves toward the point that makes
   |a - x| + |x - b| least (``moves``): the nearest point of segment ab when
   that segment is clear of every grown ball; else the apex over the ball that
   segment ab goes deepest into (where the tangents from a and b meet, in the
   plane through a, b and the ball's centre), on x's side, after a jump to the
   apex on the other side when that one is shorter.  A move goes as far as the
   exact motion check allows (``furthest_move``: the whole way, or bisection),
   and is kept only if both new segments pass and the two get shorter.  After
   each vertex, it and the next one are replaced by one apex when that is valid
   and shorter (``merge``).  Sweeps stop when no vertex moves by more than the
   tolerance (``MOVE_TOLERANCE`` times the arena radius, ``arena_radius``), when a sweep
   shortens the path by less than ``MIN_SWEEP_GAIN`` of its length, or after
   ``MAX_SWEEPS``.  Then ``pull`` again.
3. Refinement passes, at most ``MAX_PASSES``: ``cut_corners`` replaces each
   corner v (neighbours a, b) by v + s (a - v) and v + s (b - v), the largest
   s <= 1/2 for which the segment between them passes (``CUT_HALVINGS``
   bisection steps; corners straight to within ``CORNER_EXCESS`` of the path's
   length are kept), then ``relax`` for at most ``PASS_SWEEPS`` sweeps and
   ``pull`` over the next ``PULL_WINDOW`` vertices.  A pass that shortens the
   path by less than ``MIN_PASS_GAIN`` of its length is the last.

>>> from spherebench.world import world_from_dict
>>> from spherebench.validity import ValidityChecker
>>> w = world_from_dict({"boundary": {"center": [0, 0, 0], "radius": 10},
...     "obstacles": [{"center": [0, 0, 0], "radius": 1}], "start": [-5, 0, 0], "goal": [5, 0, 0]})
>>> path = reference_shortcut(w, ValidityChecker(w), [(-5, 0, 0), (-1, 2, 0), (1, 2, 0), (5, 0, 0)])
>>> len(path) > 4, path[0], path[-1]
(True, (-5.0, 0.0, 0.0), (5.0, 0.0, 0.0))
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import numpy as np

from spherebench.geometry import segment_point_distances
from spherebench.planners.spec.queries import Checker
from spherebench.world import World, arena_radius

MOVE_TOLERANCE = 1e-9
"""Relaxation moves are resolved to this times the arena radius (a box: half its diagonal); shorter ones are none."""
RELAX_RESOLUTION = 2.0**-12
"""A relaxation move's bisection also stops at this fraction of the move."""
MAX_SWEEPS = 20
"""Sweeps of the first relaxation at most."""
PASS_SWEEPS = 3
"""Sweeps of the relaxation in each refinement pass at most."""
MIN_SWEEP_GAIN = 1e-7
"""A sweep that shortens the path by less than this fraction of its length is the last of its relaxation."""
CUT_HALVINGS = 8
"""Bisection steps of a corner cut: s is found to 1/512 of its range."""
CORNER_EXCESS = 1e-6
"""A corner v with |a - v| + |v - b| - |a - b| below this fraction of the path's length is not cut."""
PULL_WINDOW = 8
"""String pulling in a refinement pass looks this many vertices ahead."""
MAX_PASSES = 6
"""Refinement passes at most."""
MIN_PASS_GAIN = 1e-4
"""A refinement pass that shortens the path by less than this fraction of its length is the last."""

Point = tuple[float, float, float]


def reference_shortcut(world: World, checker: Checker, path: Iterable[Sequence[float]]) -> list[Point]:
    """The shortcut of ``path`` (a valid path: points of three numbers) as a list of points."""
    points: list[Point] = [(float(p[0]), float(p[1]), float(p[2])) for p in path]
    if len(points) < 3:
        return points
    return Shortcut(world, checker).run(points)


def norm(x: float, y: float, z: float) -> float:
    return math.sqrt((x * x + y * y) + z * z)


def dist(p: Point, q: Point) -> float:
    return norm(p[0] - q[0], p[1] - q[1], p[2] - q[2])


def dot(u: Point, v: Point) -> float:
    return (u[0] * v[0] + u[1] * v[1]) + u[2] * v[2]


def length_of(points: list[Point]) -> float:
    """The sum of the segment lengths, first to last."""
    total = 0.0
    for i in range(len(points) - 1):
        total += dist(points[i], points[i + 1])
    return total


def two_segments(a: Point, x: Point, b: Point) -> float:
    return dist(a, x) + dist(x, b)


class Shortcut:
    """The shortcutting of paths in one world, asking one checker."""

    def __init__(self, world: World, checker: Checker):
        self.checker = checker
        self.motion = checker.motion_valid_xyz
        self.tolerance = MOVE_TOLERANCE * arena_radius(world.boundary)
        self.centres = world.obstacle_centers
        self.grown = world.obstacle_radii + world.safety_rim

    def run(self, points: list[Point]) -> list[Point]:
        points = self.pull(points, None)
        self.relax(points, MAX_SWEEPS)
        points = self.pull(points, None)
        length = length_of(points)
        for _ in range(MAX_PASSES):
            if len(points) < 3:
                break
            refined = self.cut_corners(points, CORNER_EXCESS * length)
            self.relax(refined, PASS_SWEEPS)
            refined = self.pull(refined, PULL_WINDOW)
            shorter = length_of(refined)
            if not shorter < length:
                break
            gain = length - shorter
            points, length = refined, shorter
            if gain < MIN_PASS_GAIN * length:
                break
        return points

    def clear(self, p: Point, q: Point) -> bool:
        return self.motion(p[0], p[1], p[2], q[0], q[1], q[2])

    # ------------------------------------------------------------------ string pulling
    def pull(self, points: list[Point], window: int | None) -> list[Point]:
        """From each kept vertex, the farthest later vertex (within ``window``) in exact line of sight."""
        kept = [points[0]]
        here, last = 0, len(points) - 1
        while here < last:
            end = last if window is None else min(last, here + window)
            visible = self.checker.motions_valid_from(points[here], points[here + 1 : end + 1], count_points=False)
            reached = np.flatnonzero(visible)
            # the next vertex is always in sight: every segment of the path passed this check
            here += 1 + (int(reached[-1]) if len(reached) else 0)
            kept.append(points[here])
        return kept

    # ------------------------------------------------------------------ relaxation
    def relax(self, points: list[Point], sweeps: int) -> None:
        """Move the interior vertices (in place) toward the locally shortest path, at most ``sweeps`` sweeps."""
        length = length_of(points)
        for _ in range(sweeps):
            moved = 0.0
            i = 1
            while i < len(points) - 1:
                moved = max(moved, self.relax_vertex(points, i))
                if i + 2 < len(points) and self.merge(points, i):
                    moved = math.inf
                i += 1
            shorter = length_of(points)
            if moved <= self.tolerance or length - shorter < MIN_SWEEP_GAIN * shorter:
                return
            length = shorter

    def relax_vertex(self, points: list[Point], i: int) -> float:
        """Vertex ``i``'s moves (``moves``), each kept if valid and shorter; how far it went."""
        a, b = points[i - 1], points[i + 1]
        moved = 0.0
        for target, bisect in self.moves(a, points[i], b):
            step = self.furthest_move(a, points[i], target, b, bisect)
            if step is None:
                continue
            there, distance = step
            if two_segments(a, there, b) < two_segments(a, points[i], b):
                points[i] = there
                moved += distance
        return moved

    def moves(self, a: Point, x: Point, b: Point) -> list[tuple[Point, bool]]:
        """Where vertex x (between a and b) tries to go, in order: (target, bisect)."""
        ex, ey, ez = b[0] - a[0], b[1] - a[1], b[2] - a[2]
        ee = (ex * ex + ey * ey) + ez * ez
        if ee == 0.0:
            return []
        ball = self.most_blocking(a, b)
        if ball is None:  # the nearest point of segment ab
            t = min(1.0, max(0.0, (((x[0] - a[0]) * ex + (x[1] - a[1]) * ey) + (x[2] - a[2]) * ez) / ee))
            return [((a[0] + t * ex, a[1] + t * ey, a[2] + t * ez), True)]
        tops = self.apexes(a, x, b, ball)
        ahead = [(tops[0], True)] if tops else []
        if len(tops) == 2 and two_segments(a, tops[1], b) < two_segments(a, tops[0], b):
            ahead.insert(0, (tops[1], False))  # the other way round is shorter: a jump, no bisection
        return ahead

    def most_blocking(self, a: Point, b: Point) -> int | None:
        """The obstacle whose grown ball segment ab goes deepest into (the first of equals), or None."""
        if not len(self.grown):
            return None
        gaps = segment_point_distances(a, b, self.centres) - self.grown
        k = int(np.argmin(gaps))
        return None if gaps[k] > 0.0 else k

    def apexes(self, a: Point, x: Point, b: Point, ball: int) -> list[Point]:
        """Where the tangents from a and b to grown ball ``ball`` meet, in the plane through a, b and its
        centre, on either side: the best single vertex between a and b round that ball.

        Each is moved out from the centre by the tolerance, so that its segments clear the ball instead
        of touching it; the one nearer to x first.  A side whose tangents do not meet ahead of a and b
        (half a turn round or more) has none, and neither has a or b inside the ball.
        """
        centre = (float(self.centres[ball][0]), float(self.centres[ball][1]), float(self.centres[ball][2]))
        radius = float(self.grown[ball])
        span = dist(b, a)
        e1 = ((b[0] - a[0]) / span, (b[1] - a[1]) / span, (b[2] - a[2]) / span)
        w = (centre[0] - a[0], centre[1] - a[1], centre[2] - a[2])
        e2 = across(w, e1)
        if e2 is None:  # the centre is on the line ab: every plane through it will do, so take x's
            e2 = across((x[0] - a[0], x[1] - a[1], x[2] - a[2]), e1)
            if e2 is None:
                return []
        cx, cy = dot(w, e1), dot(w, e2)  # the centre, with a = (0, 0) and b = (span, 0)
        da = math.sqrt(cx * cx + cy * cy)
        db = math.sqrt((cx - span) * (cx - span) + cy * cy)
        if not (da > radius and db > radius):
            return []
        turn_a, turn_b = math.asin(radius / da), math.asin(radius / db)
        found: list[tuple[float, Point]] = []
        for side in (1.0, -1.0):
            ua = turn(cx / da, cy / da, side * turn_a)  # the tangent from a, and the one from b
            ub = turn((cx - span) / db, cy / db, -side * turn_b)
            cross = ua[0] * ub[1] - ua[1] * ub[0]
            if abs(cross) < 1e-12:
                continue  # parallel tangents
            s, t = span * ub[1] / cross, span * ua[1] / cross  # a + s ua = b + t ub
            if not (s > 0.0 and t > 0.0):
                continue
            p = (
                a[0] + s * ua[0] * e1[0] + s * ua[1] * e2[0],
                a[1] + s * ua[0] * e1[1] + s * ua[1] * e2[1],
                a[2] + s * ua[0] * e1[2] + s * ua[1] * e2[2],
            )
            stretch = 1.0 + self.tolerance / dist(p, centre)
            top = (
                centre[0] + (p[0] - centre[0]) * stretch,
                centre[1] + (p[1] - centre[1]) * stretch,
                centre[2] + (p[2] - centre[2]) * stretch,
            )
            found.append((dist(top, x), top))
        if len(found) == 2 and found[1] < found[0]:
            found.reverse()
        return [top for _, top in found]

    def furthest_move(self, a: Point, x: Point, target: Point, b: Point, bisect: bool) -> tuple[Point, float] | None:
        """The furthest point x + f (target - x), f in (0, 1], with a -> it -> b valid, and how far it is.

        f = 1 if that is valid, else (with ``bisect``) found by bisection from the tolerance up; None when
        even a move of the tolerance is blocked, or the target is no farther than that.
        """
        dx, dy, dz = target[0] - x[0], target[1] - x[1], target[2] - x[2]
        span = norm(dx, dy, dz)
        if span <= self.tolerance:
            return None
        whole = (x[0] + 1.0 * dx, x[1] + 1.0 * dy, x[2] + 1.0 * dz)
        if self.clear(a, whole) and self.clear(whole, b):
            return whole, span
        if not bisect:
            return None
        low, high = self.tolerance / span, 1.0
        q = (x[0] + low * dx, x[1] + low * dy, x[2] + low * dz)
        if not (self.clear(a, q) and self.clear(q, b)):
            return None  # pressed against an obstacle in this direction
        while (high - low) * span > self.tolerance and high - low > RELAX_RESOLUTION:
            middle = 0.5 * (low + high)
            q = (x[0] + middle * dx, x[1] + middle * dy, x[2] + middle * dz)
            if self.clear(a, q) and self.clear(q, b):
                low = middle
            else:
                high = middle
        return (x[0] + low * dx, x[1] + low * dy, x[2] + low * dz), low * span

    def merge(self, points: list[Point], i: int) -> bool:
        """Replace vertices i and i + 1 (in place) by one apex between i - 1 and i + 2, if valid and shorter."""
        a, v, w, b = points[i - 1], points[i], points[i + 1], points[i + 2]
        ball = self.most_blocking(a, b)
        if ball is None:
            return False
        middle = ((v[0] + w[0]) / 2, (v[1] + w[1]) / 2, (v[2] + w[2]) / 2)
        before = dist(a, v) + dist(v, w) + dist(w, b)
        tops = self.apexes(a, middle, b, ball)
        if len(tops) == 2 and two_segments(a, tops[1], b) < two_segments(a, tops[0], b):
            tops.reverse()
        for top in tops:
            if two_segments(a, top, b) < before and self.clear(a, top) and self.clear(top, b):
                points[i : i + 2] = [top]
                return True
        return False

    # ------------------------------------------------------------------ refinement
    def cut_corners(self, points: list[Point], straight: float) -> list[Point]:
        """Each corner replaced by two points on its segments, cut as deep as the exact check allows."""
        cut = [points[0]]
        for i in range(1, len(points) - 1):
            a, v, b = cut[-1], points[i], points[i + 1]
            if dist(a, v) + dist(v, b) - dist(a, b) < straight:
                cut.append(v)
                continue
            cut += self.deepest_cut(a, v, b)
        cut.append(points[-1])
        return cut

    def deepest_cut(self, a: Point, v: Point, b: Point) -> list[Point]:
        """[v + s (a - v), v + s (b - v)] for the largest s <= 1/2 that passes (bisection), or [v]."""
        low, high = 0.0, 0.5
        p, q = corner(a, v, b, high)
        if self.clear(p, q):
            low = high
        else:
            for _ in range(CUT_HALVINGS):
                middle = 0.5 * (low + high)
                p, q = corner(a, v, b, middle)
                if self.clear(p, q):
                    low = middle
                else:
                    high = middle
        if low == 0.0:
            return [v]
        p, q = corner(a, v, b, low)
        # a -> p and q -> b lie on the corner's own segments; asked all the same
        if self.clear(a, p) and self.clear(q, b):
            return [p, q]
        return [v]


def across(w: Point, e1: Point) -> Point | None:
    """The unit vector along the part of w across the unit vector e1; None if w is (nearly) along e1."""
    along = dot(w, e1)
    off = (w[0] - along * e1[0], w[1] - along * e1[1], w[2] - along * e1[2])
    size = math.sqrt(dot(off, off))
    if not size > 1e-12 * math.sqrt(dot(w, w)):
        return None
    return (off[0] / size, off[1] / size, off[2] / size)


def turn(x: float, y: float, angle: float) -> tuple[float, float]:
    """(x, y) turned counter-clockwise by ``angle``."""
    c, s = math.cos(angle), math.sin(angle)
    return (c * x - s * y, s * x + c * y)


def corner(a: Point, v: Point, b: Point, s: float) -> tuple[Point, Point]:
    """v + s (a - v) and v + s (b - v)."""
    return (
        (v[0] + s * (a[0] - v[0]), v[1] + s * (a[1] - v[1]), v[2] + s * (a[2] - v[2])),
        (v[0] + s * (b[0] - v[0]), v[1] + s * (b[1] - v[1]), v[2] + s * (b[2] - v[2])),
    )
