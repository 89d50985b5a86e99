"""The paper's modified A* for 3D sphere worlds (Abdul Hassan & Fadhil).

Names: the paper calls cost-so-far H and cost-to-go G, the reverse of the usual
convention.  Here ``g`` is cost-so-far (paper's H) and ``h`` is the Euclidean
distance to the goal (paper's G), so the paper's F* = H + 2G is
``f = g + weight * h`` with ``weight = 2`` (``astar``); ``weight = 1`` is the
original F = H + G (``astar-w1``).

What the search does, in the paper's terms (section 4):

* 3D lattice with 26 directions: nodes are ``start + step * (i, j, k)`` for
  integer (i, j, k); keys are packed integers, never floats.
* Open list: a binary heap of (f, h, counter, node).  Ties on f go to the node
  nearer the goal, then to the one pushed first: the counter means the heap
  never compares two nodes and the order is deterministic.
* Close list: the set of expanded lattice nodes only; obstacles live apart, in
  the world's arrays and the shared checker.
* Expand-list checks for each successor: border (inside the boundary shrunk by
  the rim: the paper's ball, or a box arena), obstacles (outside every obstacle grown by the rim), close list;
  and, beyond the paper, an exact segment check for the edge, so no returned
  segment can cut through a grown obstacle between two valid lattice points.
* Accurate convergence: when an expanded node is within ``threshold`` of the
  goal, the search switches to the goal-distance cost only: from the current
  point at distance d it takes the best of the 26 moves at step d / 2 (cost =
  distance to goal, G only), sets d to the new distance and repeats until d is
  within the goal tolerance.  If every such move is blocked the node is left
  and the search goes on with the open list.

Speed: the loop runs in C (``csrc/lattice_astar.c``, built as ``spherebench._core``
by ``pip install``), a port of the plain-Python specification kept in
``planners/spec/astar.py``; nodes exist only once reached (a hash table of
packed keys), so work grows with the search, not with the arena.  Without the
compiled core the planner runs that specification itself: the same paths and
counts, slower.  The two share only the lattice's layout
(``planners/lattice/constants.py``: directions, packed keys, clock interval);
each computes its own edge costs, convergence radius and goal test from the
parameters.
"""

from __future__ import annotations

import math
import time
from typing import Any, ClassVar

import numpy as np

from spherebench.errors import ParameterError
from spherebench.planner import Budget, ParamSpec, Planner, PlanResult, Problem, Status, invalid_endpoint
from spherebench.planners.lattice.constants import BIAS
from spherebench.planners.lattice.constants import DIRECTIONS as DIRECTIONS  # re-exported: the planner's lattice
from spherebench.planners.lattice.constants import pack as pack
from spherebench.planners.lattice.constants import unpack as unpack
from spherebench.planners.lattice.shortcut import shortcut_within
from spherebench.planners.spec.astar import ReferenceSearch
from spherebench.validity import COMPILED, CORE, ValidityChecker
from spherebench.world import Box, arena_radius, obstacle_label

# The most lattice steps from the start a search may need (the key range, with room for the
# neighbours of the outermost nodes and for rounding; the compiled core allows one more).
INDEX_SPAN = BIAS - 4

# The default memory cap of every lattice search, in MiB (parameter memory_limit_mb).
DEFAULT_MEMORY_LIMIT_MB = 2048

# the length of each of the 26 moves, in direction order (the compiled core's edge costs are step times these)
_DIRECTION_LENGTHS = np.linalg.norm(DIRECTIONS, axis=1)


# a warning about many obstacles names this many of them, then a count of the rest
SHOWN_OBSTACLES = 3


