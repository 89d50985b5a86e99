"""D* Lite in plain Python: the specification the compiled core must match.

``planners/lattice/dstarlite.py`` runs the same search in C (``csrc/lattice_dstarlite.c``);
this module keeps the loop in plain Python, step for step, so that
``tests/test_dstarlite.py`` can demand identical paths, statuses, expansion,
push, convergence-step and check counts from both over whole sensing runs.
Without the compiled core the planner runs it.  It computes its convergence
radius and edge costs from the raw parameters as the A*'s specification does
(``convergence_radius``, ``lattice_edge_costs``), apart from what the planner
hands the core, and is given the checkers by each ``replan`` call.

The search is the optimized D* Lite of Koenig and Likhachev ("D* Lite",
AAAI 2002, Figure 4) on the A*'s lattice, anchored at the original start
(nodes ``anchor + step * (i, j, k)``, the same packed keys, the 26 directions
in the same order).  It searches backward, from the goal to the robot's node,
and keeps its g and rhs values between calls; when obstacles appear, the
edges they block become infinite, the vertices at their ends are updated and
the next search repairs the old one.  Its heuristic between two lattice nodes
is their distance on the lattice without obstacles (``heuristic``): exact in
free space, so tighter than the straight line the A* uses toward its goal.

The goal end.  The search's source is a virtual goal vertex joined to every
*goal node*: a lattice node within the convergence radius (max(threshold,
step), as for the A*) of the goal, valid, whose convergence tail has not
failed; the joining edge costs the node's Euclidean distance to the goal.
So the search minimises g(n) + |n - goal| over the goal nodes n it ends at,
the A*'s own criterion (f = g + h when the convergence phase starts at n).
A goal node's tail, the A*'s accurate-convergence phase, is computed only
when a path ends there: when it fails, the node stops being a goal node and
the search is repaired again.  An obstacle whose grown sphere reaches within
(1 + sqrt(3)/2) times the convergence radius of the goal (the only place a
tail's moves can go) makes every goal node's tail unknown again.

Edges.  Each node's 26 edges are checked once, in one batched query, the
first time the search needs them (``edges``), and kept as a bit mask; an edge
already checked from its other end is taken from there, so both ends always
agree.  When obstacles become known, every kept edge that may meet one of
them (its segment within the grown radius, plus a margin, of the centre) is
checked again with a checker of the new obstacles alone (a motion is valid
in the known world exactly when it is valid among the old obstacles and among
the new ones); the edges they block are cleared at both ends, and the rhs of
both ends is recomputed.

Expansions are counted as the vertices whose g changes (the re-keying of an
out-of-date queue entry is not an expansion); pushes as ``generated``.
"""

from __future__ import annotations

import heapq
import math
import time

import numpy as np

from spherebench.planners.lattice.constants import CLOCK_EVERY, DIRECTIONS, OFFSET_KEYS, pack, unpack
from spherebench.planners.spec.astar import convergence_radius, lattice_edge_costs
from spherebench.planners.spec.queries import EXACT, INFEASIBLE, TIMEOUT, Checker

INF = math.inf
# directions n and 25 - n are opposite (DIRECTIONS is symmetric about its middle)
OPPOSITE = [25 - n for n in range(26)]
# how far from the goal a convergence tail's moves can reach, in convergence radii
TAIL_REACH = 1.0 + math.sqrt(3.0) / 2.0
# back pointers: where a node's rhs comes from (a direction 0..25, or these)
GOAL, NONE = -1, -2
# The heuristic is the free lattice's distance between nodes times this.  On every cheapest lattice path
# without obstacles the distance equals the path's cost, and a key that ties with the robot's in exact
# arithmetic could then fall either side of it by rounding (the g values are sums of edge costs, the
# heuristic a product): shrunk by 1e-9 relative, every such key stays strictly below the robot's, so
# the search's stopping test and the path that follows the least c + g are safe from rounding.
HEURISTIC_SCALE = 1.0 - 1e-9
_DIRS = DIRECTIONS.tolist()
# slack, in steps, of the test "this edge can reach that obstacle" (a broad phase: it may only say yes more often)
NEAR_MARGIN = 1e-6


