"""The headline against VAMP: Spherebench's planners and VAMP's RRT-Connect, side by side on the paper worlds.

VAMP (Thomason, Kingston and Kavraki, "Motions in Microseconds via Vectorized
Sampling-Based Planning", ICRA 2024; the package ``vamp-planner``) plans for a
flying sphere robot among sphere obstacles with SIMD instructions.  A
Spherebench world maps onto it as: the robot's radius is the safety rim, the
obstacles are the world's spheres, the bounds are the arena's bounding box.
VAMP knows nothing of the ball's wall and checks motions at discrete points
in float32, so every path it returns is re-checked here with the exact rule
(``spherebench.geometry.check_path``, which includes the wall); those that
fail are counted, with the worst penetration.

The clocks, the same on both sides:

* ``solve``: the planning work with the set-up done beforehand.  VAMP: its own
  ``nanoseconds`` (the search alone: not the conversion of its environment
  into vectors, not the allocation of its sample buffers).  Spherebench's
  lattice planners: ``time.perf_counter`` around the compiled search and, for
  the ``-sc`` planners, the compiled shortcut, with the checker built before
  (``lattice_solve``).  ``rrtconnect`` (OMPL): its ``solve_time_s``, the sum of
  OMPL's ``solve()`` calls, with the OMPL objects built before.
* ``wall``: ``time.perf_counter`` around the whole Python call: VAMP's
  ``rrtc(...)`` (environment conversion and buffers included), and
  Spherebench's ``planner.plan(...)`` (checker and OMPL objects built inside;
  for the lattice planners a second call in the same repetition, for
  ``rrtconnect`` the same call, run in-process through ``solve_here``).

The runs are interleaved (VAMP, then each of ours, repetition after
repetition) so that the machine's noise falls on both sides alike; medians and
ratios are per world.  VAMP's repetition ``i`` uses a fresh Halton sampler
advanced by ``i * STREAM_SKIP`` samples (independent streams); ``rrtconnect``'s
repetition ``i`` uses seed ``i + 1``.

The two goals per world (``verdicts``): the fastest of Spherebench's planners
finds an exact, re-proven path in less ``solve`` time than VAMP's RRT-Connect;
and the fastest lattice path within 0.5% of the world's reference length
arrives within 3x of VAMP's RRT-Connect plus simplify (``solve`` clock).

VAMP is not a dependency.  Whether it can run is asked in a child process
(``vamp_status``): a build for another processor stops the importing process
with "Illegal instruction", which must not take the suite down with it.
"""

from __future__ import annotations

import functools
import json
import os
import signal
import statistics
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from spherebench.geometry import check_path, segment_point_distances
from spherebench.metrics import path_length
from spherebench.planner import Budget, Problem, make_planner
from spherebench.validity import ValidityChecker
from spherebench.world import World, load_world

WORLDS_DIR = Path(__file__).resolve().parents[4] / "worlds"
WORLDS = ("single", "multi", "crowded", "cup", "pocket", "wall")
LATTICE_PLANNERS = ("astar", "astar-w1", "astar-sc", "thetastar-sc")
OURS = (*LATTICE_PLANNERS, "rrtconnect")
FASTEST_GOAL = 1.0  # ours must take less than this times VAMP's RRT-Connect
SHORTEST_GOAL = 3.0  # the near-reference lattice path within this times VAMP's RRT-Connect + simplify
REFERENCE_SLACK = 0.005  # "within 0.5% of bench reference"
STREAM_SKIP = 10_000  # Halton samples between two repetitions' streams
VAMP_MAX_SAMPLES = 100_000  # VAMP's sample buffers (its default, 1e6, costs wall time outside its clock)
# VAMP holds the start in float32: its first waypoint is the start rounded to float32, and
# check_path demands the exact start, so a first waypoint this close to it is taken as the start
ENDPOINT_SNAP = 1e-5

NOT_INSTALLED = "VAMP section skipped: vamp is not installed (pip install vamp-planner)"


# ------------------------------------------------------------------ can VAMP run here?


