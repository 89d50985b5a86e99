"""OMPL's geometric planners behind the toolkit's planner interface: the adapter.

This is the only module that imports ``ompl``.  It registers and runs the
planners declared in ``spherebench.planners.ompl.table`` (re-exported here with their
capability lists), runs OMPL's ``PathSimplifier`` on any planner's path
(``simplify_path``), and lets the speed suite run and time the real code path
phase by phase (``solve_here``, ``PHASES``).  Its helpers import no OMPL: the
OMPL objects of a run (space, callbacks, objectives) are built by
``spherebench.planners.ompl.scene`` from the ``ompl.base`` module handed to it, and an
anytime planner's improvement is cut into slices by ``spherebench.planners.ompl.improve``.

Set-up.  The checker and the OMPL objects that depend only on the world and
the configuration (state space, ``SpaceInformation`` with the callbacks,
problem definition and objective, and the planner where it is kept) are built
once per (world, configuration) in a process and kept between runs, as OMPL's
Benchmark does (``_setup_for``); the run that built them reports their seconds
as ``setup_s``.  Between runs the planner is cleared, replaced before the clock
or made anew on the clock, as its table entry says (``between_runs``: what
``clear()`` leaves behind differs by planner).

Timing.  ``time_s`` starts when the run starts (after the set-up) and ends
when the planner has finished; ``first_solution_s`` is when the first exact
solution existed, from the same start.  OMPL's anytime planners report a solution only when ``solve()``
returns, so an anytime planner is first run with a cost threshold every path
meets (it returns at its first solution: that instant is ``first_solution_s``)
and then resumed in slices with a threshold no path meets, its best cost
recorded after each (``cost_history``).  Other planners stop at their first
solution.

Seeding.  ``plan()`` runs the planner in a worker process (``spherebench.isolation``).
A set-up is built under ``SETUP_SEED``; each run calls ``ou.RNG.setSeed`` with
its seed before anything of the run draws (it reseeds the generator of every
new random generator), so earlier runs of the worker do not matter: a kept
set-up gives the path a fresh one gives.  What that promises is each
planner's ``reproducible`` flag.

Quirks of OMPL 2.0.1 and its bindings, found by probing each planner in a
child process, and what each required:

* ``solve()`` holds the GIL and OMPL objects cannot be pickled: runs happen in
  worker processes, which get plain data and build every OMPL object;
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
  differ from OMPL's defaults are set (a setter can switch other options);
* FMT and BFMT crash in their destructor with a Python objective: no OMPL
  object of a run is destroyed (the run's process exits instead);
* with a Python objective PRM's solution thread deadlocks, FMT finds no path
  and AORRTC measures by length anyway: the table gives them length only;
* a Python termination condition deadlocks PRM: only OMPL's own (timed,
  exact-solution, their "or") are used, and PRM and PRM* keep the clock under
  an iteration budget;
* a resumed anytime planner keeps its first, threshold-meeting solution first
  unless ``pdef.clearSolutionPaths()`` is called before each slice;
* planner specs and parameters cannot be read through the bindings: the
  table declares them (``ompl_getter_defaults`` lets a test compare);
* ``RNG.setSeed(0)`` means "pick a seed": seeds are mapped to 1 .. 2**32 - 1;
* the KPIECE family's 3-argument ``checkMotion``, the cost of building a
  callback class and the missing ``MaximizeMinClearanceObjective``: see
  ``spherebench.planners.ompl.scene``.
"""

from __future__ import annotations

import hashlib
import math
import pickle
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from spherebench.errors import ParameterError
from spherebench.isolation import in_worker, run_isolated
from spherebench.metrics import path_clearance, path_length
from spherebench.planner import (
    Budget,
    ParamSpec,
    Planner,
    PlanResult,
    Problem,
    Simplification,
    Status,
    invalid_endpoint,
    register,
)
from spherebench.planners.ompl.improve import (
    ITERATION_SLICES,
    PROGRESS_INTERVAL_S,
    SolveClock,
    improve,
    resumer,
    schedule,
)
from spherebench.planners.ompl.improve import progress_grid as progress_grid  # re-exported, as the table's names below
from spherebench.planners.ompl.scene import PHASES as PHASES
from spherebench.planners.ompl.scene import (
    PhaseClock,
    Scene,
    Validators,
    build_scene,
    checker_classes,
    path_array,
    status_of,
)
from spherebench.planners.ompl.table import FIRST_SOLUTION_REPRODUCIBLE as FIRST_SOLUTION_REPRODUCIBLE
from spherebench.planners.ompl.table import OBJECTIVES as OBJECTIVES
from spherebench.planners.ompl.table import OMPL_PLANNERS, OmplPlannerInfo
from spherebench.planners.ompl.table import REPRODUCIBLE as REPRODUCIBLE
from spherebench.planners.ompl.table import THREADED as THREADED
from spherebench.planners.ompl.table import ChoiceSpec as ChoiceSpec
from spherebench.validity import ValidityChecker
from spherebench.world import World


