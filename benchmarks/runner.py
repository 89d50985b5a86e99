"""Run planners on worlds, repeatedly and seeded, and collect contract records.

``run_benchmark`` is the pure function behind ``bench run``: it takes loaded
worlds and planner names, runs every (world, planner, run) in its own child
process (``toolkit.isolation``), re-proves every returned path with the
closed-form rule (``toolkit.geometry.check_path``), computes the metrics and
returns the records.  Nothing here prints or writes files.

Seeds: run r of a benchmark seeded K uses seed K + r for every planner on every
world, so all planners see the same random stream index per run.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from multiprocessing.connection import wait
from typing import Any, Callable, Iterable

from toolkit.geometry import check_path
from toolkit.isolation import RunningPlan, start_isolated
from toolkit.metrics import goal_distance, path_clearance, path_length
from toolkit.planner import Budget, PlanResult, Problem, Status, make_planner
from toolkit.world import World

DEFAULT_PLANNERS = ("astar", "astar-w1", "rrtstar", "prm", "rrtconnect")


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

    @property
    def key(self) -> tuple[str, str, int]:
        return (self.world.world.name, self.planner, self.run)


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


def plan_runs(worlds: Iterable[WorldEntry], planners: Iterable[str], *, runs: int, seed: int,
              overrides: dict[str, dict[str, Any]] | None = None) -> list[RunSpec]:
    """Every run of the benchmark, world by world, planner by planner, run by run."""
    planners = list(planners)
    return [RunSpec(entry, name, planner_params(entry.world, name, overrides), run, seed + run)
            for entry in worlds for name in planners for run in range(runs)]


def run_benchmark(worlds: list[WorldEntry], planners: Iterable[str], *, runs: int = 10,
                  time_limit_s: float = 1.0, seed: int = 1, jobs: int = 1,
                  overrides: dict[str, dict[str, Any]] | None = None,
                  skip: set[tuple[str, str, int]] | frozenset = frozenset(),
                  on_record: Callable[[dict[str, Any], int, int], None] | None = None) -> BenchmarkResult:
    """Run the benchmark and return its records.

    ``jobs`` child processes run at once (each run is its own process either
    way, so results do not depend on ``jobs``).  ``skip`` holds (world,
    planner, run) keys already done (for resuming).  ``on_record(record,
    done, total)`` is called as each run finishes.  A KeyboardInterrupt stops
    the children and returns what finished, with ``interrupted`` set.
    """
    budget = Budget(time_limit_s)
    specs = [s for s in plan_runs(worlds, planners, runs=runs, seed=seed, overrides=overrides) if s.key not in skip]
    result = BenchmarkResult()
    finished: dict[int, dict[str, Any]] = {}
    running: dict[int, RunningPlan] = {}
    pending = list(enumerate(specs))
    pending.reverse()  # pop() from the end keeps plan order
    try:
        while pending or running:
            while pending and len(running) < max(1, jobs):
                index, spec = pending.pop()
                planner = make_planner(spec.planner, **spec.params)
                running[index] = start_isolated(planner, Problem(spec.world.world), budget, spec.seed)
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


def _wait_for_any(running: Iterable[RunningPlan]) -> None:
    running = list(running)
    if not running:
        return
    soonest = min(r.limit_s - (time.monotonic() - r.started) for r in running)
    handles = [r.connection for r in running] + [r.process.sentinel for r in running]
    wait(handles, timeout=max(0.0, soonest) + 0.01)


def make_record(spec: RunSpec, plan: PlanResult) -> dict[str, Any]:
    """The contract's run record, after re-proving the path independently.

    A path that fails the closed-form check turns the run into ``error`` with
    the reason; it is never counted as solved.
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
    return {
        "world": world.name,
        "planner": spec.planner,
        "params": _plain(plan.params or spec.params),
        "run": spec.run,
        "seed": spec.seed,
        "status": status.value,
        "solved": solved,
        "time_s": plan.time_s,
        "first_solution_s": plan.first_solution_s if solved else None,
        "path_length": path_length(path) if solved else None,
        "min_clearance": path_clearance(world, path) if solved else None,
        "goal_distance": goal_distance(world, path) if solved else None,
        "expanded": plan.expanded,
        "graph_states": plan.graph_states,
        "collision_checks": plan.collision_checks,
        "waypoints": len(path) if solved else None,
        "message": message or None,
        "cost_history": [[float(t), float(c)] for t, c in plan.cost_history] if plan.cost_history else None,
        "path": path.tolist() if solved else None,
    }


def _plain(params: dict[str, Any]) -> dict[str, Any]:
    """Parameters as JSON-ready scalars (numpy floats become floats)."""
    out = {}
    for key, value in params.items():
        if hasattr(value, "item"):
            value = value.item()
        out[key] = value
    return out