@functools.cache
def vamp_status(module: str = "vamp") -> tuple[bool, str]:
    """(True, "") when ``module`` imports and makes a Halton sampler in a child process, else (False, one line)."""
    code = f"import {module} as v; v.sphere.halton()"
    try:
        done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    except subprocess.TimeoutExpired:
        return False, "VAMP section skipped: importing vamp did not finish in 120 s"
    if done.returncode == 0:
        return True, ""
    if done.returncode == -signal.SIGILL:
        return False, (
            "VAMP section skipped: vamp is installed but stops with 'Illegal instruction' on this processor "
            "(it was built for another instruction set; build it here: "
            "pip install --no-binary vamp-planner vamp-planner)"
        )
    last = (done.stderr.strip().splitlines() or [f"exit status {done.returncode}"])[-1]
    if "ModuleNotFoundError" in last and repr(module.split(".")[0]) in last:
        return False, NOT_INSTALLED
    return False, f"VAMP section skipped: vamp cannot be imported ({last[:160]})"


# ------------------------------------------------------------------ the exact re-check of a foreign path


def bounding_box(world: World) -> tuple[list[float], list[float]]:
    """The arena's axis-aligned bounding box (a ball's, or a box boundary's own corners)."""
    boundary = world.boundary
    low, high = getattr(boundary, "min", None), getattr(boundary, "max", None)
    if low is not None and high is not None:
        return [float(v) for v in low], [float(v) for v in high]
    centre, radius = boundary.center, float(boundary.radius)
    return [float(c) - radius for c in centre], [float(c) + radius for c in centre]


def penetration(world: World, path) -> float:
    """How deep ``path`` goes into a grown obstacle or past the wall at worst (0 when it never does).

    Obstacles: grown radius minus the segment's exact distance to the centre; the wall (a ball):
    the waypoint's distance from the centre minus (R - rim), largest at a waypoint since the
    distance is convex along a segment.
    """
    points = np.asarray(path, dtype=float).reshape(-1, 3)
    worst = 0.0
    grown = world.obstacle_radii + world.safety_rim
    centres = world.obstacle_centers
    if len(centres):
        segments = zip(points[:-1], points[1:]) if len(points) > 1 else [(points[0], points[0])]
        for p, q in segments:
            worst = max(worst, float(np.max(grown - segment_point_distances(p, q, centres))))
    boundary = world.boundary
    if hasattr(boundary, "radius"):
        reach = np.linalg.norm(points - np.asarray(boundary.center, dtype=float), axis=1)
        worst = max(worst, float(np.max(reach - (boundary.radius - world.safety_rim))))
    else:  # a box: how far past the shrunk box, per axis
        low = np.asarray(boundary.min, dtype=float) + world.safety_rim
        high = np.asarray(boundary.max, dtype=float) - world.safety_rim
        worst = max(worst, float(np.max(np.maximum(low - points, points - high))))
    return worst


def snapped(world: World, path) -> np.ndarray:
    """``path`` in float64, its first waypoint replaced by the exact start when it is the start rounded."""
    points = np.array(path, dtype=float).reshape(-1, 3)
    start = np.asarray(world.start, dtype=float)
    if len(points) and float(np.linalg.norm(points[0] - start)) <= ENDPOINT_SNAP:
        points[0] = start
    return points


@dataclass
class RecheckTally:
    """Foreign paths re-checked with the exact rule: how many, how many failed, the worst penetration."""

    checked: int = 0
    failed: int = 0
    worst_penetration: float = 0.0
    first_reason: str = ""

    def add(self, world: World, path) -> bool:
        """Re-check one path; True when it is valid."""
        points = snapped(world, path)
        verdict = check_path(world, points)
        self.checked += 1
        if not verdict.valid:
            self.failed += 1
            self.first_reason = self.first_reason or verdict.reason
            self.worst_penetration = max(self.worst_penetration, penetration(world, points))
        return verdict.valid

    def as_dict(self) -> dict:
        return {
            "checked": self.checked,
            "failed": self.failed,
            "worst_penetration": self.worst_penetration,
            "first_reason": self.first_reason,
        }


# ------------------------------------------------------------------ the verdicts (pure functions)