class OmplPlanner(Planner):
    """One OMPL geometric planner (``info``, its entry in the table, says which)."""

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
    def reproducible(self) -> str:  # type: ignore[override]
        """Does the same seed give the same path: "yes"; "first solution" (anytime planners: the
        whole path too under an iteration budget, ``--iterations``); or "no"."""
        return self.info.reproducible

    @property
    def threaded(self) -> bool:  # type: ignore[override]
        """Does it plan in a second thread (PRM, PRM*): then an iteration budget cannot apply."""
        return self.info.threaded

    def get_params(self) -> dict[str, Any]:
        params = super().get_params()
        if params.get("informed_sampling") and params.get("sample_rejection"):
            raise ParameterError(
                f"{self.name}: informed_sampling and sample_rejection cannot both be true "
                "(OMPL refuses the combination)"
            )
        if params.get("pruned_measure") and not (params.get("informed_sampling") and params.get("tree_pruning")):
            raise ParameterError(f"{self.name}: pruned_measure needs informed_sampling and tree_pruning")
        if params.get("ordered_sampling") and not (params.get("informed_sampling") or params.get("sample_rejection")):
            raise ParameterError(
                f"{self.name}: ordered_sampling needs informed_sampling or sample_rejection "
                "(OMPL 2.0.1 crashes without one)"
            )
        return params

    def plan(self, problem: Problem, budget: Budget, *, seed: int | None = None) -> PlanResult:
        self.get_params()  # misuse raises here, in the caller's process
        if in_worker():
            return _solve_here(self.info, self.get_params(), problem, budget, seed)
        return run_isolated(self, problem, budget, seed)


def solve_here(
    planner: OmplPlanner,
    problem: Problem,
    budget: Budget,
    *,
    seed: int | None = None,
    phases: dict[str, float] | None = None,
    validators: Validators | None = None,
    uninterrupted: bool = False,
    fresh: bool = False,
) -> PlanResult:
    """Plan in this process, on the code path a worker runs for ``planner.plan()``.

    The speed suite's way to observe the adapter itself (benchmarks/perf):

    phases : a dict that receives the seconds each phase took, keyed by the
        names of ``PHASES``, in that order: the set-up's phases when this call
        builds the set-up, then the run's (a run that ends early, e.g. at an
        invalid start, reports the phases it reached).
        Timing costs one clock read per phase, taken whether or not a dict
        is given.
    validators : ``(ob, si, checker) -> (state checker, motion validator)``
        used instead of the adapter's callbacks (which hand OMPL the
        checker's C functions), e.g. to time a naive integration; they
        should count their checks on ``checker.counts``.
    uninterrupted : run the planner as a plain OMPL loop would, the reference
        the tests compare the adapter's sampling with: under a time budget one
        ``solve()`` for the whole budget, optimising from the start (no stop at
        the first solution, no cost history, ``first_solution_s`` None); under
        an iteration budget the first solution, then all the iterations in one
        more ``solve()``.

    fresh : build a new set-up even if this process holds one for the same
        world and configuration (the set-up is otherwise kept between calls,
        as in a worker; the result's ``setup_s`` says whether this call built it).

    Every OMPL object of the run is kept to the end of the process (some
    cannot be destroyed): call it in a process that ends with ``os._exit``,
    as the workers do.
    """
    return _solve_here(
        planner.info,
        planner.get_params(),
        problem,
        budget,
        seed,
        phases=phases,
        validators=validators,
        uninterrupted=uninterrupted,
        fresh=fresh,
    )