def safety_condition_violations(world, step: float) -> list[str]:
    """One message per obstacle that breaks the paper's safety condition radius + rim >= step.

    The paper (section 4, "Safety rim") asks for it so that a lattice move of
    length ``step`` can never jump over a grown obstacle.  Spherebench checks
    every edge exactly, so a violation cannot produce a colliding path here; it
    can only make the search miss a passage or take a detour.  Callers print
    these as warnings, not errors.

    >>> from spherebench.world import world_from_dict
    >>> w = world_from_dict({"boundary": {"center": [0, 0, 0], "radius": 10}, "safety_rim": 0.1,
    ...     "obstacles": [{"center": [0, 0, 0], "radius": 0.2}, {"center": [3, 0, 0], "radius": 1}],
    ...     "start": [-5, 0, 0], "goal": [5, 0, 0]})
    >>> safety_condition_violations(w, 0.5)
    ['obstacles[0]: radius 0.2 + safety_rim 0.1 = 0.3 < step 0.5 (the paper asks radius + rim >= step)']
    """
    rim = world.safety_rim
    return [
        f"{obstacle_label(k, o)}: radius {o.radius:g} + safety_rim {rim:g} = {o.radius + rim:g} < step {step:g} "
        f"(the paper asks radius + rim >= step)"
        for k, o in enumerate(world.obstacles)
        if o.radius + rim < step
    ]


def safety_condition_warning(world, step: float, shown: int = SHOWN_OBSTACLES) -> list[str]:
    """The violations of ``safety_condition_violations`` as one line (none if there are none).

    One obstacle gets its own message; more get a count and the first ``shown``
    of them, so a world of 25 small spheres gives one warning, not 25.

    >>> from spherebench.world import world_from_dict
    >>> w = world_from_dict({"boundary": {"center": [0, 0, 0], "radius": 10},
    ...     "obstacles": [{"center": [0, 3 * i - 6, 0], "radius": 0.2, "name": f"s{i}"} for i in range(5)],
    ...     "start": [-5, 0, 0], "goal": [5, 0, 0]})
    >>> print(*safety_condition_warning(w, 0.5))  # doctest: +NORMALIZE_WHITESPACE
    5 obstacles have radius + safety_rim < step 0.5 (the paper asks radius + rim >= step):
    obstacles[0] ("s0"), obstacles[1] ("s1"), obstacles[2] ("s2") and 2 more
    """
    rim = world.safety_rim
    below = [(k, o) for k, o in enumerate(world.obstacles) if o.radius + rim < step]
    if len(below) <= 1:
        return safety_condition_violations(world, step)
    names = ", ".join(obstacle_label(k, o) for k, o in below[:shown])
    more = f" and {len(below) - shown} more" if len(below) > shown else ""
    return [
        f"{len(below)} obstacles have radius + safety_rim < step {step:g} (the paper asks radius + rim >= step): "
        f"{names}{more}"
    ]


def arena_reach(boundary, point) -> float:
    """The farthest any point of the arena lies from ``point``: |point - C| + R, or a box's farthest corner."""
    p = np.asarray(point, dtype=float)
    if isinstance(boundary, Box):
        far = np.maximum(np.abs(p - np.asarray(boundary.min, dtype=float)), np.abs(np.asarray(boundary.max) - p))
        return math.sqrt((far[0] ** 2 + far[1] ** 2) + far[2] ** 2)
    offset = p - np.asarray(boundary.center, dtype=float)
    return math.sqrt((offset[0] ** 2 + offset[1] ** 2) + offset[2] ** 2) + boundary.radius


