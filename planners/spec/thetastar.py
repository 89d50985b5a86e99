"""Lazy Theta* in plain Python: the specification the compiled core must match.

``planners/lattice/thetastar.py`` runs the same search in C (``csrc/lattice_thetastar.c``);
this module is the heapq loop it ports, step for step, so that
``tests/test_thetastar.py`` can demand identical paths, statuses, expansion and
check counts from both on many worlds.  Without the compiled core the planner
runs this search itself (through ``ModifiedAStar.plan_with``, which checks the
start and the goal first).  Like the A*'s specification it stands alone: the
lattice, edge costs, convergence radius and goal test are the A* specification's
(``ReferenceSearch``), computed from the raw parameters; of the package it uses
only the lattice's layout (``spherebench.planners.lattice.constants``), the
geometry's ``norms`` and the checker it is given.

Lazy Theta* (Nash, Koenig and Tovey, AAAI 2010) on the A*'s lattice, in that
paper's terms:

* ``Main``: the open list is the A*'s heap of (f, h, counter, node) with
  f = g + weight * h and h the Euclidean goal distance; the close list holds
  expanded nodes; a node's visible neighbours are the successors whose lattice
  edge passes the exact motion check (the A*'s batched query).
* ``ComputeCost`` (path 2, assumed without a check): a successor s' of s gets
  parent(s) as its parent and g(parent(s)) + |parent(s) - s'|, when that is
  lower than its g so far.  Distances between lattice nodes are
  step * sqrt(di^2 + dj^2 + dk^2) for the integer index differences, one
  rounding in C and in Python alike.
* ``SetVertex``, when s is taken from the open list: if the segment
  parent(s) -> s fails the exact motion check, s takes the closed neighbour
  s'' in line of sight (one batched motion check s -> s'') with the least
  g(s'') + |s'' - s| (path 1; the first of equals in direction order).  In
  exact arithmetic the neighbour s was generated from always qualifies; if
  rounding refuses it in the reverse direction, s is left closed and
  unexpanded.  The start is its own parent and needs no check.
* The goal test: the A*'s accurate-convergence phase, tried once ``SetVertex``
  has fixed the node's parent (``ReferenceSearch.converge``, shared with the A*).
  Its points join the path as successors do, checked at once (a chain has
  nothing to defer): each takes the parent of the point before it when the
  segment from there passes, else that point.  In free space the path is the
  straight segment from the start to the last point.

Every parent is in exact line of sight by the time its node is expanded, and a
closed node never changes its parent, so the returned path is valid segment by
segment.

>>> import math
>>> from spherebench.validity import ValidityChecker
>>> from spherebench.world import world_from_dict
>>> w = world_from_dict({"boundary": {"center": [0, 0, 0], "radius": 10},
...     "obstacles": [], "start": [0, 0, 0], "goal": [3.3, 0.2, 0]})
>>> search = ReferenceThetaSearch(w.start, w.goal, ValidityChecker(w), step=0.5, weight=1.0, threshold=1.0,
...     tolerance=w.goal_tolerance, accurate_convergence=True, deadline=math.inf)
>>> status, path = search.run()
>>> status, len(path)
('exact', 2)
"""

from __future__ import annotations

import heapq
import math
import time

import numpy as np

from spherebench.geometry import norms
from spherebench.planners.lattice.constants import CLOCK_EVERY, DIRECTIONS, OFFSET_KEYS, pack, unpack
from spherebench.planners.spec.astar import ReferenceSearch
from spherebench.planners.spec.queries import EXACT, INFEASIBLE, TIMEOUT


def start_distance(start: np.ndarray, goal: np.ndarray) -> float:
    """|goal - start| as both searches compute h: sqrt((x*x + y*y) + z*z)."""
    return float(norms(goal - start)[0])


