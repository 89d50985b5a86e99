"""The benchmark side of ``bench run --sensing R``: what the runs are measured against and how they read.

``spherebench.benchmarks.running.sensing.robot`` is the robot (sense, plan, move, replan, in the run's
worker); this module is what the benchmark adds around it: each planner's
full-knowledge length (its path on the whole world, the yardstick of the
travelled length), the record fields of a sensing run, the check that
``--resume`` continues a run of the same radius, and the
notices printed before the runs (docs/sensing.md).
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path
from typing import Any

from spherebench.benchmarks.running.sensing.robot import THREADED_PLAN_SHARE, SensingOptions, SensingResult, call_budget
from spherebench.errors import UsageError
from spherebench.geometry import check_path
from spherebench.isolation import RunningPlan, start_isolated
from spherebench.metrics import path_length
from spherebench.planner import Budget, PlanResult, Problem, Status, make_planner

# --------------------------------------------------------------------------- the full-knowledge reference


def with_full_knowledge(specs: list, budget: Budget, jobs: int) -> list:
    """``specs`` with each sensing run's ``full_knowledge_length``: its planner's path on the whole world.

    Planned once per (world, configuration), in worker processes (``jobs`` at once), with
    the benchmark's seed and the budget of one planning call; the path is re-proven
    before its length is used.  A KeyboardInterrupt stops them and propagates.
    """
    pairs: dict[tuple[str, str], Any] = {}
    for spec in specs:
        if spec.sensing is not None:
            pairs.setdefault((spec.world.world.name, spec.config_name), spec)
    lengths = dict(_plan_whole_worlds(list(pairs.values()), budget, jobs))
    return [
        replace(s, sensing=replace(s.sensing, full_knowledge_length=lengths.get((s.world.world.name, s.config_name))))
        if s.sensing is not None
        else s
        for s in specs
    ]


def _plan_whole_worlds(specs: list, budget: Budget, jobs: int) -> Iterator[tuple[tuple[str, str], float | None]]:
    pending = list(reversed(specs))
    running: dict[int, tuple[Any, RunningPlan]] = {}
    try:
        while pending or running:
            while pending and len(running) < max(1, jobs):
                spec = pending.pop()
                planner = make_planner(spec.planner, **spec.params)
                world = spec.world.world
                call = call_budget(planner, budget, budget.time_limit_s)
                running[id(spec)] = (spec, start_isolated(planner, Problem(world), call, spec.seed - spec.run))
            done = _first_done(running)
            spec, job = running.pop(done)
            result = job.result()
            world = spec.world.world
            length = None
            if result.status is Status.EXACT and result.path is not None and check_path(world, result.path).valid:
                length = path_length(result.path)
            yield (world.name, spec.config_name), length
    except BaseException:
        for _, job in running.values():
            job.kill()
        raise


def _first_done(running: dict[int, tuple[Any, RunningPlan]]) -> int:
    from multiprocessing.connection import wait

    while True:
        for key, (_, job) in running.items():
            if job.done():
                return key
        jobs = [job for _, job in running.values()]
        wait([job.connection for job in jobs] + [job.process.sentinel for job in jobs], timeout=0.05)


# --------------------------------------------------------------------------- records, resume, the table

RECORD_FIELDS = (
    "sensing_radius",
    "reached_goal",
    "replans",
    "planning_time_total_s",
    "planning_time_max_s",
    "known_obstacles",
    "travelled_length",
    "full_knowledge_length",
)


def record_fields(spec: Any, plan: PlanResult, record: dict[str, Any]) -> dict[str, Any]:
    """The sensing fields of a run record (and, for a travelled path that fails the re-check, ``error``).

    ``record`` is the run's record as ``make_record`` built it: for a solved run its
    ``path`` (the travelled path) has been re-proven there.  The travelled part of an
    unsolved run is re-proven here against the true world (every segment; it need
    not reach the goal).
    """
    options: SensingOptions = spec.sensing
    fields: dict[str, Any] = dict.fromkeys(RECORD_FIELDS)
    fields.update(
        sensing_radius=options.radius,
        reached_goal=bool(record["solved"]),
        full_knowledge_length=options.full_knowledge_length,
    )
    if not isinstance(plan, SensingResult):
        return fields  # killed at the hard limit, or the worker died: nothing was reported
    fields.update(
        replans=plan.replans,
        planning_time_total_s=plan.planning_time_total_s,
        planning_time_max_s=plan.planning_time_max_s,
        known_obstacles=list(plan.known_obstacles),
    )
    if record["solved"]:
        fields["travelled_length"] = record["path_length"]
    elif plan.travelled is not None and record["status"] != "error":
        verdict = check_path(spec.world.world, plan.travelled, goal_tolerance=math.inf)
        if not verdict.valid:
            fields.update(status="error", message=f"travelled path failed the exact re-check: {verdict.reason}")
        else:
            fields["travelled_length"] = path_length(plan.travelled)
    return fields


def check_resume(results_path: str | Path, radius: float | None) -> None:
    """Refuse ``--resume`` from a results file or journal made with another sensing radius (or none)."""
    results_path = Path(results_path)
    found = []
    if results_path.is_file():
        try:
            found.append((results_path, json.loads(results_path.read_text(encoding="utf-8")).get("settings", {})))
        except (ValueError, AttributeError):
            return  # journal.finished_runs says what is wrong with it
    journal = Path(f"{results_path}.journal")
    if journal.is_file():
        from spherebench.benchmarks.running.journal import read_journal

        settings, _ = read_journal(journal)
        if settings is not None:
            found.append((journal, settings))
    for source, settings in found:
        previous = settings.get("sensing_radius") if isinstance(settings, dict) else None
        if previous != radius:
            raise UsageError(
                f"--resume: {source} was made with sensing_radius = {previous!r}, not {radius!r}; "
                "rerun without --resume or with the same settings"
            )


def is_sensing(records: list[dict[str, Any]]) -> bool:
    return any(r.get("sensing_radius") is not None for r in records)


def notices(planners: list[str], options: SensingOptions, iterations: int | None, time_limit_s: float) -> list[str]:
    """What ``bench run --sensing`` tells the user before the runs start."""
    lines = [
        f"--sensing {options.radius:g}: obstacles become known within {options.radius:g} of their grown surface; "
        f"the robot moves at most {options.increment:g} between looks and replans when its path is blocked"
    ]
    made = {name: make_planner(name) for name in planners}
    anytime = [n for n, p in made.items() if p.anytime and not p.threaded]
    threaded = [n for n, p in made.items() if p.anytime and p.threaded]
    if anytime:
        n = iterations or 1
        lines.append(
            f"--sensing: {', '.join(anytime)} stop improving each plan after {n} iteration{'s' * (n != 1)}"
            + ("" if iterations else " (the first solution; --iterations N for more)")
        )
    if threaded:
        lines.append(
            f"--sensing: {', '.join(threaded)} cannot take an iteration budget: each plan gets at most "
            f"{THREADED_PLAN_SHARE * time_limit_s:g} s ({THREADED_PLAN_SHARE:g} of the time limit)"
        )
    return lines
