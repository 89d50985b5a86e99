"""D* Lite (``dstarlite``): optimal at every planning call of a sensing run, and the compiled core is its specification.

The oracle is a plain Dijkstra over the same lattice on the same known world,
written here: from the robot's node to the goal nodes (lattice nodes within the
convergence radius, valid, whose accurate-convergence tail succeeds), each at
the cost of its distance to the goal.  ``astar-w1`` from scratch (weight 1, the
same step) is compared too: its f = g + h where its convergence phase starts.
"""

from __future__ import annotations

import heapq
import math
import time

import numpy as np
import pytest
from conftest import WORLDS, make_world, sealed_shell, sealed_world

from spherebench.benchmarks.running.sensing.robot import run_sensing
from spherebench.geometry import check_path
from spherebench.planner import Budget, Problem, Status, make_planner
from spherebench.planners.lattice.astar import DIRECTIONS
from spherebench.planners.lattice.dstarlite import DStarLite
from spherebench.planners.spec.astar import ReferenceSearch
from spherebench.validity import COMPILED, ValidityChecker
from spherebench.world import World, load_world, world_from_dict

EDGE = np.linalg.norm(DIRECTIONS, axis=1)


class RecordingDStarLite(DStarLite):
    """``dstarlite`` that keeps (known world, result, lattice count) of every planning call (in this process)."""

    def __init__(self, *, reference: bool = False, **params):
        super().__init__(**params)
        self.reference = reference
        self.calls: list[tuple[World, object, int]] = []

    def sensing_session(self, problem, *, reference=False):
        session = super().sensing_session(problem, reference=self.reference or reference)
        plan = session.plan

        def recorded(known, budget, seed=None):
            result = plan(known, budget, seed)
            self.calls.append((known, result, session.lattice_count))
            return result

        session.plan = recorded
        return session


def random_world(seed: int) -> tuple[World, dict, float]:
    """A random world, D* Lite parameters and a sensing radius.

    Start and goal are free and apart, and half the spheres make a rough wall across the
    segment between them, so that the robot meets obstacles it could not see from afar.
    """
    rng = np.random.default_rng(5000 + seed)
    radius = 6.0
    rim = float(rng.choice([0.0, 0.1, 0.25]))

    def inside():
        while True:
            p = rng.uniform(-0.75 * radius, 0.75 * radius, 3).round(3)
            if np.linalg.norm(p) < 0.75 * radius:
                return p

    start, goal = inside(), inside()
    while np.linalg.norm(goal - start) < 6.0:
        start, goal = inside(), inside()
    axis = (goal - start) / np.linalg.norm(goal - start)
    across = np.linalg.svd(axis.reshape(1, 3))[2][1:]  # two unit vectors perpendicular to the axis
    middle = start + (goal - start) * rng.uniform(0.35, 0.65)
    spheres = []
    for _ in range(int(rng.integers(15, 40))):
        centre = middle + across.T @ rng.uniform(-3.0, 3.0, 2) + axis * rng.uniform(-0.8, 0.8)
        spheres.append({"center": centre.round(3).tolist(), "radius": round(float(rng.uniform(0.5, 1.1)), 3)})
    for _ in range(int(rng.integers(5, 25))):
        spheres.append(
            {
                "center": rng.uniform(-radius, radius, 3).round(3).tolist(),
                "radius": round(float(rng.uniform(0.3, 1.2)), 3),
            }
        )
    spheres = [
        s for s in spheres if min(np.linalg.norm(p - s["center"]) for p in (start, goal)) > s["radius"] + rim + 0.05
    ]
    world = world_from_dict(
        {
            "name": f"random-{seed}",
            "boundary": {"center": [0, 0, 0], "radius": radius},
            "safety_rim": rim,
            "start": start.tolist(),
            "goal": goal.tolist(),
            "obstacles": spheres,
        }
    )
    params = {"step": float(rng.choice([0.5, 0.7, 1.0])), "threshold": float(rng.choice([0.5, 1.0]))}
    return world, params, float(rng.choice([0.5, 1.0, 1.5, 2.0]))


def lattice_optimum(known: World, anchor, params: dict) -> float:
    """Dijkstra on the lattice from ``known``'s start (a node): the least g(n) + |n - goal| over goal nodes n."""
    step = params["step"]
    radius = max(params["threshold"], step)
    tolerance = known.goal_tolerance
    checker = ValidityChecker(known)
    goal = np.asarray(known.goal, dtype=float)
    tails = ReferenceSearch(
        known.start,
        known.goal,
        checker,
        step=step,
        weight=1.0,
        threshold=params["threshold"],
        tolerance=tolerance,
        accurate_convergence=True,
        deadline=math.inf,
    )

    def point(index):
        return anchor + step * np.asarray(index, dtype=float)

    start = tuple(int(v) for v in np.rint((np.asarray(known.start) - anchor) / step))
    assert np.array_equal(point(start), np.asarray(known.start))
    best = math.inf
    done = set()
    queue = [(0.0, start)]
    while queue:
        g, index = heapq.heappop(queue)
        if g >= best:
            break
        if index in done:
            continue
        done.add(index)
        p = point(index)
        h = float(np.linalg.norm(p - goal))
        if h <= radius and g + h < best and checker.point_valid(p) and tails.converge(p, h) is not None:
            best = g + h
        neighbours = [tuple(int(v) for v in np.asarray(index) + d) for d in DIRECTIONS]
        valid = checker.motions_valid_from(p, np.array([point(n) for n in neighbours]))
        for n, ok, cost in zip(neighbours, valid, EDGE * step):
            if ok and n not in done:
                heapq.heappush(queue, (g + cost, n))
    return best


