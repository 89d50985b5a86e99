"""Lazy Theta* (``thetastar``): the compiled core against its plain-Python specification, and what
makes it any-angle.

``planners/spec/thetastar.py`` is the specification; the core
(``csrc/lattice_thetastar.c``) must give the same status, the same path bit for
bit, the same expansion, generation, convergence-step and collision-check
counts, on the paper's worlds and on many random ones, and so must the
pure-Python fallback in a process without the compiled core.  Every returned
path is re-proven with the closed form.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import CONVERGENCE_RADII, convergence_edge_world, random_world, sealed_shell

from spherebench.geometry import check_path
from spherebench.planner import Budget, Problem, Status, make_planner
from spherebench.planners.lattice.thetastar import reference_plan
from spherebench.planners.spec.thetastar import ReferenceThetaSearch
from spherebench.validity import COMPILED
from spherebench.world import load_world, world_from_dict

WORLDS = Path(__file__).resolve().parent.parent / "worlds"
PAPER = ("single", "multi", "crowded", "cup", "wall", "pocket")

needs_core = pytest.mark.skipif(
    not COMPILED, reason="needs the compiled core (spherebench._core): compares it with its specification"
)


def length(path) -> float:
    return float(np.sum(np.linalg.norm(np.diff(np.asarray(path), axis=0), axis=1)))


def same_search(world, **params):
    """Plan with the core and the reference; assert they agree in everything; return the core's result."""
    core = make_planner("thetastar", **params).plan(Problem(world), Budget(30.0))
    reference = reference_plan(Problem(world), time_limit_s=60.0, **params)
    assert core.status is reference.status, (core.message, reference.message)
    assert core.expanded == reference.expanded
    assert core.collision_checks == reference.collision_checks
    assert (core.generated, core.convergence_steps) == (reference.generated, reference.convergence_steps)
    if reference.path is None:
        assert core.path is None
    else:
        assert core.path.shape == reference.path.shape
        assert np.array_equal(core.path, reference.path)  # bit for bit, not approximately
        verdict = check_path(world, core.path)
        assert verdict.valid, verdict.reason
    return core


@needs_core
@pytest.mark.parametrize("name", PAPER)
@pytest.mark.parametrize("weight", [1.0, 2.0])
def test_paper_worlds_match_the_reference(name, weight):
    result = same_search(load_world(WORLDS / f"{name}.json"), weight=weight)
    assert result.status is Status.EXACT


RANDOM_CASES = 50


def random_case(seed: int):
    """World and Lazy Theta* parameters of random case ``seed``."""
    rng = np.random.default_rng(5000 + seed)
    params = {
        "step": float(rng.choice([0.4, 0.5, 0.7, 1.0])),
        "weight": float(rng.choice([1.0, 1.0, 1.5, 2.0])),
        "threshold": float(rng.choice([0.5, 1.0, 2.0])),
        "accurate_convergence": bool(rng.random() < 0.8),
    }
    return random_world(7000 + seed), params


@needs_core
@pytest.mark.parametrize("seed", range(RANDOM_CASES))
def test_random_worlds_match_the_reference(seed):
    world, params = random_case(seed)
    same_search(world, **params)


class CountingSearch(ReferenceThetaSearch):
    """The reference, counting how often SetVertex had to replace a parent (the paper's path 1)."""

    replaced = 0

    def set_vertex(self, key, index, point, g_cost, parent, closed):
        before = parent.get(key)
        kept = super().set_vertex(key, index, point, g_cost, parent, closed)
        CountingSearch.replaced += parent.get(key) != before
        return kept


def test_the_cases_exercise_both_outcomes_and_the_lazy_repair(monkeypatch):
    # the comparisons above prove less than they claim unless the searches end both ways and
    # SetVertex's repair (a parent out of sight replaced by the best expanded neighbour) happens
    import spherebench.planners.lattice.thetastar as planner

    monkeypatch.setattr(planner, "ReferenceThetaSearch", CountingSearch)
    statuses = set()
    for world, params in map(random_case, range(RANDOM_CASES)):
        statuses.add(planner.reference_plan(Problem(world), **params).status)
    assert Status.EXACT in statuses
    assert statuses & {Status.INFEASIBLE, Status.INVALID_START, Status.INVALID_GOAL}
    assert CountingSearch.replaced > 0


@needs_core
def test_enclosed_start_is_infeasible_with_the_same_counts():
    world = world_from_dict(
        {
            "boundary": {"center": [0, 0, 0], "radius": 10},
            "obstacles": sealed_shell(3.0, 200, 0.6),
            "start": [0, 0, 0],
            "goal": [7, 0, 0],
        }
    )
    result = same_search(world, step=0.5)
    assert result.status is Status.INFEASIBLE
    assert result.expanded > 100


@needs_core
@pytest.mark.parametrize("step, threshold, accurate_convergence, radius", CONVERGENCE_RADII)
@pytest.mark.parametrize("side", [-1, 1])
def test_the_goal_test_starts_exactly_at_the_convergence_radius(step, threshold, accurate_convergence, radius, side):
    # a node 1e-9 inside the radius is where the goal test starts (a tail follows); 1e-9 outside, the
    # search goes on (without the convergence phase, to find no node within the tolerance)
    world = convergence_edge_world(step, radius, side)
    result = same_search(world, step=step, threshold=threshold, accurate_convergence=accurate_convergence)
    assert result.status is (Status.INFEASIBLE if side > 0 and not accurate_convergence else Status.EXACT)
    assert result.convergence_steps > 0 or not (side < 0 and accurate_convergence)


