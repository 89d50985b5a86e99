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
  the rim), obstacles (outside every obstacle grown by the rim), close list;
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
counts, slower.
"""

from __future__ import annotations

import math
import time
from typing import Any, ClassVar

import numpy as np

from spherebench.errors import ParameterError
from spherebench.planner import Budget, ParamSpec, Planner, PlanResult, Problem, Status, invalid_endpoint
from spherebench.planners.lattice.shortcut import shortcut_within
from spherebench.validity import COMPILED, CORE, ValidityChecker

# Packed lattice keys: each of i, j, k is offset by _BIAS and given _BITS bits,
# so neighbour keys are the node key plus a constant (see _OFFSET_KEYS).
_BITS = 21
_BIAS = 1 << (_BITS - 1)
_MASK = (1 << _BITS) - 1
# The most lattice steps from the start a search may need (the key range, with room for the
# neighbours of the outermost nodes and for rounding; the compiled core allows one more).
INDEX_SPAN = _BIAS - 4

# The default memory cap of every lattice search, in MiB (parameter memory_limit_mb).
DEFAULT_MEMORY_LIMIT_MB = 2048

# The 26 lattice directions, in a fixed order (x slowest): also the tie order of
# the convergence phase.
DIRECTIONS = np.array(
    [(dx, dy, dz) for dx in (-1, 0, 1) for dy in (-1, 0, 1) for dz in (-1, 0, 1) if (dx, dy, dz) != (0, 0, 0)],
    dtype=np.int64,
)
_OFFSET_KEYS = [(int(dx) << (2 * _BITS)) + (int(dy) << _BITS) + int(dz) for dx, dy, dz in DIRECTIONS]
_DIRECTION_LENGTHS = np.linalg.norm(DIRECTIONS, axis=1)

# how many expansions between two looks at the clock
_CLOCK_EVERY = 64


def pack(i: int, j: int, k: int) -> int:
    """The integer key of lattice index (i, j, k)."""
    return ((i + _BIAS) << (2 * _BITS)) | ((j + _BIAS) << _BITS) | (k + _BIAS)


def unpack(key: int) -> tuple[int, int, int]:
    """The lattice index (i, j, k) of ``key``."""
    return ((key >> (2 * _BITS)) & _MASK) - _BIAS, ((key >> _BITS) & _MASK) - _BIAS, (key & _MASK) - _BIAS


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
        f"obstacles[{k}]: radius {o.radius:g} + safety_rim {rim:g} = {o.radius + rim:g} < step {step:g} "
        f"(the paper asks radius + rim >= step)"
        for k, o in enumerate(world.obstacles)
        if o.radius + rim < step
    ]


def check_lattice_ranges(name: str, problem: Problem, params: dict[str, Any]) -> None:
    """ParameterError unless ``params`` keep a lattice search on ``problem`` inside its ranges.

    ``step`` and ``threshold`` at most the arena's diameter; and the lattice, anchored at the
    start, must reach the far side of the arena and the goal's convergence ball within
    ``INDEX_SPAN`` steps: ``(|start - centre| + radius + convergence radius) / step <= INDEX_SPAN``
    (the convergence radius is ``max(threshold, step)``, or the tolerance without convergence).
    The compiled core enforces the same ranges itself (a ValueError).
    """
    boundary = problem.world.boundary
    diameter = 2 * boundary.radius
    step = params["step"]
    for key in ("step", "threshold"):
        if params[key] > diameter:
            raise ParameterError(
                f"{name}: parameter {key} must be <= the arena's diameter {diameter:g}, got {params[key]:g}"
            )
    convergence_radius = max(params["threshold"], step) if params["accurate_convergence"] else params["tolerance"]
    offset = problem.start - np.asarray(boundary.center, dtype=float)
    extent = math.sqrt((offset[0] ** 2 + offset[1] ** 2) + offset[2] ** 2) + boundary.radius + convergence_radius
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
        """The obstacles that break the paper's safety condition at this step."""
        return safety_condition_violations(problem.world, self.get_params()["step"])

    def search_type(self) -> type[_Search]:
        """The search that ``plan`` runs: the compiled core's, or its plain-Python specification without it."""
        if COMPILED:
            return _Search
        from spherebench.planners.spec.astar import ReferenceSearch

        return ReferenceSearch

    def plan(self, problem: Problem, budget: Budget, *, seed: int | None = None) -> PlanResult:
        """Search; ``seed`` is accepted for the interface and unused (A* is deterministic)."""
        return self.plan_with(self.search_type(), problem, budget)

    def plan_with(self, search_type: type[_Search], problem: Problem, budget: Budget) -> PlanResult:
        """``plan`` with a given search class (the tests run the specifications through this too)."""
        clock_start = time.perf_counter()
        params = self.check_problem(problem)
        tolerance = params["tolerance"]
        world = problem.world
        checker = ValidityChecker(world)
        search = search_type(problem, checker, params, tolerance, clock_start + budget.time_limit_s)
        search_start = time.perf_counter()
        status, path, message = search.run()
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


