"""Run planners on worlds, repeatedly and seeded, and collect contract records.

``run_benchmark`` is the pure function behind ``bench run``: it takes loaded
worlds and planner names, runs every (world, planner, run) in a worker
process (``toolkit.isolation``), re-proves every returned path with the
closed-form rule (``toolkit.geometry.check_path``), computes the metrics and
returns the records.  Nothing here prints or writes files.

With ``cluster`` (``benchmarks.cluster``: ``bench run --scheduler``) the runs
go to a Dask cluster instead, where each still runs in a worker process of
``toolkit.isolation`` on the Dask worker's machine; the results come back here
and become records here, re-proven exactly as local ones.  Each record names
the host that ran it.

Seeds: run r of a benchmark seeded K uses seed K + r for every planner on every
world, so all planners see the same random stream index per run.

The same rules for every planner: the same time limit, the same goal
tolerance (the world's), one checker type and one count of collision checks
(each planner builds its own ``ValidityChecker``), the same objective where a
planner optimizes one (``objective``), and, with ``simplify``, the same
OMPL PathSimplifier pass on every planner's path, the A*'s included, run in
the run's own process (``SimplifyingPlanner``) and re-proven like the raw path.

With ``sensing`` (``bench run --sensing R``) each run is a robot that discovers
the obstacles as it moves and replans (``benchmarks.sensing``, the loop in the
run's worker); its record's path is the travelled path, re-proven like any.
"""

from __future__ import annotations

import platform
import time
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from multiprocessing.connection import wait
from typing import Any, Protocol

import planners as _shipped_planners  # noqa: F401  (importing it registers the planners Spherebench ships)
from benchmarks import sensing_runs as sensing_mode
from benchmarks.sensing import SensingOptions, SensingPlanner
from toolkit.errors import UsageError
from toolkit.geometry import check_path
from toolkit.isolation import RunningPlan, in_worker, run_isolated, start_isolated
from toolkit.metrics import goal_distance, mean_state_clearance, path_clearance, path_length
from toolkit.planner import Budget, ParamSpec, Planner, PlanResult, Problem, Simplification, Status, make_planner
from toolkit.world import World

DEFAULT_PLANNERS = ("astar", "astar-w1", "rrtstar", "prm", "rrtconnect")
# the ``host`` of a record run here
_HOST = platform.node()


@dataclass(frozen=True)
class SimplifyOptions:
    """``--simplify``: OMPL's PathSimplifier on every path; ``smooth`` adds B-spline smoothing."""

    smooth: bool = False


class SimplifyingPlanner(Planner):
    """A planner whose path is then simplified by OMPL's PathSimplifier, in the same process.

    ``plan`` returns the inner planner's result untouched (its path, times and
    counts are the planner's own) with the simplification in ``simplified``.
    The simplifier is seeded with the run's seed and has no time limit, so its
    outcome depends on the path and the seed only.  The runner re-proves the
    simplified path before recording it.
    """

    def __init__(self, planner: Planner, *, objective: str = "length", smooth: bool = False):
        super().__init__()
        self.planner = planner
        self.objective = objective
        self.smooth = smooth

    @property
    def name(self) -> str:  # type: ignore[override]
        return self.planner.name

    def get_params(self) -> dict[str, Any]:
        return self.planner.get_params()

    def plan(self, problem: Problem, budget: Budget, *, seed: int | None = None) -> PlanResult:
        if not in_worker():
            return run_isolated(self, problem, budget, seed)  # plan and simplify in one worker
        from planners.ompl import simplify_path

        result = self.planner.plan(problem, budget, seed=seed)
        if result.status is Status.EXACT and result.path is not None:
            result.simplified = simplify_path(
                problem, result.path, objective=self.objective, smooth=self.smooth, seed=seed
            )
        return result


def objective_spec(planner: str) -> ParamSpec | None:
    """The planner's ``objective`` parameter, or None if it optimizes nothing (A*, RRT, KPIECE...)."""
    return next((spec for spec in make_planner(planner).PARAMS if spec.name == "objective"), None)