def test_timeout_when_the_budget_runs_out():
    world = world_from_dict(
        {
            "boundary": {"center": [0, 0, 0], "radius": 100},
            "obstacles": sealed_shell(40.0, 2000, 3.0),
            "start": [0, 0, 0],
            "goal": [90, 0, 0],
        }
    )
    # without the compiled core, building the checker over 2000 spheres takes some 10 ms before the search starts
    result = make_planner("thetastar", step=0.5).plan(Problem(world), Budget(0.01 if COMPILED else 0.2))
    assert result.status is Status.TIMEOUT
    assert result.path is None and result.expanded > 0


@needs_core
def test_no_convergence_phase_and_invalid_endpoints_match_the_reference():
    free = world_from_dict(
        {"boundary": {"center": [0, 0, 0], "radius": 6}, "obstacles": [], "start": [0, 0, 0], "goal": [2.0, 1.0, -0.5]}
    )
    result = same_search(free, step=0.5, accurate_convergence=False)
    assert result.status is Status.EXACT
    assert result.path.tolist() == [[0.0, 0.0, 0.0], [2.0, 1.0, -0.5]]  # a lattice node on the goal, in sight
    base = {"boundary": {"center": [0, 0, 0], "radius": 5}, "obstacles": [{"center": [0, 0, 0], "radius": 1}]}
    inside = world_from_dict({**base, "start": [0, 0, 0.5], "goal": [3, 0, 0]}, check_points=False)
    outside = world_from_dict({**base, "start": [3, 0, 0], "goal": [9, 0, 0]}, check_points=False)
    assert same_search(inside).status is Status.INVALID_START
    assert same_search(outside).status is Status.INVALID_GOAL


@pytest.mark.parametrize("name", PAPER)
def test_any_angle_paths_beat_the_cheapest_lattice_path(name):
    # astar-w1 finds a cheapest path on the lattice; parents in line of sight cut its corners
    world = load_world(WORLDS / f"{name}.json")
    theta = make_planner("thetastar").plan(Problem(world), Budget(30.0))
    lattice = make_planner("astar-w1").plan(Problem(world), Budget(30.0))
    assert theta.status is lattice.status is Status.EXACT
    assert check_path(world, theta.path).valid
    assert length(theta.path) < 0.97 * length(lattice.path)
    assert len(theta.path) < len(lattice.path) / 3
    # the vertices are lattice nodes (start + step * integers) up to the convergence tail, whose points
    # (at most one per convergence step, some skipped by line of sight) end the path
    step = make_planner("thetastar").get_params()["step"]
    offsets = (theta.path - np.asarray(world.start)) / step
    on_lattice = np.all(np.abs(offsets - np.round(offsets)) <= 1e-9, axis=1)
    tail = len(theta.path) - int(np.argmin(on_lattice)) if not on_lattice.all() else 0
    assert (
        on_lattice[0] and not on_lattice[len(theta.path) - tail :].any() and on_lattice[: len(theta.path) - tail].all()
    )
    assert 1 <= tail <= theta.convergence_steps


def test_the_same_world_gives_the_same_path_and_counts():
    world = load_world(WORLDS / "crowded.json")
    first, second = (make_planner("thetastar").plan(Problem(world), Budget(30.0)) for _ in range(2))
    assert np.array_equal(first.path, second.path)
    assert (first.expanded, first.collision_checks) == (second.expanded, second.collision_checks)


# --------------------------------------------------------------------------- without the compiled core

CASES = [
    ("single,multi,crowded,cup,wall", "thetastar"),
    ("single,crowded,pocket", "thetastar-sc,astar-sc"),
]
FIELDS = ("world", "planner", "run", "status", "path", "expanded", "collision_checks", "params")

SCRIPT = """
import json, sys
from spherebench.benchmarks.running.specs import WorldEntry
from spherebench.benchmarks.running.runner import run_benchmark
from spherebench import validity
from spherebench.world import load_world
worlds_dir, cases, fields = sys.argv[1], json.loads(sys.argv[2]), json.loads(sys.argv[3])
assert not validity.COMPILED
records = []
for worlds, planners in cases:
    entries = [WorldEntry(load_world(f"{worlds_dir}/{w}.json")) for w in worlds.split(",")]
    result = run_benchmark(entries, planners.split(","), runs=1, time_limit_s=60.0, seed=4)
    records += [{k: r[k] for k in fields} for r in result.records]
print(json.dumps(records))
"""


@needs_core
def test_the_fallback_gives_the_same_paths_and_counts_as_the_compiled_core():
    from spherebench.benchmarks.running.runner import run_benchmark
    from spherebench.benchmarks.running.specs import WorldEntry

    env = {**os.environ, "SPHEREBENCH_PURE_PYTHON": "1"}
    done = subprocess.run(
        [sys.executable, "-c", SCRIPT, str(WORLDS), json.dumps(CASES), json.dumps(FIELDS)],
        env=env,
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert done.returncode == 0, done.stderr
    fallback = json.loads(done.stdout)
    compiled = []
    for worlds, planners in CASES:
        entries = [WorldEntry(load_world(WORLDS / f"{w}.json")) for w in worlds.split(",")]
        result = run_benchmark(entries, planners.split(","), runs=1, time_limit_s=60.0, seed=4)
        compiled += [{k: r[k] for k in FIELDS} for r in result.records]
    assert len(fallback) == len(compiled) == 5 + 6
    assert all(r["status"] == "exact" for r in compiled)
    for ours, theirs in zip(fallback, compiled):
        assert ours == theirs, (ours["world"], ours["planner"])  # paths bit for bit (JSON floats)
