"""The compiled core cannot crash or run away: parameter ranges, the memory cap, budgets, Ctrl-C, in-use guards.

Times are compared with loose slack (LATE_S): this machine is shared, and a process can be kept off
the CPU for tens of milliseconds by others; the checks still fail when a loop ignores the clock
(the issue's D* Lite case took seconds).
"""

from __future__ import annotations

import math
import resource
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest
from conftest import REPO, make_world

from spherebench.errors import ParameterError
from spherebench.planner import Budget, Problem, Status, make_planner
from spherebench.planners.lattice.astar import INDEX_SPAN, ModifiedAStar, _Search
from spherebench.validity import COMPILED, CORE, ValidityChecker

pytestmark = pytest.mark.skipif(not COMPILED, reason="the compiled core is not built")

LATE_S = 0.1  # slack over a time limit, for a shared machine (see the module docstring)
LATTICE = ("astar", "astar-w1", "astar-sc", "thetastar", "thetastar-sc", "dstarlite")
EDGES = (
    0.5
    * np.linalg.norm(
        np.array([(x, y, z) for x in (-1, 0, 1) for y in (-1, 0, 1) for z in (-1, 0, 1) if (x, y, z) != (0, 0, 0)]),
        axis=1,
    )
).tolist()


def big_arena(radius=1000.0):
    """A large arena with a ball between start and goal: a tiny step makes an enormous search."""
    return make_world(
        [((0.0, 0.0, 0.0), 0.4 * radius)], radius=radius, start=(-0.9 * radius, 0, 0), goal=(0.9 * radius, 0, 0)
    )


# ------------------------------------------------------------------ ranges


@pytest.mark.parametrize("name", LATTICE)
@pytest.mark.parametrize(
    "params, words",
    [
        ({"threshold": 20.5}, "threshold must be <= the arena's diameter 20"),
        ({"step": 21.0}, "step must be <= the arena's diameter 20"),
        ({"step": 1e-5}, "too small for this arena"),
        ({"memory_limit_mb": 0}, "memory_limit_mb must be >= 1"),
        ({"tolerance": 0.0}, "tolerance must be > 0"),
    ],
)
def test_out_of_range_parameters_are_parameter_errors(name, params, words):
    planner = make_planner(name, **{k: v for k, v in params.items()})
    with pytest.raises(ParameterError, match=words):
        planner.check_problem(Problem(make_world()))


def test_weight_has_an_upper_bound():
    with pytest.raises(ParameterError, match="weight must be <= 100"):
        make_planner("astar", weight=101).get_params()


def test_the_key_range_rule_admits_the_smallest_step_it_names():
    world = make_world()
    extent = math.dist(world.start, world.boundary.center) + world.boundary.radius + 1.0
    ModifiedAStar(step=extent / INDEX_SPAN * (1 + 1e-9)).check_problem(Problem(world))
    with pytest.raises(ParameterError, match="use step >="):
        ModifiedAStar(step=extent / INDEX_SPAN * (1 - 1e-6)).check_problem(Problem(world))


def test_bench_run_refuses_a_threshold_beyond_the_diameter_in_one_line(tmp_path):
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "spherebench.benchmarks",
            "run",
            str(REPO / "worlds" / "crowded.json"),
            "--planners",
            "dstarlite",
            "--param",
            "dstarlite.threshold=1e9",
            "--runs",
            "1",
        ],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=tmp_path,
    )
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "threshold must be <= the arena's diameter" in lines[0], done.stderr


def astar_arguments(checker, **changes):
    arguments = dict(
        checker=checker,
        start=[-5.0, 0, 0],
        goal=[5.0, 0, 0],
        step=0.5,
        weight=2.0,
        convergence_radius=1.0,
        tolerance=0.02,
        convergence=True,
        h_start=10.0,
        edge_costs=EDGES,
        time_left_s=1.0,
    )
    arguments.update(changes)
    return arguments


