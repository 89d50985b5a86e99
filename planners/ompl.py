"""OMPL's geometric planners behind the toolkit's planner interface.

This is the only module that imports ``ompl``.  It registers every geometric
planner OMPL 2.0.1's Python bindings offer (``OMPL_PLANNERS``), ports OMPL's
``MaximizeMinClearanceObjective`` (absent from 2.0.1) and runs OMPL's
``PathSimplifier`` on any planner's path (``simplify_path``).

The same rules for every planner:

* one ``toolkit.validity.ValidityChecker`` per run, asked for states through
  an ``ob.StateValidityChecker`` subclass and for motions through an
  ``ob.MotionValidator`` subclass that asks the checker's exact segment test,
  so no motion is judged by sampling at a resolution and every check is
  counted by the same counter the A* uses;
* the goal is the ball of radius ``goal_tolerance`` around the goal state;
* the state space is the boundary's bounding cube (the checker rejects what
  lies outside the ball);
* the objective is path length (default) or the minimum clearance.

Timing.  ``time_s`` starts before the checker is built and ends when the
planner has finished; ``first_solution_s`` is when the first exact solution
existed.  OMPL's anytime planners report a solution only when ``solve()``
returns, so an anytime planner is first run with a cost threshold every path
meets (it returns at its first solution: that instant is ``first_solution_s``)
and then resumed in slices that end on a fixed grid (every
``PROGRESS_INTERVAL_S`` seconds from the start of the run) with a threshold no
path meets, the best cost being sampled at each grid time (``cost_history``).
Other planners stop at their first solution.

Seeding.  ``plan()`` runs the planner in a worker process (see
``toolkit.isolation``) where ``ou.RNG.setSeed`` is called before the run's
planner is made (it reseeds the generator of every new random generator, so
earlier runs of the worker do not matter).  Planners that stop at their first
solution are then the same for the same seed whatever the load
(``REPRODUCIBLE``); so is the first solution of the single-threaded anytime
planners (``FIRST_SOLUTION_REPRODUCIBLE``), and their whole path under an
iteration budget (``Budget.iterations``); under the clock alone, what they find
after the first solution depends on how much work fits in the time limit.
PRM and PRM* check their growing roadmap from a second thread and grow it in
timed phases: no promise at all.

Quirks of OMPL 2.0.1 and its bindings, found by probing each planner in a
child process, and what each required:

* the bindings' ``MotionValidator`` answers the 3-argument
  ``checkMotion(s1, s2, lastValid)`` (the KPIECE family's) with the
  2-argument one and leaves ``lastValid`` as the caller set it, a fraction of
  0: an invalid motion is rejected whole, never kept in part (tested on the
  KPIECE trees);
* ``og.AORRTC`` crashes when destroyed before ``setup()``, ignores cost
  thresholds, crashes in a ``solve()`` that follows one stopped mid-search,
  and its own simplifier turns a straight-line path into [goal, goal] and
  answers "invalid goal" (so it fails in an empty world): it is never
  destroyed, stops at its first solution through
  ``exactSolnPlannerTerminationCondition``, improves in one more call (no
  cost history), an exact status counts only with an exact solution, and
  "invalid goal" for a goal the checker accepts is reported as ``error``;
* ordered sampling without informed sampling or rejection crashes RRT* and
  SORRTstar in ``solve()`` (``setFocusSearch(False)`` does that to SORRTstar):
  refused, as are the combinations OMPL itself rejects; only values that
  differ from OMPL's defaults are set;
* FMT and BFMT crash in their destructor with a Python objective: no OMPL
  object of a run is destroyed (the run's process exits instead);
* with a Python objective PRM's solution thread deadlocks, FMT finds no path
  and AORRTC measures by length anyway: these take the length objective only;
* a Python termination condition deadlocks PRM: only OMPL's own (timed,
  exact-solution, their "or") are used;
* a resumed anytime planner keeps its first, threshold-meeting solution first
  unless ``pdef.clearSolutionPaths()`` is called before each slice;
* planner specs and parameters cannot be read through the bindings: the
  table below declares them, and a test compares its defaults with OMPL's
  getters (BIT*'s delay_rewiring_to_first_solution and
  use_strict_queue_ordering are left out: "no longer has any effect");
* ``RNG.setSeed(0)`` means "pick a seed": seeds are mapped to 1 .. 2**32 - 1
  (``ompl_seed``);
* there is no ``MaximizeMinClearanceObjective``: it is ported here.
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from toolkit.errors import ParameterError
from toolkit.isolation import in_worker, run_isolated
from toolkit.metrics import path_clearance, path_length
from toolkit.planner import (Budget, ParamSpec, Planner, PlanResult, Problem, Simplification, Status,
                             invalid_endpoint, register)
from toolkit.validity import ValidityChecker
from toolkit.world import World

OBJECTIVES = ("length", "clearance")

# the granularity of the best-cost-over-time record of anytime planners
PROGRESS_INTERVAL_S = 0.05


@dataclass(frozen=True)
class ChoiceSpec(ParamSpec):
    """A parameter that takes one of a few words (e.g. the objective)."""

    choices: tuple[str, ...] = ()

    def check(self, value: Any, planner: str) -> Any:
        if value not in self.choices:
            raise ParameterError(f"{planner}: parameter {self.name} must be one of {', '.join(self.choices)}, "
                                 f"got {value!r}")
        return value

    def describe_range(self) -> str:
        return "|".join(self.choices)


@dataclass(frozen=True)
class OmplPlannerInfo:
    """What the toolkit knows about one OMPL planner class (the bindings cannot report specs).

    ``setters`` maps each toolkit parameter to the suffix of OMPL's
    ``set...``/``get...`` methods; every parameter in ``params`` except the
    objective has one.
    """

    name: str                      # the toolkit's name (lower-case class name)
    class_name: str                # the class in ompl.geometric
    asymptotically_optimal: bool
    anytime: bool                  # keeps improving its solution until the time limit
    params: tuple[ParamSpec, ...]
    setters: dict[str, str] = field(default_factory=dict)
    summary: str = ""
    reports_graph: bool = True     # getPlannerData describes the planner's graph (not AORRTC's)
    honours_threshold: bool = True  # solve() returns once the cost threshold is met (not AORRTC)
    resumable: bool = True         # solve() may be called again after a timed-out call (not AORRTC)


# --------------------------------------------------------------------------- the planner table
# Parameter names are OMPL's own (its declareParam names); defaults are OMPL's
# (checked against the getters by tests/test_ompl_planners.py); ranges follow
# OMPL's declared ranges where it gives one.

_OBJECTIVE = ChoiceSpec("objective", "length", kind=str, doc="what the planner optimizes: path length "
                        "(shorter is better) or minimum clearance (larger is better)", choices=OBJECTIVES)


def _length_only(why: str) -> ChoiceSpec:
    return ChoiceSpec("objective", "length", kind=str, doc=f"what the planner optimizes: path length only ({why})",
                      choices=("length",))


# Why some optimizing planners take the length objective only (each found by probing 2.0.1):
_PRM_LENGTH = _length_only("with a Python objective PRM's solution thread deadlocks")
_FMT_LENGTH = _length_only("with the clearance objective it finds no path; FMT needs an additive cost")
_AORRTC_LENGTH = _length_only("AORRTC measures its paths by length internally and finds none otherwise")


def _float(name, default, low=None, high=None, doc="", low_inclusive=True):
    return ParamSpec(name, default, kind=float, low=low, high=high, low_inclusive=low_inclusive, doc=doc)


def _int(name, default, low=None, high=None, doc=""):
    return ParamSpec(name, default, kind=int, low=low, high=high, doc=doc)


def _bool(name, default, doc=""):
    return ParamSpec(name, default, kind=bool, doc=doc)


_RANGE = _float("range", 0.0, 0.0, None, "longest motion one extension makes; 0 = OMPL's automatic choice "
                "(0.2 x the space's extent)")
_GOAL_BIAS = _float("goal_bias", 0.05, 0.0, 1.0, "probability of sampling the goal")
_INTERMEDIATE = _bool("intermediate_states", False, "add the states along each extension to the tree")


def _rrtstar_params(*, pruning: bool, informed: bool, ordered: bool, batch: int) -> tuple[ParamSpec, ...]:
    return (
        _RANGE, _GOAL_BIAS,
        _float("rewire_factor", 1.1, 1.0, 2.0, "scales the rewiring radius (or k) over its theoretical minimum"),
        _bool("use_k_nearest", True, "rewire to the k nearest neighbours instead of a radius"),
        _bool("delay_collision_checking", True, "check a rewiring motion only when it would be chosen"),
        _bool("tree_pruning", pruning, "prune the tree of states that cannot improve the solution"),
        _float("prune_threshold", 0.05, 0.0, 1.0, "relative cost improvement that triggers pruning"),
        _bool("informed_sampling", informed, "sample only the informed subset (cannot be combined with "
              "sample_rejection)"),
        _bool("sample_rejection", False, "reject samples that cannot improve the solution"),
        _bool("new_state_rejection", False, "reject new states that cannot improve the solution"),
        _bool("use_admissible_heuristic", True, "admissible cost-to-come estimate when pruning and rejecting"),
        _bool("pruned_measure", pruning, "use the measure of the pruned subproblem for the rewiring radius "
              "(needs informed_sampling and tree_pruning)"),
        _int("number_sampling_attempts", 100, 10, 100000, "attempts to draw an informed sample"),
        _bool("ordered_sampling", ordered, "draw samples in batches ordered by heuristic cost"),
        _int("ordering_batch_size", batch, 1, 1000000, "batch size of ordered sampling"),
        _OBJECTIVE,
    )


_RRTSTAR_SETTERS = {
    "range": "Range", "goal_bias": "GoalBias", "rewire_factor": "RewireFactor", "use_k_nearest": "KNearest",
    "delay_collision_checking": "DelayCC", "tree_pruning": "TreePruning", "prune_threshold": "PruneThreshold",
    "pruned_measure": "PrunedMeasure", "informed_sampling": "InformedSampling",
    "sample_rejection": "SampleRejection", "new_state_rejection": "NewStateRejection",
    "use_admissible_heuristic": "AdmissibleCostToCome",
    "number_sampling_attempts": "NumSamplingAttempts", "ordered_sampling": "OrderedSampling",
    "ordering_batch_size": "BatchSize",
}


def _fmt_params(*, radius_multiplier: float, heuristics: bool, k_name: str) -> tuple[ParamSpec, ...]:
    return (
        _int("num_samples", 1000, 10, 1000000, "states sampled before the search"),
        _float("radius_multiplier", radius_multiplier, 0.1, 50.0, "scales the connection radius"),
        _bool(k_name, True, "connect to the k nearest samples instead of a radius"),
        _bool("cache_cc", True, "remember the outcome of every motion check"),
        _bool("heuristics", heuristics, "order the search with the cost-to-go heuristic"),
        _bool("extended_fmt", True, "keep adding samples when the first batch holds no solution"),
        _float("free_space_volume", None, 0.0, None, "free-space volume used for the connection radius; "
               "default: OMPL's (the whole state space's measure)", low_inclusive=False),
        _FMT_LENGTH,
    )


def _fmt_setters(k_name: str) -> dict[str, str]:
    return {"num_samples": "NumSamples", "radius_multiplier": "RadiusMultiplier", k_name: "NearestK",
            "cache_cc": "CacheCC", "heuristics": "Heuristics", "extended_fmt": "ExtendedFMT",
            "free_space_volume": "FreeSpaceVolume"}


_BORDER = _float("border_fraction", 0.9, 0.0, 1.0, "share of expansions that start from border cells")
_FAILED_FACTOR = _float("failed_expansion_score_factor", 0.5, 0.0, 1.0,
                        "factor applied to a cell's score when an expansion from it fails", low_inclusive=False)


def _min_valid(default: float) -> ParamSpec:
    return _float("min_valid_path_fraction", default, 0.0, 1.0, "smallest valid fraction of a motion that is "
                  "kept (never used here: the exact motion check accepts or rejects a motion whole)",
                  low_inclusive=False)


_KPIECE_SETTERS = {"range": "Range", "goal_bias": "GoalBias", "border_fraction": "BorderFraction",
                   "failed_expansion_score_factor": "FailedExpansionCellScoreFactor",
                   "min_valid_path_fraction": "MinValidPathFraction"}

OMPL_PLANNERS: dict[str, OmplPlannerInfo] = {info.name: info for info in (
    OmplPlannerInfo("rrt", "RRT", False, False, (_RANGE, _GOAL_BIAS, _INTERMEDIATE),
                    {"range": "Range", "goal_bias": "GoalBias", "intermediate_states": "IntermediateStates"},
                    "rapidly-exploring random tree"),
    OmplPlannerInfo("rrtconnect", "RRTConnect", False, False, (_RANGE, _INTERMEDIATE),
                    {"range": "Range", "intermediate_states": "IntermediateStates"},
                    "two RRTs, from start and goal, that try to connect"),
    OmplPlannerInfo("rrtstar", "RRTstar", True, True,
                    _rrtstar_params(pruning=False, informed=False, ordered=False, batch=1), _RRTSTAR_SETTERS,
                    "RRT with rewiring: asymptotically optimal"),
    OmplPlannerInfo("informedrrtstar", "InformedRRTstar", True, True,
                    _rrtstar_params(pruning=True, informed=True, ordered=False, batch=1), _RRTSTAR_SETTERS,
                    "RRT* that samples only where a better path can lie"),
    OmplPlannerInfo("sorrtstar", "SORRTstar", True, True,
                    _rrtstar_params(pruning=True, informed=True, ordered=True, batch=100), _RRTSTAR_SETTERS,
                    "informed RRT* with batches of samples ordered by heuristic cost"),
    OmplPlannerInfo("prm", "PRM", False, True,
                    (_int("max_nearest_neighbors", 10, 1, 1000, "neighbours tried per new milestone"), _PRM_LENGTH),
                    {"max_nearest_neighbors": "MaxNearestNeighbors"}, "probabilistic roadmap"),
    OmplPlannerInfo("prmstar", "PRMstar", True, True, (_PRM_LENGTH,), {},
                    "PRM whose neighbour count grows with the roadmap: asymptotically optimal"),
    OmplPlannerInfo("bitstar", "BITstar", True, True, (
        _float("rewire_factor", 1.1, 1.0, 3.0, "scales the connection radius (or k)"),
        _int("samples_per_batch", 100, 1, 1000000, "states added per batch"),
        _bool("use_k_nearest", True, "connect to the k nearest instead of a radius"),
        _bool("use_graph_pruning", True, "prune the graph when the solution improves"),
        _float("prune_threshold_as_fractional_cost_change", 0.05, 0.0, 1.0,
               "relative cost improvement that triggers pruning"),
        # delay_rewiring_to_first_solution and use_strict_queue_ordering are left out:
        # 2.0.1 says "this option no longer has any effect" when they are touched
        _bool("use_just_in_time_sampling", False, "sample only as the search needs states"),
        _bool("drop_unconnected_samples_on_prune", False, "discard unconnected samples when pruning"),
        _bool("stop_on_each_solution_improvement", False, "return after every improvement"),
        _bool("find_approximate_solutions", False, "report the nearest approach when no path is found"),
        _OBJECTIVE,
    ), {"rewire_factor": "RewireFactor", "samples_per_batch": "SamplesPerBatch", "use_k_nearest": "UseKNearest",
        "use_graph_pruning": "Pruning", "prune_threshold_as_fractional_cost_change": "PruneThresholdFraction",
        "use_just_in_time_sampling": "JustInTimeSampling", "drop_unconnected_samples_on_prune": "DropSamplesOnPrune",
        "stop_on_each_solution_improvement": "StopOnSolnImprovement",
        "find_approximate_solutions": "ConsiderApproximateSolutions"},
        "batch informed trees: ordered search over batches of samples"),
    OmplPlannerInfo("fmt", "FMT", True, False, _fmt_params(radius_multiplier=1.1, heuristics=False,
                                                           k_name="use_k_nearest"),
                    _fmt_setters("use_k_nearest"), "fast marching tree over a fixed batch of samples"),
    OmplPlannerInfo("bfmt", "BFMT", True, False, _fmt_params(radius_multiplier=1.0, heuristics=True,
                                                             k_name="nearest_k"),
                    _fmt_setters("nearest_k"), "bidirectional fast marching tree"),
    OmplPlannerInfo("kpiece1", "KPIECE1", False, False,
                    (_RANGE, _GOAL_BIAS, _BORDER, _FAILED_FACTOR, _min_valid(0.2)), _KPIECE_SETTERS,
                    "kinodynamic planning by interior-exterior cell exploration (one tree)"),
    OmplPlannerInfo("bkpiece1", "BKPIECE1", False, False,
                    (_RANGE, _BORDER, _FAILED_FACTOR, _min_valid(0.5)), _KPIECE_SETTERS,
                    "bidirectional KPIECE"),
    OmplPlannerInfo("lbkpiece1", "LBKPIECE1", False, False,
                    (_RANGE, _BORDER, _min_valid(0.5)), _KPIECE_SETTERS,
                    "lazy bidirectional KPIECE: checks motions only on a candidate path"),
    OmplPlannerInfo("aorrtc", "AORRTC", True, True, (_RANGE, _AORRTC_LENGTH), {"range": "Range"},
                    "asymptotically optimal RRT-Connect", reports_graph=False,
                    honours_threshold=False, resumable=False),
)}

# Planners whose path is the same for the same seed, run after run, whatever
# the load (while they finish within the time limit).  Anytime planners are
# reproducible up to their first solution only; PRM and PRM* not at all.
REPRODUCIBLE = ("rrt", "rrtconnect", "fmt", "bfmt", "kpiece1", "bkpiece1", "lbkpiece1")
FIRST_SOLUTION_REPRODUCIBLE = ("rrtstar", "informedrrtstar", "sorrtstar", "bitstar", "aorrtc")
# PRM and PRM* grow their roadmap in a second thread: a Python termination condition
# deadlocks them, so an iteration budget cannot be applied (time only).
THREADED = ("prm", "prmstar")
# iterations per slice when an anytime planner improves under an iteration budget
# (the cost history is then sampled every this many iterations, not on the time grid)
ITERATION_SLICES = 20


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

    @property
    def reproducible(self) -> str:
        """Does the same seed give the same path: "yes"; "first solution" (anytime planners: the
        whole path too under an iteration budget, ``--iterations``); or "no"."""
        if self.name in REPRODUCIBLE:
            return "yes"
        return "first solution" if self.name in FIRST_SOLUTION_REPRODUCIBLE else "no"

    def get_params(self) -> dict[str, Any]:
        params = super().get_params()
        if params.get("informed_sampling") and params.get("sample_rejection"):
            raise ParameterError(f"{self.name}: informed_sampling and sample_rejection cannot both be true "
                                 "(OMPL refuses the combination)")
        if params.get("pruned_measure") and not (params.get("informed_sampling") and params.get("tree_pruning")):
            raise ParameterError(f"{self.name}: pruned_measure needs informed_sampling and tree_pruning")
        if params.get("ordered_sampling") and not (params.get("informed_sampling") or params.get("sample_rejection")):
            raise ParameterError(f"{self.name}: ordered_sampling needs informed_sampling or sample_rejection "
                                 "(OMPL 2.0.1 crashes without one)")
        return params

    def plan(self, problem: Problem, budget: Budget, *, seed: int | None = None) -> PlanResult:
        self.get_params()  # misuse raises here, in the caller's process
        if in_worker():
            return _solve_here(self.info, self.get_params(), problem, budget, seed)
        return run_isolated(self, problem, budget, seed)


def ompl_seed(seed: int) -> int:
    """The seed handed to ``ou.RNG.setSeed``: a positive 32-bit number (OMPL reads 0 as "pick one")."""
    return int(seed) % (2**32 - 1) + 1


# --------------------------------------------------------------------------- the run itself

@dataclass
class _Scene:
    """The OMPL objects of one run (space, problem, checkers, objective), kept together."""

    ob: Any
    space: Any
    si: Any
    pdef: Any
    objective: Any
    state_checker: Any
    motion_checker: Any


def _build_scene(problem: Problem, checker: ValidityChecker, objective_name: str) -> _Scene:
    from ompl import base as ob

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
    objective = _make_objective(ob, si, world, objective_name)
    pdef.setOptimizationObjective(objective)
    return _Scene(ob, space, si, pdef, objective, state_checker, motion_checker)


def _solve_here(info: OmplPlannerInfo, params: dict[str, Any], problem: Problem, budget: Budget,
                seed: int | None) -> PlanResult:
    from ompl import geometric as og, util as ou

    ou.setLogLevel(ou.LOG_NONE)
    if seed is not None:
        ou.RNG.setSeed(ompl_seed(seed))
    clock_start = time.perf_counter()
    deadline = clock_start + budget.time_limit_s
    checker = ValidityChecker(problem.world)
    invalid = invalid_endpoint(checker.point_valid, problem)
    if invalid is not None:
        return _unsolved(invalid[0], clock_start, checker, params, invalid[1])

    objective_name = params.get("objective", "length")  # planners that do not optimize: length
    scene = _build_scene(problem, checker, objective_name)
    ob, pdef, objective = scene.ob, scene.pdef, scene.objective
    cost = _cost_function(problem.world, objective_name)
    # thresholds every path meets (return at the first solution) and none meets (optimise to the limit)
    first_threshold, never_threshold = (math.inf, 0.0) if objective_name == "length" else (-math.inf, math.inf)
    # A planner that ignores thresholds gets the unreachable one at once: its solutions are then
    # all "not optimized" and the problem keeps the cheapest first.
    objective.setCostThreshold(ob.Cost(first_threshold if info.honours_threshold else never_threshold))

    planner = getattr(og, info.class_name)(scene.si)
    _ALIVE.append(planner)  # AORRTC crashes if destroyed before setup(): never let it go
    defaults = {spec.name: spec.default for spec in info.params}
    for key, value in params.items():  # table order: the options others depend on come first
        setter = info.setters.get(key)
        # Only what differs from OMPL's default is set: a setter can switch other options
        # too (setFocusSearch flips four), and None / a range of 0 mean OMPL's own choice.
        if setter is not None and value != defaults[key]:
            getattr(planner, "set" + setter)(value)
    planner.setProblemDefinition(pdef)
    planner.setup()
    used = {key: (getattr(planner, "get" + info.setters[key])() if key in info.setters else value)
            for key, value in params.items()}

    # Stop at the first exact solution: the threshold does it for most planners; AORRTC
    # ignores thresholds, so the condition also ends when the problem holds an exact solution.
    until_first = ob.plannerOrTerminationCondition(
        ob.timedPlannerTerminationCondition(max(0.0, deadline - time.perf_counter())),
        ob.exactSolnPlannerTerminationCondition(pdef))
    status = _status(ob, planner.solve(until_first))
    first_solution_s = None
    first_cost = None
    path = None
    history = None
    stopped_by = "time"
    if status is Status.EXACT and pdef.hasExactSolution():
        first_solution_s = time.perf_counter() - clock_start
        path = _path_array(pdef.getSolutionPath())
        first_cost = cost(path)
        counted = budget.iterations is not None and info.name not in THREADED
        if info.anytime and counted:
            path, history, stopped_by = _improve_counted(
                planner, pdef, objective, ob, path, cost, objective_name, never_threshold, clock_start, deadline,
                budget.iterations, slices=1 if not info.resumable else ITERATION_SLICES,
                clear_between=info.honours_threshold)
        elif info.anytime and not info.resumable:
            path = _improve_once(planner, pdef, ob, path, cost, objective_name, deadline)
        elif info.anytime:
            path, history = _improve(planner, pdef, objective, ob, path, cost, objective_name,
                                     never_threshold, clock_start, deadline, first_solution_s,
                                     clear_between=info.honours_threshold)
    elif status is Status.EXACT:
        status = Status.ERROR  # said "exact" but holds no exact solution: trust neither
    message = ""
    if status is Status.APPROXIMATE:
        # the clock ran out before the goal was reached; OMPL's closest attempt is not a solution
        status = Status.TIMEOUT
        if pdef.hasSolution():
            end = _path_array(pdef.getSolutionPath())[-1]
            message = (f"time limit reached; OMPL's approximate solution ended "
                       f"{float(np.linalg.norm(end - problem.goal)):.3g} from the goal (not counted)")
    if status is Status.INVALID_GOAL:
        # the checker accepted the goal above, so this is the planner's failure (AORRTC does this)
        status, message = Status.ERROR, f"{info.class_name} answered 'invalid goal' for a goal the checker accepts"
    elapsed = time.perf_counter() - clock_start  # the planner's work ends here; the rest is bookkeeping
    planner_data = ob.PlannerData(scene.si)
    planner.getPlannerData(planner_data)
    graph_states = int(planner_data.numVertices()) if info.reports_graph else None
    # objective: None for planners that do not optimize (they stop at their first path)
    counted = budget.iterations is not None and info.name not in THREADED
    result = PlanResult(status=status, path=path if status is Status.EXACT else None, time_s=elapsed,
                        first_solution_s=first_solution_s, expanded=None, graph_states=graph_states,
                        collision_checks=checker.counts.total, params=used, message=message,
                        cost_history=history, objective=params.get("objective"))
    if info.anytime:
        result.first_solution_cost = first_cost
        result.cost_interval_s = PROGRESS_INTERVAL_S if history is not None and not counted else None
        result.cost_interval_iterations = (-(-budget.iterations // ITERATION_SLICES)
                                           if counted and info.resumable else None)
        result.stopped_by = stopped_by if first_solution_s is not None else "time"
    # Never destroyed: FMT and BFMT crash in their destructor with a Python objective, and
    # the run's process exits without tearing anything down (see toolkit.isolation).
    _ALIVE.extend((planner, planner_data, scene))
    return result


# OMPL objects of this process's run, kept until the process exits (see _solve_here)
_ALIVE: list[Any] = []


def progress_grid(time_limit_s: float) -> list[float]:
    """The times (s from the start of a run) at which an anytime planner's best cost is sampled.

    >>> progress_grid(0.2)
    [0.05, 0.1, 0.15, 0.2]
    """
    steps = int(time_limit_s / PROGRESS_INTERVAL_S + 1e-9)
    return [round(k * PROGRESS_INTERVAL_S, 9) for k in range(1, steps + 1)]


def _improve(planner, pdef, objective, ob, path: np.ndarray, cost, objective_name: str, never_threshold: float,
             clock_start: float, deadline: float, first_solution_s: float, *, clear_between: bool):
    """Resume an anytime planner in slices ending on the progress grid; return the best path and the history.

    history : [(grid time, best cost)] for every grid time up to the limit,
    the cost None before the first solution existed.  A sample is taken when
    the slice scheduled to end at its grid time returns.
    """
    better = (lambda a, b: a < b) if objective_name == "length" else (lambda a, b: a > b)
    best_cost = cost(path)
    limit = deadline - clock_start
    grid = progress_grid(limit)
    history: list[tuple[float, float | None]] = [(t, None) for t in grid if t < first_solution_s]
    pending = [t for t in grid if t >= first_solution_s]
    objective.setCostThreshold(ob.Cost(never_threshold))
    while pending:
        slice_s = clock_start + pending[0] - time.perf_counter()
        if slice_s > 0:
            path, best_cost = _resume(planner, pdef, ob, ob.timedPlannerTerminationCondition(slice_s),
                                      path, best_cost, cost, better, clear_between=clear_between)
        now = time.perf_counter() - clock_start
        while pending and pending[0] <= now + 1e-9:
            history.append((pending.pop(0), best_cost))
    return path, history


def _resume(planner, pdef, ob, condition, path: np.ndarray, best_cost, cost, better, *, clear_between: bool):
    """One more solve() under ``condition``; returns the better of the old and the new (path, cost)."""
    if clear_between:
        # else the first solution, which met the threshold, keeps sorting first; AORRTC
        # needs its solutions kept (it crashes resuming without them)
        pdef.clearSolutionPaths()
    status = _status(ob, planner.solve(condition))
    if status is Status.EXACT and pdef.hasExactSolution():
        candidate = _path_array(pdef.getSolutionPath())
        candidate_cost = cost(candidate)
        if better(candidate_cost, best_cost):
            return candidate, candidate_cost
    return path, best_cost


def _improve_counted(planner, pdef, objective, ob, path: np.ndarray, cost, objective_name: str,
                     never_threshold: float, clock_start: float, deadline: float, iterations: int, *,
                     slices: int, clear_between: bool):
    """Resume an anytime planner for ``iterations`` more iterations, in ``slices`` equal parts.

    An iteration is one look at the termination condition (the planner's own loop).
    The count, not the clock, ends each part, so the result is the same under any
    load; the time limit still stops everything (then ``stopped_by`` says "time").
    Returns (best path, [(seconds, best cost) after each part], stopped_by).
    """
    better = (lambda a, b: a < b) if objective_name == "length" else (lambda a, b: a > b)
    best_cost = cost(path)
    history: list[tuple[float, float | None]] = [(time.perf_counter() - clock_start, best_cost)]
    objective.setCostThreshold(ob.Cost(never_threshold))
    per_slice = [iterations // slices + (1 if k < iterations % slices else 0) for k in range(slices)]
    stopped_by = "iterations"
    for allowance in (n for n in per_slice if n > 0):
        counter = [0]

        def exhausted(allowance=allowance, counter=counter) -> bool:
            counter[0] += 1
            return counter[0] > allowance or time.perf_counter() >= deadline

        path, best_cost = _resume(planner, pdef, ob, ob.PlannerTerminationCondition(exhausted),
                                  path, best_cost, cost, better, clear_between=clear_between)
        history.append((time.perf_counter() - clock_start, best_cost))
        if time.perf_counter() >= deadline:
            stopped_by = "time"
            break
    return path, history, stopped_by


def _improve_once(planner, pdef, ob, path: np.ndarray, cost, objective_name: str, deadline: float) -> np.ndarray:
    """Resume a planner that cannot be resumed twice (AORRTC) once, to the limit; return the best path.

    AORRTC crashes in a solve() that follows a solve() stopped mid-search, so
    its best cost over time cannot be sampled (no ``cost_history``).
    """
    better = (lambda a, b: a < b) if objective_name == "length" else (lambda a, b: a > b)
    remaining = deadline - time.perf_counter()
    if remaining > 0:
        status = _status(ob, planner.solve(ob.timedPlannerTerminationCondition(remaining)))
        if status is Status.EXACT and pdef.hasExactSolution():
            candidate = _path_array(pdef.getSolutionPath())
            if better(cost(candidate), cost(path)):
                path = candidate
    return path


def _unsolved(status: Status, clock_start: float, checker: ValidityChecker, params: dict, message: str) -> PlanResult:
    return PlanResult(status=status, time_s=time.perf_counter() - clock_start,
                      collision_checks=checker.counts.total, params=params, message=message,
                      objective=params.get("objective"))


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


def _cost_function(world: World, objective_name: str):
    """The exact cost of a whole path under the objective (the metric the record reports)."""
    if objective_name == "length":
        return path_length
    return lambda points: path_clearance(world, points)


def _make_state_checker(ob, si, checker: ValidityChecker):
    return _checker_classes(ob)[0](si, checker)


def _make_motion_checker(ob, si, checker: ValidityChecker):
    return _checker_classes(ob)[1](si, checker)


@functools.cache
def _checker_classes(ob):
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

def _make_objective(ob, si, world: World, name: str):
    if name == "length":
        return ob.PathLengthOptimizationObjective(si)
    if name == "clearance":
        return _make_clearance_objective(ob, si, world)
    raise ParameterError(f"unknown objective {name!r}; objectives are {', '.join(OBJECTIVES)}")


def _make_clearance_objective(ob, si, world: World):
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


# --------------------------------------------------------------------------- simplification

# how often the deterministic shortcut / vertex-reduction pass is repeated at most
SIMPLIFY_ROUNDS = 5


def simplify_path(problem: Problem, path, *, objective: str = "length", smooth: bool = False,
                  seed: int | None = None) -> Simplification:
    """Run OMPL's PathSimplifier on ``path`` (n, 3) of any planner.

    Rounds of vertex reduction, shortcutting (between points anywhere along
    the path) and collapsing of close vertices, until a round changes nothing
    or after ``SIMPLIFY_ROUNDS``; then, if ``smooth``, B-spline smoothing.
    Every new motion is asked of the shared exact checker.  There is no time
    limit, so the outcome depends on the seed only.  Call it in a run's own
    process (it seeds OMPL there if no planner has).
    """
    from ompl import geometric as og, util as ou

    ou.setLogLevel(ou.LOG_NONE)
    if seed is not None:
        ou.RNG.setSeed(ompl_seed(seed))  # a no-op after an OMPL planner has seeded this process
    clock_start = time.perf_counter()
    checker = ValidityChecker(problem.world)
    scene = _build_scene(problem, checker, objective)
    ompl_path = og.PathGeometric(scene.si)
    for point in np.asarray(path, dtype=float).reshape(-1, 3):
        state = scene.space.allocState()
        for axis in range(3):
            state[axis] = float(point[axis])
        ompl_path.append(state)
    simplifier = og.PathSimplifier(scene.si, scene.pdef.getGoal(), scene.objective)
    rounds = 0
    for rounds in range(1, SIMPLIFY_ROUNDS + 1):
        changed = simplifier.reduceVertices(ompl_path)
        changed = simplifier.partialShortcutPath(ompl_path) or changed
        changed = simplifier.collapseCloseVertices(ompl_path) or changed
        if not changed:
            break
    if smooth and ompl_path.getStateCount() > 2:
        simplifier.smoothBSpline(ompl_path, 3, ompl_path.length() / 100.0)
    simplified = _path_array(ompl_path)
    elapsed = time.perf_counter() - clock_start
    _ALIVE.extend((simplifier, ompl_path, scene))  # as in _solve_here: never destroyed
    return Simplification(simplified, elapsed, checker.counts.total, rounds, smooth=smooth, objective=objective)


def ompl_getter_defaults(name: str) -> dict[str, Any]:
    """What OMPL's getters report for a fresh planner ``name``, before set-up (to check the table).

    (PRM reports 0 neighbours until set-up puts in its default, 10.)

    Builds OMPL objects and keeps them to the end of the process (AORRTC
    cannot be destroyed unconfigured): call it in a throwaway process.
    """
    from ompl import base as ob, geometric as og

    info = OMPL_PLANNERS[name]
    space = ob.RealVectorStateSpace(3)
    bounds = ob.RealVectorBounds(3)
    bounds.setLow(-1.0)
    bounds.setHigh(1.0)
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    planner = getattr(og, info.class_name)(si)
    _ALIVE.extend((planner, si, space))
    return {spec.name: getattr(planner, "get" + info.setters[spec.name])()
            for spec in info.params if spec.name in info.setters}


for _info in OMPL_PLANNERS.values():
    register(_info.name, lambda _info=_info, **params: OmplPlanner(_info, **params))
