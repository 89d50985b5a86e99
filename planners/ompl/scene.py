"""The OMPL objects of one run: how they are built from ``ompl.base``, and how they are read back.

``build_scene`` makes what every run shares, in the order ``PHASES`` times it:
the state space (the arena's bounding box: the cube round the ball, or a box
arena itself; the checker rejects what lies outside the wall shrunk by the
rim), its ``SpaceInformation`` with the validity callbacks, and
the problem definition (the goal is the ball of radius ``goal_tolerance``
around the goal state) with its objective.

* ``make_validators``: an ``ob.StateValidityChecker`` and an
  ``ob.MotionValidator`` over the run's ``spherebench.validity.ValidityChecker``;
  the motion validator asks the checker's exact segment test, so no motion is
  judged by sampling at a resolution, and every check is counted by the
  checker's counter (the same the A* uses).  Each instance hands OMPL the
  checker's C functions as its ``isValid`` and ``checkMotion``, which the
  bindings then call with the state directly: no Python frame per check.
* ``make_objective``: path length (OMPL's) or the minimum clearance, a port of
  OMPL's ``MaximizeMinClearanceObjective``, which 2.0.1 lacks.
* ``status_of`` and ``path_array``: a planner's answer as the toolkit's.

Facts of OMPL 2.0.1's bindings behind them: building a Python subclass costs
about 25 us, so the two callback classes are built once per process
(``checker_classes``, cached; the fork server builds them before it forks,
see ``spherebench.planners.ompl.adapter.preload_ompl``); and the bindings answer the 3-argument
``checkMotion(s1, s2, lastValid)`` of the KPIECE family with the 2-argument
one and leave ``lastValid`` as the caller set it, a fraction of 0, so an
invalid motion is rejected whole, never kept in part (tested on the KPIECE
trees).

Everything here is given the ``ompl.base`` module by the adapter (``ob``):
this module imports no OMPL (``spherebench.planners.ompl.adapter`` is the only one that does).
"""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from spherebench.errors import ParameterError, did_you_mean
from spherebench.metrics import path_clearance
from spherebench.planner import Problem, Status
from spherebench.planners.ompl.table import OBJECTIVES
from spherebench.validity import ValidityChecker
from spherebench.world import World, arena_bounds

# The phases of a set-up and of a run, in order, as ``spherebench.planners.ompl.adapter.solve_here(phases=...)``
# reports them.  The set-up (once per world and configuration in a process, ``setup_s``) is the checker
# (with its check of the start and the goal), the OMPL scene and, for a planner kept between runs, the
# planner and its ``setup()`` (its parameters set and read back).  A run starts at "start and goal checks"
# (the planner was cleared or replaced before, off the clock); "planner cleared or made" is a new planner
# object and its ``setup()`` for a planner made per run, and the cost threshold; the run's phases up to
# "solve" make up ``first_solution_s``, "improvement" ends with ``time_s`` (an anytime planner's reading of
# its status and its resumed search) and "records" is what follows (the status of a planner that stops at
# its first path, the path, planner data, the result).  A run on a kept set-up reports the run's phases.
SETUP_PHASES = (
    "checker",
    "state space and SpaceInformation",
    "callback classes",
    "si.setup",
    "problem definition and objective",
    "planner and its setup",
)
RUN_PHASES = (
    "start and goal checks",
    "planner cleared or made",
    "solve",
    "improvement",
    "records",
)
PHASES = SETUP_PHASES + RUN_PHASES

# validators(ob, si, checker) -> (state validity checker, motion validator)
Validators = Callable[[Any, Any, ValidityChecker], tuple[Any, Any]]


class PhaseClock:
    """The clock of one run: ``mark(name)`` ends phase ``name`` (recorded into ``spent`` if given)."""

    def __init__(self, spent: dict[str, float] | None = None):
        self.spent = spent
        self.last = time.perf_counter()

    def mark(self, name: str) -> float:
        """End phase ``name``; returns the time (``time.perf_counter()``) it ended."""
        now = time.perf_counter()
        if self.spent is not None:
            self.spent[name] = now - self.last
        self.last = now
        return now


@dataclass
class Scene:
    """The OMPL objects of one run (space, problem, checkers, objective), kept together."""

    ob: Any
    space: Any
    si: Any
    pdef: Any
    objective: Any
    state_checker: Any
    motion_checker: Any


def build_scene(
    ob,
    problem: Problem,
    checker: ValidityChecker,
    objective_name: str,
    *,
    validators: Validators | None = None,
    clock: PhaseClock | None = None,
) -> Scene:
    """The scene of one run over ``checker``; ``validators`` replace ``make_validators`` if given."""
    clock = clock or PhaseClock()
    world = problem.world
    space = ob.RealVectorStateSpace(3)
    bounds = ob.RealVectorBounds(3)
    low, high = arena_bounds(world.boundary)
    for axis in range(3):
        bounds.setLow(axis, low[axis])
        bounds.setHigh(axis, high[axis])
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    clock.mark("state space and SpaceInformation")
    state_checker, motion_checker = (validators or make_validators)(ob, si, checker)
    clock.mark("callback classes")
    si.setStateValidityChecker(state_checker)
    si.setMotionValidator(motion_checker)
    si.setup()
    clock.mark("si.setup")

    pdef = ob.ProblemDefinition(si)
    start, goal = space.allocState(), space.allocState()
    for axis in range(3):
        start[axis] = float(problem.start[axis])
        goal[axis] = float(problem.goal[axis])
    pdef.setStartAndGoalStates(start, goal, float(problem.goal_tolerance))
    objective = make_objective(ob, si, world, objective_name)
    pdef.setOptimizationObjective(objective)
    clock.mark("problem definition and objective")
    return Scene(ob, space, si, pdef, objective, state_checker, motion_checker)


