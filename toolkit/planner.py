"""One planner interface for the A* and every OMPL planner, and the registry.

Modelled on OMPL's Planner / ProblemDefinition / PlannerStatus split and on
scikit-learn's estimator convention:

* ``Problem``: what to solve (a world: boundary, obstacles, rim, start, goal,
  tolerance).
* ``Budget``: how long it may take.  The budget is an argument of
  ``plan()``, not state of the planner.
* ``Planner.plan(problem, budget, *, seed=None) -> PlanResult``.  Outcomes are
  values (``Status``), never exceptions; exceptions mean misuse (an unknown or
  out-of-range parameter: ``ParameterError``).
* Constructors only store their keyword parameters; ``get_params()`` reads
  them back (with defaults filled in) for the benchmark record.

>>> from spherebench.planner import make_planner, planner_names
>>> 'astar' in planner_names() and 'rrtstar' in planner_names()
True
>>> make_planner('astar', step=0.25).get_params()['step']
0.25
"""

from __future__ import annotations

import enum
import functools
import time
from collections.abc import Callable
from dataclasses import KW_ONLY, dataclass, field
from typing import Any, ClassVar

import numpy as np

from spherebench.errors import ParameterError, did_you_mean
from spherebench.world import World, start_to_goal


class Status(str, enum.Enum):
    """How a planning run ended (the contract's ``status`` values)."""

    EXACT = "exact"
    APPROXIMATE = "approximate"
    TIMEOUT = "timeout"
    INFEASIBLE = "infeasible"
    INVALID_START = "invalid_start"
    INVALID_GOAL = "invalid_goal"
    ERROR = "error"

    def __str__(self) -> str:
        return self.value


@dataclass(frozen=True)
class Budget:
    """The resources a run may use.

    time_limit_s : wall-clock seconds (> 0), for every planner.
    iterations : optional work budget for anytime planners once they hold a
        solution: they stop improving after this many more iterations (or at the
        time limit, whichever comes first).  Work, unlike time, does not depend
        on the machine's load, so single-threaded anytime planners then give the
        same path for the same seed.  None: improve until the time limit.
    """

    time_limit_s: float = 1.0
    iterations: int | None = None

    def __post_init__(self):
        if not (
            isinstance(self.time_limit_s, (int, float)) and self.time_limit_s > 0 and np.isfinite(self.time_limit_s)
        ):
            raise ParameterError(f"time limit must be a finite number of seconds > 0, got {self.time_limit_s!r}")
        if self.iterations is not None and (
            isinstance(self.iterations, bool) or not isinstance(self.iterations, int) or self.iterations < 1
        ):
            raise ParameterError(f"iterations must be a whole number >= 1, got {self.iterations!r}")


@dataclass(frozen=True)
class Problem:
    """A planning query: the world, whose start, goal and tolerance it uses."""

    world: World

    @property
    def start(self) -> np.ndarray:
        return np.asarray(self.world.start, dtype=float)

    @property
    def goal(self) -> np.ndarray:
        return np.asarray(self.world.goal, dtype=float)

    @property
    def goal_tolerance(self) -> float:
        return self.world.goal_tolerance


def invalid_endpoint(point_valid: Callable[[Any], bool], problem: Problem) -> tuple[Status, str] | None:
    """(status, message) if the problem's start or goal is not a valid point, else None.

    The check every planner makes before it plans, so that all of them answer an
    impossible problem with the same status and words.
    """
    if not point_valid(problem.start):
        return Status.INVALID_START, "start is outside the boundary or inside an obstacle grown by the rim"
    if not point_valid(problem.goal):
        return Status.INVALID_GOAL, "goal is outside the boundary or inside an obstacle grown by the rim"
    return None


@dataclass
class Simplification:
    """A path after OMPL's PathSimplifier.

    path : (n, 3) float (the input when nothing changed).
    time_s : seconds spent simplifying (set-up included).
    collision_checks : point plus motion checks the simplifier asked.
    rounds : simplification rounds run.
    smooth, objective : how it was asked for (B-spline smoothing; what it kept low).
    """

    path: np.ndarray
    time_s: float
    collision_checks: int
    rounds: int
    smooth: bool = False
    objective: str = "length"