def fastest_verdict(vamp_solve_s: float | None, ours: dict[str, dict]) -> dict:
    """Goal 1 on one world: the fastest of ours with every path re-proven, against VAMP's RRT-Connect.

    ``ours``: planner -> {"solve_s": median seconds, "all_valid": every run exact and re-proven}.
    """
    proven = {name: row["solve_s"] for name, row in ours.items() if row.get("all_valid") and row.get("solve_s")}
    if vamp_solve_s is None or not proven:
        return {"met": False, "planner": None, "ratio": None, "note": "nothing to compare"}
    planner = min(proven, key=proven.__getitem__)
    ratio = proven[planner] / vamp_solve_s
    return {"met": ratio < FASTEST_GOAL, "planner": planner, "solve_s": proven[planner], "ratio": ratio, "note": ""}


def shortest_verdict(vamp_total_s: float | None, ours: dict[str, dict], reference: float | None) -> dict:
    """Goal 2 on one world: the fastest lattice path within 0.5% of ``reference``, against 3x VAMP + simplify.

    ``ours``: planner -> {"solve_s", "all_valid", "length"}; only LATTICE_PLANNERS count.
    """
    if reference is None or vamp_total_s is None:
        return {"met": False, "planner": None, "ratio": None, "note": "no reference length or no VAMP time"}
    lattice = {n: r for n, r in ours.items() if n in LATTICE_PLANNERS and r.get("all_valid") and r.get("length")}
    near = {n: r for n, r in lattice.items() if r["length"] <= (1.0 + REFERENCE_SLACK) * reference}
    if not near:
        shortest = min((r["length"] for r in lattice.values()), default=None)
        words = f"shortest lattice path {shortest:.4f}" if shortest is not None else "no lattice path"
        return {
            "met": False,
            "planner": None,
            "ratio": None,
            "note": f"{words}, not within {REFERENCE_SLACK:.1%} of the reference {reference:.4f}",
        }
    planner = min(near, key=lambda n: near[n]["solve_s"])
    ratio = near[planner]["solve_s"] / vamp_total_s
    return {
        "met": ratio <= SHORTEST_GOAL,
        "planner": planner,
        "solve_s": near[planner]["solve_s"],
        "length": near[planner]["length"],
        "ratio": ratio,
        "note": "",
    }


def median_or_none(values) -> float | None:
    values = [v for v in values if v is not None]
    return statistics.median(values) if values else None


# ------------------------------------------------------------------ one side's runs


def lattice_solve(planner, problem: Problem, checker: ValidityChecker, time_limit_s: float = 10.0):
    """(status string, path, seconds) of a lattice planner's search (+ shortcut) with ``checker`` built before.

    The same steps as ``ModifiedAStar.plan_with`` minus building the checker (tests hold the
    path equal to ``plan()``'s): the ``solve`` clock of this section.
    """
    from spherebench.planners.lattice.astar import _Search
    from spherebench.planners.lattice.shortcut import shortcut_within

    params = planner.check_problem(problem)
    settings = {key: params[key] for key in ("step", "weight", "threshold", "tolerance", "accurate_convergence")}
    search_type = planner.search_type()
    if issubclass(search_type, _Search):
        settings["memory_limit_mb"] = params["memory_limit_mb"]
    t0 = time.perf_counter()
    search = search_type(problem.start, problem.goal, checker, **settings, deadline=t0 + time_limit_s)
    outcome, path = search.run()
    if params["shortcut"] and outcome == "exact" and path is not None:
        path, _ = shortcut_within(problem.world, checker, path, t0 + time_limit_s)
    return outcome, path, time.perf_counter() - t0