def criterion(path: np.ndarray, lattice_count: int, goal) -> float:
    """Lattice cost of the path's lattice part plus its last node's distance to the goal."""
    lattice = path[:lattice_count]
    cost = float(np.linalg.norm(np.diff(lattice, axis=0), axis=1).sum()) if len(lattice) > 1 else 0.0
    return cost + float(np.linalg.norm(lattice[-1] - np.asarray(goal)))


def sensing_run(world, params, radius, *, reference=False, time_limit_s=120.0):
    planner = RecordingDStarLite(reference=reference, **params)
    result = run_sensing(planner, Problem(world), Budget(time_limit_s), 1, radius)
    return planner, result


RANDOM_WORLDS = 50


@pytest.mark.parametrize("seed", range(RANDOM_WORLDS))
def test_every_planning_call_is_as_cheap_as_an_optimal_search_from_scratch(seed):
    world, params, radius = random_world(seed)
    planner, result = sensing_run(world, params, radius)
    assert result.status in (Status.EXACT, Status.INFEASIBLE), result.message
    if result.status is Status.EXACT:
        assert check_path(world, result.path).valid
    anchor = np.asarray(world.start, dtype=float)
    for call, (known, plan, lattice_count) in enumerate(planner.calls):
        optimum = lattice_optimum(known, anchor, params)
        if plan.status is Status.INFEASIBLE:
            assert optimum == math.inf, f"call {call}: D* Lite found no path, Dijkstra one of {optimum}"
            continue
        assert plan.status is Status.EXACT, plan.message
        assert check_path(known, plan.path).valid
        found = criterion(plan.path, lattice_count, world.goal)
        assert found == pytest.approx(optimum, rel=1e-9, abs=1e-9), f"call {call}"
        # astar-w1 from scratch on the same known world, from the same node, with the same step
        astar = make_planner("astar-w1", **params).plan(Problem(known), Budget(60.0))
        assert astar.status is Status.EXACT, astar.message
        ends = len(astar.path) - astar.convergence_steps
        assert criterion(astar.path, ends, world.goal) == pytest.approx(found, rel=1e-9, abs=1e-9), f"call {call}"


def test_the_random_runs_replan_and_take_every_way_to_a_node():
    # the comparison above proves less than it claims unless the runs replan, and the robot's
    # ways back to a lattice node (ahead to the next one, back to the last) are taken
    replans, revisits = 0, 0
    for seed in range(RANDOM_WORLDS):
        world, params, radius = random_world(seed)
        planner, result = sensing_run(world, params, radius)
        replans += result.replans
        travelled = [tuple(p) for p in result.travelled]
        revisits += len(travelled) - len(set(travelled))
    assert replans > RANDOM_WORLDS and revisits > 0


@pytest.mark.parametrize("name", ["crowded", "cup", "wall", "pocket"])
def test_repairing_does_less_work_than_searching_again(name):
    # expansions and checks of the replans, against a new search on the same known world from the same node
    world = load_world(WORLDS / f"{name}.json")
    planner, result = sensing_run(world, {}, 2.0)
    assert result.status is Status.EXACT and result.replans >= 1
    replans = [plan for _, plan, _ in planner.calls[1:]]
    fresh = [make_planner("dstarlite").plan(Problem(known), Budget(60.0)) for known, _, _ in planner.calls[1:]]
    assert [f.status for f in fresh] == [p.status for p in replans]
    assert sum(p.expanded for p in replans) < sum(f.expanded for f in fresh) / 2
    assert sum(p.collision_checks for p in replans) < sum(f.collision_checks for f in fresh)


# ---------------------------------------------------------------- the compiled core against its specification


def assert_same_runs(world, params, radius, *, time_limit_s=120.0):
    """A whole sensing run with the compiled core and with the specification: every call identical."""
    compiled, first = sensing_run(world, params, radius, time_limit_s=time_limit_s)
    reference, second = sensing_run(world, params, radius, reference=True, time_limit_s=time_limit_s)
    assert first.status is second.status, (first.message, second.message)
    assert np.array_equal(first.travelled, second.travelled)
    assert len(compiled.calls) == len(reference.calls)
    for (known_a, a, count_a), (known_b, b, count_b) in zip(compiled.calls, reference.calls):
        assert known_a.obstacles == known_b.obstacles and known_a.start == known_b.start
        assert a.status is b.status, (a.message, b.message)
        assert (a.expanded, a.generated, a.convergence_steps) == (b.expanded, b.generated, b.convergence_steps)
        assert a.collision_checks == b.collision_checks
        if b.path is None:
            assert a.path is None
        else:
            assert np.array_equal(a.path, b.path) and count_a == count_b  # bit for bit
    return first