class ReferenceThetaSearch(ReferenceSearch):
    """One Lazy Theta* search in plain Python (the specification of the compiled core).

    It shares the A* specification's set-up (the same arguments), lattice,
    convergence phase and path reconstruction (``ReferenceSearch``) and replaces
    the main loop.  ``parent``
    has no entry for the start: Nash et al.'s parent(start) = start.
    """

    def run(self) -> tuple[str, np.ndarray | None]:
        checker = self.checker
        start_key = pack(0, 0, 0)
        h_start = start_distance(self.start, self.goal)
        g_cost = {start_key: 0.0}
        parent: dict[int, int] = {}
        closed: set[int] = set()
        counter = 0
        open_heap = [(self.weight * h_start, h_start, counter, start_key)]
        directions = DIRECTIONS
        step = self.step
        while open_heap:
            if self.expanded % CLOCK_EVERY == 0 and time.perf_counter() > self.deadline:
                return TIMEOUT, None
            _, h, _, key = heapq.heappop(open_heap)
            if key in closed:
                continue  # a stale entry: this node was already expanded
            closed.add(key)
            index = np.array(unpack(key), dtype=np.int64)
            point = self.point_of(index)
            if not self.set_vertex(key, index, point, g_cost, parent, closed):
                continue
            if h <= self.convergence_radius:
                tail = self.converge(point, h)
                if tail is not None:
                    return EXACT, self.attach_tail(self.reconstruct(parent, key, []), tail)
            self.expanded += 1
            fresh = [n for n, off in enumerate(OFFSET_KEYS) if key + off not in closed]
            if not fresh:
                continue
            successor_index = index + directions[fresh]
            successors = self.point_of(successor_index)
            valid = checker.motions_valid_from(point, successors)
            # ComputeCost, path 2: the successor's parent is this node's parent, in line of sight or not
            via = parent.get(key, key)
            g_via = g_cost[via]
            vi, vj, vk = unpack(via)
            h_next = norms(successors - self.goal)
            for slot in np.flatnonzero(valid):
                n = fresh[slot]
                next_key = key + OFFSET_KEYS[n]
                di, dj, dk = (int(v) for v in successor_index[slot])
                di, dj, dk = di - vi, dj - vj, dk - vk
                g_next = g_via + step * math.sqrt(di * di + dj * dj + dk * dk)
                if g_next < g_cost.get(next_key, math.inf):
                    g_cost[next_key] = g_next
                    parent[next_key] = via
                    counter += 1
                    self.generated += 1
                    hn = float(h_next[slot])
                    heapq.heappush(open_heap, (g_next + self.weight * hn, hn, counter, next_key))
        return INFEASIBLE, None

    def attach_tail(self, lattice: np.ndarray, tail: list[np.ndarray]) -> np.ndarray:
        """The lattice path with the convergence tail joined by path 2, checked at once."""
        rows = list(lattice)
        for point in tail:
            if len(rows) >= 2 and self.checker.motion_valid(rows[-2], point):
                rows[-1] = point  # the point before it is skipped: its parent is in line of sight
            else:
                rows.append(point)
        return np.array(rows, dtype=float).reshape(-1, 3)

    def set_vertex(
        self,
        key: int,
        index: np.ndarray,
        point: np.ndarray,
        g_cost: dict[int, float],
        parent: dict[int, int],
        closed: set[int],
    ) -> bool:
        """Lazy Theta*'s SetVertex: make sure ``key``'s parent is in line of sight; False if none can be."""
        via = parent.get(key)
        if via is None:
            return True  # the start is its own parent
        if self.checker.motion_valid(self.point_of(unpack(via)), point):
            return True
        # path 1: the best closed neighbour in line of sight
        neighbours = [n for n, off in enumerate(OFFSET_KEYS) if key + off in closed]
        visible = self.checker.motions_valid_from(
            point, self.point_of(index + DIRECTIONS[neighbours]), count_points=False
        )
        best, best_g = None, math.inf
        for slot in np.flatnonzero(visible):
            n = neighbours[slot]
            g = g_cost[key + OFFSET_KEYS[n]] + self.edge_costs[n]
            if g < best_g:  # the first of equals: direction order
                best, best_g = key + OFFSET_KEYS[n], g
        if best is None:
            return False
        parent[key] = best
        g_cost[key] = best_g
        return True