class Ours:
    """One of Spherebench's planners on one world, set up once (checker built) for many timed runs."""

    def __init__(self, name: str, world: World):
        self.name = name
        self.world = world
        self.problem = Problem(world)
        self.planner = make_planner(name, **dict(world.planners.get(name, {})))
        self.checker = ValidityChecker(world) if name in LATTICE_PLANNERS else None

    def once(self, repetition: int) -> dict:
        """Both clocks of one run, and the path re-proven (outside the clocks)."""
        if self.checker is not None:
            outcome, path, solve_s = lattice_solve(self.planner, self.problem, self.checker)
            t0 = time.perf_counter()
            self.planner.plan(self.problem, Budget(10.0))
            wall_s = time.perf_counter() - t0
            exact = outcome == "exact"
        else:  # OMPL in this process, on a worker's code path (plan() would hand it to another process)
            from spherebench.planners.ompl.adapter import solve_here

            t0 = time.perf_counter()
            result = solve_here(self.planner, self.problem, Budget(10.0), seed=repetition + 1)
            wall_s = time.perf_counter() - t0
            path, solve_s, exact = result.path, result.solve_time_s, result.solved
        valid = bool(exact and path is not None and check_path(self.world, path).valid)
        return {"solve_s": solve_s, "wall_s": wall_s, "valid": valid, "length": path_length(path) if valid else None}


@dataclass
class VampSetup:
    """One world in VAMP's terms, built once before its timed runs."""

    module: object
    env: object
    start: list
    goal: list
    settings: object
    simplify_settings: object


def vamp_setup(vamp, world: World) -> VampSetup:
    """The world as VAMP sees it: robot radius = rim, the spheres, the bounding box (set globally in vamp.sphere)."""
    env = vamp.Environment()
    for obstacle in world.obstacles:
        env.add_sphere(vamp.Sphere([float(c) for c in obstacle.center], float(obstacle.radius)))
    low, high = bounding_box(world)
    vamp.sphere.set_lows(low)
    vamp.sphere.set_highs(high)
    vamp.sphere.set_radius(float(world.safety_rim))
    _, _, settings, simplify_settings = vamp.configure_robot_and_planner_with_kwargs("sphere", "rrtc")
    settings.max_samples = VAMP_MAX_SAMPLES
    settings.max_iterations = VAMP_MAX_SAMPLES
    return VampSetup(
        vamp,
        env,
        [float(v) for v in world.start],
        [float(v) for v in world.goal],
        settings,
        simplify_settings,
    )


def vamp_once(setup: VampSetup, repetition: int) -> dict:
    """VAMP's RRT-Connect, then its simplify, on its own stream of Halton samples; both clocks."""
    sphere = setup.module.sphere
    rng = sphere.halton()
    rng.skip(repetition * STREAM_SKIP)
    t0 = time.perf_counter()
    result = sphere.rrtc(setup.start, setup.goal, setup.env, setup.settings, rng)
    wall_s = time.perf_counter() - t0
    row: dict = {"solved": bool(result.solved), "solve_s": result.nanoseconds * 1e-9, "wall_s": wall_s}
    if not result.solved:
        return row
    t0 = time.perf_counter()
    simplified = sphere.simplify(result.path, setup.env, setup.simplify_settings, rng)
    row["simplify_wall_s"] = time.perf_counter() - t0
    row["simplify_s"] = simplified.nanoseconds * 1e-9
    row["path"] = np.asarray(result.path.numpy(), dtype=float)
    row["simplified"] = np.asarray(simplified.path.numpy(), dtype=float)
    return row


# ------------------------------------------------------------------ the section


def world_reference(world: World, *, time_limit_s: float) -> tuple[float | None, str]:
    """The world's stored reference length, or one found now with ``bench reference``'s search."""
    if world.reference is not None:
        return float(world.reference["length"]), "stored in the world file"
    from spherebench.benchmarks.running.specs import WorldEntry
    from spherebench.benchmarks.worlds.reference import find_reference

    found = find_reference(WorldEntry(world), time_limit_s=time_limit_s)
    if found is None:
        return None, "bench reference found no path"
    return found.length, f"bench reference's search now ({found.planner}, {time_limit_s:g} s per planner)"


