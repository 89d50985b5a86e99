"""``bench run --sensing R``: planning in a world the robot discovers as it moves (docs/sensing.md).

The model:

* the robot starts knowing only the boundary; obstacle k becomes known when
  the robot stands where |position - c_k| - (r_k + rim) <= R (it looks at the
  start, and after every move);
* it plans on what it knows (a ``World`` holding the known obstacles only,
  whose start is where the robot stands) with the chosen planner;
* it follows the path in moves of at most the increment R / 2 (a segment
  longer than that is cut into equal parts), each move checked exactly
  against the known world before it is made; an obstacle unknown before a
  move lies more than R from where the move begins, so the move stays more
  than R / 2 clear of it;
* when the rest of its path crosses a newly known obstacle (an exact motion
  check against the known world) it replans from where it stands;
* the run ends at the goal (``exact``), when no path exists on what it knows
  (``infeasible``), or at the time limit (``timeout``).

Planners: every registered planner replans from scratch (``FromScratch``).
A planner with a ``sensing_session(problem)`` method (``dstarlite``) repairs
its previous search instead: the session plans from lattice nodes only, so
when the robot must replan between two nodes it first goes on to the next
node, when the rest of that edge is clear, or else back the way it came to
the last node (``Sensing.to_node``).

Budgets: the run has the time limit; each planning call gets what is left of
it.  Anytime planners stop improving each plan after ``--iterations N``
iterations (1 without it: the first solution); PRM and PRM*, which cannot
take an iteration budget, get at most ``THREADED_PLAN_SHARE`` of the time
limit per call.  Seeds: call 0 of a run seeded s uses s, call k > 0
``replan_seed(s, k)``.

The ``SensingPlanner`` wrapper runs the whole loop inside the run's worker
process, as ``spherebench.benchmarks.running.runner.SimplifyingPlanner`` runs its simplifier.
What the benchmark adds around it (the full-knowledge lengths, the record
fields, the sensing table) is in ``spherebench.benchmarks.running.sensing.runs``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from typing import Any, Protocol

import numpy as np

from spherebench.errors import UsageError
from spherebench.geometry import check_path, norms
from spherebench.isolation import in_worker, run_isolated
from spherebench.planner import Budget, Planner, PlanResult, Problem, Status
from spherebench.validity import ValidityChecker
from spherebench.world import World

# per planning call, PRM and PRM* (which grow their roadmap in a second thread until their time is
# up, and cannot take an iteration budget) get at most this share of the run's time limit
THREADED_PLAN_SHARE = 0.05


@dataclass(frozen=True)
class SensingOptions:
    """``--sensing R``; ``full_knowledge_length`` is filled in per (world, planner) by ``with_full_knowledge``."""

    radius: float
    full_knowledge_length: float | None = None

    def __post_init__(self):
        if isinstance(self.radius, bool) or not (isinstance(self.radius, (int, float)) and 0 < self.radius < math.inf):
            raise UsageError(f"--sensing: the sensing radius must be a finite number > 0, got {self.radius!r}")

    @property
    def increment(self) -> float:
        """The longest move between two looks: half the sensing radius."""
        return self.radius / 2.0


def replan_seed(seed: int | None, call: int) -> int | None:
    """The seed of planning call ``call`` of a run seeded ``seed``: the seed itself for call 0.

    >>> replan_seed(7, 0), replan_seed(7, 1) == replan_seed(7, 1), replan_seed(7, 1) != replan_seed(8, 1)
    (7, True, True)
    """
    if seed is None or call == 0:
        return seed
    return int(np.random.SeedSequence([int(seed), call]).generate_state(1, dtype=np.uint32)[0])


def call_budget(planner: Planner, budget: Budget, remaining_s: float) -> Budget:
    """The budget of one planning call with ``remaining_s`` of the run left (see the module docstring)."""
    if not planner.anytime:
        return Budget(remaining_s)
    if planner.threaded:
        return Budget(min(remaining_s, THREADED_PLAN_SHARE * budget.time_limit_s))
    return Budget(remaining_s, iterations=budget.iterations or 1)


@dataclass
class SensingResult(PlanResult):
    """A sensing run's outcome: ``path`` is the travelled path when the robot reached the goal.

    travelled : (n, 3) every position the robot stood at, from the start, whatever the status.
    replans : planning calls after the first.
    planning_time_total_s, planning_time_max_s : wall-clock seconds of all planning calls, and of
        the longest (the robot's longest wait).
    known_obstacles : indices (into the world's obstacles) known at the end, sorted.
    """

    travelled: np.ndarray | None = None
    replans: int = 0
    planning_time_total_s: float = 0.0
    planning_time_max_s: float = 0.0
    known_obstacles: list[int] = field(default_factory=list)


class Session(Protocol):
    """How the loop plans: one call per (re)plan, on the known world, from where the robot stands.

    ``node_bound``: plans only from lattice nodes, and ``lattice_count`` is how many leading
    points of the last path are lattice nodes (the rest is the convergence tail).
    """

    node_bound: bool
    lattice_count: int

    def plan(self, known: World, budget: Budget, seed: int | None) -> PlanResult: ...


class FromScratch:
    """Every (re)plan is a new ``plan()`` call on the known world, whose start is the robot's position."""

    node_bound = False
    lattice_count = 0

    def __init__(self, planner: Planner):
        self.planner = planner

    def plan(self, known: World, budget: Budget, seed: int | None) -> PlanResult:
        return self.planner.plan(Problem(known), budget, seed=seed)


def make_session(planner: Planner, problem: Problem) -> Session:
    """The planner's own incremental session if it has one (``sensing_session``), else ``FromScratch``."""
    factory = getattr(planner, "sensing_session", None)
    return factory(problem) if factory is not None else FromScratch(planner)


class Sensing:
    """The robot: what it knows, where it stands, where it has been."""

    def __init__(self, world: World, radius: float):
        self.world = world
        self.radius = radius
        self.increment = radius / 2.0
        self.grown = world.obstacle_radii + world.safety_rim
        self.known = np.zeros(len(world.obstacles), dtype=bool)
        self.position = np.asarray(world.start, dtype=float)
        self.travelled = [self.position]
        self.checker: ValidityChecker | None = None

    def sense(self) -> bool:
        """Look from the current position; True when something new became known."""
        if not len(self.grown):
            return False
        seen = (norms(self.world.obstacle_centers - self.position) - self.grown <= self.radius) & ~self.known
        if not seen.any():
            return self.checker is None and self._rebuild()
        self.known |= seen
        return self._rebuild()

    def _rebuild(self) -> bool:
        self.checker = ValidityChecker(self.known_world())
        return True

    def known_world(self) -> World:
        """The world as the robot knows it, with its start where the robot stands."""
        obstacles = tuple(o for o, k in zip(self.world.obstacles, self.known) if k)
        start = (float(self.position[0]), float(self.position[1]), float(self.position[2]))
        return replace(self.world, obstacles=obstacles, start=start)

    def known_indices(self) -> list[int]:
        return [int(k) for k in np.flatnonzero(self.known)]

    def move(self, target: np.ndarray) -> None:
        self.position = target
        self.travelled.append(target)

    def stops(self, target: np.ndarray) -> list[np.ndarray]:
        """The moves from the current position to ``target``: equal parts no longer than the increment."""
        length = float(np.linalg.norm(target - self.position))
        parts = max(1, math.ceil(length / self.increment))
        while length / parts > self.increment:  # guard the division's rounding
            parts += 1
        start = self.position
        return [start + (target - start) * (k / parts) for k in range(1, parts)] + [target]

    def motion_known_valid(self, a, b) -> bool:
        if self.checker is None:
            self._rebuild()
        assert self.checker is not None
        return bool(self.checker.motion_valid(a, b))

    def rest_blocked(self, path: np.ndarray, index: int) -> bool:
        """Does the path from the current position through ``path[index:]`` cross a known obstacle?"""
        points = [self.position, *path[index:]]
        return any(not self.motion_known_valid(a, b) for a, b in zip(points[:-1], points[1:]))


def run_sensing(planner: Planner, problem: Problem, budget: Budget, seed: int | None, radius: float) -> SensingResult:
    """One sensing run of ``planner`` (in this process): plan, move, look, replan, until it ends."""
    clock_start = time.perf_counter()
    deadline = clock_start + budget.time_limit_s
    world = problem.world
    robot = Sensing(world, radius)
    session = make_session(planner, problem)
    calls: list[PlanResult] = []
    waits: list[float] = []

    def finish(status: Status, message: str = "") -> SensingResult:
        return _result(planner, status, message, robot, calls, waits, time.perf_counter() - clock_start)

    def plan_here() -> PlanResult:
        known = robot.known_world()
        began = time.perf_counter()
        result = session.plan(known, call_budget(planner, budget, deadline - began), replan_seed(seed, len(calls)))
        waits.append(time.perf_counter() - began)
        calls.append(result)
        if result.status is Status.EXACT and result.path is not None:
            verdict = check_path(known, result.path)
            if not verdict.valid:
                result.status = Status.ERROR
                result.message = f"plan {len(calls) - 1} failed the exact re-check on the known world: {verdict.reason}"
        return result

    def out_of_time() -> str:
        return f"time limit reached after {len(calls)} planning calls; {known_summary()}"

    def known_summary() -> str:
        indices = robot.known_indices()
        shown = ", ".join(map(str, indices[:40])) + (", ..." if len(indices) > 40 else "")
        return f"{len(indices)} of {len(world.obstacles)} obstacles known ([{shown}])"

    robot.sense()
    route: np.ndarray | None = None  # the waypoints being followed; route[0] is where it began
    kind = "plan"  # "plan": a planned path; "ahead", "back": to a lattice node (node-bound sessions)
    lattice_count = 0  # leading points of a planned route that are lattice nodes
    since_node: list[np.ndarray] = [robot.position]  # positions since the last lattice node, from it
    index = 1  # the next waypoint
    pending: list[np.ndarray] = []  # the moves to route[index]
    while True:
        if route is None:
            if time.perf_counter() >= deadline:
                return finish(Status.TIMEOUT, out_of_time())
            plan = plan_here()
            if plan.status is not Status.EXACT or plan.path is None:
                return finish(*_unsolved(plan, len(calls), known_summary()))
            route = np.asarray(plan.path, dtype=float)
            if not np.array_equal(route[0], robot.position):
                return finish(Status.ERROR, f"plan {len(calls) - 1} does not start where the robot stands")
            kind, index, pending, since_node = "plan", 1, [], [robot.position]
            lattice_count = session.lattice_count if session.node_bound else 0
        if index >= len(route):
            if kind == "plan":
                return finish(Status.EXACT)
            route = None  # at a lattice node: replan here
            continue
        if not pending:
            pending = robot.stops(route[index])
        trusted = kind == "back"  # back along moves already made: they were checked when made
        blocked = not trusted and not robot.motion_known_valid(robot.position, pending[0])
        if not blocked:
            robot.move(pending.pop(0))
            if not pending:
                index += 1
            arrived = not pending and (index - 1 < lattice_count if kind == "plan" else index >= len(route))
            since_node = [robot.position] if arrived else [*since_node, robot.position]
            if time.perf_counter() >= deadline:
                return finish(Status.TIMEOUT, out_of_time())
            if robot.sense() and not trusted:
                blocked = robot.rest_blocked(route, index)
        if not blocked:
            continue
        pending = []
        if not session.node_bound or len(since_node) == 1:
            route = None  # replan from where the robot stands
            continue
        # between lattice nodes: on to the next node when the rest of the edge is clear, else back
        ahead = route[index] if kind == "plan" and index < lattice_count else None
        if ahead is not None and robot.motion_known_valid(robot.position, ahead):
            route, kind, index = np.array([robot.position, ahead]), "ahead", 1
        else:
            route, kind, index = np.array([robot.position, *reversed(since_node[:-1])]), "back", 1


def _unsolved(plan: PlanResult, calls: int, known: str) -> tuple[Status, str]:
    """The run's status and message when planning call ``calls`` - 1 found no path."""
    if plan.status is Status.INFEASIBLE:
        return Status.INFEASIBLE, f"no path on what is known after {calls - 1} replans: {known}; {plan.message}"
    if plan.status is Status.TIMEOUT:
        return Status.TIMEOUT, f"time limit reached in planning call {calls - 1}; {known}; {plan.message}"
    if calls == 1 and plan.status in (Status.INVALID_START, Status.INVALID_GOAL):
        return plan.status, plan.message
    return Status.ERROR, f"planning call {calls - 1} ended in {plan.status.value}: {plan.message}"


def _sum(values: list[Any]) -> Any:
    present = [v for v in values if v is not None]
    return sum(present) if present else None


def _result(
    planner: Planner,
    status: Status,
    message: str,
    robot: Sensing,
    calls: list[PlanResult],
    waits: list[float],
    elapsed: float,
) -> SensingResult:
    travelled = np.array(robot.travelled, dtype=float).reshape(-1, 3)
    solved = status is Status.EXACT
    first = calls[0] if calls else None
    return SensingResult(
        status=status,
        path=travelled if solved else None,
        time_s=elapsed,
        solve_time_s=_sum([c.solve_time_s for c in calls]),
        first_solution_s=elapsed if solved else None,
        expanded=_sum([c.expanded for c in calls]),
        graph_states=_sum([c.graph_states for c in calls]),
        collision_checks=sum(c.collision_checks for c in calls),
        params=first.params if first is not None and first.params else planner.get_params(),
        message=message,
        objective=first.objective if first is not None else None,
        generated=_sum([c.generated for c in calls]),
        convergence_steps=_sum([c.convergence_steps for c in calls]),
        travelled=travelled,
        replans=max(0, len(calls) - 1),
        planning_time_total_s=float(sum(waits)),
        planning_time_max_s=float(max(waits, default=0.0)),
        known_obstacles=robot.known_indices(),
    )


class SensingPlanner(Planner):
    """A planner run in sensing mode, the whole loop in the run's worker process."""

    def __init__(self, planner: Planner, options: SensingOptions):
        super().__init__()
        self.planner = planner
        self.options = options

    @property
    def name(self) -> str:  # type: ignore[override]
        return self.planner.name

    def get_params(self) -> dict[str, Any]:
        return self.planner.get_params()

    def plan(self, problem: Problem, budget: Budget, *, seed: int | None = None) -> PlanResult:
        if not in_worker():
            return run_isolated(self, problem, budget, seed)
        return run_sensing(self.planner, problem, budget, seed, self.options.radius)
