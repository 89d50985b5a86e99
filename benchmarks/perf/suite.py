"""The speed suites, side by side in one run.

``python -m benchmarks.perf`` (or ``bench perf``) measures, on this machine,
in one process run:

1. end to end (load the world file, set up, plan) for ``astar`` and
   ``astar-w1`` on the paper-sized worlds, against every installed
   alternative (benchmarks.perf.alternatives) on the same worlds;
2. search throughput of ``astar-w1`` (expansions per second) on worlds that
   need tens to hundreds of thousands of expansions, against a plain heapq
   loop with numpy checks and against the plain-Python reference search;
3. scale: ``astar`` on a radius-100 arena with 2000 spheres at step 1 (time
   and memory, in a fresh process), then sweeps of arena radius / step from
   20 to 400 and of obstacle count from 10 to 10,000, with the cost of one
   motion check;
4. OMPL RRTConnect's time to first solution from Python against the same
   planner and checker in C++ (benchmarks/perf/ompl_rrtconnect.cpp).

It prints the ratios, and writes ``perf.json``, ``perf.png`` (log-log) and
``perf.log`` to ``--out``.  Absolute times are for orientation only: the
machine is shared; the ratios compare figures measured minutes apart.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from benchmarks.perf import alternatives, ompl_suite
from benchmarks.perf.worlds import PAPER_WORLDS, big_arena, paper_sized, paper_world, sphere_arena, write_world
from toolkit.planner import Budget, Problem, make_planner
from toolkit.validity import ValidityChecker
from toolkit.world import load_world

ROOT = Path(__file__).resolve().parents[2]
FORMAT = "spherebench-perf/1"
TARGET_END_TO_END_RATIO = 25.0
TARGET_CROWDED_MS = 5.0
TARGET_EXPANSIONS_PER_S = 500_000
TARGET_BIG_ARENA_S = 1.0
TARGET_BIG_ARENA_MB = 1024.0
TARGET_OMPL_RATIO = 5.0


@dataclass
class Settings:
    out: Path
    quick: bool = False
    big_alternatives: bool = False
    alternative_limit_s: float = 60.0
    sections: tuple = ("end_to_end", "throughput", "scale", "ompl")

    @property
    def repeats(self) -> int:
        return 7 if self.quick else 30

    @property
    def alternative_repeats(self) -> int:
        return 1 if self.quick else 2


def say(message: str) -> None:
    sys.stderr.write(message + "\n")
    sys.stderr.flush()


def environment() -> dict:
    import numpy

    try:
        import ompl  # noqa: F401  (only to read its version)
        from importlib.metadata import version

        ompl_version = version("ompl")
    except Exception:  # pragma: no cover - reported, not needed
        ompl_version = None
    cpu = ""
    try:
        cpu = next(line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo") if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    return {"python": platform.python_version(), "numpy": numpy.__version__, "ompl": ompl_version,
            "debian_libompl_dev": ompl_suite.debian_ompl_version(), "host": platform.node(), "cpu": cpu,
            "cores": os.cpu_count(), "load_average_at_start": list(os.getloadavg()),
            "alternatives_installed": {m: alternatives.available(m) for m in alternatives.RUNNERS}}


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
    return {"method": planner, "total_s": statistics.median(t for t, _ in runs), "solved": result.solved,
            "expansions": result.expanded, "collision_checks": result.collision_checks}


def end_to_end(settings: Settings, world_files: dict[str, Path]) -> list[dict]:
    rows = []
    for name, path in world_files.items():
        world = load_world(path)
        t0 = time.perf_counter()
        load_world(path)
        load_s = time.perf_counter() - t0
        for planner in ("astar", "astar-w1"):
            rows.append({"world": name, "obstacles": len(world.obstacles),
                         **end_to_end_ours(path, planner, settings.repeats)})
        step = float(world.planners.get("astar", {}).get("step", 0.5))
        for method, run in alternatives.RUNNERS.items():
            if not alternatives.available(method):
                rows.append({"world": name, "obstacles": len(world.obstacles), "method": method,
                             "total_s": None, "note": "not installed: pip install '.[perf]'"})
                continue
            say(f"  end to end: {name} / {method}")
            if method == "python_motion_planning":
                outcome = run(world, step, repeats=settings.alternative_repeats + 1)
            else:
                outcomes = [run(world, step) for _ in range(settings.alternative_repeats)]
                outcome = min(outcomes, key=lambda o: o.total_s)  # the alternative's best showing
            rows.append({"world": name, "obstacles": len(world.obstacles), **asdict(outcome),
                         "total_s": load_s + outcome.total_s})
    return rows


# ------------------------------------------------------------------ 2. throughput

def throughput(settings: Settings) -> list[dict]:
    from planners.astar_reference import reference_plan

    cases = [(paper_world("crowded"), 0.25), (paper_world("crowded"), 0.15),
             (sphere_arena(30.0, 1000, seed=3, sphere_radii=(0.8, 2.0), rim=0.3), 0.5), (big_arena(), 1.0)]
    rows = []
    limit = 1.0 if settings.quick else 3.0
    for world, step in cases:
        say(f"  throughput: {world.name} step {step:g}")
        planner = make_planner("astar-w1", step=step)
        results = [planner.plan(Problem(world), Budget(60.0)) for _ in range(3 if settings.quick else 5)]
        seconds = statistics.median(r.time_s for r in results)
        heapq_run = alternatives.run_heapq(world, step, time_limit_s=limit)
        reference = reference_plan(Problem(world), step=step, weight=1.0, time_limit_s=limit)
        row = {"world": world.name, "step": step, "expansions": results[0].expanded, "time_s": seconds,
               "expansions_per_s": results[0].expanded / seconds,
               "heapq_expansions_per_s": heapq_run.expansions / heapq_run.search_s,
               "reference_expansions_per_s": reference.expanded / reference.time_s}
        row["speedup_vs_heapq"] = row["expansions_per_s"] / row["heapq_expansions_per_s"]
        rows.append(row)
    return rows


# ------------------------------------------------------------------ 3. scale

def probe(spec: dict, timeout_s: float = 600.0) -> dict:
    """benchmarks.perf.probe in a fresh process (address space capped at 8 GB)."""
    prelude = "import resource; resource.setrlimit(resource.RLIMIT_AS, (8 << 30, 8 << 30)); "
    code = prelude + "import runpy, sys; sys.argv = ['probe', sys.argv[1]]; runpy.run_module('benchmarks.perf.probe', run_name='__main__')"
    try:
        done = subprocess.run([sys.executable, "-c", code, json.dumps(spec)], capture_output=True, text=True,
                              timeout=timeout_s, cwd=ROOT)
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
    from planners.astar import DIRECTIONS

    offsets = DIRECTIONS.astype(float)
    out = np.empty(26, dtype=bool)
    batches = [np.ascontiguousarray(o + offsets) for o in origins]
    core = checker.core
    t0 = time.perf_counter()
    for o, targets in zip(origins, batches):
        core.motions_valid_from(o, targets, out, True)
    batch_s = time.perf_counter() - t0
    candidates = [len(checker.candidates(o - 1.0, o + 1.0)) for o in origins[:500]]
    return {"obstacles": len(world.obstacles), "ns_per_motion_check": 1e9 * batch_s / (26 * len(origins)),
            "candidates_per_query": float(np.mean(candidates)), "checker_setup_s": setup_s,
            "grid_cells_per_axis": core.cells_per_axis}


def scale(settings: Settings) -> dict:
    section: dict = {}
    say("  scale: the big arena")
    section["big_arena"] = {"astar": probe({**BIG, "step": 1.0, "planner": "astar", "repeats": 5}),
                            "astar-w1": probe({**BIG, "step": 1.0, "planner": "astar-w1", "repeats": 1})}
    steps = [5.0, 2.5, 1.0, 0.5, 0.25]
    section["step_sweep"] = []
    for step in steps:
        say(f"  scale: radius 100 / step {step:g}")
        section["step_sweep"].append({"radius_over_step": 100.0 / step, "step": step,
                                      **probe({**BIG, "step": step, "planner": "astar"})})
    section["arena_sweep"] = []
    for radius in ([20.0, 40.0, 100.0, 200.0] if settings.quick else [20.0, 40.0, 100.0, 200.0, 400.0]):
        count = max(1, round(2000 * (radius / 100.0) ** 3))  # the big arena's density
        say(f"  scale: radius {radius:g} / step 1 with {count} spheres")
        section["arena_sweep"].append({"radius_over_step": radius, "radius": radius,
                                       **probe({**BIG, "radius": radius, "count": count, "step": 1.0})})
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
                section["big_arena_alternatives"][method] = probe({**BIG, "step": 1.0, "alternative": method},
                                                                  timeout_s=settings.alternative_limit_s)
    return section


# ------------------------------------------------------------------ 4. OMPL

def ompl(settings: Settings, world_files: dict[str, Path]) -> dict:
    binary, why = ompl_suite.build_harness(settings.out / "build")
    rows = []
    for name, path in world_files.items():
        say(f"  ompl: {name}")
        rows.append(ompl_suite.measure(load_world(path), path, binary, runs=10 if settings.quick else 30,
                                       warm_runs=30 if settings.quick else 100,
                                       cold_processes=5 if settings.quick else 15))
    say("  ompl: where the time goes (crowded)")
    breakdown = ompl_suite.phases(world_files["crowded"], 10 if settings.quick else 40)
    return {"cpp_harness": str(binary) if binary else None, "cpp_missing": why, "worlds": rows,
            "phases_crowded": breakdown}


# ------------------------------------------------------------------ targets

def _geometric_mean(values):
    values = [v for v in values if v]
    return float(np.exp(np.mean(np.log(values)))) if values else None


def targets(results: dict) -> dict:
    found: dict = {}
    rows = results.get("end_to_end")
    if rows:
        per_world = {}
        for row in rows:
            per_world.setdefault(row["world"], []).append(row)
        ratios = {"astar": {}, "astar-w1": {}}
        for world, entries in per_world.items():
            alts = [e for e in entries if e["method"] in alternatives.RUNNERS and e.get("total_s")]
            if not alts:
                continue
            fastest = min(alts, key=lambda e: e["total_s"])
            for planner in ratios:
                ours = next(e for e in entries if e["method"] == planner)
                ratios[planner][world] = {"ratio": fastest["total_s"] / ours["total_s"], "fastest": fastest["method"],
                                          "fastest_s": fastest["total_s"], "ours_s": ours["total_s"]}
        crowded = next((e["total_s"] for e in rows if e["world"] == "crowded" and e["method"] == "astar"), None)
        worst = min((r["ratio"] for r in ratios["astar"].values()), default=None)
        found["1"] = {"ratios": ratios, "min_ratio_astar": worst,
                      "min_ratio_astar_w1": min((r["ratio"] for r in ratios["astar-w1"].values()), default=None),
                      "crowded_astar_ms": crowded * 1e3 if crowded else None,
                      "met": bool(worst and worst >= TARGET_END_TO_END_RATIO and crowded
                                  and crowded * 1e3 < TARGET_CROWDED_MS)}
    rows = results.get("throughput")
    if rows:
        big_enough = [r for r in rows if r["expansions"] >= 10_000]
        slowest = min(r["expansions_per_s"] for r in big_enough)
        found["2"] = {"min_expansions_per_s": slowest, "met": slowest >= TARGET_EXPANSIONS_PER_S}
    section = results.get("scale")
    if section:
        big = section["big_arena"]["astar"]
        sweep = section["obstacle_sweep"]
        cost_growth = sweep[-1]["ns_per_motion_check"] / sweep[0]["ns_per_motion_check"]
        log_growth = np.log(sweep[-1]["count"]) / np.log(sweep[0]["count"])
        found["3"] = {"big_arena_s": big.get("time_s"), "big_arena_process_peak_mb": big.get("process_peak_mb"),
                      "check_cost_growth_10_to_10000": cost_growth, "log_count_growth": float(log_growth),
                      "met": bool(big.get("status") == "exact" and big["time_s"] < TARGET_BIG_ARENA_S
                                  and big["process_peak_mb"] < TARGET_BIG_ARENA_MB and cost_growth <= log_growth)}
    section = results.get("ompl")
    if section and section["worlds"] and section["worlds"][0].get("cpp_warm_s"):
        worlds = section["worlds"]
        found["4"] = {name: _geometric_mean(w.get(name) for w in worlds)
                      for name in ("isolated_vs_cpp_warm", "isolated_vs_cpp_cold", "warm_vs_cpp_warm",
                                   "numpy_warm_vs_cpp_warm")}
        found["4"]["max_warm_vs_cpp_warm"] = max(w["warm_vs_cpp_warm"] for w in worlds)
        found["4"]["max_isolated_vs_cpp_warm"] = max(w["isolated_vs_cpp_warm"] for w in worlds)
        found["4"]["met_warm"] = found["4"]["max_warm_vs_cpp_warm"] <= TARGET_OMPL_RATIO
        found["4"]["met_isolated"] = found["4"]["max_isolated_vs_cpp_warm"] <= TARGET_OMPL_RATIO
    return found


# ------------------------------------------------------------------ report

def _ms(seconds) -> str:
    if seconds is None:
        return "-"
    return f"{seconds * 1e3:.3g} ms" if seconds >= 1e-3 else f"{seconds * 1e6:.3g} us"


def report(results: dict) -> str:
    lines = [f"Spherebench perf ({results['environment']['cpu']}, {results['environment']['cores']} cores, "
             f"load {results['environment']['load_average_at_start'][0]:.2f} at start)", ""]
    goals = results["targets"]
    rows = results.get("end_to_end")
    if rows:
        lines.append("1. End to end (load + set up + plan), median; alternatives: build + search, best of runs")
        methods = list(dict.fromkeys(r["method"] for r in rows))
        worlds = list(dict.fromkeys(r["world"] for r in rows))
        lines.append("| world | spheres | " + " | ".join(methods) + " | fastest alternative / astar | ... / astar-w1 |")
        lines.append("|" + "---|" * (len(methods) + 4))
        for world in worlds:
            entries = {r["method"]: r for r in rows if r["world"] == world}
            cells = [_ms(entries[m].get("total_s")) if m in entries else "-" for m in methods]
            one = goals["1"]["ratios"]
            lines.append(f"| {world} | {next(iter(entries.values()))['obstacles']} | " + " | ".join(cells) +
                         f" | {one['astar'].get(world, {}).get('ratio', 0):.0f}x"
                         f" | {one['astar-w1'].get(world, {}).get('ratio', 0):.0f}x |")
        g = goals["1"]
        lines.append(f"Target 1: smallest ratio {g['min_ratio_astar']:.0f}x (astar), {g['min_ratio_astar_w1']:.0f}x "
                     f"(astar-w1), goal >= {TARGET_END_TO_END_RATIO:g}x; astar on crowded {g['crowded_astar_ms']:.2f} ms "
                     f"(goal < {TARGET_CROWDED_MS:g} ms): {'met' if g['met'] else 'NOT met'}")
        lines.append("")
    rows = results.get("throughput")
    if rows:
        lines.append("2. astar-w1 search throughput (expansions per second, median)")
        lines.append("| world | step | expansions | time | expansions/s | plain heapq + numpy | reference (heapq + compiled checks) | speed-up |")
        lines.append("|---|---|---|---|---|---|---|---|")
        for r in rows:
            lines.append(f"| {r['world']} | {r['step']:g} | {r['expansions']} | {_ms(r['time_s'])} | "
                         f"{r['expansions_per_s']:,.0f} | {r['heapq_expansions_per_s']:,.0f} | "
                         f"{r['reference_expansions_per_s']:,.0f} | {r['speedup_vs_heapq']:.0f}x |")
        g = goals["2"]
        lines.append(f"Target 2: slowest {g['min_expansions_per_s']:,.0f} expansions/s on worlds of >= 10,000 "
                     f"expansions (goal >= {TARGET_EXPANSIONS_PER_S:,}): {'met' if g['met'] else 'NOT met'}")
        lines.append("")
    section = results.get("scale")
    if section:
        lines.append("3. Scale (each point a fresh process; memory = peak added by the plan / whole process)")
        for planner, row in section["big_arena"].items():
            lines.append(f"big arena (radius 100, 2000 spheres, step 1, a 4.2M-node lattice), {planner}: "
                         f"{row.get('status')}, {row.get('expanded')} expansions, {_ms(row.get('time_s'))}, "
                         f"+{row.get('memory_mb', 0):.1f} MB / {row.get('process_peak_mb', 0):.0f} MB")
        lines.append("| sweep | R/step | spheres | status | expansions | time | memory added | process peak |")
        lines.append("|---|---|---|---|---|---|---|---|")
        for name in ("step_sweep", "arena_sweep"):
            for r in section[name]:
                lines.append(f"| {name.replace('_', ' ')} | {r['radius_over_step']:g} | {r.get('obstacles', '-')} | "
                             f"{r.get('status')} | {r.get('expanded')} | {_ms(r.get('time_s'))} | "
                             f"{r.get('memory_mb', 0):.1f} MB | {r.get('process_peak_mb', 0):.0f} MB |")
        lines.append("| obstacles (R 100, step 1) | astar: expansions, time | astar-w1: expansions, time, memory added "
                     "| ns per motion check | candidates per query | checker set-up |")
        lines.append("|---|---|---|---|---|---|")
        for r in section["obstacle_sweep"]:
            lines.append(f"| {r['obstacles']} | {r.get('expanded')}, {_ms(r.get('time_s'))} | {r.get('w1_expanded')}, "
                         f"{_ms(r.get('w1_time_s'))}, {r.get('w1_memory_mb') or 0:.1f} MB | "
                         f"{r['ns_per_motion_check']:.0f} | {r['candidates_per_query']:.2f} | {_ms(r['checker_setup_s'])} |")
        for method, row in section.get("big_arena_alternatives", {}).items():
            lines.append(f"big arena, {method}: {row.get('note') or ('build ' + _ms(row.get('build_s')) + ', search ' + _ms(row.get('search_s')))}")
        g = goals["3"]
        lines.append(f"Target 3: big arena {_ms(g['big_arena_s'])} (goal < 1 s), process peak "
                     f"{g['big_arena_process_peak_mb']:.0f} MB (goal < 1 GB); check cost x{g['check_cost_growth_10_to_10000']:.2f} "
                     f"from 10 to 10,000 spheres (log growth would be x{g['log_count_growth']:.0f}): "
                     f"{'met' if g['met'] else 'NOT met'}")
        lines.append("")
    section = results.get("ompl")
    if section:
        lines.append("4. RRTConnect, time to first solution (median; set-up included on both sides)")
        if not section["cpp_harness"]:
            lines.append(f"C++ harness not run: {section['cpp_missing']}")
        lines.append("| world | spheres | Python, as bench runs it | Python, warm process | Python, numpy callbacks (warm) | "
                     "C++ warm | C++ first run of a process | bench/C++ warm | warm/C++ warm | bench/C++ first run |")
        lines.append("|---|---|---|---|---|---|---|---|---|---|")
        for r in section["worlds"]:
            ratio = lambda k: f"{r[k]:.1f}x" if r.get(k) else "-"  # noqa: E731
            lines.append(f"| {r['world']} | {r['obstacles']} | {_ms(r['python_isolated_s'])} | {_ms(r['python_warm_s'])} | "
                         f"{_ms(r['python_numpy_warm_s'])} | {_ms(r.get('cpp_warm_s'))} | {_ms(r.get('cpp_cold_s'))} | "
                         f"{ratio('isolated_vs_cpp_warm')} | {ratio('warm_vs_cpp_warm')} | {ratio('isolated_vs_cpp_cold')} |")
        breakdown = section.get("phases_crowded")
        if breakdown:
            lines.append("")
            lines.append(f"Where the time goes (crowded, median of runs; {breakdown['fresh']['callbacks']:.0f} validity callbacks per run):")
            lines.append("| phase | fresh forked child | warm process |")
            lines.append("|---|---|---|")
            for name, fresh_s in breakdown["fresh"]["phases_s"].items():
                lines.append(f"| {name} | {_ms(fresh_s)} | {_ms(breakdown['warm']['phases_s'][name])} |")
            lines.append(f"| total | {_ms(breakdown['fresh']['total_s'])} | {_ms(breakdown['warm']['total_s'])} |")
        g = goals.get("4")
        if g:
            lines.append(f"Target 4 (within {TARGET_OMPL_RATIO:g}x of C++): warm process at most {g['max_warm_vs_cpp_warm']:.1f}x "
                         f"({'met' if g['met_warm'] else 'NOT met'}); as bench runs it (reused workers) at most "
                         f"{g['max_isolated_vs_cpp_warm']:.1f}x of warm C++ ({'met' if g['met_isolated'] else 'NOT met'}), "
                         f"{g['isolated_vs_cpp_cold']:.1f}x of C++'s own first run (geometric mean); "
                         f"numpy callbacks: {g['numpy_warm_vs_cpp_warm']:.1f}x")
    return "\n".join(lines) + "\n"


# ------------------------------------------------------------------ run

def run(settings: Settings) -> dict:
    settings.out.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    results: dict = {"format": FORMAT, "environment": environment(),
                     "settings": {"quick": settings.quick, "big_alternatives": settings.big_alternatives,
                                  "sections": list(settings.sections)}}
    world_dir = settings.out / "worlds"
    world_files = {name: ROOT / "worlds" / f"{name}.json" for name in PAPER_WORLDS}
    for count, seed in ((60, 1), (120, 2), (240, 3)):
        world = paper_sized(count, seed)
        world_files[world.name] = write_world(world, world_dir)
    if "end_to_end" in settings.sections:
        say("1. end to end")
        results["end_to_end"] = end_to_end(settings, world_files)
    if "throughput" in settings.sections:
        say("2. throughput")
        results["throughput"] = throughput(settings)
    if "scale" in settings.sections:
        say("3. scale")
        results["scale"] = scale(settings)
    if "ompl" in settings.sections:
        say("4. ompl")
        results["ompl"] = ompl(settings, world_files)
    results["targets"] = targets(results)
    results["environment"]["load_average_at_end"] = list(os.getloadavg())
    results["elapsed_s"] = time.perf_counter() - started
    return results


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", default="perf-results", metavar="DIR",
                        help="where perf.json, perf.png and perf.log go (default: perf-results)")
    parser.add_argument("--quick", action="store_true", help="fewer repetitions (a rough run in about a minute)")
    parser.add_argument("--big-alternatives", action="store_true",
                        help="also run the alternatives on the radius-100 arena (each capped at --alternative-limit)")
    parser.add_argument("--alternative-limit", type=float, default=60.0, metavar="SECONDS",
                        help="time limit of each alternative on the big arena (default 60)")
    parser.add_argument("--only", default=None, metavar="SECTIONS",
                        help="comma-separated subset of end_to_end,throughput,scale,ompl")


def main_with(args: argparse.Namespace) -> int:
    from toolkit.errors import UsageError
    from toolkit.files import check_writable, write_atomic

    sections = Settings.sections if args.only is None else tuple(s.strip() for s in args.only.split(","))
    unknown = set(sections) - set(Settings.sections)
    if unknown:
        raise UsageError(f"--only: unknown section(s) {', '.join(sorted(unknown))}; "
                         f"choose from {', '.join(Settings.sections)}")
    if not args.alternative_limit > 0:
        raise UsageError(f"--alternative-limit must be > 0, got {args.alternative_limit}")
    out = Path(args.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise UsageError(f"--out {out}: cannot create the folder ({error.strerror})") from None
    check_writable(out / "perf.json", "--out")
    settings = Settings(out=out, quick=args.quick, big_alternatives=args.big_alternatives,
                        alternative_limit_s=args.alternative_limit, sections=sections)
    results = run(settings)
    text = report(results)
    write_atomic(out / "perf.json", json.dumps(results, indent=1, default=float) + "\n")
    write_atomic(out / "perf.log", text)
    try:
        from toolkit.plot import write_perf_plot as plot

        plot(results, out / "perf.png")
    except ImportError as error:  # pragma: no cover - matplotlib is a dependency
        say(f"no plot: {error}")
    sys.stdout.write(text)
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.perf", description=__doc__.split("\n\n")[0])
    add_arguments(parser)
    return main_with(parser.parse_args(argv))