def measure_world(
    vamp, world: World, repeats: int, *, reference: float | None, planners: tuple[str, ...] = OURS
) -> dict:
    """Interleaved repetitions of VAMP and each of ours on ``world``: medians, ratios, re-check tallies, verdicts."""
    setup = vamp_setup(vamp, world)
    ours = {name: Ours(name, world) for name in planners}
    for side in ours.values():  # one untimed run each: first-call costs are not what a loop of plans pays
        side.once(0)
    vamp_once(setup, 0)
    vamp_runs: list[dict] = []
    our_runs: dict[str, list[dict]] = {name: [] for name in planners}
    raw, simple = RecheckTally(), RecheckTally()
    for repetition in range(1, repeats + 1):
        run = vamp_once(setup, repetition)
        vamp_runs.append(run)
        if run["solved"]:
            raw.add(world, run["path"])
            run["simplified_valid"] = simple.add(world, run["simplified"])
            run["simplified_length"] = path_length(run["simplified"])
        for name, side in ours.items():
            our_runs[name].append(side.once(repetition))
    return summarize(world.name, vamp_runs, our_runs, raw, simple, reference)


def summarize(
    name: str,
    vamp_runs: list[dict],
    our_runs: dict[str, list[dict]],
    raw: RecheckTally,
    simple: RecheckTally,
    reference: float | None,
) -> dict:
    """Medians of the measured runs, the ratios and the two verdicts (pure: no planning here)."""
    solved = [r for r in vamp_runs if r["solved"]]
    vamp = {
        "runs": len(vamp_runs),
        "solved": len(solved),
        "solve_s": median_or_none(r["solve_s"] for r in solved),
        "wall_s": median_or_none(r["wall_s"] for r in solved),
        "simplify_s": median_or_none(r["simplify_s"] for r in solved),
        "simplify_wall_s": median_or_none(r["simplify_wall_s"] for r in solved),
        "total_s": median_or_none(r["solve_s"] + r["simplify_s"] for r in solved),
        "simplified_length": median_or_none(r.get("simplified_length") for r in solved),
        "recheck_raw": raw.as_dict(),
        "recheck_simplified": simple.as_dict(),
    }
    ours: dict[str, dict] = {}
    for planner, runs in our_runs.items():
        lengths = [r["length"] for r in runs if r["length"] is not None]
        ours[planner] = {
            "runs": len(runs),
            "all_valid": bool(runs) and all(r["valid"] for r in runs),
            "valid_runs": sum(r["valid"] for r in runs),
            "solve_s": median_or_none(r["solve_s"] for r in runs),
            "wall_s": median_or_none(r["wall_s"] for r in runs),
            "length": median_or_none(lengths),
        }
        for clock in ("solve", "wall"):
            theirs, mine = vamp[f"{clock}_s"], ours[planner][f"{clock}_s"]
            ours[planner][f"{clock}_vs_vamp"] = mine / theirs if theirs and mine else None
    return {
        "world": name,
        "reference": reference,
        "vamp": vamp,
        "ours": ours,
        "fastest": fastest_verdict(vamp["solve_s"], ours),
        "shortest": shortest_verdict(vamp["total_s"], ours, reference),
    }


def section(settings, *, module: str = "vamp") -> dict:
    """The VAMP comparison on the six paper worlds, or {"skipped": one line} when vamp cannot run here."""
    from spherebench.benchmarks.perf.options import say

    ok, note = vamp_status(module)
    if not ok:
        say(f"  {note}")
        return {"skipped": note}
    repeats = 20 if settings.quick else 200
    # in a child that ends with os._exit: OMPL's objects made in-process cannot all be destroyed
    root = Path(__file__).resolve().parents[4]
    try:
        done = subprocess.run(
            [sys.executable, "-m", "spherebench.benchmarks.perf.sections.limits.vamp_headline", module, str(repeats)],
            stdout=subprocess.PIPE,  # its progress lines go to this process's stderr as they come
            text=True,
            timeout=3600,
            cwd=root,
        )
    except subprocess.TimeoutExpired:
        return {"skipped": "VAMP section stopped: it did not finish in an hour"}
    if done.returncode:
        return {"skipped": f"VAMP section failed with exit status {done.returncode} (its error is above)"}
    return json.loads(done.stdout.strip().splitlines()[-1])