def ompl_seed(seed: int) -> int:
    """The seed handed to ``ou.RNG.setSeed``: a positive 32-bit number (OMPL reads 0 as "pick one")."""
    return int(seed) % (2**32 - 1) + 1


def preload_ompl() -> None:
    """Import OMPL's modules and build the two callback classes in this process, before any run.

    The fork server calls it (``spherebench.planners.ompl.preload``) so that every worker
    inherits them instead of building them on its clock (about 0.15 ms of a
    fresh child's first solution).  No OMPL object is made, so no random
    generator exists yet and each run's ``RNG.setSeed`` still takes full effect.
    """
    import ompl.geometric  # noqa: F401  (imported here, not on a run's clock)
    import ompl.util  # noqa: F401
    from ompl import base as ob

    checker_classes(ob)


# --------------------------------------------------------------------------- the run itself


def _build_scene(problem: Problem, checker: ValidityChecker, objective_name: str, **options) -> Scene:
    """``spherebench.planners.ompl.scene.build_scene`` with ``ompl.base`` (the simplifier's and the tests' way in)."""
    from ompl import base as ob

    return build_scene(ob, problem, checker, objective_name, **options)


# What every set-up is built under: a set-up draws random numbers (the state space's default
# projection, KPIECE's, and the random generators a planner makes when it is built), and a fresh
# set-up must give each run what a kept one gives it, whatever the run's seed.
SETUP_SEED = 1


@dataclass(eq=False)
class _Setup:
    """The OMPL objects of one (world, configuration) in this process, built once and kept between runs."""

    info: OmplPlannerInfo
    params: dict[str, Any]
    key: tuple
    world: World
    fingerprint: bytes
    checker: ValidityChecker
    scene: Scene | None  # None: the start or the goal is invalid, every run answers so without planning
    planner: Any = None  # the planner object (kept, or the last run's for a planner made per run)
    used: dict[str, Any] | None = None  # the parameters as the planner reports them after set-up
    seconds: float = 0.0
    reported: bool = False  # setup_s goes with the first run on it only
    runs: int = 0  # runs made on it
    start: tuple[float, float, float] = (0.0, 0.0, 0.0)
    goal: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def make_planner(self, *, seeded: bool = False) -> Any:
        """A new planner object on the scene, its parameters set, ``setup()`` done (reads ``used`` once).

        ``seeded``: made under ``SETUP_SEED``, so that what it draws at random while it is built is
        the same every time (a planner kept between runs, or replaced before each).
        """
        from ompl import geometric as og
        from ompl import util as ou

        assert self.scene is not None
        if seeded:
            ou.RNG.setSeed(SETUP_SEED)
        info, params = self.info, self.params
        planner = getattr(og, info.class_name)(self.scene.si)
        _ALIVE.append(planner)  # AORRTC crashes if destroyed before setup(): never let it go
        defaults = {spec.name: spec.default for spec in info.params}
        for key, value in params.items():  # table order: the options others depend on come first
            setter = info.setters.get(key)
            # Only what differs from OMPL's default is set: a setter can switch other options
            # too (setFocusSearch flips four), and None / a range of 0 mean OMPL's own choice.
            if setter is not None and value != defaults[key]:
                getattr(planner, "set" + setter)(value)
        planner.setProblemDefinition(self.scene.pdef)
        planner.setup()
        if self.used is None:
            self.used = {
                key: (getattr(planner, "get" + info.setters[key])() if key in info.setters else value)
                for key, value in params.items()
            }
        return planner

    def prepare(self) -> None:
        """Before a run's clock starts: clear the kept planner, or replace the last run's (see ``between_runs``)."""
        if self.scene is None:
            return
        mode = self.info.between_runs
        if mode == "clear" or (mode == "replace" and self.runs == 0):
            # clear() also for a planner's first run, so that every run follows the same calls
            self.planner.clear()  # its graph or roadmap, sampler and query: gone
        elif mode == "replace":
            self._retire_planner()
            self.planner = self.make_planner(seeded=True)
        self.scene.pdef.clearSolutionPaths()

    def planner_for_run(self) -> Any:
        """On the run's clock, after its seed is set: the planner, made now if it must be (``between_runs``)."""
        self.runs += 1
        if self.info.between_runs == "new":
            self._retire_planner()
            self.planner = self.make_planner()
        return self.planner

    def _retire_planner(self) -> None:
        if self.planner is not None:
            self.planner.clear()  # frees the last run's tree; the object is kept (never destroyed)


