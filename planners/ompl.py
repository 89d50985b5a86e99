"""OMPL's geometric planners behind the toolkit's planner interface.

This is the only module that imports ``ompl``.  Every OMPL planner plans over
the same ``toolkit.validity.ValidityChecker`` as the A*:

* states through an ``ob.StateValidityChecker`` subclass (with clearance);
* motions through an ``ob.MotionValidator`` subclass that asks the checker's
  exact segment test, so no motion is judged by sampling at a resolution;
* the goal is the ball of radius ``goal_tolerance`` around the goal state;
* the state space is the boundary's bounding cube (the checker rejects what
  lies outside the ball).

Timing.  ``time_s`` starts before the checker is built and ends when the
planner has finished; ``first_solution_s`` is when the first exact solution
existed.  OMPL's anytime planners (RRT*, PRM, ...) report a solution only
when ``solve()`` returns, so an optimizing planner is first run with a cost
threshold of +inf (it returns at its first solution: that instant is
``first_solution_s``) and then resumed in slices until the time limit with an
unreachable threshold, the best cost being recorded after each slice
(``cost_history``).  Non-optimizing planners stop at their first solution.

Seeding.  ``plan()`` runs the planner in a fresh child process (see
``toolkit.isolation``) where ``ou.RNG.setSeed(seed)`` is set before any
planner exists, so the same seed gives the same path, call after call.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from toolkit.isolation import in_worker, run_isolated
from toolkit.planner import Budget, ParamSpec, Planner, PlanResult, Problem, Status, register
from toolkit.validity import ValidityChecker


@dataclass(frozen=True)
class OmplPlannerInfo:
    """What the toolkit knows about one OMPL planner class (the bindings cannot report specs)."""

    name: str                      # the toolkit's name (lower-case class name)
    class_name: str                # the class in ompl.geometric
    asymptotically_optimal: bool
    anytime: bool                  # keeps improving its solution until the time limit
    params: tuple[ParamSpec, ...]


def _range(doc: str = "longest motion a single extension makes; 0 = OMPL's default (0.2 x space extent)"):
    return ParamSpec("range", 0.0, float, 0.0, None, True, doc)


_GOAL_BIAS = ParamSpec("goal_bias", 0.05, float, 0.0, 1.0, True, "probability of sampling the goal")
_REWIRE = ParamSpec("rewire_factor", 1.1, float, 1.0, None, True, "scales the rewiring radius")

OMPL_PLANNERS: dict[str, OmplPlannerInfo] = {
    info.name: info for info in (
        OmplPlannerInfo("rrtstar", "RRTstar", True, True, (_range(), _GOAL_BIAS, _REWIRE)),
        OmplPlannerInfo("prm", "PRM", False, True, (
            ParamSpec("max_nearest_neighbors", 10, int, 1, None, True, "neighbours tried per new milestone"),)),
        OmplPlannerInfo("rrtconnect", "RRTConnect", False, False, (_range(),)),
    )
}

# OMPL setter/getter names for each toolkit parameter name
_OMPL_NAMES = {"range": "Range", "goal_bias": "GoalBias", "rewire_factor": "RewireFactor",
               "max_nearest_neighbors": "MaxNearestNeighbors"}

# the granularity of the best-cost-over-time record of anytime planners
PROGRESS_INTERVAL_S = 0.05


class OmplPlanner(Planner):
    """One OMPL geometric planner (``info`` says which)."""

    info: OmplPlannerInfo

    def __init__(self, info: OmplPlannerInfo, **params: Any):
        super().__init__(**params)
        self.info = info

    # the registry's view of this instance
    @property
    def name(self) -> str:  # type: ignore[override]
        return self.info.name

    @property
    def PARAMS(self) -> tuple[ParamSpec, ...]:  # type: ignore[override]
        return self.info.params

    @property
    def asymptotically_optimal(self) -> bool:  # type: ignore[override]
        return self.info.asymptotically_optimal

    @property
    def anytime(self) -> bool:  # type: ignore[override]
        return self.info.anytime

    def plan(self, problem: Problem, budget: Budget, *, seed: int | None = None) -> PlanResult:
        self.get_params()  # misuse raises here, in the caller's process
        if in_worker():
            return _solve_here(self.info, self.get_params(), problem, budget, seed)
        return run_isolated(self, problem, budget, seed)


# --------------------------------------------------------------------------- the run itself

def _solve_here(info: OmplPlannerInfo, params: dict[str, Any], problem: Problem, budget: Budget,
                seed: int | None) -> PlanResult:
    from ompl import base as ob, geometric as og, util as ou

    ou.setLogLevel(ou.LOG_NONE)
    if seed is not None:
        ou.RNG.setSeed(int(seed))
    clock_start = time.perf_counter()
    deadline = clock_start + budget.time_limit_s
    checker = ValidityChecker(problem.world)
    if not checker.point_valid(problem.start):
        return _unsolved(Status.INVALID_START, clock_start, checker, params,
                         "start is outside the boundary or inside an obstacle grown by the rim")
    if not checker.point_valid(problem.goal):
        return _unsolved(Status.INVALID_GOAL, clock_start, checker, params,
                         "goal is outside the boundary or inside an obstacle grown by the rim")

    world = problem.world
    space = ob.RealVectorStateSpace(3)
    bounds = ob.RealVectorBounds(3)
    for axis in range(3):
        bounds.setLow(axis, world.boundary.center[axis] - world.boundary.radius)
        bounds.setHigh(axis, world.boundary.center[axis] + world.boundary.radius)
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    state_checker = _make_state_checker(ob, si, checker)
    motion_checker = _make_motion_checker(ob, si, checker)
    si.setStateValidityChecker(state_checker)
    si.setMotionValidator(motion_checker)
    si.setup()

    pdef = ob.ProblemDefinition(si)
    start, goal = space.allocState(), space.allocState()
    for axis in range(3):
        start[axis] = float(problem.start[axis])
        goal[axis] = float(problem.goal[axis])
    pdef.setStartAndGoalStates(start, goal, float(problem.goal_tolerance))
    objective = ob.PathLengthOptimizationObjective(si)
    objective.setCostThreshold(ob.Cost(math.inf))  # +inf: return at the first solution
    pdef.setOptimizationObjective(objective)

    planner = getattr(og, info.class_name)(si)
    for key, value in params.items():
        if not (key == "range" and value == 0.0):  # 0: keep OMPL's own default
            getattr(planner, "set" + _OMPL_NAMES[key])(value)
    planner.setProblemDefinition(pdef)
    planner.setup()
    used = {key: getattr(planner, "get" + _OMPL_NAMES[key])() for key in params}

    status = _status(ob, planner.solve(ob.timedPlannerTerminationCondition(max(0.0, deadline - time.perf_counter()))))
    first_solution_s = None
    path = None
    history = None
    if status is Status.EXACT and pdef.hasExactSolution():
        first_solution_s = time.perf_counter() - clock_start
        path = _path_array(pdef.getSolutionPath())
        if info.anytime:
            history = [(first_solution_s, _length(path))]
            objective.setCostThreshold(ob.Cost(0.0))  # unreachable for a length: optimise to the limit
            while time.perf_counter() < deadline:
                pdef.clearSolutionPaths()  # else the first ("satisfied") solution keeps sorting first
                slice_s = min(PROGRESS_INTERVAL_S, deadline - time.perf_counter())
                if slice_s <= 0:
                    break
                slice_status = _status(ob, planner.solve(ob.timedPlannerTerminationCondition(slice_s)))
                if slice_status is Status.EXACT and pdef.hasExactSolution():
                    candidate = _path_array(pdef.getSolutionPath())
                    if _length(candidate) < _length(path):
                        path = candidate
                history.append((time.perf_counter() - clock_start, _length(path)))
    elif status is Status.EXACT:
        status = Status.ERROR  # said "exact" but holds no exact solution: trust neither
    planner_data = ob.PlannerData(si)
    planner.getPlannerData(planner_data)
    graph_states = int(planner_data.numVertices())
    elapsed = time.perf_counter() - clock_start
    result = PlanResult(status=status, path=path if status is Status.EXACT else None, time_s=elapsed,
                        first_solution_s=first_solution_s, expanded=None, graph_states=graph_states,
                        collision_checks=checker.counts.total, params=used, cost_history=history)
    # release OMPL objects here, in function scope, planner first
    del planner, planner_data, pdef, objective, si, state_checker, motion_checker, space
    return result


def _unsolved(status: Status, clock_start: float, checker: ValidityChecker, params: dict, message: str) -> PlanResult:
    return PlanResult(status=status, time_s=time.perf_counter() - clock_start,
                      collision_checks=checker.counts.total, params=params, message=message)


def _status(ob, planner_status) -> Status:
    code = planner_status.getStatus()
    kinds = ob.PlannerStatus
    return {
        kinds.EXACT_SOLUTION: Status.EXACT,
        kinds.APPROXIMATE_SOLUTION: Status.APPROXIMATE,
        kinds.TIMEOUT: Status.TIMEOUT,
        kinds.INFEASIBLE: Status.INFEASIBLE,
        kinds.INVALID_START: Status.INVALID_START,
        kinds.INVALID_GOAL: Status.INVALID_GOAL,
    }.get(code, Status.ERROR)


def _path_array(path) -> np.ndarray:
    count = path.getStateCount()
    points = np.empty((count, 3), dtype=float)
    for i in range(count):
        state = path.getState(i)
        points[i] = (state[0], state[1], state[2])
    return points


def _length(points: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum()) if len(points) > 1 else 0.0


def _make_state_checker(ob, si, checker: ValidityChecker):
    class SphereStateChecker(ob.StateValidityChecker):
        """OMPL's view of the shared checker's point rule."""

        # a C function of the checker, called by OMPL with the state: no Python frame per check
        isValid = checker.state_valid

        def __init__(self):
            super().__init__(si)

        def clearance(self, state) -> float:
            return checker.clearance((state[0], state[1], state[2]))

    return SphereStateChecker()


def _make_motion_checker(ob, si, checker: ValidityChecker):
    class SphereMotionChecker(ob.MotionValidator):
        """The exact segment test: OMPL never samples a motion at a resolution here."""

        # a C function of the checker taking (a, b) or (a, b, last_valid), the last left untouched
        checkMotion = checker.motion_valid_states

        def __init__(self):
            super().__init__(si)

    return SphereMotionChecker()


for _info in OMPL_PLANNERS.values():
    register(_info.name, lambda _info=_info, **params: OmplPlanner(_info, **params))
