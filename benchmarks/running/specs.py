"""What a benchmark runs: the worlds, each run's configuration, parameters and seed, and the objective.

A configuration (``Config``) is a name for a registered planner with parameters of its own
(``bench run --config fine=astar:step=0.25``, ``--sweep``); a plain planner name is its own
configuration.  ``plan_runs`` turns worlds and configurations into ``RunSpec`` values, plain data that
travels to worker processes and Dask workers; the runner (``spherebench.benchmarks.running.runner``)
runs them and the records (``records``) describe them.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from functools import cached_property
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


def world_sha256(data: dict[str, Any]) -> str:
    """The SHA-256 of a world's canonical JSON (``World.to_dict()``, keys sorted, no spaces): its identity.

    The results file embeds ``to_dict()`` as each world's ``data``, and JSON keeps
    every float exactly, so the hash of the embedded data is the hash of the world run.
    """
    text = json.dumps(data, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


@dataclass(frozen=True)
class Config:
    """A named configuration: a registered planner and the parameters this name gives it.

    ``params`` are the configuration's own (``--config``, ``--sweep``, an experiment's
    ``[configs]``); for each world they go above the world file's ``planners`` entry and
    ``--param``.  A plain planner name is ``Config(name, name)``.
    """

    name: str
    planner: str
    params: dict[str, Any] = field(default_factory=dict)


def as_config(item: str | Config) -> Config:
    """A configuration from a planner name or a configuration."""
    return item if isinstance(item, Config) else Config(item, item)


@dataclass(frozen=True)
class WorldEntry:
    """A loaded world and the file it came from (None when built in code)."""

    world: World
    file: str | None = None

    @cached_property
    def sha256(self) -> str:
        """``world_sha256`` of this world (computed once)."""
        return world_sha256(self.world.to_dict())


@dataclass(frozen=True)
class RunSpec:
    """One run to do: which world, which configuration (planner and parameters), which seed, which budget."""

    world: WorldEntry
    planner: str
    params: dict[str, Any]
    run: int
    seed: int
    objective: str | None = None
    simplify: SimplifyOptions | None = None
    sensing: SensingOptions | None = None
    config: str | None = None  # the configuration's name; None: the planner's name
    time_limit_s: float | None = None  # recorded in the run's record (the runner's budget)
    iterations: int | None = None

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
    def config_name(self) -> str:
        return self.config or self.planner

    @property
    def key(self) -> tuple[str, str, int]:
        """(world, configuration, run): what identifies a run within one benchmark (journal, --resume)."""
        return (self.world.world.name, self.config_name, self.run)


class Dispatcher(Protocol):
    """Where runs go instead of local workers (``spherebench.benchmarks.running.cluster.client.ClusterSession``).

    ``dispatch(specs, budget)`` yields ``(index into specs, PlanResult, host)``
    as runs finish, in any order; on GeneratorExit or KeyboardInterrupt it stops
    what it started.  The runner keeps the first result of each index.
    """

    def dispatch(self, specs: list[RunSpec], budget: Budget) -> Iterator[tuple[int, PlanResult, str]]: ...


def planner_params(world: World, planner: str | Config, overrides: dict[str, dict[str, Any]] | None) -> dict[str, Any]:
    """A configuration's parameters for one world: the world file's ``planners`` entry, then overrides,
    then the configuration's own parameters."""
    config = as_config(planner)
    params = dict(world.planners.get(config.planner, {}))
    params.update((overrides or {}).get(config.planner, {}))
    params.update(config.params)
    return params


def plan_runs(
    worlds: Iterable[WorldEntry],
    planners: Iterable[str | Config],
    *,
    runs: int,
    seed: int,
    overrides: dict[str, dict[str, Any]] | None = None,
    objective: str | None = None,
    simplify: SimplifyOptions | None = None,
    sensing: SensingOptions | None = None,
    time_limit_s: float | None = None,
    iterations: int | None = None,
) -> list[RunSpec]:
    """Every run of the benchmark, world by world, configuration by configuration, run by run.

    ``planners`` holds planner names or configurations (``Config``).  ``objective``
    None leaves each planner's own setting (length by default).
    """
    configs = [as_config(item) for item in planners]
    specs: list[RunSpec] = []
    for entry in worlds:
        for config in configs:
            params = with_objective(
                config.planner,
                planner_params(entry.world, config, overrides),
                objective,
                source=entry.file or "--param",
            )
            specs.extend(
                RunSpec(
                    entry,
                    config.planner,
                    params,
                    run,
                    seed + run,
                    objective,
                    simplify,
                    sensing,
                    config.name,
                    time_limit_s,
                    iterations,
                )
                for run in range(runs)
            )
    return specs
