"""Run planners on worlds, repeatedly and seeded, and collect contract records.

``run_benchmark`` is the pure function behind ``bench run``: it takes loaded
worlds and planner names or configurations, runs every (world, configuration, run) in a worker
process (``spherebench.isolation``), re-proves every returned path with the
closed-form rule (``spherebench.geometry.check_path``), computes the metrics and
returns the records.  Nothing here prints or writes files.

With ``cluster`` (``spherebench.benchmarks.running.cluster``: ``bench run --scheduler``) the runs
go to a Dask cluster instead, where each still runs in a worker process of
``spherebench.isolation`` on the Dask worker's machine; the results come back here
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
the obstacles as it moves and replans (``spherebench.benchmarks.running.sensing.robot``, the loop in the
run's worker); its record's path is the travelled path, re-proven like any.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from multiprocessing.connection import wait
from typing import Any

import spherebench.planners as _shipped_planners  # noqa: F401  (importing it registers the planners Spherebench ships)
from spherebench.benchmarks.running.records import make_record
from spherebench.benchmarks.running.sensing import runs as sensing_mode
from spherebench.benchmarks.running.sensing.robot import SensingOptions
from spherebench.benchmarks.running.simplify import SimplifyOptions
from spherebench.benchmarks.running.specs import Config, Dispatcher, RunSpec, WorldEntry, plan_runs
from spherebench.isolation import RunningPlan, start_isolated
from spherebench.planner import Budget, Problem


@dataclass
class BenchmarkResult:
    """Records of the runs that finished, in plan order, and whether it was cut short."""

    records: list[dict[str, Any]] = field(default_factory=list)
    interrupted: bool = False
    not_run: int = 0


def run_benchmark(
    worlds: list[WorldEntry],
    planners: Iterable[str | Config],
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
    either way, seeded before anything of the run draws, so results do not depend on
    ``jobs`` beyond what the load changes: times, and what anytime planners
    reach within the limit).  ``planners`` holds planner names or configurations
    (``specs.Config``).  ``skip`` holds (world, configuration, run) keys already
    done (for resuming).  ``on_record(record,
    done, total)`` is called as each run finishes.  A KeyboardInterrupt stops
    the children and returns what finished, with ``interrupted`` set.
    ``cluster`` sends the runs there instead (``jobs`` is then unused).
    ``sensing`` makes every run a sensing run (``spherebench.benchmarks.running.sensing.robot``); each
    (world, configuration) is first planned once on the whole world, for the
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
            time_limit_s=time_limit_s,
            iterations=iterations,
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