needs_core = pytest.mark.skipif(
    not COMPILED, reason="needs the compiled core (spherebench._core): compares it with its specification"
)


@needs_core
@pytest.mark.parametrize("seed", range(RANDOM_WORLDS))
def test_the_compiled_core_is_its_specification_on_random_sensing_runs(seed):
    assert_same_runs(*random_world(seed))


@needs_core
@pytest.mark.parametrize("radius", [1.0, 2.0, 5.0])
@pytest.mark.parametrize("name", ["single", "multi", "crowded", "cup", "wall", "pocket"])
def test_the_compiled_core_is_its_specification_on_the_paper_worlds(name, radius):
    result = assert_same_runs(load_world(WORLDS / f"{name}.json"), {}, radius)
    assert result.status is Status.EXACT


@needs_core
def test_the_compiled_core_is_its_specification_when_there_is_no_path():
    result = assert_same_runs(sealed_world(), {}, 5.0)
    assert result.status is Status.INFEASIBLE


@needs_core
@pytest.mark.parametrize("accurate_convergence", [True, False])
def test_the_compiled_core_is_its_specification_with_either_goal_end(accurate_convergence):
    world = load_world(WORLDS / "cup.json")
    params = {"step": 0.5, "accurate_convergence": accurate_convergence, "tolerance": 0.3}
    world = world_from_dict({**world.to_dict(), "goal_tolerance": 0.3})
    result = assert_same_runs(world, params, 2.0)
    assert result.status is Status.EXACT


def test_a_search_out_of_time_is_a_timeout():
    # a sealed start with a large inside to search, and 10 ms to do it
    shell = sealed_shell(40.0, 2000, 3.0)
    world = world_from_dict(
        {"boundary": {"center": [0, 0, 0], "radius": 100}, "obstacles": shell, "start": [0, 0, 0], "goal": [90, 0, 0]}
    )
    began = time.perf_counter()
    # without the compiled core, building the checker over 2000 spheres and the goal region takes
    # some 10 ms before the search starts
    result = make_planner("dstarlite").plan(Problem(world), Budget(0.01 if COMPILED else 0.2))
    assert result.status is Status.TIMEOUT and result.path is None and result.expanded > 0
    assert time.perf_counter() - began < 1.0


def test_the_session_plans_from_lattice_nodes_only():
    world = make_world()
    session = DStarLite().sensing_session(Problem(world))
    assert session.plan(world, Budget(5.0)).status is Status.EXACT
    off_lattice = world_from_dict({**world.to_dict(), "start": [-4.9, 0.1, 0.0]})
    with pytest.raises(ValueError, match="lattice nodes only"):
        session.plan(off_lattice, Budget(5.0))


FALLBACK_SCRIPT = """
import json, sys
from spherebench.benchmarks.running.specs import WorldEntry
from spherebench.benchmarks.running.runner import run_benchmark
from spherebench.benchmarks.running.sensing.robot import SensingOptions
from spherebench import validity
from spherebench.world import load_world
assert not validity.COMPILED
worlds_dir, names, fields = sys.argv[1], sys.argv[2].split(","), json.loads(sys.argv[3])
entries = [WorldEntry(load_world(f"{worlds_dir}/{name}.json")) for name in names]
result = run_benchmark(entries, ["dstarlite", "astar"], runs=1, time_limit_s=120.0, sensing=SensingOptions(2.0))
print(json.dumps([{k: r[k] for k in fields} for r in result.records]))
"""
FALLBACK_FIELDS = ["world", "planner", "status", "path", "expanded", "collision_checks", "replans", "known_obstacles"]


@needs_core
def test_the_pure_python_fallback_gives_the_same_sensing_runs():
    import json
    import os
    import subprocess
    import sys

    from spherebench.benchmarks.running.runner import run_benchmark
    from spherebench.benchmarks.running.sensing.robot import SensingOptions
    from spherebench.benchmarks.running.specs import WorldEntry

    names = ["crowded", "wall"]
    env = {**os.environ, "SPHEREBENCH_PURE_PYTHON": "1"}
    done = subprocess.run(
        [sys.executable, "-c", FALLBACK_SCRIPT, str(WORLDS), ",".join(names), json.dumps(FALLBACK_FIELDS)],
        capture_output=True,
        text=True,
        env=env,
        timeout=900,
    )
    assert done.returncode == 0, done.stderr
    fallback = json.loads(done.stdout)
    entries = [WorldEntry(load_world(WORLDS / f"{name}.json")) for name in names]
    compiled = run_benchmark(entries, ["dstarlite", "astar"], runs=1, time_limit_s=120.0, sensing=SensingOptions(2.0))
    assert [{k: r[k] for k in FALLBACK_FIELDS} for r in compiled.records] == fallback
    assert all(r["status"] == "exact" for r in fallback)