# this process's set-up: one (world, configuration) at a time (a worker's runs come grouped by it)
_SETUP: _Setup | None = None


def _world_fingerprint(world: World) -> bytes:
    """What tells two worlds apart in a worker, where each run brings its own copy of the world."""
    return hashlib.sha256(pickle.dumps(world, protocol=pickle.HIGHEST_PROTOCOL)).digest()


def _setup_for(
    info: OmplPlannerInfo,
    params: dict[str, Any],
    problem: Problem,
    validators: Validators | None,
    phases: dict[str, float] | None,
    fresh: bool,
) -> _Setup:
    """The kept set-up of (world, configuration), or a new one (``fresh``: always new)."""
    global _SETUP
    key = (info.name, repr(sorted(params.items())), validators)
    kept = _SETUP
    if not fresh and kept is not None and kept.key == key:
        if kept.world is problem.world or kept.fingerprint == _world_fingerprint(problem.world):
            kept.world = problem.world  # the next run of a worker brings this copy again: no hashing then
            return kept
    from ompl import util as ou

    if kept is not None and kept.planner is not None:
        kept.planner.clear()  # its memory back; the object itself is kept (never destroyed)
    ou.RNG.setSeed(SETUP_SEED)
    clock = PhaseClock(phases)
    began = clock.last
    checker = ValidityChecker(problem.world)
    setup = _Setup(info, params, key, problem.world, _world_fingerprint(problem.world), checker, None)
    setup.start = tuple(float(v) for v in problem.start)  # type: ignore[assignment]
    setup.goal = tuple(float(v) for v in problem.goal)  # type: ignore[assignment]
    clock.mark("checker")
    if invalid_endpoint(checker.point_valid, problem) is None:
        objective_name = params.get("objective", "length")  # planners that do not optimize: length
        setup.scene = _build_scene(problem, checker, objective_name, validators=validators, clock=clock)
        if info.between_runs != "new":
            setup.planner = setup.make_planner(seeded=True)
        clock.mark("planner and its setup")
    setup.seconds = clock.last - began  # the sum of the set-up phases
    _ALIVE.append(setup)  # never destroyed (see _solve_here)
    _SETUP = setup
    return setup


