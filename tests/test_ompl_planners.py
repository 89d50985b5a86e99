"""OMPL's planners behind the toolkit interface: the table, the runs, the objective, the simplifier.

Every plan() here runs in a worker process (spherebench.isolation).  Checks
that need OMPL objects themselves (getter defaults, the ported objective, the
KPIECE trees) run in a throwaway interpreter, so this process never builds an
OMPL object.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from spherebench.errors import ParameterError
from spherebench.geometry import check_path
from spherebench.metrics import path_clearance, path_length
from spherebench.planner import Budget, Problem, Status, make_planner, planner_names
from spherebench.planners.ompl.adapter import (
    FIRST_SOLUTION_REPRODUCIBLE,
    OMPL_PLANNERS,
    PHASES,
    PROGRESS_INTERVAL_S,
    REPRODUCIBLE,
    THREADED,
    ompl_seed,
    progress_grid,
)
from spherebench.world import load_world, world_from_dict

ROOT = Path(__file__).resolve().parents[1]
SINGLE = load_world(ROOT / "worlds" / "single.json")  # one sphere across the straight line
CROWDED = load_world(ROOT / "worlds" / "crowded.json")

# every geometric planner OMPL 2.0.1's bindings offer
EXPECTED = {
    "rrt",
    "rrtconnect",
    "rrtstar",
    "informedrrtstar",
    "sorrtstar",
    "prm",
    "prmstar",
    "bitstar",
    "fmt",
    "bfmt",
    "kpiece1",
    "bkpiece1",
    "lbkpiece1",
    "aorrtc",
}


def run_script(body: str) -> dict:
    """Run ``body`` in a fresh interpreter (cwd: the project); it prints one JSON object."""
    script = "import json, os, sys\n" + textwrap.dedent(body) + "\nsys.stdout.flush()\nos._exit(0)\n"
    done = subprocess.run([sys.executable, "-c", script], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


def plan(name: str, world=SINGLE, limit: float = 0.5, seed: int = 3, **params):
    return make_planner(name, **params).plan(Problem(world), Budget(limit), seed=seed)


# --------------------------------------------------------------------------- the table


def test_every_geometric_planner_is_registered_by_lower_case_name():
    assert set(OMPL_PLANNERS) == EXPECTED
    assert EXPECTED <= set(planner_names())
    for name, info in OMPL_PLANNERS.items():
        assert info.class_name.lower() == name


def test_capability_flags_are_the_tables_and_every_planner_reads_them():
    assert THREADED == ("prm", "prmstar")
    assert REPRODUCIBLE == ("rrt", "rrtconnect", "fmt", "bfmt", "kpiece1", "bkpiece1", "lbkpiece1")
    assert FIRST_SOLUTION_REPRODUCIBLE == ("rrtstar", "informedrrtstar", "sorrtstar", "bitstar", "aorrtc")
    for name, info in OMPL_PLANNERS.items():
        planner = make_planner(name)
        assert (planner.threaded, planner.reproducible, planner.anytime) == (
            info.threaded,
            info.reproducible,
            info.anytime,
        )
        # a planner that stops at its first path is reproducible; a threaded one is not
        assert info.reproducible == ("no" if info.threaded else "first solution" if info.anytime else "yes")
    assert make_planner("astar").threaded is False and make_planner("astar").reproducible == "yes"


def test_declared_defaults_are_what_ompl_reports():
    got = run_script("""
        from spherebench.planners.ompl.adapter import OMPL_PLANNERS, ompl_getter_defaults
        print(json.dumps({name: ompl_getter_defaults(name) for name in OMPL_PLANNERS}))
    """)
    for name, info in OMPL_PLANNERS.items():
        for spec in info.params:
            if spec.name not in info.setters or spec.default is None:
                continue  # the objective; None means "OMPL's own choice" (read back after the run)
            if (name, spec.name) == ("prm", "max_nearest_neighbors"):
                assert got[name][spec.name] == 0  # PRM fills in its default of 10 at set-up (checked below)
                continue
            assert got[name][spec.name] == pytest.approx(spec.default), (name, spec.name)


def test_parameters_reach_ompl_and_are_read_back():
    result = plan("rrt", range=0.75)
    assert result.solved and result.params["range"] == 0.75
    assert np.linalg.norm(np.diff(result.path, axis=0), axis=1).max() <= 0.75 + 1e-9  # no extension is longer
    assert plan("prm", limit=0.2).params["max_nearest_neighbors"] == 10
    auto = plan("rrtconnect").params["range"]
    assert auto == pytest.approx(0.2 * math.sqrt(3) * 20.0)  # OMPL's automatic range, read back


@pytest.mark.parametrize(
    "params, words",
    [
        ({"nonsense": 1}, "unknown parameter"),
        ({"goal_bias": 1.5}, "<= 1"),
        ({"informed_sampling": True, "sample_rejection": True}, "cannot both"),
        ({"ordered_sampling": True}, "ordered_sampling needs"),
        ({"pruned_measure": True}, "pruned_measure needs"),
        ({"objective": "speed"}, "must be one of"),
    ],
)
def test_bad_parameters_are_refused_before_planning(params, words):
    with pytest.raises(ParameterError, match=words):
        make_planner("rrtstar", **params).plan(Problem(SINGLE), Budget(0.1))


@pytest.mark.parametrize("name", ["prm", "prmstar", "fmt", "bfmt", "aorrtc"])
def test_planners_that_cannot_optimize_clearance_refuse_it(name):
    with pytest.raises(ParameterError, match="length"):
        make_planner(name, objective="clearance").get_params()


# --------------------------------------------------------------------------- runs


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_every_planner_solves_a_world_with_an_exactly_valid_path(name):
    result = plan(name)
    assert result.status is Status.EXACT, result.message
    assert check_path(SINGLE, result.path).valid
    assert result.collision_checks > 0
    assert result.first_solution_s is not None and 0 < result.first_solution_s <= result.time_s


@pytest.mark.parametrize("name", sorted(REPRODUCIBLE))
def test_same_seed_same_path(name):
    # a generous limit: these stop at their first path, and a timeout under load would hide the point
    first, second = plan(name, world=CROWDED, limit=5.0, seed=11), plan(name, world=CROWDED, limit=5.0, seed=11)
    assert first.solved and second.solved
    assert np.array_equal(first.path, second.path)


@pytest.mark.parametrize("name", sorted(FIRST_SOLUTION_REPRODUCIBLE))
def test_same_seed_same_first_solution_for_anytime_planners(name):
    first, second = plan(name, world=CROWDED, limit=0.3, seed=11), plan(name, world=CROWDED, limit=0.3, seed=11)
    assert first.solved and second.solved
    assert first.first_solution_cost == second.first_solution_cost


def test_invalid_start_is_reported_not_raised():
    world = world_from_dict(
        {
            "boundary": {"center": [0, 0, 0], "radius": 10},
            "safety_rim": 0.3,
            "obstacles": [{"center": [0, 0, 0], "radius": 2}],
            "start": [0.5, 0, 0],
            "goal": [5, 0, 0],
        },
        check_points=False,
    )
    for name in ("rrtconnect", "rrtstar", "aorrtc"):
        result = make_planner(name).plan(Problem(world), Budget(0.2), seed=1)
        assert result.status is Status.INVALID_START and result.path is None


def test_aorrtc_never_returns_a_path_the_check_rejects():
    # AORRTC's own simplifier turns a straight-line path into [goal, goal] and answers
    # "invalid goal"; whatever it does, only an exact status with a valid path counts.
    free = world_from_dict(
        {"boundary": {"center": [0, 0, 0], "radius": 10}, "obstacles": [], "start": [-5, 0, 0], "goal": [5, 0, 0]}
    )
    result = plan("aorrtc", world=free, limit=0.3)
    if result.status is Status.EXACT:
        assert check_path(free, result.path).valid
    else:
        assert result.status is Status.ERROR and result.path is None and "invalid goal" in result.message


def test_seed_zero_and_negative_seeds_are_valid_ompl_seeds():
    assert ompl_seed(0) == 1 and ompl_seed(-1) >= 1 and ompl_seed(2**40) < 2**32
    assert len({ompl_seed(k) for k in range(100)}) == 100


# --------------------------------------------------------------------------- best cost over time


def test_progress_grid_is_fixed():
    assert progress_grid(0.2) == [0.05, 0.1, 0.15, 0.2]
    assert progress_grid(0.01) == []
    assert PROGRESS_INTERVAL_S == 0.05


@pytest.mark.parametrize("objective", ["length", "clearance"])
def test_cost_history_is_sampled_on_the_grid_and_ends_at_the_returned_path(objective):
    result = plan("rrtstar", world=CROWDED, limit=0.4, objective=objective)
    assert result.solved
    times = [t for t, _ in result.cost_history]
    assert times == progress_grid(0.4)
    costs = [c for _, c in result.cost_history if c is not None]
    assert all(c is None for t, c in result.cost_history if t < result.first_solution_s)
    measure = path_length if objective == "length" else (lambda p: path_clearance(CROWDED, p))
    assert costs[-1] == pytest.approx(measure(result.path))
    steps = np.diff(costs)
    assert np.all(steps <= 1e-12) if objective == "length" else np.all(steps >= -1e-12)  # never worse
    first = result.first_solution_cost
    assert (costs[-1] <= first + 1e-12) if objective == "length" else (costs[-1] >= first - 1e-12)
    assert result.objective == objective


def test_planners_that_stop_at_the_first_path_have_no_history():
    result = plan("rrtconnect")
    assert result.cost_history is None and result.objective is None


# --------------------------------------------------------------------------- OMPL objects themselves


def test_ported_clearance_objective_behaves_like_ompls():
    got = run_script("""
        import math
        import numpy as np
        from ompl import base as ob
        from spherebench.planners.ompl import adapter as P
        from spherebench.metrics import path_clearance
        from spherebench.planner import Problem
        from spherebench.validity import ValidityChecker
        from spherebench.world import load_world
        world = load_world("worlds/crowded.json")
        scene = P._build_scene(Problem(world), ValidityChecker(world), "clearance")
        obj = scene.objective
        a, b = scene.space.allocState(), scene.space.allocState()
        for i, (x, y) in enumerate(zip((-7, -5, -2), (7, 5, 3))):
            a[i], b[i] = float(x), float(y)
        P._ALIVE.append(scene)
        print(json.dumps({
            "state": obj.stateCost(a).value(), "state_exact": path_clearance(world, np.array([[-7, -5, -2.]])),
            "motion": obj.motionCost(a, b).value(),
            "motion_exact": path_clearance(world, np.array([[-7, -5, -2.], [7, 5, 3.]])),
            "combine": obj.combineCosts(ob.Cost(2.0), ob.Cost(1.0)).value(),
            "better": obj.isCostBetterThan(ob.Cost(2.0), ob.Cost(1.0)),
            "worse": obj.isCostBetterThan(ob.Cost(1.0), ob.Cost(2.0)),
            "identity": str(obj.identityCost().value()), "infinite": str(obj.infiniteCost().value()),
            "satisfied_by_any": obj.isSatisfied(ob.Cost(1e9)),
        }))
    """)
    assert got["state"] == pytest.approx(got["state_exact"])
    assert got["motion"] == pytest.approx(got["motion_exact"]) and got["motion"] < got["state"]
    assert got["combine"] == 1.0 and got["better"] and not got["worse"]
    assert got["identity"] == "inf" and got["infinite"] == "-inf"
    assert not got["satisfied_by_any"]  # as OMPL's: the threshold is +inf, optimise to the limit


def test_kpiece_trees_hold_only_states_and_motions_the_checker_accepted():
    # The bindings answer KPIECE's 3-argument checkMotion with the 2-argument one and leave
    # lastValid's fraction at 0: a rejected motion must never leave part of itself in a tree.
    got = run_script("""
        import numpy as np
        from ompl import base as ob, geometric as og, util as ou
        from spherebench.planners.ompl import adapter as P
        from spherebench.geometry import motion_valid, point_valid
        from spherebench.planner import Problem
        from spherebench.validity import ValidityChecker
        from spherebench.world import world_from_dict
        ou.setLogLevel(ou.LOG_NONE)
        ou.RNG.setSeed(5)
        rng = np.random.default_rng(3)
        obstacles = []
        while len(obstacles) < 150:
            c = rng.uniform(-8, 8, 3)
            if min(np.linalg.norm(c - [-7, 0, 0]), np.linalg.norm(c - [7, 0, 0])) > 2 and np.linalg.norm(c) < 8.5:
                obstacles.append({"center": c.tolist(), "radius": 1.0})
        world = world_from_dict({"boundary": {"center": [0, 0, 0], "radius": 10}, "obstacles": obstacles,
                                 "safety_rim": 0.2, "start": [-7, 0, 0], "goal": [7, 0, 0]})
        out = {}
        for name in ("KPIECE1", "BKPIECE1"):
            checker = ValidityChecker(world)
            scene = P._build_scene(Problem(world), checker, "length")
            planner = getattr(og, name)(scene.si)
            planner.setProblemDefinition(scene.pdef)
            planner.setup()
            planner.solve(ob.timedPlannerTerminationCondition(0.3))
            data = ob.PlannerData(scene.si)
            planner.getPlannerData(data)
            points = [(data.getVertex(i).getState()[0], data.getVertex(i).getState()[1],
                       data.getVertex(i).getState()[2]) for i in range(data.numVertices())]
            edges = [(i, j) for i in range(len(points)) for j in data.getEdges(i)]
            out[name] = {"vertices": len(points), "edges": len(edges), "motions": checker.counts.motions,
                         "bad_vertices": sum(not point_valid(world, p) for p in points),
                         "bad_edges": sum(not motion_valid(world, points[i], points[j]) for i, j in edges)}
            P._ALIVE.extend((planner, data, scene))
        print(json.dumps(out))
    """)
    for name, tree in got.items():
        assert tree["bad_vertices"] == 0 and tree["bad_edges"] == 0, (name, tree)
        assert tree["motions"] > tree["edges"] > 0, (name, tree)  # some motions were rejected, none kept in part


def test_solve_here_is_the_workers_code_path_and_times_its_phases():
    got = run_script("""
        from spherebench.planners.ompl.adapter import PHASES, solve_here
        from spherebench.planners.ompl.scene import RUN_PHASES, SETUP_PHASES
        from spherebench.planners.ompl.scene import make_validators
        from spherebench.planner import Budget, Problem, make_planner
        from spherebench.world import load_world
        problem = Problem(load_world("worlds/crowded.json"))
        spent, calls = {}, []
        result = solve_here(make_planner("rrtconnect"), problem, Budget(5.0), seed=11, phases=spent)

        def validators(ob, si, checker):
            calls.append(1)
            return make_validators(ob, si, checker)

        again = solve_here(make_planner("rrtconnect"), problem, Budget(5.0), seed=11, validators=validators)
        kept_spent = {}
        kept = solve_here(make_planner("rrtconnect"), problem, Budget(5.0), seed=11, validators=validators,
                          phases=kept_spent)
        print(json.dumps({"phases": list(spent), "to_first": sum(spent[p] for p in RUN_PHASES[:3]),
                          "to_end": sum(spent[p] for p in RUN_PHASES[:4]), "first_solution_s": result.first_solution_s,
                          "setup": sum(spent[p] for p in SETUP_PHASES), "setup_s": result.setup_s,
                          "time_s": result.time_s, "path": result.path.tolist(), "again": again.path.tolist(),
                          "kept_phases": list(kept_spent), "kept_setup_s": kept.setup_s, "kept": kept.path.tolist(),
                          "calls": len(calls)}))
    """)
    assert got["phases"] == list(PHASES)
    assert got["setup"] == pytest.approx(got["setup_s"], abs=1e-9)
    # the second call with the same validators kept its set-up: the run's phases only, no setup_s
    assert got["kept_phases"] == list(PHASES[len(PHASES) - 5 :]) and got["kept_setup_s"] is None
    assert got["kept"] == got["path"]
    assert got["to_first"] == pytest.approx(got["first_solution_s"], abs=1e-9)
    assert got["to_end"] == pytest.approx(got["time_s"], abs=1e-9)
    assert got["calls"] == 1 and got["again"] == got["path"]  # the validators hook replaces the callbacks only
    # the same path as a worker's run of the same seed
    assert np.array_equal(plan("rrtconnect", world=CROWDED, limit=5.0, seed=11).path, np.array(got["path"]))


# --------------------------------------------------------------------------- simplification


def test_simplifier_shortens_any_planners_path_and_keeps_it_valid():
    from spherebench.benchmarks.running.simplify import SimplifyingPlanner

    for name in ("astar", "rrt"):
        result = SimplifyingPlanner(make_planner(name)).plan(Problem(CROWDED), Budget(1.0), seed=4)
        assert result.solved
        simplified = result.simplified
        assert check_path(CROWDED, simplified.path).valid
        assert np.array_equal(simplified.path[0], CROWDED.start)
        assert path_length(simplified.path) <= path_length(result.path) + 1e-9
        assert len(simplified.path) <= len(result.path)
        assert simplified.time_s > 0 and simplified.collision_checks > 0


def test_simplifier_is_deterministic_for_a_seed_and_smoothing_stays_valid():
    from spherebench.benchmarks.running.simplify import SimplifyingPlanner

    astar = make_planner("astar")
    runs = [
        SimplifyingPlanner(astar, smooth=smooth).plan(Problem(CROWDED), Budget(1.0), seed=4)
        for smooth in (False, False, True)
    ]
    assert np.array_equal(runs[0].simplified.path, runs[1].simplified.path)
    assert check_path(CROWDED, runs[2].simplified.path).valid
    assert runs[2].simplified.smooth is True
