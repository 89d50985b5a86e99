"""Without the compiled core every planner still works and answers exactly as with it.

``SPHEREBENCH_PURE_PYTHON=1`` makes a process (and its workers) run as an
install without a C compiler does: the checker on FCL's broad phase with the
numpy closed form, the A* as its plain-Python specification.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import pytest
from conftest import WORLDS

import spherebench
from spherebench.benchmarks.running.runner import run_benchmark
from spherebench.benchmarks.running.specs import WorldEntry
from spherebench.validity import COMPILED
from spherebench.world import load_world

pytestmark = pytest.mark.skipif(not COMPILED, reason="compares the compiled core with the fallback")

# (worlds, planners, runs): the A* on every paper world, OMPL's reproducible planners on two
CASES = [
    ("single,multi,crowded,cup,wall,pocket", "astar", 1),
    ("single,crowded", "astar-w1", 1),
    ("crowded,cup", "rrtconnect,kpiece1", 3),
    # every other deterministic planner: the lattice planners, and OMPL's that stop at their first solution
    ("crowded", "astar-sc,thetastar,thetastar-sc,dstarlite", 1),
    ("crowded", "rrt,fmt,bfmt,bkpiece1,lbkpiece1", 1),
    # a box arena: the fallback's shrunk faces and the core's are the same floats
    ("warehouse", "astar,astar-sc,thetastar,dstarlite,rrtconnect,kpiece1", 1),
]
FIELDS = ("world", "planner", "run", "status", "path", "expanded", "graph_states", "collision_checks", "params")

SCRIPT = """
import json, sys
from spherebench.benchmarks.running.specs import WorldEntry
from spherebench.benchmarks.running.runner import run_benchmark
from spherebench import validity
from spherebench.world import load_world
worlds_dir, cases, fields = sys.argv[1], json.loads(sys.argv[2]), json.loads(sys.argv[3])
assert not validity.COMPILED
records = []
for worlds, planners, runs in cases:
    entries = [WorldEntry(load_world(f"{worlds_dir}/{w}.json")) for w in worlds.split(",")]
    result = run_benchmark(entries, planners.split(","), runs=runs, time_limit_s=30.0, seed=4)
    records += [{k: r[k] for k in fields} for r in result.records]
print(json.dumps(records))
"""


def compiled_records():
    records = []
    for worlds, planners, runs in CASES:
        entries = [WorldEntry(load_world(WORLDS / f"{w}.json")) for w in worlds.split(",")]
        result = run_benchmark(entries, planners.split(","), runs=runs, time_limit_s=30.0, seed=4)
        records += [{k: r[k] for k in FIELDS} for r in result.records]
    return records


def test_the_fallback_gives_the_same_paths_and_counts_as_the_compiled_core():
    env = {**os.environ, "SPHEREBENCH_PURE_PYTHON": "1"}
    done = subprocess.run(
        [sys.executable, "-c", SCRIPT, str(WORLDS), json.dumps(CASES), json.dumps(FIELDS)],
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr
    fallback = json.loads(done.stdout)
    compiled = compiled_records()
    assert len(fallback) == len(compiled) == 6 + 2 + 12 + 4 + 5 + 6
    assert all(r["status"] == "exact" for r in compiled)
    for ours, theirs in zip(fallback, compiled):
        assert ours == theirs, (ours["world"], ours["planner"], ours["run"])  # paths bit for bit (JSON floats)


def test_bench_run_without_the_core_says_so_once_and_plans(tmp_path):
    env = {**os.environ, "SPHEREBENCH_PURE_PYTHON": "1"}
    out = tmp_path / "r.json"
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "spherebench.benchmarks",
            "run",
            str(WORLDS / "crowded.json"),
            "--planners",
            "astar,rrtstar",
            "--runs",
            "2",
            "--time-limit",
            "0.3",
            "--json",
            str(out),
            "--quiet",
        ],
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
        cwd=tmp_path,
    )
    assert done.returncode == 0, done.stderr
    assert done.stderr.count("the compiled core (spherebench._core) is not installed") == 1
    assert {r["status"] for r in json.loads(out.read_text())["runs"]} == {"exact"}


def test_the_fallback_checker_refuses_the_grid_and_reports_its_broad_phase():
    code = textwrap.dedent("""
        from spherebench.validity import ValidityChecker
        from spherebench.world import load_world
        import sys
        checker = ValidityChecker(load_world(sys.argv[1]))
        print(checker.broad_phase, checker.core)
        try:
            ValidityChecker(load_world(sys.argv[1]), broad_phase="grid")
        except ValueError as error:
            print(error)
    """)
    env = {**os.environ, "SPHEREBENCH_PURE_PYTHON": "1"}
    done = subprocess.run(
        [sys.executable, "-c", code, str(WORLDS / "crowded.json")], env=env, capture_output=True, text=True, timeout=120
    )
    assert done.stdout.splitlines() == [
        "fcl None",
        "broad_phase 'grid' needs the compiled core (spherebench._core), which is not installed",
    ], done.stderr


def test_bench_says_which_core_is_in_use():
    for env, core in (({}, "compiled core"), ({"SPHEREBENCH_PURE_PYTHON": "1"}, "pure-Python core")):
        done = subprocess.run(
            [sys.executable, "-m", "spherebench.benchmarks", "--version"],
            env={**os.environ, "SPHEREBENCH_PURE_PYTHON": "0", **env},
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert done.returncode == 0 and done.stdout == f"spherebench {spherebench.__version__} ({core})\n"
        run = subprocess.run(
            [sys.executable, "-m", "spherebench.benchmarks", "run", "single", "--planners", "astar", "--runs", "1"],
            env={**os.environ, "SPHEREBENCH_PURE_PYTHON": "0", **env},
            capture_output=True,
            text=True,
            timeout=300,
        )
        assert run.returncode == 0 and run.stderr.splitlines()[0] == done.stdout.strip()