@dataclass
class PlanResult:
    """What one ``plan()`` call produced.

    path : (n, 3) float or None.  Present only for ``exact`` results; the first
        point is exactly the start, the last is within the goal tolerance.
    time_s : wall-clock seconds of the planner's own work for this run.  The
        lattice planners include building their checker; the OMPL planners
        exclude the set-up that depends only on the world and the
        configuration (the checker and the OMPL objects), which a process
        builds once and keeps between runs (``setup_s``).
    setup_s : seconds of that set-up, on the run that built it (None on the
        runs that reused it, and for planners without one).
    solve_time_s : seconds inside the search alone, OMPL's definition of a
        planner's time (the sum of its ``solve()`` calls; the A*'s search
        without building the checker), or None.
    first_solution_s : seconds from the same origin until the first valid
        solution existed, or None.
    expanded : lattice nodes expanded (A*) or None.
    graph_states : vertices in the planner's graph or tree (OMPL) or None.
    collision_checks : point plus motion checks the shared checker answered.
    cost_history : [(seconds, best cost)] for anytime planners, else None.
    objective : what the planner optimized ("length", "clearance"), None if nothing.
    first_solution_cost : the first solution's cost under ``objective`` (anytime planners).
    cost_interval_s, cost_interval_iterations : how ``cost_history`` was sampled
        (every so many seconds, or every so many iterations under an iteration budget).
    stopped_by : what ended an anytime planner's improvement: "time" or "iterations".
    generated, convergence_steps : lattice nodes pushed, and accurate-convergence
        moves taken (the A*).
    simplified : the path after OMPL's PathSimplifier, when the run asked for it.
    traceback : where a planner that raised was (``error`` results).
    """

    status: Status
    path: np.ndarray | None = None
    time_s: float = 0.0
    setup_s: float | None = None
    solve_time_s: float | None = None
    first_solution_s: float | None = None
    expanded: int | None = None
    graph_states: int | None = None
    collision_checks: int = 0
    params: dict[str, Any] = field(default_factory=dict)
    message: str = ""
    cost_history: list[tuple[float, float]] | None = None
    objective: str | None = None
    first_solution_cost: float | None = None
    cost_interval_s: float | None = None
    cost_interval_iterations: int | None = None
    stopped_by: str | None = None
    generated: int | None = None
    convergence_steps: int | None = None
    simplified: Simplification | None = None
    traceback: str | None = None

    @property
    def solved(self) -> bool:
        return self.status is Status.EXACT and self.path is not None


@dataclass(frozen=True)
class ParamSpec:
    """A declared planner parameter: name, default, accepted range, meaning (all but the first two by keyword)."""

    name: str
    default: Any
    _: KW_ONLY
    kind: type = float
    low: float | None = None
    high: float | None = None
    low_inclusive: bool = True
    doc: str = ""

    def check(self, value: Any, planner: str) -> Any:
        """Coerce ``value`` to this parameter's type or raise ``ParameterError``."""
        if value is None and self.default is None:
            return None
        if self.kind is bool:
            if isinstance(value, str) and value.lower() in ("true", "false", "1", "0"):
                return value.lower() in ("true", "1")
            if isinstance(value, bool):
                return value
            raise ParameterError(f"{planner}: parameter {self.name} must be true or false, got {value!r}")
        try:
            if isinstance(value, bool):
                raise ValueError
            coerced = self.kind(value)
            if self.kind is int and isinstance(value, float) and not value.is_integer():
                raise ValueError
        except (TypeError, ValueError):
            raise ParameterError(
                f"{planner}: parameter {self.name} must be {self.kind.__name__}, got {value!r}"
            ) from None
        if isinstance(coerced, float) and not np.isfinite(coerced):
            raise ParameterError(f"{planner}: parameter {self.name} must be finite, got {value!r}")
        if self.low is not None and (coerced < self.low or (coerced == self.low and not self.low_inclusive)):
            op = ">=" if self.low_inclusive else ">"
            raise ParameterError(f"{planner}: parameter {self.name} must be {op} {self.low}, got {value!r}")
        if self.high is not None and coerced > self.high:
            raise ParameterError(f"{planner}: parameter {self.name} must be <= {self.high}, got {value!r}")
        return coerced

    def describe_range(self) -> str:
        lo = "" if self.low is None else f"{'[' if self.low_inclusive else '('}{self.low:g}"
        hi = "" if self.high is None else f"{self.high:g}]"
        if self.kind is bool:
            return "true|false"
        if not lo and not hi:
            return "any"
        return f"{lo or '(-inf'}, {hi or 'inf)'}"