def check_lattice_ranges(name: str, problem: Problem, params: dict[str, Any]) -> None:
    """ParameterError unless ``params`` keep a lattice search on ``problem`` inside its ranges.

    ``step`` and ``threshold`` at most the arena's diameter (2 R; a box's diagonal); and the
    lattice, anchored at the start, must reach the far side of the arena and the goal's
    convergence ball within ``INDEX_SPAN`` steps: ``(reach + convergence radius) / step <= INDEX_SPAN``,
    where reach is ``|start - centre| + radius`` (a box: the distance from the start to its farthest
    corner) and the convergence radius is ``max(threshold, step)``, or the tolerance without
    convergence.  The compiled core enforces the same ranges itself (a ValueError).
    """
    boundary = problem.world.boundary
    diameter = 2 * arena_radius(boundary)
    step = params["step"]
    for key in ("step", "threshold"):
        if params[key] > diameter:
            raise ParameterError(
                f"{name}: parameter {key} must be <= the arena's diameter {diameter:g}, got {params[key]:g}"
            )
    convergence_radius = max(params["threshold"], step) if params["accurate_convergence"] else params["tolerance"]
    extent = arena_reach(boundary, problem.start) + convergence_radius
    if extent / step > INDEX_SPAN:
        raise ParameterError(
            f"{name}: step {step:g} is too small for this arena: the lattice would need "
            f"{extent / step:.0f} steps from the start (at most {INDEX_SPAN}); use step >= {extent / INDEX_SPAN:.3g}"
        )


def memory_message(params: dict[str, Any], expanded: int) -> str:
    """The message of a search that reached its memory cap."""
    return (
        f"memory cap reached: the search stopped at memory_limit_mb={params['memory_limit_mb']} MiB after "
        f"{expanded} expansions (raise it with bench run --memory-limit MB, or use a coarser step)"
    )


