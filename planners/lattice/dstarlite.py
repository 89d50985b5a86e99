"""D* Lite (Koenig and Likhachev, AAAI 2002) on the A*'s 26-direction lattice: planner ``dstarlite``.

The lattice is the A*'s (``planners/lattice/astar.py``): nodes ``start + step * (i, j,
k)``, packed keys, the 26 directions in the same order, edge costs ``step *
|direction|``, every edge checked exactly by the shared checker.  The search
runs backward, from the goal to the robot, and is kept between the planning
calls of a sensing run (``bench run --sensing R``, ``benchmarks/running/sensing/robot.py``):
the lattice stays anchored at the ORIGINAL start while the robot moves along
its nodes; when obstacles become known, the edges they block become infinite,
the vertices at their ends are updated, km grows by the heuristic distance the
robot has moved, and the next search repairs the old one instead of starting
over.

The goal end (see ``planners/spec/dstarlite.py``): the search's source is
a virtual goal joined to every valid lattice node within the convergence
radius max(threshold, step) of the goal, at the cost of the node's distance
to the goal, and the path ends with the A*'s accurate-convergence tail from
the node it reaches (a node whose tail fails stops being a goal node).  What
that makes optimal: at every planning call, the lattice part of the path
minimises (lattice cost) + (distance from its last node to the goal) over the
lattice paths from the robot's node to a goal node whose tail succeeds, on the
known world; that is the least f = g + h at which ``astar-w1`` starts its
convergence phase, so the two agree to rounding on the same lattice.

Outside sensing mode ``plan`` is one from-scratch search (a new session): an
optimal lattice search in the sense above, deterministic (``uses_seed`` is
False).  The search runs in C (``csrc/lattice_dstarlite.c``, one translation
unit with the A*'s core), a port of ``planners/spec/dstarlite.py``;
without the compiled core the specification runs itself, with the same
paths and counts.
"""

from __future__ import annotations

import time
from dataclasses import replace
from typing import Any, ClassVar

import numpy as np

from spherebench.planner import Budget, ParamSpec, PlanResult, Problem, Status, invalid_endpoint
from spherebench.planners.lattice.astar import _DIRECTION_LENGTHS, ModifiedAStar, memory_message
from spherebench.planners.spec.dstarlite import ReferenceDStarLite
from spherebench.planners.spec.queries import EXACT, TIMEOUT
from spherebench.validity import COMPILED, CORE, ValidityChecker
from spherebench.world import World

MEMORY = "memory"  # the compiled search's status when it reached its memory cap (the search is released)


class DStarLite(ModifiedAStar):
    """D* Lite on the A*'s lattice, anchored at the start.

    Parameters are the A*'s lattice parameters: ``step``, ``threshold``
    (convergence radius max(threshold, step)), ``tolerance`` and
    ``accurate_convergence`` (false: the goal nodes are the lattice nodes within
    the tolerance, with no tail).  There is no weight: the search is optimal.

    Examples
    --------
    >>> from spherebench.world import world_from_dict
    >>> w = world_from_dict({"boundary": {"center": [0, 0, 0], "radius": 10},
    ...     "obstacles": [], "start": [0, 0, 0], "goal": [3.3, 0.2, 0]})
    >>> r = DStarLite().plan(Problem(w), Budget(1.0))
    >>> r.status.value, bool(np.linalg.norm(r.path[-1] - w.goal) <= 0.02)
    ('exact', True)
    """

    name = "dstarlite"
    PARAMS: ClassVar[tuple[ParamSpec, ...]] = tuple(
        spec
        for spec in ModifiedAStar.PARAMS
        if spec.name in ("step", "threshold", "tolerance", "accurate_convergence", "memory_limit_mb")
    )

    def plan(self, problem: Problem, budget: Budget, *, seed: int | None = None) -> PlanResult:
        """One from-scratch search; ``seed`` is accepted for the interface and unused."""
        return self.sensing_session(problem).plan(problem.world, budget, seed)

    def sensing_session(self, problem: Problem, *, reference: bool = False) -> DStarLiteSession:
        """A search kept across the planning calls of a sensing run whose world is ``problem``'s."""
        return DStarLiteSession(self, problem, reference=reference)


