"""Hypothesis drives every compiled entry point (checker, A*, Theta*, the shortcut, D* Lite with and
without new obstacles) with extreme but legal input and asserts: no crash, the budget held, memory under
the cap, and every returned path valid under the exact re-check (spherebench.geometry.check_path).

The budget is checked with LATE_S of slack (see tests/test_core_limits.py: a shared machine can keep a
process off the CPU for tens of milliseconds); a loop that ignores the clock overshoots by far more.
Over the slack, a call still passes when this thread's CPU time stayed within it: the planners never
wait, so time they did not spend on the CPU is the machine's load, not an overrun (a loop that ignores
the clock burns CPU time and fails either way).
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from spherebench.errors import WorldError
from spherebench.geometry import check_path
from spherebench.planner import Budget, Problem, Status, make_planner
from spherebench.planners.lattice.astar import INDEX_SPAN, _Search
from spherebench.validity import COMPILED
from spherebench.world import world_from_dict

pytestmark = pytest.mark.skipif(not COMPILED, reason="the compiled core is not built")

LATE_S = 0.1
PLANNERS = ("astar", "astar-w1", "astar-sc", "thetastar", "thetastar-sc", "dstarlite")


def fuzz_world(seed: int, count: int, arena: float, rim: float):
    """``count`` spheres with radii from 1e-6 to the arena's radius; start and goal on (1e-9 outside) a grown
    surface when one is free, else anywhere free.  None when no free start and goal were found."""
    rng = np.random.default_rng(seed)
    # mostly small spheres, a few up to the arena's radius: radius = arena * 10^u, u in [-6, 0]
    exponents = rng.uniform(-6.0, 0.0, count) if count < 50 else rng.uniform(-6.0, math.log10(2.0 / count**0.5), count)
    radii = arena * 10.0**exponents
    directions = rng.normal(size=(count, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    centres = directions * arena * rng.uniform(0.0, 1.0, (count, 1)) ** (1 / 3)
    centres, keep = np.unique(centres.round(12), axis=0, return_index=True)
    radii = radii[keep]
    grown = radii + rim

    def free(points):
        inside = np.linalg.norm(points, axis=1) < (arena - rim) * (1 - 1e-9)
        gaps = np.linalg.norm(points[:, None, :] - centres[None, :, :], axis=2) - grown[None, :]
        return inside & np.all(gaps > 0, axis=1)

    picks = rng.integers(0, len(radii), 64)
    towards = rng.normal(size=(64, 3))
    towards /= np.linalg.norm(towards, axis=1, keepdims=True)
    surface = centres[picks] + towards * (grown[picks] * (1 + 1e-9) + 1e-12 * arena)[:, None]
    anywhere = rng.uniform(-arena, arena, (256, 3))
    candidates = np.concatenate([surface[free(surface)], anywhere[free(anywhere)]])
    if len(candidates) < 2:
        return None
    start, goal = candidates[0], candidates[-1]
    try:
        return world_from_dict(
            {
                "boundary": {"center": [0.0, 0.0, 0.0], "radius": arena},
                "safety_rim": rim,
                "goal_tolerance": 0.01 * arena,
                "start": start.tolist(),
                "goal": goal.tolist(),
                "obstacles": [{"center": c.tolist(), "radius": float(r)} for c, r in zip(centres, radii)],
            }
        )
    except WorldError:
        return None


def one_of(draw_data, label, choices):
    return draw_data.draw(st.sampled_from(choices), label=label)


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(data=st.data())
def test_extreme_legal_input_never_crashes_overruns_or_returns_an_invalid_path(data):
    arena = one_of(data, "arena", [1.0, 10.0, 1000.0])
    count = one_of(data, "spheres", [1, 3, 100, 10_000])
    rim = one_of(data, "rim", [0.0, 1e-6 * arena, 0.01 * arena])
    world = fuzz_world(data.draw(st.integers(0, 2**32 - 1), label="seed"), count, arena, rim)
    assume(world is not None)
    name = one_of(data, "planner", PLANNERS)
    convergence = data.draw(st.booleans(), label="accurate_convergence")
    tolerance = one_of(data, "tolerance", [world.goal_tolerance, world.goal_tolerance * 1e-6, 1e-12 * arena])
    threshold = one_of(data, "threshold", [0.0, 0.3 * arena, 2 * arena])
    radius_of_convergence = max(threshold, 2 * arena) if convergence else tolerance
    extent = float(np.linalg.norm(world.start)) + arena + radius_of_convergence
    smallest = extent / INDEX_SPAN * (1 + 1e-9)
    step = one_of(data, "step", [smallest, math.sqrt(smallest * 2 * arena), 0.05 * arena, 2 * arena])
    params = {
        "step": step,
        "threshold": threshold,
        "tolerance": tolerance,
        "accurate_convergence": convergence,
        "memory_limit_mb": one_of(data, "memory_limit_mb", [1, 16, 64]),
    }
    if name != "dstarlite":
        params["weight"] = one_of(data, "weight", [1.0, 2.0, 100.0])
    planner = make_planner(name, **params)
    limit = one_of(data, "time_limit", [0.01, 0.05, 0.1])
    problem = Problem(world)
    planner.check_problem(problem)  # legal by construction: a ParameterError here is a bug in this test
    cap = params["memory_limit_mb"] * 2**20

    if name == "dstarlite":
        session = planner.sensing_session(problem)
        calls = [replace(world, obstacles=()), world]  # the second call learns every obstacle (the update)
        for known in calls:
            began, cpu = time.perf_counter(), time.thread_time()
            result = session.plan(known, Budget(limit))
            check_result(known, result, time.perf_counter() - began, limit, time.thread_time() - cpu)
            assert session.search.core.peak_bytes <= cap
            if result.status is not Status.EXACT:
                break
        return

    seen = []

    class Recorded(planner.search_type()):
        def run(self):
            seen.append(self)
            return super().run()

    assert issubclass(Recorded, _Search)
    began, cpu = time.perf_counter(), time.thread_time()
    result = planner.plan_with(Recorded, problem, Budget(limit))
    check_result(world, result, time.perf_counter() - began, limit, time.thread_time() - cpu)
    assert seen and getattr(seen[0], "peak_bytes", 0) <= cap


def check_result(world, result, wall_s, limit, cpu_s):
    late = limit + LATE_S
    assert min(wall_s, cpu_s) <= late, (wall_s, cpu_s, result.status, result.message)
    assert min(result.time_s, cpu_s) <= late
    if result.status is Status.ERROR:
        assert "memory cap reached" in result.message, result.message
    else:
        assert result.status in (Status.EXACT, Status.TIMEOUT, Status.INFEASIBLE), (result.status, result.message)
    if result.path is not None:
        verdict = check_path(world, result.path)
        assert verdict.valid, verdict.reason
    assert (result.path is not None) == (result.status is Status.EXACT)