class ReferenceDStarLite:
    """One D* Lite search, kept between the robot's planning calls.

    anchor : the lattice's origin (the original start); goal; the A*'s lattice parameters
    step, threshold, tolerance (the final goal distance) and accurate_convergence, from
    which it computes, as the A*'s specification does, the convergence radius (the goal
    nodes' distance) and the cost of each lattice move.  ``replan`` is given the checkers.
    """

    def __init__(self, anchor, goal, *, step: float, threshold: float, tolerance: float, accurate_convergence: bool):
        self.anchor = [float(v) for v in anchor]
        self.goal = [float(v) for v in goal]
        self.step = float(step)
        self.tolerance = float(tolerance)
        self.convergence_radius = float(convergence_radius(self.step, threshold, self.tolerance, accurate_convergence))
        self.edge_costs = lattice_edge_costs(self.step)
        # an axis move, a face diagonal, a cube diagonal: directions 12 (0, 0, -1)... see DIRECTIONS
        self.move_costs = (self.edge_costs[12], self.edge_costs[9], self.edge_costs[0])
        self.g: dict[int, float] = {}
        self.rhs: dict[int, float] = {}  # every node the search has touched has an rhs
        self.bp: dict[int, int] = {}  # where each rhs comes from (``recompute``)
        self.mask: dict[int, int] = {}  # valid edges, bit n for direction n, once checked
        self.open: dict[int, int] = {}  # the push counter of a node's live queue entry (-1: not queued)
        self.open_key: dict[int, tuple[float, float]] = {}  # and that entry's key
        self.heap: list[tuple[float, float, int, int]] = []
        self.counter = 0
        self.km = 0.0
        self.s_start = -1
        self.s_last = -1
        self.region: list[int] = []  # lattice nodes within the convergence radius, in key order
        self.region_h: dict[int, float] = {}
        self.region_valid: dict[int, bool] = {}
        self.tail_failed: set[int] = set()
        self.checker: Checker | None = None
        self.deadline = INF
        self.expanded = 0
        self.generated = 0
        self.convergence_steps = 0
        self.lattice_count = 0

    # ------------------------------------------------------------------ geometry
    def point(self, key: int) -> list[float]:
        i, j, k = unpack(key)
        a, s = self.anchor, self.step
        return [a[0] + s * i, a[1] + s * j, a[2] + s * k]

    def neighbour_points(self, key: int, directions: list[int]) -> np.ndarray:
        """The points of ``key``'s neighbours in ``directions``, (len, 3)."""
        i, j, k = unpack(key)
        a, s = self.anchor, self.step
        points = [
            [a[0] + s * (i + dx), a[1] + s * (j + dy), a[2] + s * (k + dz)]
            for dx, dy, dz in map(_DIRS.__getitem__, directions)
        ]
        return np.array(points, dtype=float).reshape(-1, 3)

    def goal_distance(self, p) -> float:
        dx, dy, dz = p[0] - self.goal[0], p[1] - self.goal[1], p[2] - self.goal[2]
        return math.sqrt((dx * dx + dy * dy) + dz * dz)

    def heuristic(self, a: int, b: int) -> float:
        """The free lattice's distance between nodes ``a`` and ``b``, shrunk by ``HEURISTIC_SCALE``.

        With |index differences| sorted x >= y >= z the cheapest 26-direction path takes z cube
        diagonals, y - z face diagonals and x - y axis moves: the exact distance on the lattice
        without obstacles, a metric, so a consistent heuristic (and tighter than the straight line
        by up to 12.8%).
        """
        (ai, aj, ak), (bi, bj, bk) = unpack(a), unpack(b)
        x, y, z = sorted((abs(ai - bi), abs(aj - bj), abs(ak - bk)), reverse=True)
        axis, face, cube = self.move_costs
        return ((cube * z + face * (y - z)) + axis * (x - y)) * HEURISTIC_SCALE

    # ------------------------------------------------------------------ the queue
    def key_of(self, s: int) -> tuple[float, float]:
        m = min(self.g.get(s, INF), self.rhs.get(s, INF))
        return ((m + self.heuristic(self.s_start, s)) + self.km, m)

    def push(self, s: int, key: tuple[float, float]) -> None:
        self.counter += 1
        self.generated += 1
        self.open[s] = self.counter
        self.open_key[s] = key
        heapq.heappush(self.heap, (key[0], key[1], self.counter, s))

    def top(self) -> tuple[float, float, int, int] | None:
        """The live entry with the least key (stale entries are dropped on the way), or None."""
        heap = self.heap
        while heap and self.open.get(heap[0][3], -1) != heap[0][2]:
            heapq.heappop(heap)
        return heap[0] if heap else None

    def update_vertex(self, s: int) -> None:
        """Figure 4's UpdateVertex; queueing a node already queued with the same key changes nothing."""
        if self.g.get(s, INF) != self.rhs.get(s, INF):
            key = self.key_of(s)
            if self.open.get(s, -1) < 0 or self.open_key[s] != key:
                self.push(s, key)
        elif self.open.get(s, -1) >= 0:
            self.open[s] = -1

    # ------------------------------------------------------------------ edges and rhs
    def touch(self, s: int) -> None:
        if s not in self.rhs:
            self.rhs[s] = INF

    def edges(self, s: int) -> int:
        """The valid edges of ``s`` as a bit mask, checked once (an edge checked from its other end is reused)."""
        bits = self.mask.get(s)
        if bits is not None:
            return bits
        bits = 0
        unknown = []
        for n in range(26):
            other = self.mask.get(s + OFFSET_KEYS[n])
            if other is None:
                unknown.append(n)
            elif (other >> OPPOSITE[n]) & 1:
                bits |= 1 << n
        if unknown:
            targets = self.neighbour_points(s, unknown)
            assert self.checker is not None
            valid = self.checker.motions_valid_from(np.array(self.point(s), dtype=float), targets)
            for slot, n in enumerate(unknown):
                if valid[slot]:
                    bits |= 1 << n
        self.touch(s)
        self.mask[s] = bits
        return bits

    def goal_cost(self, s: int) -> float:
        """The cost of the edge from ``s`` to the virtual goal: its distance to the goal, for a goal node."""
        if self.region_valid.get(s, False) and s not in self.tail_failed:
            return self.region_h[s]
        return INF

    def recompute(self, s: int) -> None:
        """rhs(s) = min(goal cost, min over valid edges of cost + g), and the back pointer to where it came from.

        ``bp[s]``: GOAL for the virtual goal, else the direction of the neighbour that gives the
        rhs (the first in direction order among equals, the goal before them), NONE when it is +inf.
        """
        best, where = self.goal_cost(s), GOAL
        bits = self.edges(s)
        for n in range(26):
            if (bits >> n) & 1:
                cost = self.edge_costs[n] + self.g.get(s + OFFSET_KEYS[n], INF)
                if cost < best:
                    best, where = cost, n
        self.rhs[s] = best
        self.bp[s] = where if best < INF else NONE

    # ------------------------------------------------------------------ the search
    def initialize(self, start: int) -> None:
        """The goal nodes: every lattice node within the convergence radius of the goal, valid ones as sources."""
        self.s_start = self.s_last = start
        lo, hi = [], []
        for axis in range(3):
            offset = self.goal[axis] - self.anchor[axis]
            lo.append(math.floor((offset - self.convergence_radius) / self.step) - 1)
            hi.append(math.ceil((offset + self.convergence_radius) / self.step) + 1)
        assert self.checker is not None
        for i in range(lo[0], hi[0] + 1):
            for j in range(lo[1], hi[1] + 1):
                for k in range(lo[2], hi[2] + 1):
                    key = pack(i, j, k)
                    h = self.goal_distance(self.point(key))
                    if not h <= self.convergence_radius:
                        continue
                    self.region.append(key)
                    self.region_h[key] = h
                    valid = self.checker.point_valid(self.point(key))
                    self.region_valid[key] = valid
                    self.touch(key)
                    if valid:
                        self.rhs[key] = h
                        self.bp[key] = GOAL
                        self.push(key, self.key_of(key))

    def compute_shortest_path(self) -> bool:
        """Figure 4's ComputeShortestPath; False when the time ran out.

        A neighbour is updated (UpdateVertex) only when its rhs changed: otherwise all the
        update could do is give its queue entry the key of the robot's current node and km,
        and an out-of-date key is a lower bound that is brought up to date when it is popped
        (Figure 4, lines 13-14).  When g(u) rises, the neighbours whose rhs came from u are
        the ones whose back pointer names u (Figure 4's test rhs(s) = c(s, u) + g_old also
        takes every neighbour that merely ties, and the lattice has many ties).
        """
        loops = 0
        start = self.s_start
        while True:
            if loops % CLOCK_EVERY == 0 and time.perf_counter() > self.deadline:
                return False
            loops += 1
            entry = self.top()
            top_key = (INF, INF) if entry is None else (entry[0], entry[1])
            if not (top_key < self.key_of(start) or self.rhs.get(start, INF) > self.g.get(start, INF)):
                return True
            assert entry is not None
            u = entry[3]
            new_key = self.key_of(u)
            if top_key < new_key:
                self.push(u, new_key)
                continue
            g_u, rhs_u = self.g.get(u, INF), self.rhs[u]
            self.expanded += 1
            if g_u > rhs_u:
                self.g[u] = rhs_u
                self.open[u] = -1
                bits = self.edges(u)
                for n in range(26):
                    if (bits >> n) & 1:
                        s = u + OFFSET_KEYS[n]
                        self.touch(s)
                        cost = self.edge_costs[n] + rhs_u
                        if cost < self.rhs[s]:
                            self.rhs[s] = cost
                            self.bp[s] = OPPOSITE[n]
                            self.update_vertex(s)
            else:
                self.g[u] = INF
                bits = self.edges(u)
                for n in range(26):
                    if (bits >> n) & 1:
                        s = u + OFFSET_KEYS[n]
                        self.touch(s)
                        if self.bp.get(s, NONE) == OPPOSITE[n]:  # its rhs came from u
                            before = self.rhs[s]
                            self.recompute(s)
                            if self.rhs[s] != before:
                                self.update_vertex(s)
                self.update_vertex(u)

    def obstacles_appeared(self, delta: Checker, centers, grown) -> None:
        """Edges blocked by new obstacles become infinite; the vertices at their ends are updated.

        ``delta`` checks against the new obstacles alone; ``centers`` (m, 3) and
        ``grown`` (m,) are theirs (radius + rim).
        """
        obstacles = [
            ([float(v) for v in c], float(r))
            for c, r in zip(np.asarray(centers, dtype=float).reshape(-1, 3), np.asarray(grown, dtype=float).reshape(-1))
        ]
        margin = NEAR_MARGIN * self.step
        changed: set[int] = set()
        for s in sorted(self.mask):
            bits = self.mask[s]
            if not bits:
                continue
            p = self.point(s)
            near = self.near_edges(s, p, bits, obstacles, margin)
            if not near:
                continue
            directions = [n for n in range(26) if (near >> n) & 1]
            targets = self.neighbour_points(s, directions)
            valid = delta.motions_valid_from(np.array(p, dtype=float), targets)
            for slot, n in enumerate(directions):
                if valid[slot]:
                    continue
                # Figure 4, lines 39-46: an end whose rhs the edge gave (its back pointer names the other
                # end) has it recomputed; the edge is gone from both ends' masks
                self.mask[s] &= ~(1 << n)
                other = s + OFFSET_KEYS[n]
                if self.bp.get(s, NONE) == n:
                    changed.add(s)
                if other in self.mask:
                    self.mask[other] &= ~(1 << OPPOSITE[n])
                if self.bp.get(other, NONE) == OPPOSITE[n]:
                    changed.add(other)
        for s in self.region:
            if self.region_valid[s] and not delta.point_valid(self.point(s)):
                self.region_valid[s] = False
                changed.add(s)
        tail_ball = TAIL_REACH * self.convergence_radius
        for c, r in obstacles:
            if self.goal_distance(c) - r <= tail_ball + margin:
                self.tail_failed.clear()
                changed.update(self.region)
                break
        for s in sorted(changed):
            self.recompute(s)
            self.update_vertex(s)

    def near_edges(self, s: int, p: list[float], bits: int, obstacles, margin: float) -> int:
        """The edges of ``bits`` at node ``s`` (point ``p``) that may meet a new obstacle, as a bit mask.

        A broad phase, never a decision: an edge is kept when its segment comes within
        (r + margin) of an obstacle's centre (squared distances, from the segment's closest
        point as the checker finds it), and those kept are asked of the checker; an edge
        further away than that clears the obstacle by far more than any rounding.  Nodes
        farther than r + (longest edge) + margin from every centre are passed over.
        """
        near = 0
        longest = self.edge_costs[0]  # direction 0, (-1, -1, -1): a cube diagonal, the longest move
        i, j, k = unpack(s)
        a, step = self.anchor, self.step
        for c, r in obstacles:
            dx, dy, dz = p[0] - c[0], p[1] - c[1], p[2] - c[2]
            largest = (r + longest) + margin
            if (dx * dx + dy * dy) + dz * dz > largest * largest:
                continue
            reach = r + margin
            rx, ry, rz = c[0] - p[0], c[1] - p[1], c[2] - p[2]
            for n in range(26):
                if not (bits >> n) & 1 or (near >> n) & 1:
                    continue
                ox, oy, oz = _DIRS[n]
                ex, ey, ez = (
                    (a[0] + step * (i + ox)) - p[0],
                    (a[1] + step * (j + oy)) - p[1],
                    (a[2] + step * (k + oz)) - p[2],
                )
                dd = (ex * ex + ey * ey) + ez * ez
                t = min(max(((rx * ex + ry * ey) + rz * ez) / dd, 0.0), 1.0)
                fx, fy, fz = c[0] - (p[0] + t * ex), c[1] - (p[1] + t * ey), c[2] - (p[2] + t * ez)
                if (fx * fx + fy * fy) + fz * fz <= reach * reach:
                    near |= 1 << n
        return near

    def converge(self, point: list[float], distance: float) -> list[list[float]] | None:
        """The A*'s accurate-convergence tail from ``point`` (``ReferenceSearch.converge``), or None."""
        tail: list[list[float]] = []
        current = np.array(point, dtype=float)
        goal = np.array(self.goal, dtype=float)
        assert self.checker is not None
        while distance > self.tolerance:
            if time.perf_counter() > self.deadline:
                return None
            candidates = current + (distance / 2.0) * DIRECTIONS
            valid = self.checker.motions_valid_from(current, candidates)
            d = candidates - goal
            remaining = np.sqrt((d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]) + d[:, 2] * d[:, 2])
            remaining[~valid] = math.inf
            best = int(np.argmin(remaining))  # first of equals: DIRECTIONS order
            if not remaining[best] < distance:
                return None
            current = candidates[best]
            distance = float(remaining[best])
            tail.append(current.tolist())
            self.convergence_steps += 1
        return tail

    def extract(self) -> tuple[list[int], int] | None:
        """Follow the least c + g from the robot's node to a goal node: (lattice keys, the goal node), or None."""
        s = self.s_start
        keys = [s]
        limit = len(self.rhs) + 1
        while True:
            best_cost, best = self.goal_cost(s), -1
            bits = self.edges(s)
            for n in range(26):
                if (bits >> n) & 1:
                    cost = self.edge_costs[n] + self.g.get(s + OFFSET_KEYS[n], INF)
                    if cost < best_cost:
                        best_cost, best = cost, n
            if best_cost == INF or len(keys) > limit:
                return None
            if best < 0:
                return keys, s
            s += OFFSET_KEYS[best]
            keys.append(s)

    def replan(
        self,
        checker: Checker,
        delta: Checker | None,
        centers,
        grown,
        start_index: tuple[int, int, int],
        deadline: float,
    ) -> tuple[str, np.ndarray | None]:
        """Plan from lattice node ``start_index`` on the known world ``checker`` answers for.

        ``delta``, ``centers`` and ``grown``: the obstacles that became known since the
        last call (``delta`` checks against them alone; None when there are none).
        Returns (status, path); ``lattice_count`` is then the number of leading path
        points that are lattice nodes (the rest is the convergence tail).
        """
        self.checker = checker
        self.deadline = deadline
        start = pack(*start_index)
        if self.s_start < 0:
            self.initialize(start)
        else:
            if start != self.s_last:
                self.km += self.heuristic(self.s_last, start)
                self.s_last = start
            self.s_start = start
            if delta is not None:
                self.obstacles_appeared(delta, centers, grown)
        self.touch(start)
        while True:
            if not self.compute_shortest_path():
                return TIMEOUT, None
            if self.rhs[start] == INF:
                return INFEASIBLE, None
            found = self.extract()
            if found is None:
                raise RuntimeError("D* Lite: no path could be followed from the robot's node")
            keys, end = found
            tail = self.converge(self.point(end), self.region_h[end])
            if tail is not None:
                self.lattice_count = len(keys)
                return EXACT, np.array([self.point(k) for k in keys] + tail, dtype=float).reshape(-1, 3)
            if time.perf_counter() > self.deadline:
                return TIMEOUT, None
            self.tail_failed.add(end)
            self.recompute(end)
            self.update_vertex(end)
