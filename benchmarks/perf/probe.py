"""One A* plan in a fresh process, reporting its time and the memory it added.

``python -m spherebench.benchmarks.perf.probe '{"radius": 100, "count": 2000, "seed": 7, "step": 1.0}'`` builds
the world with ``spherebench.benchmarks.perf.arenas.sphere_arena`` (or ``big_arena``
parameters), plans, and prints one JSON line: status, expansions, plan
seconds (median of ``repeats``), and memory: ``memory_mb``, the process's peak
resident memory after the first plan minus its resident memory just before
it (what the search added; the interpreter and the world excluded), and
``process_peak_mb``, the whole process's peak (an upper bound on everything).
With ``"alternative": NAME`` it runs that alternative planner instead.
A fresh process per point keeps one point's memory out of the next's.
"""

from __future__ import annotations

import json
import resource
import statistics
import sys


def peak_rss_mb() -> float:
    """The process's resident high-water mark (VmHWM), in MB."""
    try:
        with open("/proc/self/status") as status:
            for line in status:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # Linux reports KiB


def reset_peak_rss() -> None:
    """Start the high-water mark afresh (Linux >= 4.0), so the peak that follows is the plan's."""
    try:
        with open("/proc/self/clear_refs", "w") as clear_refs:
            clear_refs.write("5")
    except OSError:
        pass


def current_rss_mb() -> float:
    with open("/proc/self/statm") as statm:
        return int(statm.read().split()[1]) * resource.getpagesize() / 2**20


def probe(spec: dict) -> dict:
    from spherebench.benchmarks.perf.arenas import sphere_arena
    from spherebench.planner import Budget, Problem, make_planner

    world = sphere_arena(
        spec["radius"],
        spec["count"],
        seed=spec["seed"],
        sphere_radii=tuple(spec.get("sphere_radii", (1.5, 4.0))),
        rim=spec.get("rim", 0.0),
    )
    if "alternative" in spec:
        return alternative(spec, world)
    planner = make_planner(spec.get("planner", "astar"), step=spec["step"])
    budget = Budget(spec.get("time_limit_s", 60.0))
    process_peak = peak_rss_mb()
    reset_peak_rss()
    before = current_rss_mb()
    first = planner.plan(Problem(world), budget)
    after = peak_rss_mb()
    times = [first.time_s] + [planner.plan(Problem(world), budget).time_s for _ in range(spec.get("repeats", 3) - 1)]
    return {
        "status": first.status.value,
        "expanded": first.expanded,
        "generated": first.generated,
        "collision_checks": first.collision_checks,
        "time_s": statistics.median(times),
        "memory_mb": max(0.0, after - before),
        "process_peak_mb": max(process_peak, after),
        "obstacles": len(world.obstacles),
    }


def alternative(spec: dict, world) -> dict:
    """One of spherebench.benchmarks.perf.sections.alternatives on the world (the caller enforces the time limit)."""
    import dataclasses

    from spherebench.benchmarks.perf.sections.alternatives import RUNNERS

    outcome = RUNNERS[spec["alternative"]](world, spec["step"])
    return {**dataclasses.asdict(outcome), "total_s": outcome.total_s, "process_peak_mb": peak_rss_mb()}


if __name__ == "__main__":
    print(json.dumps(probe(json.loads(sys.argv[1]))))