def with_objective(
    planner: str, params: dict[str, Any], objective: str | None, source: str = "--param"
) -> dict[str, Any]:
    """``params`` with the benchmark's objective set where the planner can optimize it.

    A planner without an objective ignores it (it is recorded as null); one
    that optimizes length only keeps length (recorded as such).  An explicit
    parameter that contradicts ``objective`` is a UsageError.
    """
    spec = objective_spec(planner) if objective is not None else None
    if spec is None or objective not in getattr(spec, "choices", (objective,)):
        return params
    if params.get("objective", objective) != objective:
        raise UsageError(f"{source}: {planner}.objective={params['objective']} contradicts --objective {objective}")
    return {**params, "objective": objective}


@dataclass(frozen=True)
class WorldEntry:
    """A loaded world and the file it came from (None when built in code)."""

    world: World
    file: str | None = None


@dataclass(frozen=True)
class RunSpec:
    """One run to do: which world, which planner with which parameters, which seed."""

    world: WorldEntry
    planner: str
    params: dict[str, Any]
    run: int
    seed: int
    objective: str | None = None
    simplify: SimplifyOptions | None = None
    sensing: SensingOptions | None = None

    def make_planner(self) -> Planner:
        """The planner this run uses (parameters only: it is pickled into the run's process)."""
        planner = make_planner(self.planner, **self.params)
        if self.sensing is not None:
            if self.simplify is not None:
                raise UsageError("--simplify: not with --sensing (the record's path is the path the robot travelled)")
            return SensingPlanner(planner, self.sensing)
        if self.simplify is None:
            return planner
        return SimplifyingPlanner(
            planner, objective=self.objective or self.params.get("objective", "length"), smooth=self.simplify.smooth
        )

    @property
    def key(self) -> tuple[str, str, int]:
        return (self.world.world.name, self.planner, self.run)


class Dispatcher(Protocol):
    """Where runs go instead of local workers (``benchmarks.cluster.client.ClusterSession``).

    ``dispatch(specs, budget)`` yields ``(index into specs, PlanResult, host)``
    as runs finish, in any order; on GeneratorExit or KeyboardInterrupt it stops
    what it started.  The runner keeps the first result of each index.
    """

    def dispatch(self, specs: list[RunSpec], budget: Budget) -> Iterator[tuple[int, PlanResult, str]]: ...


@dataclass
class BenchmarkResult:
    """Records of the runs that finished, in plan order, and whether it was cut short."""

    records: list[dict[str, Any]] = field(default_factory=list)
    interrupted: bool = False
    not_run: int = 0


def planner_params(world: World, planner: str, overrides: dict[str, dict[str, Any]] | None) -> dict[str, Any]:
    """A planner's parameters for one world: the world file's ``planners`` entry, then overrides."""
    params = dict(world.planners.get(planner, {}))
    params.update((overrides or {}).get(planner, {}))
    return params


def plan_runs(
    worlds: Iterable[WorldEntry],
    planners: Iterable[str],
    *,
    runs: int,
    seed: int,
    overrides: dict[str, dict[str, Any]] | None = None,
    objective: str | None = None,
    simplify: SimplifyOptions | None = None,
    sensing: SensingOptions | None = None,
) -> list[RunSpec]:
    """Every run of the benchmark, world by world, planner by planner, run by run.

    ``objective`` None leaves each planner's own setting (length by default).
    """
    planners = list(planners)
    specs = []
    for entry in worlds:
        for name in planners:
            params = with_objective(
                name, planner_params(entry.world, name, overrides), objective, source=entry.file or "--param"
            )
            specs.extend(
                RunSpec(entry, name, params, run, seed + run, objective, simplify, sensing) for run in range(runs)
            )
    return specs


