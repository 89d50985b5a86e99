"""A run's record: the contract's fields from its spec and the planner's result, re-proven exactly."""

from __future__ import annotations

import platform
from typing import Any

from spherebench.benchmarks.running.sensing import runs as sensing_mode
from spherebench.benchmarks.running.specs import RunSpec
from spherebench.geometry import check_path
from spherebench.metrics import goal_distance, mean_state_clearance, path_clearance, path_length
from spherebench.planner import PlanResult, Simplification, Status
from spherebench.world import World

# the ``host`` of a record run here
_HOST = platform.node()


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
        "world_sha256": spec.world.sha256,
        "config": spec.config_name,
        "planner": spec.planner,
        "params": _plain(plan.params or spec.params),
        "time_limit_s": spec.time_limit_s,
        "iterations": spec.iterations,
        "objective": plan.objective if plan.objective is not None else (plan.params or spec.params).get("objective"),
        "run": spec.run,
        "seed": spec.seed,
        "host": (_HOST if host is None else host) or None,  # "": no machine answered for the run
        "status": status.value,
        "solved": solved,
        "time_s": plan.time_s,
        "setup_s": plan.setup_s,
        "solve_time_s": plan.solve_time_s,
        "first_solution_s": plan.first_solution_s if solved else None,
        "first_solution_cost": _finite_or_none(plan.first_solution_cost) if solved else None,
        "path_length": path_length(path) if solved else None,
        "min_clearance": path_clearance(world, path) if solved else None,
        "mean_state_clearance": mean_state_clearance(world, path) if solved else None,
        "goal_distance": goal_distance(world, path) if solved else None,
        "expanded": plan.expanded,
        "graph_states": plan.graph_states,
        "collision_checks": plan.collision_checks,
        "waypoints": len(path) if path is not None else None,
        "message": message or None,
        "cost_interval_s": plan.cost_interval_s if solved else None,
        "cost_interval_iterations": plan.cost_interval_iterations if solved else None,
        "stopped_by": plan.stopped_by if solved else None,
        "cost_history": (
            [[float(t), _finite_or_none(c)] for t, c in plan.cost_history] if solved and plan.cost_history else None
        ),
        "path": path.tolist() if path is not None else None,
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


def _finite_or_none(value: Any) -> float | None:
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