@pytest.mark.parametrize("entry", ["lattice_astar", "lattice_thetastar"])
@pytest.mark.parametrize(
    "changes, words",
    [
        ({"start": [math.nan, 0, 0]}, "start and goal must be finite"),
        ({"step": 0.0}, "step must be finite and > 0"),
        ({"step": math.inf}, "step must be finite"),
        ({"step": 1e-6}, "21-bit key range"),
        ({"step": 25.0}, "at most the arena's diameter"),
        ({"convergence_radius": 1e300}, "at most the arena's diameter"),
        ({"tolerance": -1.0}, "tolerance must be finite and > 0"),
        ({"weight": 1e9}, "weight must be between 1 and 100"),
        ({"h_start": math.nan}, "h_start"),
        ({"edge_costs": [0.0] * 26}, "edge_costs"),
        ({"time_left_s": math.nan}, "time_left_s"),
        ({"memory_limit_mb": 0.5}, "memory_limit_mb"),
        ({"memory_limit_mb": math.nan}, "memory_limit_mb"),
    ],
)
def test_the_c_entry_points_check_the_ranges_themselves(entry, changes, words):
    checker = ValidityChecker(make_world()).core
    with pytest.raises(ValueError, match=words):
        getattr(CORE, entry)(**astar_arguments(checker, **changes))


def test_dstarlite_entry_points_check_the_ranges():
    anchor, goal = [-5.0, 0, 0], [5.0, 0, 0]
    with pytest.raises(ValueError, match="step must be finite"):
        CORE.DStarLite(anchor, goal, math.nan, 0.02, 1.0, EDGES)
    with pytest.raises(ValueError, match="anchor and goal must be finite"):
        CORE.DStarLite([math.inf, 0, 0], goal, 0.5, 0.02, 1.0, EDGES)
    checker = ValidityChecker(make_world()).core
    empty = np.zeros(0)
    # a convergence radius far beyond the arena: the region box would leave the key range
    huge = CORE.DStarLite(anchor, goal, 0.5, 0.02, 1e12, EDGES)
    with pytest.raises(ValueError, match="diameter"):
        huge.replan(checker, None, empty, empty, 0, 0, 0, 1.0)
    tiny = CORE.DStarLite(anchor, goal, 1e-6, 0.02, 1.0, [e * 2e-6 for e in EDGES])
    with pytest.raises(ValueError, match="key range"):
        tiny.replan(checker, None, empty, empty, 0, 0, 0, 1.0)
    search = CORE.DStarLite(anchor, goal, 0.5, 0.02, 1.0, EDGES)
    with pytest.raises(ValueError, match="time_left_s"):
        search.replan(checker, None, empty, empty, 0, 0, 0, math.nan)
    assert search.replan(checker, None, empty, empty, 0, 0, 0, 1.0)[0] == "exact"
    with pytest.raises(ValueError, match="finite"):
        search.replan(checker, checker, np.array([math.nan, 0, 0]), np.array([1.0]), 0, 0, 0, 1.0)


def test_checker_and_shortcut_refuse_non_finite_input():
    class Ball:
        def __init__(self, center, radius):
            self.center, self.radius = center, radius

    with pytest.raises(ValueError, match=r"obstacles\[1\]"):
        CORE.Checker([Ball((0, 0, 0), 1.0), Ball((0, math.nan, 0), 1.0)], 0.0, (0.0, 0, 0), 10.0, 10.0, 1e-5)
    with pytest.raises(ValueError, match="radius"):
        CORE.Checker([], 0.0, (0.0, 0, 0), math.inf, 10.0, 1e-5)
    checker = ValidityChecker(make_world()).core
    with pytest.raises(ValueError, match="finite"):
        CORE.shortcut(
            checker, np.array([[0.0, 0, 0], [math.nan, 0, 0]]), 1e-8, 2**-12, 20, 3, 1e-7, 8, 1e-6, 8, 6, 1e-4
        )
    with pytest.raises(ValueError, match="cut_halvings"):
        CORE.shortcut(checker, np.zeros((2, 3)), 1e-8, 2**-12, 20, 3, 1e-7, 10**6, 1e-6, 8, 6, 1e-4)


# ------------------------------------------------------------------ the memory cap


class _Recording(_Search):
    """The compiled A* search, remembered (the test reads its peak_bytes)."""

    last: _Search | None = None

    def run(self):
        _Recording.last = self
        return super().run()


@pytest.mark.parametrize("name", ["astar-w1", "thetastar"])
def test_a_tiny_step_over_a_large_arena_stops_at_the_memory_cap(name):
    planner = make_planner(name, step=0.01, memory_limit_mb=8)
    search_type = type("Recorded", (_Recording, planner.search_type()), {})
    began = time.perf_counter()
    result = planner.plan_with(search_type, Problem(big_arena()), Budget(60.0))
    assert time.perf_counter() - began < 30  # stopped by the cap, long before the clock
    assert result.status is Status.ERROR
    assert "memory cap reached" in result.message and "memory_limit_mb=8 MiB" in result.message
    assert 0 < _Recording.last.peak_bytes <= 8 * 2**20