class ModifiedAStar(Planner):
    """Modified A* on a 26-connected lattice anchored at the start.

    Parameters
    ----------
    step : float, default 0.5
        Lattice spacing (world units); diagonal moves are step*sqrt(2) and
        step*sqrt(3) long.  The paper's safety condition is radius + rim >= step.
    weight : float, default 2.0
        Weight of the cost-to-go: f = g + weight * h.  2 is the paper's F*.
    threshold : float, default 1.0
        Distance to the goal that starts the accurate-convergence phase.  The
        phase starts within max(threshold, step) so that some lattice node is
        always close enough (every point is within step*sqrt(3)/2 of a node).
    tolerance : float or None, default None
        Stop when the path ends this close to the goal; None means the world's
        goal_tolerance (a larger value would produce paths the contract rejects).
    accurate_convergence : bool, default True
        False gives plain lattice A*: success only when an expanded node itself
        lies within the tolerance (used to compare with hand-computed costs).
    shortcut : bool, default False
        After the search, shorten the path by exact line of sight and relax it
        toward the locally shortest path (``spherebench.planners.lattice.shortcut``); its time and
        checks are the planner's.  Off: the paper's planner.

    Examples
    --------
    >>> from spherebench.world import world_from_dict
    >>> w = world_from_dict({"boundary": {"center": [0, 0, 0], "radius": 10},
    ...     "obstacles": [], "start": [0, 0, 0], "goal": [3.3, 0.2, 0]})
    >>> r = ModifiedAStar().plan(Problem(w), Budget(1.0))
    >>> r.status.value, bool(np.linalg.norm(r.path[-1] - w.goal) <= 0.02)
    ('exact', True)
    """

    name = "astar"
    PARAMS: ClassVar[tuple[ParamSpec, ...]] = (
        ParamSpec("step", 0.5, low=0.0, low_inclusive=False, doc="lattice spacing (world units)"),
        ParamSpec("weight", 2.0, low=1.0, high=100.0, doc="f = g + weight*h; 2 is the paper's F*"),
        ParamSpec(
            "threshold",
            1.0,
            low=0.0,
            doc="goal distance that starts accurate convergence (at most the arena's diameter)",
        ),
        ParamSpec(
            "tolerance",
            None,
            low=0.0,
            low_inclusive=False,
            doc="final goal distance; default: the world's goal_tolerance",
        ),
        ParamSpec("accurate_convergence", True, kind=bool, doc="the paper's convergence phase on/off"),
        ParamSpec(
            "shortcut", False, kind=bool, doc="exact shortcutting after the search (planners/lattice/shortcut.py)"
        ),
        ParamSpec(
            "memory_limit_mb",
            DEFAULT_MEMORY_LIMIT_MB,
            kind=int,
            low=1,
            high=1 << 20,
            doc="memory cap of the search (MiB): reaching it ends the run with status error",
        ),
    )
    asymptotically_optimal = False
    anytime = False
    uses_seed = False  # a lattice search: the same problem gives the same path, whatever the seed

    def check_problem(self, problem: Problem) -> dict[str, Any]:
        """The parameters with ``tolerance`` resolved; ParameterError if they cannot serve ``problem``."""
        params = self.get_params()
        if params["tolerance"] is None:
            params["tolerance"] = problem.goal_tolerance
        if params["tolerance"] > problem.goal_tolerance:
            raise ParameterError(
                f"{self.name}: tolerance {params['tolerance']:g} exceeds the world's goal_tolerance "
                f"{problem.goal_tolerance:g}; its paths would not count as reaching the goal"
            )
        check_lattice_ranges(self.name, problem, params)
        return params

    def warnings(self, problem: Problem) -> list[str]:
        """The obstacles that break the paper's safety condition at this step, in one line."""
        return safety_condition_warning(problem.world, self.get_params()["step"])

    def search_type(self) -> type[_Search] | type[ReferenceSearch]:
        """The search that ``plan`` runs: the compiled core's, or its plain-Python specification without it."""
        return _Search if COMPILED else ReferenceSearch

    def plan(self, problem: Problem, budget: Budget, *, seed: int | None = None) -> PlanResult:
        """Search; ``seed`` is accepted for the interface and unused (A* is deterministic)."""
        return self.plan_with(self.search_type(), problem, budget)

    def plan_with(
        self, search_type: type[_Search] | type[ReferenceSearch], problem: Problem, budget: Budget
    ) -> PlanResult:
        """``plan`` with a given search class (the tests run the specifications through this too).

        The search is made from the raw parameters, ``search_type(start, goal, checker, step=...,
        weight=..., threshold=..., tolerance=..., accurate_convergence=..., deadline=...)``, and its
        ``run()`` returns (status string, path or None); this method checks the start and the goal,
        turns the status into ``Status`` and words the message.
        """
        clock_start = time.perf_counter()
        params = self.check_problem(problem)
        world = problem.world
        checker = ValidityChecker(world)
        settings = {key: params[key] for key in ("step", "weight", "threshold", "tolerance", "accurate_convergence")}
        if issubclass(search_type, _Search):  # the compiled search's memory cap (the specification has none)
            settings["memory_limit_mb"] = params["memory_limit_mb"]
        search = search_type(
            problem.start, problem.goal, checker, **settings, deadline=clock_start + budget.time_limit_s
        )
        search_start = time.perf_counter()
        invalid = invalid_endpoint(checker.point_valid, problem)
        if invalid is not None:
            (status, message), path = invalid, None
        else:
            outcome, path = search.run()
            if outcome == "memory":
                status, message = Status.ERROR, memory_message(params, search.expanded)
            else:
                status = Status(outcome)
                message = _message(status, search.expanded, params["step"])
        solve_time_s = time.perf_counter() - search_start  # OMPL's measure: the search, without the set-up
        if params["shortcut"] and status is Status.EXACT and path is not None:
            path, finished = shortcut_within(world, checker, path, clock_start + budget.time_limit_s)
            if not finished:
                message = "the time limit stopped the shortcutting: the path is the search's, not shortened"
        elapsed = time.perf_counter() - clock_start
        solved = status is Status.EXACT
        return PlanResult(
            status=status,
            path=path,
            time_s=elapsed,
            solve_time_s=solve_time_s,
            first_solution_s=elapsed if solved else None,
            expanded=search.expanded,
            graph_states=None,
            collision_checks=checker.counts.total,
            params=params,
            message=message,
            generated=search.generated,
            convergence_steps=search.convergence_steps,
        )