class DStarLiteSession:
    """The planning calls of one robot: each on the known world, from the lattice node the robot stands at.

    ``reference`` runs the plain-Python specification even with the compiled core
    (the tests compare the two).
    """

    node_bound = True  # plans from lattice nodes only (benchmarks/running/sensing/robot.py takes the robot to one)

    def __init__(self, planner: DStarLite, problem: Problem, *, reference: bool = False):
        self.params: dict[str, Any] = planner.check_problem(problem)
        self.step = float(self.params["step"])
        self.tolerance = float(self.params["tolerance"])
        self.anchor = problem.start
        self.goal = problem.goal
        search_type = _search_type(reference)
        settings = {
            "step": self.step,
            "threshold": self.params["threshold"],
            "tolerance": self.tolerance,
            "accurate_convergence": self.params["accurate_convergence"],
        }
        if search_type is _CompiledDStarLite:  # the specification has no memory cap
            settings["memory_limit_mb"] = self.params["memory_limit_mb"]
        self.search: Any = search_type(self.anchor, self.goal, **settings)
        self.known: set[tuple] = set()
        self.checker: ValidityChecker | None = None
        self.started = False
        self.lattice_count = 0

    def lattice_index(self, point: np.ndarray) -> tuple[int, int, int] | None:
        """The lattice index of ``point``, or None when it is not exactly a lattice node."""
        index = np.rint((point - self.anchor) / self.step).astype(np.int64)
        if not np.array_equal(self.anchor + self.step * index.astype(float), point):
            return None
        return int(index[0]), int(index[1]), int(index[2])

    def plan(self, known: World, budget: Budget, seed: int | None = None) -> PlanResult:
        """Plan on ``known`` from its start (a lattice node), repairing the previous search."""
        clock_start = time.perf_counter()
        deadline = clock_start + budget.time_limit_s
        problem = Problem(known)
        index = self.lattice_index(problem.start)
        if index is None:
            raise ValueError(f"dstarlite plans from lattice nodes only; {problem.start.tolist()} is not one")
        new = [o for o in known.obstacles if (o.center, o.radius) not in self.known]
        if self.checker is None or new:
            self.checker = ValidityChecker(known)
        checker = self.checker
        before = checker.counts.total
        search = self.search
        counts = (search.expanded, search.generated, search.convergence_steps)
        invalid = invalid_endpoint(checker.point_valid, problem)
        if invalid is not None:
            return self._result(invalid[0], None, invalid[1], clock_start, None, checker.counts.total - before, counts)
        delta = None
        if self.started and new:
            delta = ValidityChecker(replace(known, obstacles=tuple(new)))
        self.known.update((o.center, o.radius) for o in new)
        centers = np.array([o.center for o in new], dtype=float).reshape(-1, 3)
        grown = np.array([o.radius for o in new], dtype=float).reshape(-1) + known.safety_rim
        search_start = time.perf_counter()
        status, path = search.replan(checker, delta, centers, grown, index, deadline)
        solve_time_s = time.perf_counter() - search_start
        self.started = True
        checks = checker.counts.total - before + (delta.counts.total if delta is not None else 0)
        if status == EXACT:
            self.lattice_count = search.lattice_count
            return self._result(Status.EXACT, path, "", clock_start, solve_time_s, checks, counts)
        if status == TIMEOUT:
            message = f"time limit reached after {search.expanded - counts[0]} expansions"
            return self._result(Status.TIMEOUT, None, message, clock_start, solve_time_s, checks, counts)
        if status == MEMORY:
            message = memory_message(self.params, search.expanded - counts[0])
            return self._result(Status.ERROR, None, message, clock_start, solve_time_s, checks, counts)
        message = (
            f"no lattice path at step {self.step:g}: no goal node can be reached from the robot's node "
            "on the known world; a smaller step may find one"
        )
        return self._result(Status.INFEASIBLE, None, message, clock_start, solve_time_s, checks, counts)

    def _result(self, status, path, message, clock_start, solve_time_s, checks, counts) -> PlanResult:
        elapsed = time.perf_counter() - clock_start
        search = self.search
        return PlanResult(
            status=status,
            path=path,
            time_s=elapsed,
            solve_time_s=solve_time_s,
            first_solution_s=elapsed if status is Status.EXACT else None,
            expanded=search.expanded - counts[0],
            graph_states=None,
            collision_checks=checks,
            params=dict(self.params),
            message=message,
            generated=search.generated - counts[1],
            convergence_steps=search.convergence_steps - counts[2],
        )


class _CompiledDStarLite:
    """One D* Lite search in the compiled core (``csrc/lattice_dstarlite.c``), kept between calls.

    The core is a port of ``spherebench.planners.spec.dstarlite.ReferenceDStarLite``: the same
    constructor, ``replan`` and counters, and tests demand identical paths and counts
    from both.  The convergence radius and edge costs the core starts from are computed
    here, apart from the specification's own.  It asks the checkers' compiled cores and
    adds to their counters.
    """

    def __init__(
        self,
        anchor,
        goal,
        *,
        step: float,
        threshold: float,
        tolerance: float,
        accurate_convergence: bool,
        memory_limit_mb: int,
    ):
        convergence_radius = max(threshold, step) if accurate_convergence else tolerance
        edge_costs = step * _DIRECTION_LENGTHS
        self.core = CORE.DStarLite(
            np.asarray(anchor, dtype=float).tolist(),
            np.asarray(goal, dtype=float).tolist(),
            float(step),
            float(tolerance),
            float(convergence_radius),
            edge_costs.tolist(),
            float(memory_limit_mb),
        )
        self.expanded = self.generated = self.convergence_steps = 0
        self.lattice_count = 0

    def replan(
        self,
        checker: ValidityChecker,
        delta: ValidityChecker | None,
        centers,
        grown,
        start_index: tuple[int, int, int],
        deadline: float,
    ) -> tuple[str, np.ndarray | None]:
        status, path, lattice_count, self.expanded, self.generated, self.convergence_steps = self.core.replan(
            checker.core,
            None if delta is None else delta.core,
            np.ascontiguousarray(centers, dtype=float).reshape(-1),
            np.ascontiguousarray(grown, dtype=float).reshape(-1),
            *start_index,
            deadline - time.perf_counter(),
        )
        if status == "broken":
            raise RuntimeError("D* Lite: no path could be followed from the robot's node")
        if status == EXACT:
            self.lattice_count = lattice_count
            return status, np.frombuffer(path, dtype=float).reshape(-1, 3)
        return status, None


def _search_type(reference: bool) -> type:
    """The compiled search, or its plain-Python specification (asked for, or without the compiled core)."""
    return ReferenceDStarLite if reference or not COMPILED else _CompiledDStarLite