def status_of(ob, planner_status) -> Status:
    """OMPL's ``PlannerStatus`` as the toolkit's ``Status`` (anything else: ``ERROR``)."""
    return _status_codes(ob).get(planner_status.getStatus(), Status.ERROR)


@functools.cache
def _status_codes(ob) -> dict[Any, Status]:
    """OMPL's status codes to the toolkit's, built once per process (a run reads it after every ``solve()``)."""
    kinds = ob.PlannerStatus
    return {
        kinds.EXACT_SOLUTION: Status.EXACT,
        kinds.APPROXIMATE_SOLUTION: Status.APPROXIMATE,
        kinds.TIMEOUT: Status.TIMEOUT,
        kinds.INFEASIBLE: Status.INFEASIBLE,
        kinds.INVALID_START: Status.INVALID_START,
        kinds.INVALID_GOAL: Status.INVALID_GOAL,
    }


def path_array(path) -> np.ndarray:
    """An OMPL ``PathGeometric`` as an (n, 3) array."""
    count = path.getStateCount()
    points = np.empty((count, 3), dtype=float)
    for i in range(count):
        state = path.getState(i)
        points[i] = (state[0], state[1], state[2])
    return points


def make_validators(ob, si, checker: ValidityChecker):
    """The state checker and motion validator of one run, over ``checker``."""
    state_class, motion_class = checker_classes(ob)
    return state_class(si, checker), motion_class(si, checker)


@functools.cache
def checker_classes(ob):
    """The two callback classes, made once per process (building a class costs ~25 us a run)."""

    class SphereStateChecker(ob.StateValidityChecker):
        """OMPL's view of the shared checker's point rule."""

        def __init__(self, si, checker: ValidityChecker):
            super().__init__(si)
            # a C function of the checker, called by OMPL with the state: no Python frame per
            # check (an instance attribute overrides the class's isValid for the bindings too)
            self.isValid = checker.state_valid
            self._checker = checker

        def isValid(self, state) -> bool:  # replaced per instance in __init__
            return self._checker.state_valid(state)

        def clearance(self, state) -> float:
            return self._checker.clearance((state[0], state[1], state[2]))

    class SphereMotionChecker(ob.MotionValidator):
        """The exact segment test: OMPL never samples a motion at a resolution here.

        Only the 2-argument checkMotion reaches Python: the bindings answer the
        3-argument form (KPIECE's) with this one and leave lastValid untouched.
        """

        def __init__(self, si, checker: ValidityChecker):
            super().__init__(si)
            # a C function taking (a, b) or (a, b, last_valid), the last left untouched
            self.checkMotion = checker.motion_valid_states
            self._checker = checker

        def checkMotion(self, a, b, *last_valid) -> bool:  # replaced per instance in __init__
            return self._checker.motion_valid_states(a, b)

    return SphereStateChecker, SphereMotionChecker


# --------------------------------------------------------------------------- objectives


def make_objective(ob, si, world: World, name: str):
    """The objective ``name`` (``OBJECTIVES``) for one run."""
    if name == "length":
        return ob.PathLengthOptimizationObjective(si)
    if name == "clearance":
        return make_clearance_objective(ob, si, world)
    hint = did_you_mean(name, OBJECTIVES)
    raise ParameterError(f"unknown objective {name!r}{hint}; objectives are {', '.join(OBJECTIVES)}")


def make_clearance_objective(ob, si, world: World):
    """OMPL's MaximizeMinClearanceObjective (missing from 2.0.1), ported.

    As in OMPL (a MinimaxObjective): a state costs its clearance, costs combine
    by min, larger is better, the identity is +inf and the infinite cost -inf.
    One deliberate difference: OMPL's motion cost samples the motion at the
    space's resolution; here it is the exact minimum clearance over the
    segment (the same closed form as the recorded ``min_clearance``), so the
    planner optimises exactly the metric the benchmark reports.
    """

    def clearance_of(*states) -> float:
        return path_clearance(world, np.array([(s[0], s[1], s[2]) for s in states], dtype=float))

    class MaximizeMinClearanceObjective(ob.OptimizationObjective):
        def __init__(self):
            super().__init__(si)
            self.setCostThreshold(ob.Cost(math.inf))  # as OMPL: never satisfied, optimise to the limit

        def stateCost(self, state):
            return ob.Cost(clearance_of(state))

        def motionCost(self, a, b):
            return ob.Cost(clearance_of(a, b))

        def combineCosts(self, c1, c2):
            return c1 if c1.value() <= c2.value() else c2

        def isCostBetterThan(self, c1, c2) -> bool:
            return c1.value() > c2.value()

        def identityCost(self):
            return ob.Cost(math.inf)

        def infiniteCost(self):
            return ob.Cost(-math.inf)

    return MaximizeMinClearanceObjective()
