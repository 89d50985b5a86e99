"""The modified A* in plain Python: the specification the compiled core must match.

``planners/lattice/astar.py`` runs the same search in C (``csrc/lattice_astar.c``);
this module keeps the original heapq loop, line for line, so that
``tests/test_astar_core.py`` can demand identical paths, statuses, expansion
and check counts from both on many worlds.  It is slow (a few thousand
expansions per second): use it for checking, not for planning.

>>> from spherebench.world import world_from_dict
>>> from spherebench.planner import Problem
>>> w = world_from_dict({"boundary": {"center": [0, 0, 0], "radius": 10},
...     "obstacles": [], "start": [0, 0, 0], "goal": [3.3, 0.2, 0]})
>>> r = reference_plan(Problem(w), step=0.5, weight=2.0)
>>> r.status.value, r.expanded
('exact', 5)
"""

from __future__ import annotations

import heapq
import math
import time

import numpy as np

from spherebench.planner import Budget, PlanResult, Problem, Status, invalid_endpoint
from spherebench.planners.lattice.astar import (
    _CLOCK_EVERY,
    _OFFSET_KEYS,
    DIRECTIONS,
    ModifiedAStar,
    _Search,
    pack,
    unpack,
)


def reference_plan(
    problem: Problem,
    *,
    step: float = 0.5,
    weight: float = 2.0,
    threshold: float = 1.0,
    tolerance: float | None = None,
    accurate_convergence: bool = True,
    time_limit_s: float = 60.0,
) -> PlanResult:
    """Plan with the plain-Python search; the same parameters and result fields as ``astar``."""
    planner = ModifiedAStar(
        step=step, weight=weight, threshold=threshold, tolerance=tolerance, accurate_convergence=accurate_convergence
    )
    return planner.plan_with(ReferenceSearch, problem, Budget(time_limit_s))


class ReferenceSearch(_Search):
    """One A* search in plain Python (the specification of the compiled core).

    It shares ``_Search``'s set-up (the same parameters and starting floats) and
    replaces the compiled ``run`` with the original heapq loop.
    """

    def point_of(self, index) -> np.ndarray:
        # Always start + step * index (never accumulated), so a node has one exact position.
        return self.start + self.step * np.asarray(index, dtype=float)

    def run(self) -> tuple[Status, np.ndarray | None, str]:
        checker = self.checker
        invalid = invalid_endpoint(checker.point_valid, self.problem)
        if invalid is not None:
            return invalid[0], None, invalid[1]

        start_key = pack(0, 0, 0)
        h_start = float(np.linalg.norm(self.goal - self.start))
        g_cost = {start_key: 0.0}
        parent: dict[int, int] = {}
        closed: set[int] = set()
        counter = 0
        open_heap = [(self.weight * h_start, h_start, counter, start_key)]
        directions = DIRECTIONS
        while open_heap:
            if self.expanded % _CLOCK_EVERY == 0 and time.perf_counter() > self.deadline:
                return Status.TIMEOUT, None, self.timeout_message()
            _, h, _, key = heapq.heappop(open_heap)
            if key in closed:
                continue  # a stale entry: this node was already expanded with a better g
            closed.add(key)
            index = np.array(unpack(key), dtype=np.int64)
            point = self.point_of(index)
            if h <= self.convergence_radius:
                tail = self.converge(point, h)
                if tail is not None:
                    return Status.EXACT, self.reconstruct(parent, key, tail), ""
            self.expanded += 1
            # close-list check first: it is free, the geometric checks are not
            fresh = [n for n, off in enumerate(_OFFSET_KEYS) if key + off not in closed]
            if not fresh:
                continue
            successor_index = index + directions[fresh]
            successors = self.point_of(successor_index)
            valid = checker.motions_valid_from(point, successors)
            g_here = g_cost[key]
            h_next = np.linalg.norm(successors - self.goal, axis=1)
            for slot in np.flatnonzero(valid):
                n = fresh[slot]
                next_key = key + _OFFSET_KEYS[n]
                g_next = g_here + self.edge_costs[n]
                if g_next < g_cost.get(next_key, math.inf):
                    g_cost[next_key] = g_next
                    parent[next_key] = key
                    counter += 1
                    self.generated += 1
                    hn = float(h_next[slot])
                    heapq.heappush(open_heap, (g_next + self.weight * hn, hn, counter, next_key))
        return Status.INFEASIBLE, None, self.infeasible_message()

    def converge(self, point: np.ndarray, distance: float) -> list[np.ndarray] | None:
        """The accurate-convergence tail from ``point``, or None if it is blocked.

        Each move is one of the 26 directions at step d / 2, chosen by the
        distance to the goal alone; d then becomes the new distance.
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