def run_benchmark(
    worlds: list[WorldEntry],
    planners: Iterable[str],
    *,
    runs: int = 10,
    time_limit_s: float = 1.0,
    seed: int = 1,
    jobs: int = 1,
    overrides: dict[str, dict[str, Any]] | None = None,
    objective: str | None = None,
    simplify: SimplifyOptions | None = None,
    iterations: int | None = None,
    skip: set[tuple[str, str, int]] | frozenset = frozenset(),
    on_record: Callable[[dict[str, Any], int, int], None] | None = None,
    cluster: Dispatcher | None = None,
    sensing: SensingOptions | None = None,
) -> BenchmarkResult:
    """Run the benchmark and return its records.

    ``jobs`` worker processes run at once (every run happens in a worker
    either way, seeded before its planner exists, so results do not depend on
    ``jobs`` beyond what the load changes: times, and what anytime planners
    reach within the limit).  ``skip`` holds (world,
    planner, run) keys already done (for resuming).  ``on_record(record,
    done, total)`` is called as each run finishes.  A KeyboardInterrupt stops
    the children and returns what finished, with ``interrupted`` set.
    ``cluster`` sends the runs there instead (``jobs`` is then unused).
    ``sensing`` makes every run a sensing run (``benchmarks.sensing``); each
    (world, planner) is first planned once on the whole world, for the
    records' ``full_knowledge_length``.
    """
    budget = Budget(time_limit_s, iterations)
    specs = [
        s
        for s in plan_runs(
            worlds,
            planners,
            runs=runs,
            seed=seed,
            overrides=overrides,
            objective=objective,
            simplify=simplify,
            sensing=sensing,
        )
        if s.key not in skip
    ]
    if sensing is not None:
        try:
            specs = sensing_mode.with_full_knowledge(specs, budget, jobs)
        except KeyboardInterrupt:
            return BenchmarkResult(interrupted=True, not_run=len(specs))
    if cluster is not None:
        return _run_dispatched(cluster, specs, budget, on_record)
    result = BenchmarkResult()
    finished: dict[int, dict[str, Any]] = {}
    running: dict[int, RunningPlan] = {}
    pending = list(enumerate(specs))
    pending.reverse()  # pop() from the end keeps plan order
    try:
        while pending or running:
            while pending and len(running) < max(1, jobs):
                index, spec = pending.pop()
                running[index] = start_isolated(spec.make_planner(), Problem(spec.world.world), budget, spec.seed)
            _wait_for_any(running.values())
            for index in [i for i, r in running.items() if r.done()]:
                plan_result = running.pop(index).result()
                record = make_record(specs[index], plan_result)
                finished[index] = record
                if on_record is not None:
                    on_record(record, len(finished), len(specs))
    except KeyboardInterrupt:
        for r in running.values():
            r.kill()
        result.interrupted = True
    result.records = [finished[i] for i in sorted(finished)]
    result.not_run = len(specs) - len(finished)
    return result


def _run_dispatched(
    cluster: Dispatcher,
    specs: list[RunSpec],
    budget: Budget,
    on_record: Callable[[dict[str, Any], int, int], None] | None,
) -> BenchmarkResult:
    """``run_benchmark`` through ``cluster``: each run recorded once, as its result comes back."""
    result = BenchmarkResult()
    finished: dict[int, dict[str, Any]] = {}
    stream = cluster.dispatch(specs, budget)
    try:
        for index, plan_result, host in stream:
            if index in finished:
                continue  # exactly once: the first result of a run is its record
            record = make_record(specs[index], plan_result, host=host)
            finished[index] = record
            if on_record is not None:
                on_record(record, len(finished), len(specs))
    except KeyboardInterrupt:
        result.interrupted = True
    finally:
        close = getattr(stream, "close", None)
        if close is not None:
            close()  # cancels what is still pending (a no-op once the stream has ended)
    result.records = [finished[i] for i in sorted(finished)]
    result.not_run = len(specs) - len(finished)
    return result


def _wait_for_any(running: Iterable[RunningPlan]) -> None:
    running = list(running)
    if not running:
        return
    soonest = min(r.limit_s - (time.monotonic() - r.started) for r in running)
    handles = [r.connection for r in running] + [r.process.sentinel for r in running]
    wait(handles, timeout=max(0.0, soonest) + 0.01)