def _solve_here(
    info: OmplPlannerInfo,
    params: dict[str, Any],
    problem: Problem,
    budget: Budget,
    seed: int | None,
    *,
    phases: dict[str, float] | None = None,
    validators: Validators | None = None,
    uninterrupted: bool = False,
    fresh: bool = False,
) -> PlanResult:
    from ompl import util as ou

    ou.setLogLevel(ou.LOG_NONE)
    setup = _setup_for(info, params, problem, validators, phases, fresh)
    setup_s = None if setup.reported else setup.seconds
    setup.reported = True

    # what the run needs that is not the planner's work, made before its clock starts
    checker = setup.checker
    counts = checker.counts
    objective_name = params.get("objective", "length")  # planners that do not optimize: length
    cost = _cost_function(problem.world, objective_name)
    # thresholds every path meets (return at the first solution) and none meets (optimise to the limit)
    first_threshold, never_threshold = (math.inf, 0.0) if objective_name == "length" else (-math.inf, math.inf)
    # A planner that ignores thresholds gets the unreachable one at once: its solutions are then
    # all "not optimized" and the problem keeps the cheapest first.
    stop_at_first = info.honours_threshold and not (uninterrupted and budget.iterations is None)
    whole_budget = uninterrupted and budget.iterations is None  # one solve() for the whole budget
    scene = setup.scene
    setup.prepare()

    # ---- the run: its clock starts here
    clock = PhaseClock(phases)
    clock_start = clock.last
    if seed is not None:
        ou.RNG.setSeed(ompl_seed(seed))
    deadline = clock_start + budget.time_limit_s
    counts.points = counts.motions = counts.clearances = 0  # this run's checks only
    # the checks every planner makes before it plans (counted), on the set-up's floats: the start,
    # then the goal if the start is valid
    start_valid = bool(checker.point_valid_xyz(*setup.start))
    goal_valid = start_valid and bool(checker.point_valid_xyz(*setup.goal))
    clock.mark("start and goal checks")
    if not goal_valid or scene is None:
        answers = iter((start_valid, goal_valid))  # what invalid_endpoint asks, in its order, answered above
        status, message = invalid_endpoint(lambda _point: next(answers), problem) or (
            Status.ERROR,
            "internal error: valid endpoints, but no scene was built for them",
        )
        result = _unsolved(status, clock_start, checker, params, message)
        result.setup_s = setup_s
        return result

    ob, pdef, objective = scene.ob, scene.pdef, scene.objective
    planner = setup.planner_for_run()
    objective.setCostThreshold(ob.Cost(first_threshold if stop_at_first else never_threshold))
    clock.mark("planner cleared or made")

    # Stop at the first exact solution: the threshold does it for most planners; AORRTC
    # ignores thresholds, so the condition also ends when the problem holds an exact solution.
    if whole_budget:
        until_first = ob.timedPlannerTerminationCondition(max(0.0, deadline - time.perf_counter()))
    else:
        until_first = ob.plannerOrTerminationCondition(
            ob.timedPlannerTerminationCondition(max(0.0, deadline - time.perf_counter())),
            ob.exactSolnPlannerTerminationCondition(pdef),
        )
    solving = SolveClock()
    answer = solving.solve(planner, until_first)
    solve_end = clock.mark("solve")
    improves = info.anytime and not whole_budget
    first_cost = None
    path = None
    history = None
    stopped_by = "time"
    counted = budget.iterations is not None and not info.threaded
    if improves:  # the status decides whether it goes on: part of the run's work
        status = status_of(ob, answer)
        solved = status is Status.EXACT and pdef.hasExactSolution()
    if improves and solved:
        path = path_array(pdef.getSolutionPath())
        first_cost = cost(path)
        objective.setCostThreshold(ob.Cost(never_threshold))  # optimise to the limit (AORRTC's already is)
        slices = schedule(
            budget.iterations,
            threaded=info.threaded,
            resumable=info.resumable and not uninterrupted,
            clock_start=clock_start,
            deadline=deadline,
            first_solution_s=solve_end - clock_start,
            first_cost=first_cost,
        )
        better = (lambda a, b: a < b) if objective_name == "length" else (lambda a, b: a > b)
        path, history, stopped_by = improve(
            slices,
            resumer(planner, scene, cost, solving, clear_between=info.honours_threshold),
            path,
            first_cost,
            better,
        )
    # the planner's work ends here; the rest (reading the status and the path) is bookkeeping
    elapsed = clock.mark("improvement") - clock_start
    if not improves:
        status = status_of(ob, answer)
        solved = status is Status.EXACT and pdef.hasExactSolution()
    first_solution_s = None if whole_budget or not solved else solve_end - clock_start
    used = dict(setup.used or params)  # read back from the planner once, at its first set-up
    if solved and path is None:
        path = path_array(pdef.getSolutionPath())
        first_cost = cost(path)
    if status is Status.EXACT and not solved:
        status = Status.ERROR  # said "exact" but holds no exact solution: trust neither
    message = ""
    if status is Status.APPROXIMATE:
        # the clock ran out before the goal was reached; OMPL's closest attempt is not a solution
        status = Status.TIMEOUT
        if pdef.hasSolution():
            end = path_array(pdef.getSolutionPath())[-1]
            message = (
                f"time limit reached; OMPL's approximate solution ended "
                f"{float(np.linalg.norm(end - problem.goal)):.3g} from the goal (not counted)"
            )
    if status is Status.INVALID_GOAL:
        # the checker accepted the goal above, so this is the planner's failure (AORRTC does this)
        status, message = Status.ERROR, f"{info.class_name} answered 'invalid goal' for a goal the checker accepts"
    planner_data = ob.PlannerData(scene.si)
    planner.getPlannerData(planner_data)
    graph_states = int(planner_data.numVertices()) if info.reports_graph else None
    # objective: None for planners that do not optimize (they stop at their first path)
    result = PlanResult(
        status=status,
        path=path if status is Status.EXACT else None,
        time_s=elapsed,
        solve_time_s=solving.seconds,
        first_solution_s=first_solution_s,
        expanded=None,
        graph_states=graph_states,
        collision_checks=checker.counts.total,
        params=used,
        message=message,
        cost_history=history,
        objective=params.get("objective"),
    )
    if info.anytime:
        result.first_solution_cost = first_cost
        result.cost_interval_s = PROGRESS_INTERVAL_S if history is not None and not counted else None
        result.cost_interval_iterations = (
            -(-budget.iterations // ITERATION_SLICES)
            if budget.iterations is not None and counted and info.resumable
            else None
        )
        result.stopped_by = stopped_by if first_solution_s is not None else "time"
    result.setup_s = setup_s
    # Never destroyed (the planner and the scene are kept with the set-up): FMT and BFMT crash in
    # their destructor with a Python objective, and the run's process exits without tearing
    # anything down (see spherebench.isolation).
    _ALIVE.append(planner_data)
    clock.mark("records")
    return result


# OMPL objects of this process's runs, kept until the process exits (see _solve_here)
_ALIVE: list[Any] = []


# --------------------------------------------------------------------------- helpers


def _unsolved(status: Status, clock_start: float, checker: ValidityChecker, params: dict, message: str) -> PlanResult:
    return PlanResult(
        status=status,
        time_s=time.perf_counter() - clock_start,
        collision_checks=checker.counts.total,
        params=params,
        message=message,
        objective=params.get("objective"),
    )


def _cost_function(world: World, objective_name: str):
    """The exact cost of a whole path under the objective (the metric the record reports)."""
    if objective_name == "length":
        return path_length
    return lambda points: path_clearance(world, points)


# --------------------------------------------------------------------------- simplification

# how often the deterministic shortcut / vertex-reduction pass is repeated at most
SIMPLIFY_ROUNDS = 5


def simplify_path(
    problem: Problem, path, *, objective: str = "length", smooth: bool = False, seed: int | None = None
) -> Simplification:
    """Run OMPL's PathSimplifier on ``path`` (n, 3) of any planner.

    Rounds of vertex reduction, shortcutting (between points anywhere along
    the path) and collapsing of close vertices, until a round changes nothing
    or after ``SIMPLIFY_ROUNDS``; then, if ``smooth``, B-spline smoothing.
    Every new motion is asked of the shared exact checker.  There is no time
    limit, so the outcome depends on the seed only.  Call it in a run's own
    process (it seeds OMPL there if no planner has).
    """
    from ompl import geometric as og
    from ompl import util as ou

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
    while rounds < SIMPLIFY_ROUNDS:
        rounds += 1
        changed = simplifier.reduceVertices(ompl_path)
        changed = simplifier.partialShortcutPath(ompl_path) or changed
        changed = simplifier.collapseCloseVertices(ompl_path) or changed
        if not changed:
            break
    if smooth and ompl_path.getStateCount() > 2:
        simplifier.smoothBSpline(ompl_path, 3, ompl_path.length() / 100.0)
    simplified = path_array(ompl_path)
    elapsed = time.perf_counter() - clock_start
    _ALIVE.extend((simplifier, ompl_path, scene))  # as in _solve_here: never destroyed
    return Simplification(simplified, elapsed, checker.counts.total, rounds, smooth=smooth, objective=objective)


def ompl_getter_defaults(name: str) -> dict[str, Any]:
    """What OMPL's getters report for a fresh planner ``name``, before set-up (to check the table).

    (PRM reports 0 neighbours until set-up puts in its default, 10.)

    Builds OMPL objects and keeps them to the end of the process (AORRTC
    cannot be destroyed unconfigured): call it in a throwaway process.
    """
    from ompl import base as ob
    from ompl import geometric as og

    info = OMPL_PLANNERS[name]
    space = ob.RealVectorStateSpace(3)
    bounds = ob.RealVectorBounds(3)
    bounds.setLow(-1.0)
    bounds.setHigh(1.0)
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    planner = getattr(og, info.class_name)(si)
    _ALIVE.extend((planner, si, space))
    return {
        spec.name: getattr(planner, "get" + info.setters[spec.name])()
        for spec in info.params
        if spec.name in info.setters
    }


for _info in OMPL_PLANNERS.values():
    register(_info.name, lambda _info=_info, **params: OmplPlanner(_info, **params))
