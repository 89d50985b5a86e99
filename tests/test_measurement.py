"""Measuring must not disturb: sampling the best cost leaves the planner as one uninterrupted solve() would.

Runs in a child process: OMPL objects of a run are kept until the process
ends with ``os._exit`` (some cannot be destroyed), as in the workers.
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import pytest
from conftest import WORLDS

from spherebench.planners.ompl.adapter import THREADED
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


def test_threaded_planners_are_never_sliced_and_build_as_much_as_one_uninterrupted_solve():
    assert set(THREADED) == {"prm", "prmstar"}
    results = pairs(THREADED, seeds=7, time_limit_s=1.0)
    for name in THREADED:
        mine = [p for p in results if p["planner"] == name]
        assert all(p["sliced"]["history"] is None for p in mine)  # no history: sampling would mean slicing
        # roadmap states per CPU-second of the process (both threads): what the machine's other load
        # takes away from one run or the other cancels out, what the schedule does to PRM does not
        rate = lambda run: run["states"] / run["cpu"]  # noqa: E731
        ratios = sorted(rate(p["sliced"]) / rate(p["uninterrupted"]) for p in mine)
        median = ratios[len(ratios) // 2]
        # a few percent on a quiet machine; 10% leaves room for a shared one (the schedule itself is asserted above)
        assert 0.90 <= median <= 1.10, (name, ratios)


@pytest.mark.parametrize("planner", ["rrtstar", "prm"])
def test_solve_time_is_the_time_inside_solve(planner):
    for pair in pairs([planner], seeds=1, time_limit_s=0.3):
        run = pair["sliced"]
        assert 0 < run["solve"] <= run["time"]