def measure_all(module: str, repeats: int, *, quick: bool) -> dict:
    """Every paper world, measured in this process (the child of ``section``)."""
    import importlib

    from spherebench.benchmarks.perf.options import say

    vamp = importlib.import_module(module)
    rows = []
    for name in WORLDS:
        world = load_world(WORLDS_DIR / f"{name}.json")
        reference, how = world_reference(world, time_limit_s=0.5 if quick else 2.0)
        say(f"  vamp: {name}, {repeats} interleaved repetitions")
        row = measure_world(vamp, world, repeats, reference=reference)
        row["reference_from"] = how
        rows.append(row)
    return {
        "worlds": rows,
        "repeats": repeats,
        "vamp_max_samples": VAMP_MAX_SAMPLES,
        "stream_skip": STREAM_SKIP,
        "met_fastest": sum(bool(r["fastest"]["met"]) for r in rows),
        "met_shortest": sum(bool(r["shortest"]["met"]) for r in rows),
    }


# ------------------------------------------------------------------ report


def _us(seconds) -> str:
    return "-" if seconds is None else f"{seconds * 1e6:.0f}"


def _x(ratio) -> str:
    return "-" if ratio is None else f"{ratio:.2f}x"


def report_lines(section_result: dict) -> list[str]:
    """The section's part of perf.log."""
    lines = ["5. Against VAMP's RRT-Connect (paper worlds, medians in us; solve clock = set-up excluded on both sides)"]
    if "skipped" in section_result:
        return [*lines, section_result["skipped"], ""]
    planners = list(section_result["worlds"][0]["ours"]) if section_result["worlds"] else []
    lines.append(
        "| world | VAMP rrtc solve / wall | VAMP simplify | VAMP rrtc+simplify | "
        + " | ".join(f"{p} solve / wall" for p in planners)
        + " | VAMP re-check failed (raw / simplified), worst penetration |"
    )
    lines.append("|" + "---|" * (len(planners) + 5))
    for row in section_result["worlds"]:
        v = row["vamp"]
        cells = [f"{_us(row['ours'][p]['solve_s'])} / {_us(row['ours'][p]['wall_s'])}" for p in planners]
        worst = max(v["recheck_raw"]["worst_penetration"], v["recheck_simplified"]["worst_penetration"])
        lines.append(
            f"| {row['world']} | {_us(v['solve_s'])} / {_us(v['wall_s'])} | {_us(v['simplify_s'])} | "
            f"{_us(v['total_s'])} | " + " | ".join(cells) + f" | {v['recheck_raw']['failed']} / "
            f"{v['recheck_simplified']['failed']} of {v['solved']}, {worst:.2g} |"
        )
    lines.append(
        "| world | fastest of ours / VAMP rrtc (goal < 1) "
        "| near-reference lattice path / VAMP rrtc+simplify (goal <= 3) |"
    )
    lines.append("|---|---|---|")
    for row in section_result["worlds"]:
        f, s = row["fastest"], row["shortest"]
        first = f"{f['planner']} {_x(f['ratio'])} {'met' if f['met'] else 'NOT met'}" if f["planner"] else f["note"]
        second = (
            f"{s['planner']} ({s['length']:.3f} vs reference {row['reference']:.3f}) {_x(s['ratio'])} "
            f"{'met' if s['met'] else 'NOT met'}"
            if s["planner"]
            else f"NOT met: {s['note']}"
        )
        lines.append(f"| {row['world']} | {first} | {second} |")
    n = len(section_result["worlds"])
    lines.append(
        f"Target 5: fastest re-proven path under VAMP's RRT-Connect on {section_result['met_fastest']} of {n} worlds; "
        f"near-reference lattice path within {SHORTEST_GOAL:g}x of VAMP + simplify on "
        f"{section_result['met_shortest']} of {n} worlds"
    )
    return [*lines, ""]


def main(argv: list[str]) -> None:
    module, repeats = argv[0], int(argv[1])
    result = measure_all(module, repeats, quick=repeats < 50)
    sys.stdout.write(json.dumps(result, default=float) + "\n")
    sys.stdout.flush()
    os._exit(0)  # skip teardown: OMPL's objects (see ``section``)


if __name__ == "__main__":
    main(sys.argv[1:])
