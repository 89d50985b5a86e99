"""A planner's OMPL set-up is built once per (world, configuration) in a worker and kept between runs.

What must hold: a run on a kept set-up gives exactly what a fresh set-up gives for its seed (path
and counts), for every seeded planner of the registry; ``setup_s`` comes with the run that built
the set-up only; a worker that died (or was killed) takes its set-up with it, so the next run
builds one again and says so.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import WORLDS

from spherebench import isolation
from spherebench.benchmarks.running.runner import run_benchmark
from spherebench.benchmarks.running.simplify import SimplifyingPlanner
from spherebench.benchmarks.running.specs import WorldEntry
from spherebench.geometry import check_path
from spherebench.planner import Budget, Problem, Status, make_planner, planner_names
from spherebench.planners.ompl.table import CLEARED_BETWEEN_RUNS, OMPL_PLANNERS, REPLACED_BETWEEN_RUNS
from spherebench.world import load_world

# every registered planner whose path depends on its seed, and reproducibly so (PRM and PRM*
# plan in two threads: no two runs give the same path, set-up kept or not)
SEEDED = [n for n in planner_names() if make_planner(n).uses_seed and make_planner(n).reproducible != "no"]
SEEDS = (5, 9, 5)


def budget_for(name: str) -> Budget:
    return Budget(20.0, iterations=200 if make_planner(name).anytime else None)


def same(a, b) -> bool:
    return a is not None and b is not None and a.shape == b.shape and np.array_equal(a, b)


def test_every_seeded_planner_is_covered():
    # the OMPL planners are seeded; a seeded planner added to the registry lands in SEEDED by itself
    assert set(OMPL_PLANNERS) - {"prm", "prmstar"} <= set(SEEDED)


@pytest.mark.parametrize("world_name", ["multi", "crowded"])
@pytest.mark.parametrize("name", SEEDED)
def test_a_kept_set_up_gives_what_a_fresh_one_gives(name, world_name):
    world = load_world(WORLDS / f"{world_name}.json")
    problem = Problem(world)
    planner = make_planner(name)
    budget = budget_for(name)
    isolation.shutdown()
    kept = [planner.plan(problem, budget, seed=s) for s in SEEDS]  # one worker, one set-up
    fresh = []
    for s in SEEDS:
        isolation.shutdown()  # a new worker: a fresh set-up
        fresh.append(planner.plan(problem, budget, seed=s))
    assert [r.setup_s is not None for r in kept] == [True, False, False]  # the set-up was kept
    assert all(r.setup_s is not None and r.setup_s > 0 for r in fresh)
    for k, f in zip(kept, fresh):
        assert k.status is Status.EXACT and f.status is Status.EXACT, (k.message, f.message)
        assert check_path(world, k.path).valid
        assert same(k.path, f.path)
        assert k.collision_checks == f.collision_checks and k.graph_states == f.graph_states
    assert not same(kept[0].path, kept[1].path)  # the seed matters


def test_the_simplifier_on_a_kept_set_up_gives_what_a_fresh_one_gives():
    world = load_world(WORLDS / "multi.json")
    problem = Problem(world)
    planner = SimplifyingPlanner(make_planner("rrtconnect"))
    isolation.shutdown()
    kept = [planner.plan(problem, Budget(20.0), seed=s) for s in SEEDS]
    fresh = []
    for s in SEEDS:
        isolation.shutdown()
        fresh.append(planner.plan(problem, Budget(20.0), seed=s))
    assert kept[1].setup_s is None and kept[2].setup_s is None
    for k, f in zip(kept, fresh):
        assert same(k.simplified.path, f.simplified.path)


def test_only_the_planners_whose_clear_is_proven_are_kept_whole():
    # the others get a new planner object per run (clear() leaves state that steers the next run);
    # the test above is what proves this list: mark another planner and it fails for it
    assert set(CLEARED_BETWEEN_RUNS) == {"prm", "prmstar", "bitstar", "fmt", "bfmt", "bkpiece1"}
    assert REPLACED_BETWEEN_RUNS == ("rrtconnect",)


def test_another_world_or_configuration_gets_its_own_set_up():
    multi = Problem(load_world(WORLDS / "multi.json"))
    crowded = Problem(load_world(WORLDS / "crowded.json"))
    isolation.shutdown()
    a = make_planner("rrtconnect").plan(multi, Budget(20.0), seed=1)
    b = make_planner("rrtconnect").plan(crowded, Budget(20.0), seed=1)
    c = make_planner("rrtconnect", range=2.0).plan(crowded, Budget(20.0), seed=1)
    d = make_planner("rrtconnect", range=2.0).plan(crowded, Budget(20.0), seed=2)
    # a copy of the same world (as each run brings to a worker) keeps the set-up
    e = make_planner("rrtconnect", range=2.0).plan(Problem(load_world(WORLDS / "crowded.json")), Budget(20.0), seed=3)
    assert [r.setup_s is not None for r in (a, b, c, d, e)] == [True, True, True, False, False]
    assert c.params["range"] == 2.0 and b.params["range"] != 2.0


def test_a_worker_that_died_takes_its_set_up_with_it():
    problem = Problem(load_world(WORLDS / "multi.json"))
    planner = make_planner("rrtconnect")
    isolation.shutdown()
    first = planner.plan(problem, Budget(20.0), seed=1)
    second = planner.plan(problem, Budget(20.0), seed=2)
    assert first.setup_s is not None and second.setup_s is None
    for worker in isolation._idle:
        worker.process.kill()  # as a crash in the last run's destructor would
        worker.process.join(5)
    third = planner.plan(problem, Budget(20.0), seed=1)
    assert third.setup_s is not None and same(third.path, first.path)


def test_bench_runs_record_setup_s_once_per_world_configuration_and_worker(tmp_path):
    entry = WorldEntry(load_world(WORLDS / "multi.json"))
    isolation.shutdown()
    result = run_benchmark([entry], ["rrtconnect", "bkpiece1"], runs=3, time_limit_s=5.0, seed=3)
    setups = [(r["config"], r["run"], r["setup_s"] is not None) for r in result.records]
    assert setups == [
        ("rrtconnect", 0, True),
        ("rrtconnect", 1, False),
        ("rrtconnect", 2, False),
        ("bkpiece1", 0, True),
        ("bkpiece1", 1, False),
        ("bkpiece1", 2, False),
    ]
    # the runs' time is their own: the set-up is not in it
    assert all(r["time_s"] >= r["solve_time_s"] > 0 for r in result.records)
    again = run_benchmark([entry], ["rrtconnect", "bkpiece1"], runs=3, time_limit_s=5.0, seed=3, jobs=2)
    assert [r["path"] for r in again.records] == [r["path"] for r in result.records]
    assert sum(r["setup_s"] is not None for r in again.records) >= 2


def test_a_run_goes_to_the_worker_that_holds_its_set_up():
    multi = Problem(load_world(WORLDS / "multi.json"))
    crowded = Problem(load_world(WORLDS / "crowded.json"))
    planner = make_planner("rrtconnect")
    isolation.shutdown()
    on_crowded = isolation.start_isolated(planner, crowded, Budget(20.0), 1)
    on_multi = isolation.start_isolated(planner, multi, Budget(20.0), 1)  # a second worker: the first is busy
    assert on_crowded.result().setup_s is not None
    assert on_multi.result().setup_s is not None  # given back last: the idle worker taken first without a key
    again = planner.plan(crowded, Budget(20.0), seed=2)
    assert again.setup_s is None  # the crowded worker took it, with its set-up
    assert len(isolation._idle) == 2


def _paths_built_under(setup_seed: int, names: list[str], world: str) -> dict:
    """Each planner's paths for seeds 3, 4 and 7 when its set-up (and planner) is built under ``setup_seed``."""
    import json
    import subprocess
    import sys

    script = f"""
import json, os
import spherebench.planners
import spherebench.planners.ompl.adapter as adapter
from spherebench.planner import Budget, Problem, make_planner
from spherebench.world import load_world
adapter.SETUP_SEED = {setup_seed}
problem = Problem(load_world({str(WORLDS / f"{world}.json")!r}))
out = {{}}
for name in {names!r}:
    planner = make_planner(name)
    runs = [adapter.solve_here(planner, problem, Budget(20.0), seed=s, fresh=True) for s in (3, 4, 7)]
    out[name] = [r.path.tolist() for r in runs]
print(json.dumps(out))
os._exit(0)
"""
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("world", ["multi", "crowded"])
def test_a_replaced_planner_draws_nothing_for_its_path_while_it_is_built(world):
    # "replace" builds every run's planner under the set-up's seed; that gives independent runs only
    # if what the planner draws while it is built never reaches its path. BKPIECE1, built under the
    # set-up's seed too, shows that the check can tell: its path follows the state space's random
    # projection (drawn at set-up, the same for all its runs, as in OMPL's Benchmark).
    names = list(REPLACED_BETWEEN_RUNS) + ["bkpiece1"]
    one, other = _paths_built_under(1, names, world), _paths_built_under(987654, names, world)
    for name in REPLACED_BETWEEN_RUNS:
        assert one[name] == other[name], name
    assert one["bkpiece1"] != other["bkpiece1"]


@pytest.mark.parametrize(
    ("where", "status", "checks"), [("start", Status.INVALID_START, 1), ("goal", Status.INVALID_GOAL, 2)]
)
def test_an_invalid_endpoint_is_answered_alike_on_a_kept_set_up(where, status, checks):
    from conftest import make_world

    ends = {"start": (-4.0, 1.0, 0.0), "goal": (4.0, -1.0, 2.0), where: (0.0, 0.0, 0.0)}
    world = make_world(obstacles=[((0.0, 0.0, 0.0), 1.0)], check_points=False, **ends)
    planner = make_planner("rrtconnect")
    isolation.shutdown()
    results = [planner.plan(Problem(world), Budget(5.0), seed=s) for s in (1, 2)]
    assert [r.setup_s is not None for r in results] == [True, False]
    # the same status, words and count of checks (the start, then the goal if the start is valid)
    assert [(r.status, r.collision_checks) for r in results] == [(status, checks)] * 2
    assert results[0].message == results[1].message and where in results[0].message
