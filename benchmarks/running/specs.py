"""What a benchmark runs: the worlds, each run's planner, parameters and seed, and the objective.

``plan_runs`` turns worlds and planner names into ``RunSpec`` values, plain data that
travels to worker processes and Dask workers; the runner (``spherebench.benchmarks.running.runner``)
runs them and the records (``records``) describe them.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from typing import Any, Protocol

from spherebench.benchmarks.running.sensing.robot import SensingOptions, SensingPlanner
from spherebench.benchmarks.running.simplify import SimplifyingPlanner, SimplifyOptions
from spherebench.errors import UsageError
from spherebench.planner import Budget, ParamSpec, Planner, PlanResult, make_planner
from spherebench.world import World

DEFAULT_PLANNERS = ("astar", "astar-w1", "rrtstar", "prm", "rrtconnect")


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


def check_run_options(simplify: SimplifyOptions | bool | None, sensing: SensingOptions | float | None) -> None:
    """UsageError for options that cannot go together: a sensing run's path is the path the robot travelled."""
    if sensing is not None and simplify:
        raise UsageError("--simplify: not with --sensing (the record's path is the path the robot travelled)")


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
        check_run_options(self.simplify, self.sensing)
        if self.sensing is not None:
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
    """Where runs go instead of local workers (``spherebench.benchmarks.running.cluster.client.ClusterSession``).

    ``dispatch(specs, budget)`` yields ``(index into specs, PlanResult, host)``
    as runs finish, in any order; on GeneratorExit or KeyboardInterrupt it stops
    what it started.  The runner keeps the first result of each index.
    """

    def dispatch(self, specs: list[RunSpec], budget: Budget) -> Iterator[tuple[int, PlanResult, str]]: ...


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
    specs: list[RunSpec] = []
    for entry in worlds:
        for name in planners:
            params = with_objective(
                name, planner_params(entry.world, name, overrides), objective, source=entry.file or "--param"
            )
            specs.extend(
                RunSpec(entry, name, params, run, seed + run, objective, simplify, sensing) for run in range(runs)
            )
    return specs
