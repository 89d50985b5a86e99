"""Sections 1 to 3 of the speed suite: the A* end to end, its search throughput, and how it scales.

1. ``end_to_end``: load the world file, set up and plan, for ``astar`` and
   ``astar-w1`` on the paper-sized worlds, against every installed
   alternative (spherebench.benchmarks.perf.sections.alternatives) on the same worlds;
2. ``throughput``: expansions per second of ``astar-w1`` on worlds that need
   tens to hundreds of thousands of expansions, against a plain heapq loop
   with numpy checks and against the plain-Python reference search;
   ``paper_searches`` (run with it): expansions per second of ``astar`` and ``astar-w1`` on each
   of the six bundled worlds (expansions / ``solve_time_s``, the median over repeats) against
   the 3 million target on cup, pocket and wall, and the shortcut step's time over the search's
   (``astar-sc``, ``thetastar-sc``) against the 20% target;
3. ``scale``: ``astar`` on a radius-100 arena with 2000 spheres at step 1
   (time and memory, each point in a fresh process: ``probe``), then sweeps
   of arena radius / step from 20 to 400 and of obstacle count from 10 to
   10,000, with the cost of one motion check (``check_cost``).

Each returns the rows that ``spherebench.benchmarks.perf.suite`` writes to perf.json.
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np

from spherebench.benchmarks.perf.arenas import big_arena, paper_world, sphere_arena
from spherebench.benchmarks.perf.options import Settings, say
from spherebench.benchmarks.perf.sections import alternatives
from spherebench.planner import Budget, Problem, make_planner
from spherebench.validity import ValidityChecker
from spherebench.world import load_world

ROOT = Path(__file__).resolve().parents[2]


# ------------------------------------------------------------------ 1. end to end


def end_to_end_ours(path: Path, planner: str, repeats: int) -> dict:
    def once():
        t0 = time.perf_counter()
        world = load_world(path)
        result = make_planner(planner).plan(Problem(world), Budget(10.0))
        return time.perf_counter() - t0, result

    once()  # one untimed run: first-call costs are not what a loop of plans pays
    runs = [once() for _ in range(repeats)]
    result = runs[0][1]
    return {
        "method": planner,
        "total_s": statistics.median(t for t, _ in runs),
        "solved": result.solved,
        "expansions": result.expanded,
        "collision_checks": result.collision_checks,
    }


def end_to_end(settings: Settings, world_files: dict[str, Path]) -> list[dict]:
    rows = []
    for name, path in world_files.items():
        world = load_world(path)
        t0 = time.perf_counter()
        load_world(path)
        load_s = time.perf_counter() - t0
        for planner in ("astar", "astar-w1"):
            rows.append(
                {"world": name, "obstacles": len(world.obstacles), **end_to_end_ours(path, planner, settings.repeats)}
            )
        step = float(world.planners.get("astar", {}).get("step", 0.5))
        for method, run in alternatives.RUNNERS.items():
            if not alternatives.available(method):
                rows.append(
                    {
                        "world": name,
                        "obstacles": len(world.obstacles),
                        "method": method,
                        "total_s": None,
                        "note": alternatives.missing_note(method),
                    }
                )
                continue
            say(f"  end to end: {name} / {method}")
            if method == "python_motion_planning":
                outcome = run(world, step, repeats=settings.alternative_repeats + 1)
            else:
                outcomes = [run(world, step) for _ in range(settings.alternative_repeats)]
                outcome = min(outcomes, key=lambda o: o.total_s)  # the alternative's best showing
            rows.append(
                {
                    "world": name,
                    "obstacles": len(world.obstacles),
                    **asdict(outcome),
                    "total_s": load_s + outcome.total_s,
                }
            )
    return rows


# ------------------------------------------------------------------ 2. throughput


def throughput(settings: Settings) -> list[dict]:
    from spherebench.planners.lattice.astar import reference_plan

    cases = [
        (paper_world("crowded"), 0.25),
        (paper_world("crowded"), 0.15),
        (sphere_arena(30.0, 1000, seed=3, sphere_radii=(0.8, 2.0), rim=0.3), 0.5),
        (big_arena(), 1.0),
    ]
    rows = []
    limit = 1.0 if settings.quick else 3.0
    for world, step in cases:
        say(f"  throughput: {world.name} step {step:g}")
        planner = make_planner("astar-w1", step=step)
        results = [planner.plan(Problem(world), Budget(60.0)) for _ in range(3 if settings.quick else 5)]
        seconds = statistics.median(r.time_s for r in results)
        heapq_run = alternatives.run_heapq(world, step, time_limit_s=limit)
        reference = reference_plan(Problem(world), step=step, weight=1.0, time_limit_s=limit)
        row = {
            "world": world.name,
            "step": step,
            "expansions": results[0].expanded,
            "time_s": seconds,
            "expansions_per_s": results[0].expanded / seconds,
            "heapq_expansions_per_s": heapq_run.expansions / heapq_run.search_s,
            "reference_expansions_per_s": reference.expanded / reference.time_s,
        }
        row["speedup_vs_heapq"] = row["expansions_per_s"] / row["heapq_expansions_per_s"]
        rows.append(row)
    return rows


# ------------------------------------------------------------------ 2b. the paper worlds' searches

BUNDLED_WORLDS = ("single", "multi", "crowded", "cup", "pocket", "wall")
TARGET_PAPER_EXPANSIONS_PER_S = 3_000_000
TARGET_PAPER_WORLDS = ("cup", "pocket", "wall")
TARGET_SHORTCUT_SHARE = 0.20


def paper_searches(settings: Settings) -> dict:
    """Per bundled world: ``astar`` / ``astar-w1`` expansions per second (expansions over the median
    ``solve_time_s``), and the shortcut step's median time over the median search time of the planner
    it follows (``astar`` for ``astar-sc``, ``thetastar`` for ``thetastar-sc``), the step timed alone
    on the search's path with a fresh checker, as the planner runs it."""
    from spherebench.planners.lattice.shortcut import shortcut_path

    repeats = settings.repeats
    rows = []
    for name in BUNDLED_WORLDS:
        world = paper_world(name)
        say(f"  paper searches: {name}")
        row: dict = {"world": name, "obstacles": len(world.obstacles)}
        for planner in ("astar", "astar-w1", "thetastar"):
            made = make_planner(planner)
            made.plan(Problem(world), Budget(60.0))  # untimed: first-call costs
            results = [made.plan(Problem(world), Budget(60.0)) for _ in range(repeats)]
            solve_s = statistics.median(r.solve_time_s for r in results)
            row[planner] = {
                "expansions": results[0].expanded,
                "solve_time_s": solve_s,
                "time_s": statistics.median(r.time_s for r in results),
                "expansions_per_s": results[0].expanded / solve_s,
            }
            if planner in ("astar", "thetastar") and results[0].path is not None:
                path = results[0].path
                shortcut_path(world, ValidityChecker(world), path)  # untimed
                times = []
                for _ in range(repeats):
                    checker = ValidityChecker(world)
                    t0 = time.perf_counter()
                    shortcut_path(world, checker, path)
                    times.append(time.perf_counter() - t0)
                shortcut_s = statistics.median(times)
                row[planner + "-sc"] = {"shortcut_s": shortcut_s, "share_of_search": shortcut_s / solve_s}
        rows.append(row)
    return {"worlds": rows, **paper_search_verdict(rows)}