class _Search:
    """One A* search, run by the compiled core (``csrc/lattice_astar.c``).

    The core is a port of ``spherebench.planners.spec.astar.ReferenceSearch`` (the
    plain-Python specification): same lattice, directions, heap order, close
    list, convergence phase, exact edge checks, counters and statuses; tests
    demand identical paths and counts from both.  It asks the same compiled
    checker as every other planner and adds to the same check counters, and
    it reads the clock while it searches (every 64 expansions and at every
    convergence step), so the budget holds.
    """

    def __init__(self, problem: Problem, checker: ValidityChecker, params: dict, tolerance: float, deadline: float):
        self.problem = problem
        self.start = problem.start
        self.goal = problem.goal
        self.checker = checker
        self.step = params["step"]
        self.weight = params["weight"]
        self.tolerance = tolerance
        self.convergence = params["accurate_convergence"]
        self.convergence_radius = max(params["threshold"], self.step) if self.convergence else tolerance
        self.deadline = deadline
        self.params = params
        self.expanded = 0
        self.generated = 0
        self.convergence_steps = 0
        # computed here with numpy, as the reference does, so every float the core starts from is the same
        self.edge_costs = self.step * _DIRECTION_LENGTHS

    def run(self) -> tuple[Status, np.ndarray | None, str]:
        checker = self.checker
        invalid = invalid_endpoint(checker.point_valid, self.problem)
        if invalid is not None:
            return invalid[0], None, invalid[1]
        h_start = float(np.linalg.norm(self.goal - self.start))
        status, path, self.expanded, self.generated, self.convergence_steps, self.peak_bytes = CORE.lattice_astar(
            checker.core,
            self.start.tolist(),
            self.goal.tolist(),
            self.step,
            self.weight,
            self.convergence_radius,
            self.tolerance,
            self.convergence,
            h_start,
            self.edge_costs.tolist(),
            self.deadline - time.perf_counter(),
            self.params["memory_limit_mb"],
        )
        return self.outcome(status, path)

    def outcome(self, status: str, path) -> tuple[Status, np.ndarray | None, str]:
        """The core's answer as ``run`` returns it."""
        if status == "exact":
            return Status.EXACT, np.frombuffer(path, dtype=float).reshape(-1, 3), ""
        if status == "timeout":
            return Status.TIMEOUT, None, self.timeout_message()
        if status == "memory":
            return Status.ERROR, None, memory_message(self.params, self.expanded)
        return Status.INFEASIBLE, None, self.infeasible_message()

    def timeout_message(self) -> str:
        return f"time limit reached after {self.expanded} expansions"

    def infeasible_message(self) -> str:
        """What an exhausted search proves: no path on this lattice, not that no path exists."""
        return (
            f"no lattice path at step {self.step:g}: all {self.expanded} reachable nodes expanded; "
            "a smaller step may find one"
        )


class OriginalAStar(ModifiedAStar):
    """The same planner with the original evaluation F = g + h (weight 1)."""

    name = "astar-w1"
    PARAMS = tuple(
        ParamSpec("weight", 1.0, low=1.0, high=100.0, doc="f = g + weight*h; 1 is the original F")
        if spec.name == "weight"
        else spec
        for spec in ModifiedAStar.PARAMS
    )