def _message(status: Status, expanded: int, step: float) -> str:
    """The words of a search's outcome: none for a path, else what ended the search."""
    if status is Status.TIMEOUT:
        return f"time limit reached after {expanded} expansions"
    if status is Status.INFEASIBLE:
        # what an exhausted search proves: no path on this lattice, not that no path exists
        return f"no lattice path at step {step:g}: all {expanded} reachable nodes expanded; a smaller step may find one"
    return ""


class _Search:
    """One A* search, run by the compiled core (``csrc/lattice_astar.c``).

    The core is a port of ``spherebench.planners.spec.astar.ReferenceSearch`` (the
    plain-Python specification), made the same way and answering the same way: same
    lattice, directions, heap order, close list, convergence phase, exact edge checks,
    counters and statuses; tests demand identical paths and counts from both.  What
    the core starts from (convergence radius, edge costs, the start's goal distance)
    is computed here, apart from the specification's own, so that a mistake in either
    shows.  It asks the same compiled checker as every other planner and adds to the
    same check counters, and it reads the clock while it searches (every 64
    expansions and at every convergence step), so the budget holds.
    """

    def __init__(
        self,
        start,
        goal,
        checker: ValidityChecker,
        *,
        step: float,
        weight: float,
        threshold: float,
        tolerance: float,
        accurate_convergence: bool,
        deadline: float,
        memory_limit_mb: int = DEFAULT_MEMORY_LIMIT_MB,
    ):
        self.start = np.asarray(start, dtype=float)
        self.goal = np.asarray(goal, dtype=float)
        self.checker = checker
        self.step = step
        self.weight = weight
        self.tolerance = tolerance
        self.convergence = accurate_convergence
        self.convergence_radius = max(threshold, step) if accurate_convergence else tolerance
        self.deadline = deadline
        self.memory_limit_mb = memory_limit_mb
        self.peak_bytes = 0
        self.expanded = 0
        self.generated = 0
        self.convergence_steps = 0
        # apart from the specification's own math.sqrt; both round the lengths 1, sqrt(2), sqrt(3) correctly
        self.edge_costs = step * _DIRECTION_LENGTHS

    def start_distance(self) -> float:
        """h at the start, as the core's search computes h everywhere else."""
        return float(np.linalg.norm(self.goal - self.start))

    def core_search(self):
        """The compiled search this class runs."""
        return CORE.lattice_astar

    def run(self) -> tuple[str, np.ndarray | None]:
        """(status, path): ``exact`` with the path, or ``timeout``, ``infeasible`` or ``memory`` (the cap)."""
        status, path, self.expanded, self.generated, self.convergence_steps, self.peak_bytes = self.core_search()(
            self.checker.core,
            self.start.tolist(),
            self.goal.tolist(),
            self.step,
            self.weight,
            self.convergence_radius,
            self.tolerance,
            self.convergence,
            self.start_distance(),
            self.edge_costs.tolist(),
            self.deadline - time.perf_counter(),
            self.memory_limit_mb,
        )
        if status == "exact":
            return status, np.frombuffer(path, dtype=float).reshape(-1, 3)
        return status, None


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
    """``astar`` planning with its plain-Python specification, even with the compiled core (for the tests)."""
    planner = ModifiedAStar(
        step=step, weight=weight, threshold=threshold, tolerance=tolerance, accurate_convergence=accurate_convergence
    )
    return planner.plan_with(ReferenceSearch, problem, Budget(time_limit_s))


class OriginalAStar(ModifiedAStar):
    """The same planner with the original evaluation F = g + h (weight 1)."""

    name = "astar-w1"
    PARAMS = tuple(
        ParamSpec("weight", 1.0, low=1.0, high=100.0, doc="f = g + weight*h; 1 is the original F")
        if spec.name == "weight"
        else spec
        for spec in ModifiedAStar.PARAMS
    )