def make_record(spec: RunSpec, plan: PlanResult, *, host: str | None = None) -> dict[str, Any]:
    """The contract's run record, after re-proving the path independently.

    A path that fails the closed-form check turns the run into ``error`` with
    the reason; it is never counted as solved.  A simplified path is re-proven
    the same way; one that fails is left out (``simplify_message`` says why)
    and the run keeps its raw path.  ``host`` is the machine that ran it (this one by default;
    ``""`` for a run that no machine answered for, recorded as null).
    """
    world = spec.world.world
    status = plan.status
    message = plan.message
    path = plan.path if status is Status.EXACT else None
    if status is Status.EXACT and path is None:
        status, message = Status.ERROR, "planner reported an exact solution but returned no path"
    if path is not None:
        verdict = check_path(world, path)
        if not verdict.valid:
            status, message, path = Status.ERROR, f"returned path failed the exact re-check: {verdict.reason}", None
    solved = status is Status.EXACT
    record = {
        "world": world.name,
        "planner": spec.planner,
        "params": _plain(plan.params or spec.params),
        "objective": plan.objective if plan.objective is not None else (plan.params or spec.params).get("objective"),
        "run": spec.run,
        "seed": spec.seed,
        "host": (_HOST if host is None else host) or None,  # "": no machine answered for the run
        "status": status.value,
        "solved": solved,
        "time_s": plan.time_s,
        "solve_time_s": plan.solve_time_s,
        "first_solution_s": plan.first_solution_s if solved else None,
        "first_solution_cost": _finite(plan.first_solution_cost) if solved else None,
        "path_length": path_length(path) if solved else None,
        "min_clearance": path_clearance(world, path) if solved else None,
        "mean_state_clearance": mean_state_clearance(world, path) if solved else None,
        "goal_distance": goal_distance(world, path) if solved else None,
        "expanded": plan.expanded,
        "graph_states": plan.graph_states,
        "collision_checks": plan.collision_checks,
        "waypoints": len(path) if solved else None,
        "message": message or None,
        "cost_interval_s": plan.cost_interval_s if solved else None,
        "cost_interval_iterations": plan.cost_interval_iterations if solved else None,
        "stopped_by": plan.stopped_by if solved else None,
        "cost_history": (
            [[float(t), _finite(c)] for t, c in plan.cost_history] if solved and plan.cost_history else None
        ),
        "path": path.tolist() if solved else None,
    }
    if spec.simplify is not None:
        record.update(_simplified_fields(world, plan.simplified if solved else None))
    if spec.sensing is not None:
        record.update(sensing_mode.record_fields(spec, plan, record))
    return record


def _simplified_fields(world: World, simplified: Simplification | None) -> dict[str, Any]:
    """The record's ``simplified_*`` fields: the simplified path re-proven, then measured."""
    fields: dict[str, Any] = {
        "simplified_path_length": None,
        "simplified_min_clearance": None,
        "simplified_waypoints": None,
        "simplify_time_s": None,
        "simplify_checks": None,
        "simplify_message": None,
        "simplified_path": None,
    }
    if simplified is None:
        return fields
    points = simplified.path
    fields["simplify_time_s"] = simplified.time_s
    fields["simplify_checks"] = simplified.collision_checks
    verdict = check_path(world, points)
    if not verdict.valid:
        fields["simplify_message"] = f"simplified path failed the exact re-check: {verdict.reason}"
        return fields
    fields.update(
        simplified_path_length=path_length(points),
        simplified_min_clearance=path_clearance(world, points),
        simplified_waypoints=len(points),
        simplified_path=points.tolist(),
    )
    return fields


def _finite(value: Any) -> float | None:
    """A float for the JSON file, or None (JSON has no infinities)."""
    if value is None:
        return None
    value = float(value)
    return value if value == value and abs(value) != float("inf") else None


def _plain(params: dict[str, Any]) -> dict[str, Any]:
    """Parameters as JSON-ready scalars (numpy floats become floats)."""
    out = {}
    for key, value in params.items():
        if hasattr(value, "item"):
            value = value.item()
        out[key] = value
    return out