def test_dstarlite_stops_at_the_memory_cap_and_starts_over():
    world = make_world(radius=10.0)
    planner = make_planner("dstarlite", threshold=8, step=0.05, memory_limit_mb=16)
    session = planner.sensing_session(Problem(world))
    result = session.plan(world, Budget(30.0))
    assert result.status is Status.ERROR and "memory_limit_mb=16 MiB" in result.message
    core = session.search.core
    assert core.peak_bytes <= 16 * 2**20
    assert core.held_bytes < 2**20  # released: the next call initialises again


def test_the_cap_bounds_the_resident_size(tmp_path):
    """In a fresh process, a search capped at 64 MiB on a tiny step grows the peak RSS by less than 64 MiB + slack."""
    script = textwrap.dedent(
        """
        import resource, sys
        sys.path.insert(0, sys.argv[1])
        from test_core_limits import big_arena
        from spherebench.planner import Budget, Problem, make_planner
        world = big_arena()
        planner = make_planner("astar-w1", step=0.01, memory_limit_mb=64)
        planner.plan(Problem(world), Budget(0.01))  # every import and first touch done
        before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        result = planner.plan(Problem(world), Budget(120.0))
        after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        print(result.status.value, (after - before) // 1024)
        """
    )
    done = subprocess.run(
        [sys.executable, "-c", script, str(REPO / "tests")], capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr
    status, grown_mib = done.stdout.split()
    assert status == "error"
    assert int(grown_mib) < 64 + 16  # the cap, plus the path's conversion and allocator slack


def test_bench_run_memory_limit_sets_every_lattice_planner_and_is_recorded(tmp_path):
    out = tmp_path / "r.json"
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "spherebench.benchmarks",
            "run",
            str(REPO / "worlds" / "crowded.json"),
            "--planners",
            "astar,dstarlite,rrtconnect",
            "--memory-limit",
            "1",
            "--param",
            "astar.memory_limit_mb=3",
            "--runs",
            "1",
            "--time-limit",
            "0.5",
            "--json",
            str(out),
            "--quiet",
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode in (0, 1), done.stderr
    import json

    document = json.loads(out.read_text())
    assert document["settings"]["memory_limit_mb"] == 1
    params = {run["planner"]: run["params"] for run in document["runs"]}
    assert params["astar"]["memory_limit_mb"] == 3  # --param wins
    assert params["dstarlite"]["memory_limit_mb"] == 1
    assert "memory_limit_mb" not in params["rrtconnect"]


# ------------------------------------------------------------------ budgets and Ctrl-C


def test_the_issues_dstarlite_case_holds_its_budget():
    world = make_world(radius=10.0)
    planner = make_planner("dstarlite", threshold=8, step=0.05)
    rss_before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    began = time.perf_counter()
    result = planner.plan(Problem(world), Budget(0.2))
    assert time.perf_counter() - began <= 0.2 + LATE_S
    assert result.status is Status.TIMEOUT
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - rss_before < 600 * 1024  # KiB: was 1.5 GiB


def test_the_shortcut_holds_the_budget():
    """A long arc round a ball (each vertex sees only its neighbours, so string pulling asks n^2/2 motions):
    the compiled shortcut stops at the deadline and the path comes back unchanged."""
    from spherebench.planners.lattice.shortcut import shortcut_within

    world = make_world([((0.0, 0.0, 0.0), 5.0)], radius=100.0, start=(5.01, 0, 0), goal=(5.01, 0, 0.001))
    angles = np.linspace(0.0, 1.9 * np.pi, 40_000)
    path = np.column_stack([5.00001 * np.cos(angles), 5.00001 * np.sin(angles), np.zeros(angles.size)])
    began = time.perf_counter()
    out, finished = shortcut_within(world, ValidityChecker(world), path, time.perf_counter() + 0.05)
    assert time.perf_counter() - began <= 0.05 + LATE_S
    assert not finished and out is not None and np.array_equal(out, path)


def _interrupt_after(seconds):
    """Raise KeyboardInterrupt from a SIGALRM handler after ``seconds``; returns where its delay is put."""
    delays = []
    due = time.perf_counter() + seconds

    def handler(signum, frame):
        delays.append(time.perf_counter() - due)
        raise KeyboardInterrupt

    signal.signal(signal.SIGALRM, handler)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    return delays


@pytest.mark.parametrize(
    "name, params, world",
    [
        ("astar-w1", {"step": 0.01}, "big"),
        ("thetastar", {"step": 0.01}, "big"),
        ("dstarlite", {"threshold": 8, "step": 0.05}, "small"),  # Ctrl-C while it initialises
        ("dstarlite", {"step": 0.01}, "big"),
    ],
)
def test_ctrl_c_is_honoured_at_once(name, params, world):
    problem = Problem(big_arena() if world == "big" else make_world(radius=10.0))
    planner = make_planner(name, memory_limit_mb=4096, **params)
    previous = signal.getsignal(signal.SIGALRM)
    try:
        delays = _interrupt_after(0.3)
        with pytest.raises(KeyboardInterrupt):
            planner.plan(problem, Budget(60.0))
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    assert len(delays) == 1 and delays[0] <= 0.05 + LATE_S


# ------------------------------------------------------------------ no use after free

_REINIT = """
import signal, sys
import numpy as np
sys.path.insert(0, {tests!r})
from conftest import make_world
from spherebench.planner import Problem
from spherebench.validity import ValidityChecker, CORE
from spherebench.planners.lattice.astar import _DIRECTION_LENGTHS

world = make_world([((0.0, 0.0, 0.0), 3.0)], radius=10.0)  # a ball in the way: the A* below runs long
checker = ValidityChecker(world).core
edges = (0.05 * _DIRECTION_LENGTHS).tolist()
outcome = []

def reinit(signum, frame):
    try:
        {reinit}
        outcome.append("re-initialised")
    except RuntimeError as error:
        outcome.append(str(error))

signal.signal(signal.SIGALRM, reinit)
signal.setitimer(signal.ITIMER_REAL, 0.05)
{search}
signal.setitimer(signal.ITIMER_REAL, 0)
print(outcome)
"""


@pytest.mark.parametrize(
    "reinit, search",
    [
        (  # DStarLite re-initialised while replan initialises its (large) goal region
            "search.__init__([9.0, 0, 0], [-9.0, 0, 0], 0.5, 0.02, 1.0, edges)",
            "search = CORE.DStarLite([-5.0, 0, 0], [5.0, 0, 0], 0.05, 0.02, 8.0, edges)\n"
            "search.replan(checker, None, np.zeros(0), np.zeros(0), 0, 0, 0, 1.0)",
        ),
        (  # a second replan of the same search from the handler
            "search.replan(checker, None, np.zeros(0), np.zeros(0), 0, 0, 0, 1.0)",
            "search = CORE.DStarLite([-5.0, 0, 0], [5.0, 0, 0], 0.05, 0.02, 8.0, edges)\n"
            "search.replan(checker, None, np.zeros(0), np.zeros(0), 0, 0, 0, 1.0)",
        ),
        (  # the checker a running A* searches with, re-initialised with no obstacles
            "checker.__init__([], 0.0, (0.0, 0.0, 0.0), 1.0, 1.0, 1e-6)",
            "CORE.lattice_astar(checker, [-5.0, 0, 0], [5.0, 0, 0], 0.001, 1.0, 1.0, 0.02, True, 10.0,\n"
            "                   (0.001 * _DIRECTION_LENGTHS).tolist(), 0.5)",
        ),
        (  # the checker a running D* Lite searches with
            "checker.__init__([], 0.0, (0.0, 0.0, 0.0), 1.0, 1.0, 1e-6)",
            "search = CORE.DStarLite([-5.0, 0, 0], [5.0, 0, 0], 0.05, 0.02, 8.0, edges)\n"
            "search.replan(checker, None, np.zeros(0), np.zeros(0), 0, 0, 0, 1.0)",
        ),
    ],
)
def test_an_object_in_use_refuses_re_initialisation_from_a_signal_handler(reinit, search):
    script = _REINIT.format(tests=str(REPO / "tests"), reinit=reinit, search=search)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, (done.returncode, done.stderr[-2000:])  # -11 (SIGSEGV) before the fix
    assert "is in use by a running search" in done.stdout, done.stdout  # the handler ran during the search
