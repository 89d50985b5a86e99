"""Measuring must not disturb: sampling the best cost leaves the planner as one uninterrupted solve() would.

Runs in a child process: OMPL objects of a run are kept until the process
ends with ``os._exit`` (some cannot be destroyed), as in the workers.
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
import time

import pytest
from conftest import WORLDS

from spherebench.planners.ompl.adapter import THREADED
from spherebench.planners.ompl.improve import schedule
from spherebench.planners.ompl.table import OMPL_PLANNERS

SLICED = [name for name, info in OMPL_PLANNERS.items() if info.anytime and info.resumable and not info.threaded]

CHILD = textwrap.dedent("""
    import json, os, sys, time
    import spherebench.planners
    from spherebench.planners.ompl.adapter import solve_here
    from spherebench.planner import Budget, Problem, make_planner
    from spherebench.world import load_world
    world = load_world(sys.argv[1])
    out = []
    for name in sys.argv[2].split(","):
        for seed in range(1, int(sys.argv[3]) + 1):
            budget = Budget(float(sys.argv[4]), None if sys.argv[5] == "-" else int(sys.argv[5]))
            pair = []
            for uninterrupted in (False, True):  # interleaved: both see the same load
                cpu = time.process_time()
                r = solve_here(make_planner(name), Problem(world), budget, seed=seed, uninterrupted=uninterrupted)
                pair.append({"states": r.graph_states, "path": None if r.path is None else r.path.tolist(),
                             "history": r.cost_history, "solve": r.solve_time_s, "time": r.time_s,
                             "cpu": time.process_time() - cpu})
            out.append({"planner": name, "seed": seed, "sliced": pair[0], "uninterrupted": pair[1]})
    print(json.dumps(out))
    sys.stdout.flush()
    os._exit(0)
""")


def pairs(planners, seeds, time_limit_s, iterations=None):
    done = subprocess.run(
        [
            sys.executable,
            "-c",
            CHILD,
            str(WORLDS / "crowded.json"),
            ",".join(planners),
            str(seeds),
            str(time_limit_s),
            "-" if iterations is None else str(iterations),
        ],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


def test_slicing_a_single_threaded_planner_changes_nothing_it_builds():
    # Under an iteration budget the work is fixed: 20 slices must build the very graph and path of one call.
    for pair in pairs(SLICED, seeds=2, time_limit_s=60.0, iterations=1500):
        sliced, whole = pair["sliced"], pair["uninterrupted"]
        assert sliced["states"] == whole["states"] and sliced["path"] == whole["path"], (pair["planner"], pair["seed"])
        assert len(sliced["history"]) > 2 and whole["history"] is not None


def test_threaded_planners_are_never_sliced():
    # what slicing would cost PRM's roadmap is a matter of speed (measured, not asserted here); what is
    # asserted is the schedule: one call to the time limit, and no cost history (sampling means slicing)
    assert set(THREADED) == {"prm", "prmstar"}
    for pair in pairs(THREADED, seeds=2, time_limit_s=0.3):
        assert pair["sliced"]["history"] is None, pair["planner"]


@pytest.mark.parametrize("iterations", [None, 1500])
@pytest.mark.parametrize("resumable", [False, True])
def test_the_schedule_of_a_threaded_planner_is_one_call_to_the_time_limit(iterations, resumable):
    now = time.perf_counter()
    slices = list(
        schedule(
            iterations,
            threaded=True,
            resumable=resumable,
            clock_start=now,
            deadline=now + 5.0,
            first_solution_s=0.01,
            first_cost=1.0,
        )
    )
    assert len(slices) == 1 and 4.0 < slices[0] <= 5.0


@pytest.mark.parametrize("planner", ["rrtstar", "prm"])
def test_solve_time_is_the_time_inside_solve(planner):
    for pair in pairs([planner], seeds=1, time_limit_s=0.3):
        run = pair["sliced"]
        assert 0 < run["solve"] <= run["time"]