class Planner:
    """Base class of every registered planner.

    Subclasses set ``name``, ``PARAMS`` (a tuple of ``ParamSpec``) and the
    capability flags, and implement ``plan``; a planner whose parameters can
    be wrong for one problem only (a tolerance above the world's) also
    overrides ``check_problem``, so a benchmark refuses them before any run.
    """

    name: ClassVar[str] = "planner"
    PARAMS: ClassVar[tuple[ParamSpec, ...]] = ()
    # capability flags, read by benchmarks and ``bench planners`` instead of planner names
    asymptotically_optimal: ClassVar[bool] = False
    anytime: ClassVar[bool] = False
    # does the same seed give the same path: "yes", "first solution" (anytime planners: the whole
    # path too under an iteration budget) or "no"
    reproducible: ClassVar[str] = "yes"
    # plans in more than one thread, so an iteration budget cannot make it reproducible
    threaded: ClassVar[bool] = False
    # draws random numbers: a different seed gives a different path (False: deterministic, seed unused)
    uses_seed: ClassVar[bool] = True

    def __init_subclass__(cls, **kwargs: Any):
        super().__init_subclass__(**kwargs)
        if "plan" in cls.__dict__:
            cls.plan = _answering_trivial_problems(cls.__dict__["plan"])  # type: ignore[method-assign]

    def __init__(self, **params: Any):
        self.params = dict(params)

    def get_params(self) -> dict[str, Any]:
        """Every declared parameter, validated, with defaults filled in."""
        known = {spec.name: spec for spec in self.PARAMS}
        for key in self.params:
            if key not in known:
                allowed = ", ".join(known) or "none"
                raise ParameterError(
                    f"{self.name}: unknown parameter {key!r}{did_you_mean(key, known)}; its parameters are {allowed}"
                )
        return {spec.name: spec.check(self.params.get(spec.name, spec.default), self.name) for spec in self.PARAMS}

    def check_problem(self, problem: Problem) -> dict[str, Any]:
        """The parameters for ``problem``, or ``ParameterError`` if they cannot serve it."""
        return self.get_params()

    def warnings(self, problem: Problem) -> list[str]:
        """What the user should know about these parameters on ``problem`` (it still plans)."""
        return []

    def plan(self, problem: Problem, budget: Budget, *, seed: int | None = None) -> PlanResult:
        raise NotImplementedError

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.params.items())
        return f"{type(self).__name__}({args})"


def trivial_problem(problem: Problem) -> str:
    """Why ``problem`` needs no planning (its start is a valid point within the goal tolerance), or "".

    Such a problem is answered by the one-point path ``[start]``: it starts
    exactly at the start and ends within the tolerance of the goal, which is all
    the path rule asks (``spherebench.geometry.check_path``).
    """
    from spherebench.geometry import point_valid  # the closed form, as check_path judges the answer

    world = problem.world
    distance = start_to_goal(world)  # as check_path measures a path's miss, so that the answer is accepted
    if not distance <= world.goal_tolerance or not point_valid(world, problem.start):
        return ""
    if not point_valid(world, problem.goal):
        return ""  # the planner answers invalid_goal, as for any problem
    return (
        f"the start is {distance:.6g} from the goal, within goal_tolerance {world.goal_tolerance:g}: "
        "the one-point path [start] answers it (the planner was not called)"
    )


def _answering_trivial_problems(plan: Callable[..., PlanResult]) -> Callable[..., PlanResult]:
    """``plan``, but a problem whose start is already within the goal tolerance gets ``[start]`` at once.

    Installed on every subclass's ``plan`` by ``Planner.__init_subclass__``, so that the A*, the OMPL
    planners, any registered planner and every wrapper answer such a problem alike: status exact,
    length 0, no checks, without starting the search (some would wander away and back).
    """

    @functools.wraps(plan)
    def wrapper(self: Planner, problem: Problem, budget: Budget, *, seed: int | None = None) -> PlanResult:
        reason = trivial_problem(problem)
        if not reason:
            return plan(self, problem, budget, seed=seed)
        clock = time.perf_counter()
        params = self.check_problem(problem)  # misuse is still refused
        return PlanResult(
            Status.EXACT,
            path=problem.start.reshape(1, 3).copy(),
            time_s=time.perf_counter() - clock,
            first_solution_s=0.0,
            params=params,
            message=reason,
        )

    return wrapper


# --------------------------------------------------------------------------- registry

# The registry is filled from above: a package of planners calls ``register`` when it is
# imported, and names itself under the entry-point group ``spherebench.planners`` so that
# the registry can import it on first use (the toolkit never imports a planner package by name).
ENTRY_POINT_GROUP = "spherebench.planners"
_REGISTRY: dict[str, Callable[..., Planner]] = {}
_entry_points_loaded = False


def register(name: str, factory: Callable[..., Planner]) -> None:
    """Make ``factory(**params)`` available as planner ``name``."""
    _REGISTRY[name] = factory


def _load_entry_points() -> None:
    """Import every installed planner package (entry-point group ``spherebench.planners``) once."""
    global _entry_points_loaded
    if _entry_points_loaded:
        return
    _entry_points_loaded = True
    from importlib.metadata import entry_points

    for entry in entry_points(group=ENTRY_POINT_GROUP):
        entry.load()


def planner_names() -> list[str]:
    """Registered planner names, in registration order (the A* first, then OMPL's)."""
    _load_entry_points()
    return list(_REGISTRY)


def make_planner(name: str, **params: Any) -> Planner:
    """Build the registered planner ``name`` with ``params``; unknown names raise ParameterError."""
    _load_entry_points()
    if name not in _REGISTRY:
        raise ParameterError(
            f"unknown planner {name!r}{did_you_mean(name, _REGISTRY)}; known planners: {', '.join(_REGISTRY)}"
        )
    return _REGISTRY[name](**params)