def paper_search_verdict(rows: list[dict]) -> dict:
    """The two targets of the paper worlds' searches: >= 3M expansions/s for astar and astar-w1 on cup,
    pocket and wall; the shortcut step <= 20% of the search on every world."""
    rates = [r[p]["expansions_per_s"] for r in rows if r["world"] in TARGET_PAPER_WORLDS for p in ("astar", "astar-w1")]
    shares = [r[p]["share_of_search"] for r in rows for p in ("astar-sc", "thetastar-sc") if p in r]
    return {
        "slowest_expansions_per_s": min(rates) if rates else None,
        "expansions_met": bool(rates) and min(rates) >= TARGET_PAPER_EXPANSIONS_PER_S,
        "largest_shortcut_share": max(shares) if shares else None,
        "shortcut_met": bool(shares) and max(shares) <= TARGET_SHORTCUT_SHARE,
    }


def paper_search_lines(section: dict) -> list[str]:
    """The report's lines for ``paper_searches``."""
    lines = [
        "2b. The bundled worlds' searches (median over repeats; expansions / solve_time_s; shortcut step "
        "alone / the search it follows)",
        "| world | spheres | astar expansions | astar exp/s | astar-w1 expansions | astar-w1 exp/s "
        "| thetastar exp/s | astar-sc: shortcut / search | thetastar-sc: shortcut / search |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in section["worlds"]:

        def share(planner: str, r: dict = r) -> str:
            if planner not in r:
                return "-"
            return f"{r[planner]['shortcut_s'] * 1e6:.0f} us ({r[planner]['share_of_search']:.2f})"

        lines.append(
            f"| {r['world']} | {r['obstacles']} | {r['astar']['expansions']} | {r['astar']['expansions_per_s']:,.0f} "
            f"| {r['astar-w1']['expansions']} | {r['astar-w1']['expansions_per_s']:,.0f} "
            f"| {r['thetastar']['expansions_per_s']:,.0f} | {share('astar-sc')} | {share('thetastar-sc')} |"
        )
    lines.append(
        f"Target 2b: slowest {section['slowest_expansions_per_s']:,.0f} expansions/s for astar and astar-w1 on "
        f"{', '.join(TARGET_PAPER_WORLDS)} (goal >= {TARGET_PAPER_EXPANSIONS_PER_S:,}): "
        f"{'met' if section['expansions_met'] else 'NOT met'}; largest shortcut share of its search "
        f"{section['largest_shortcut_share']:.2f} (goal <= {TARGET_SHORTCUT_SHARE:.2f}): "
        f"{'met' if section['shortcut_met'] else 'NOT met'}"
    )
    return lines


# ------------------------------------------------------------------ 3. scale


def probe(spec: dict, timeout_s: float = 600.0) -> dict:
    """spherebench.benchmarks.perf.probe in a fresh process (address space capped at 8 GB)."""
    prelude = "import resource; resource.setrlimit(resource.RLIMIT_AS, (8 << 30, 8 << 30)); "
    code = (
        prelude + "import runpy, sys; sys.argv = ['probe', sys.argv[1]]; "
        "runpy.run_module('spherebench.benchmarks.perf.probe', run_name='__main__')"
    )
    try:
        done = subprocess.run(
            [sys.executable, "-c", code, json.dumps(spec)], capture_output=True, text=True, timeout=timeout_s, cwd=ROOT
        )
    except subprocess.TimeoutExpired:
        return {"status": "did_not_finish", "note": f"did not finish in {timeout_s:g} s"}
    if done.returncode:
        last = (done.stderr.strip().splitlines() or ["?"])[-1]
        if "MemoryError" in last:
            last = "ran out of memory (the probe's 8 GB address-space cap)"
        return {"status": "failed", "note": last[:200]}
    return json.loads(done.stdout.strip().splitlines()[-1])


BIG = {"radius": 100.0, "count": 2000, "seed": 7, "sphere_radii": [1.5, 4.0]}


def check_cost(count: int, radius: float = 100.0, seed: int = 7) -> dict:
    """ns per motion check (batches of 26 lattice motions at random valid origins) and candidates per query."""
    world = sphere_arena(radius, count, seed=seed, sphere_radii=(1.5, 4.0))
    t0 = time.perf_counter()
    checker = ValidityChecker(world)
    setup_s = time.perf_counter() - t0
    rng = np.random.default_rng(seed)
    origins = rng.uniform(-0.7 * radius, 0.7 * radius, (6000, 3))
    origins = origins[checker.points_valid(origins)][:3000]
    from spherebench.planners.lattice.astar import DIRECTIONS

    offsets = DIRECTIONS.astype(float)
    out = np.empty(26, dtype=bool)
    batches = [np.ascontiguousarray(o + offsets) for o in origins]
    core = checker.core
    t0 = time.perf_counter()
    for o, targets in zip(origins, batches):
        core.motions_valid_from(o, targets, out, True)
    batch_s = time.perf_counter() - t0
    candidates = [len(checker.candidates(o - 1.0, o + 1.0)) for o in origins[:500]]
    return {
        "obstacles": len(world.obstacles),
        "ns_per_motion_check": 1e9 * batch_s / (26 * len(origins)),
        "candidates_per_query": float(np.mean(candidates)),
        "checker_setup_s": setup_s,
        "grid_cells_per_axis": core.cells_per_axis,
    }


def scale(settings: Settings) -> dict:
    section: dict = {}
    say("  scale: the big arena")
    section["big_arena"] = {
        "astar": probe({**BIG, "step": 1.0, "planner": "astar", "repeats": 5}),
        "astar-w1": probe({**BIG, "step": 1.0, "planner": "astar-w1", "repeats": 1}),
    }
    steps = [5.0, 2.5, 1.0, 0.5, 0.25]
    section["step_sweep"] = []
    for step in steps:
        say(f"  scale: radius 100 / step {step:g}")
        section["step_sweep"].append(
            {"radius_over_step": 100.0 / step, "step": step, **probe({**BIG, "step": step, "planner": "astar"})}
        )
    section["arena_sweep"] = []
    for radius in [20.0, 40.0, 100.0, 200.0] if settings.quick else [20.0, 40.0, 100.0, 200.0, 400.0]:
        count = max(1, round(2000 * (radius / 100.0) ** 3))  # the big arena's density
        say(f"  scale: radius {radius:g} / step 1 with {count} spheres")
        section["arena_sweep"].append(
            {
                "radius_over_step": radius,
                "radius": radius,
                **probe({**BIG, "radius": radius, "count": count, "step": 1.0}),
            }
        )
    section["obstacle_sweep"] = []
    for count in [10, 100, 1000, 2000, 5000, 10000]:
        say(f"  scale: radius 100 with {count} spheres")
        row = {"count": count, **probe({**BIG, "count": count, "step": 1.0})}
        w1 = probe({**BIG, "count": count, "step": 1.0, "planner": "astar-w1", "repeats": 1})
        row.update({"w1_" + key: w1.get(key) for key in ("status", "expanded", "time_s", "memory_mb")})
        row.update(check_cost(count))
        section["obstacle_sweep"].append(row)
    if settings.big_alternatives:
        section["big_arena_alternatives"] = {}
        for method in alternatives.RUNNERS:
            if alternatives.available(method):
                say(f"  scale: big arena / {method} (limit {settings.alternative_limit_s:g} s)")
                section["big_arena_alternatives"][method] = probe(
                    {**BIG, "step": 1.0, "alternative": method}, timeout_s=settings.alternative_limit_s
                )
    return section
