"""The modified A* in plain Python: the specification the compiled core must match.

``planners/lattice/astar.py`` runs the same search in C (``csrc/lattice_astar.c``);
this module keeps the original heapq loop, line for line, so that
``tests/test_astar_core.py`` can demand identical paths, statuses, expansion
and check counts from both on many worlds.  It is slow (a few thousand
expansions per second): use it for checking, not for planning.  Without the
compiled core the planner runs it (through ``ModifiedAStar.plan_with``).

It stands alone: from the raw parameters (step, weight, threshold, tolerance,
accurate_convergence) it computes its own lattice points, edge costs
(step * sqrt(dx*dx + dy*dy + dz*dz)), convergence radius and goal test; of the
package it uses only the lattice's fixed layout
(``spherebench.planners.lattice.constants``: the directions in their order, the
packed keys, the clock interval) and the checker it is given.  So a mistake in
what the planner hands the compiled core shows as a difference between the two.
The planner checks the start and the goal before the search starts.

>>> import math
>>> from spherebench.validity import ValidityChecker
>>> from spherebench.world import world_from_dict
>>> w = world_from_dict({"boundary": {"center": [0, 0, 0], "radius": 10},
...     "obstacles": [], "start": [0, 0, 0], "goal": [3.3, 0.2, 0]})
>>> search = ReferenceSearch(w.start, w.goal, ValidityChecker(w), step=0.5, weight=2.0, threshold=1.0,
...     tolerance=w.goal_tolerance, accurate_convergence=True, deadline=math.inf)
>>> status, path = search.run()
>>> status, search.expanded, len(path)
('exact', 5, 11)
"""

from __future__ import annotations

import heapq
import math
import time

import numpy as np

from spherebench.planners.lattice.constants import CLOCK_EVERY, DIRECTIONS, OFFSET_KEYS, pack, unpack
from spherebench.planners.spec.queries import EXACT, INFEASIBLE, TIMEOUT, Checker


def lattice_edge_costs(step: float) -> list[float]:
    """The cost of each of the 26 moves, in direction order: step times the move's length."""
    return [step * math.sqrt(dx * dx + dy * dy + dz * dz) for dx, dy, dz in DIRECTIONS.tolist()]


def convergence_radius(step: float, threshold: float, tolerance: float, accurate_convergence: bool) -> float:
    """The goal distance at which an expanded node tries the goal.

    With the convergence phase, max(threshold, step): every point is within step*sqrt(3)/2 of a
    lattice node, so some node is always close enough.  Without it, the tolerance itself: a node
    reaches the goal only by lying within it.
    """
    return max(threshold, step) if accurate_convergence else tolerance


class ReferenceSearch:
    """One A* search in plain Python (the specification of the compiled core).

    ``start`` and ``goal`` are points (3,); ``checker`` answers the validity queries
    (``spherebench.planners.spec.queries.Checker``) and counts them; ``deadline`` is a
    ``time.perf_counter()`` value.  ``run`` returns (status, path): status one of
    ``queries.SEARCH_STATUSES``, path (n, 3) float or None.  ``expanded``, ``generated``
    and ``convergence_steps`` count the search's work.
    """

    def __init__(
        self,
        start,
        goal,
        checker: Checker,
        *,
        step: float,
        weight: float,
        threshold: float,
        tolerance: float,
        accurate_convergence: bool,
        deadline: float,
    ):
        self.start = np.asarray(start, dtype=float)
        self.goal = np.asarray(goal, dtype=float)
        self.checker = checker
        self.step = step
        self.weight = weight
        self.tolerance = tolerance
        self.convergence_radius = convergence_radius(step, threshold, tolerance, accurate_convergence)
        self.edge_costs = lattice_edge_costs(step)
        self.deadline = deadline
        self.expanded = 0
        self.generated = 0
        self.convergence_steps = 0

    def point_of(self, index) -> np.ndarray:
        # Always start + step * index (never accumulated), so a node has one exact position.
        return self.start + self.step * np.asarray(index, dtype=float)

    def run(self) -> tuple[str, np.ndarray | None]:
        checker = self.checker
        start_key = pack(0, 0, 0)
        h_start = float(np.linalg.norm(self.goal - self.start))
        g_cost = {start_key: 0.0}
        parent: dict[int, int] = {}
        closed: set[int] = set()
        counter = 0
        open_heap = [(self.weight * h_start, h_start, counter, start_key)]
        directions = DIRECTIONS
        while open_heap:
            if self.expanded % CLOCK_EVERY == 0 and time.perf_counter() > self.deadline:
                return TIMEOUT, None
            _, h, _, key = heapq.heappop(open_heap)
            if key in closed:
                continue  # a stale entry: this node was already expanded with a better g
            closed.add(key)
            index = np.array(unpack(key), dtype=np.int64)
            point = self.point_of(index)
            if h <= self.convergence_radius:
                tail = self.converge(point, h)
                if tail is not None:
                    return EXACT, self.reconstruct(parent, key, tail)
            self.expanded += 1
            # close-list check first: it is free, the geometric checks are not
            fresh = [n for n, off in enumerate(OFFSET_KEYS) if key + off not in closed]
            if not fresh:
                continue
            successor_index = index + directions[fresh]
            successors = self.point_of(successor_index)
            valid = checker.motions_valid_from(point, successors)
            g_here = g_cost[key]
            h_next = np.linalg.norm(successors - self.goal, axis=1)
            for slot in np.flatnonzero(valid):
                n = fresh[slot]
                next_key = key + OFFSET_KEYS[n]
                g_next = g_here + self.edge_costs[n]
                if g_next < g_cost.get(next_key, math.inf):
                    g_cost[next_key] = g_next
                    parent[next_key] = key
                    counter += 1
                    self.generated += 1
                    hn = float(h_next[slot])
                    heapq.heappush(open_heap, (g_next + self.weight * hn, hn, counter, next_key))
        return INFEASIBLE, None

    def converge(self, point: np.ndarray, distance: float) -> list[np.ndarray] | None:
        """The accurate-convergence tail from ``point``, or None if it is blocked.

        Each move is one of the 26 directions at step d / 2, chosen by the
        distance to the goal alone; d then becomes the new distance.  The goal
        test: done once d is within the tolerance (at once, for a node already
        within it).
        """
        tail: list[np.ndarray] = []
        current = point
        while distance > self.tolerance:
            if time.perf_counter() > self.deadline:
                return None
            candidates = current + (distance / 2.0) * DIRECTIONS
            valid = self.checker.motions_valid_from(current, candidates)
            remaining = np.linalg.norm(candidates - self.goal, axis=1)
            remaining[~valid] = math.inf
            best = int(np.argmin(remaining))  # first of equals: DIRECTIONS order
            if not remaining[best] < distance:
                return None
            current = candidates[best]
            distance = float(remaining[best])
            tail.append(current)
            self.convergence_steps += 1
        return tail

    def reconstruct(self, parent: dict[int, int], key: int, tail: list[np.ndarray]) -> np.ndarray:
        keys = [key]
        while keys[-1] in parent:
            keys.append(parent[keys[-1]])
        lattice = [self.point_of(unpack(k)) for k in reversed(keys)]
        return np.array(lattice + tail, dtype=float).reshape(-1, 3)
