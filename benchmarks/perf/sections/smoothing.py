"""How close each lattice variant gets to the shortest path, and at what cost.

``python -m spherebench.benchmarks.perf.sections.smoothing`` runs ``astar``, ``astar-w1``,
``astar-sc``, ``thetastar``, ``thetastar-sc`` and ``rrtstar`` (1 s) side by side
in one benchmark on the six paper worlds (``--runs`` runs each, seed 1), and a
longer ``informedrrtstar`` run per world as an independent reference, whose
path is also shortcut (``spherebench.planners.lattice.shortcut``) so that the reference can reach a
way round the lattice planners did not take.  It prints two Markdown tables:
the median path length as a ratio to the best length known (the shortest path
any of them found; on ``single`` also the closed-form shortest path round its
one sphere to the goal ball), and the median ``time_s`` in milliseconds with
its ratio to ``astar``'s, both as ``bench run`` measures it (each run in a
worker process) and in this process over ``--repeats`` plans (steadier on a
busy machine).  The numbers in docs/smoothing.md come from it.
"""

from __future__ import annotations

import argparse
import math
import statistics

import numpy as np

from spherebench.benchmarks.running.runner import run_benchmark
from spherebench.benchmarks.running.specs import WorldEntry
from spherebench.geometry import check_path
from spherebench.metrics import path_length
from spherebench.planner import Budget, Problem, make_planner
from spherebench.planners.lattice.shortcut import shortcut_path
from spherebench.validity import ValidityChecker
from spherebench.world import World, bundled_worlds_dir, load_world

WORLDS = ("single", "multi", "crowded", "cup", "wall", "pocket")
PLANNERS = ("astar", "astar-w1", "astar-sc", "thetastar", "thetastar-sc", "rrtstar")
REFERENCE = "informedrrtstar"
COARSE = "thetastar-sc step 1"  # thetastar-sc with --param thetastar-sc.step=1.0


def round_one_sphere(world: World) -> float:
    """The closed-form shortest path from the start to the goal ball round a world's only sphere (grown by
    the rim): the shortest path to the goal, less the goal tolerance it may stop short by."""
    (centre,), (radius,) = world.obstacle_centers, world.obstacle_radii + world.safety_rim
    a, b = np.asarray(world.start) - centre, np.asarray(world.goal) - centre
    d1, d2 = float(np.linalg.norm(a)), float(np.linalg.norm(b))
    phi = math.acos(float(np.clip(a @ b / (d1 * d2), -1.0, 1.0)))
    wrap = phi - math.acos(radius / d1) - math.acos(radius / d2)
    if wrap <= 0:
        return float(np.linalg.norm(b - a)) - world.goal_tolerance
    tangents = math.sqrt(d1 * d1 - radius * radius) + math.sqrt(d2 * d2 - radius * radius)
    return tangents + radius * wrap - world.goal_tolerance


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m spherebench.benchmarks.perf.sections.smoothing", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("--runs", type=int, default=5, help="runs per planner and world (default 5)")
    parser.add_argument("--time-limit", type=float, default=1.0, help="seconds per run (default 1, RRT*'s budget)")
    parser.add_argument("--reference-s", type=float, default=10.0, help=f"seconds of the {REFERENCE} reference run")
    parser.add_argument("--repeats", type=int, default=25, help="in-process plans per lattice variant (default 25)")
    args = parser.parse_args(argv)
    entries = [WorldEntry(load_world(bundled_worlds_dir() / f"{w}.json")) for w in WORLDS]
    same = {"runs": args.runs, "time_limit_s": args.time_limit, "seed": 1}
    main_run = run_benchmark(entries, PLANNERS, **same)
    coarse = run_benchmark(entries, ["thetastar-sc"], **same, overrides={"thetastar-sc": {"step": 1.0}})
    reference = run_benchmark(entries, [REFERENCE], runs=1, time_limit_s=args.reference_s, seed=1)
    records = main_run.records + [{**r, "planner": COARSE} for r in coarse.records] + reference.records
    by_name = {entry.world.name: entry.world for entry in entries}
    for record in reference.records:
        if record["solved"]:
            world = by_name[record["world"]]
            path = shortcut_path(world, ValidityChecker(world), np.asarray(record["path"], dtype=float))
            assert check_path(world, path).valid
            records.append({**record, "planner": f"{REFERENCE}+shortcut", "path_length": path_length(path)})

    def values(world: str, planner: str, field: str) -> list[float]:
        return [r[field] for r in records if r["world"] == world and r["planner"] == planner and r["solved"]]

    best = {}
    for entry in entries:
        name = entry.world.name
        lengths = [r["path_length"] for r in records if r["world"] == name and r["solved"]]
        best[name] = min(lengths + ([round_one_sphere(entry.world)] if name == "single" else []))
    columns = [*PLANNERS, COARSE, REFERENCE, f"{REFERENCE}+shortcut"]
    print(f"Median path length / best known ({args.runs} runs; {REFERENCE}: 1 run of {args.reference_s:g} s)\n")
    print("| world | best known | " + " | ".join(columns) + " |")
    print("|---|---|" + "---|" * len(columns))
    for name in WORLDS:
        cells = []
        for planner in columns:
            lengths = values(name, planner, "path_length")
            cells.append(f"{statistics.median(lengths) / best[name]:.4f}" if lengths else "-")
        print(f"| {name} | {best[name]:.3f} | " + " | ".join(cells) + " |")
    print(f"\nMedian time_s in ms (and / astar's), bench run: {args.runs} runs, each in a worker process\n")
    timed = [*PLANNERS, COARSE]
    time_table(timed, {(w, p): values(w, p, "time_s") for w in WORLDS for p in timed})
    lattice = [p for p in timed if p != "rrtstar"]
    in_process = {}
    for entry in entries:
        for planner in lattice:
            made = make_planner("thetastar-sc", step=1.0) if planner == COARSE else make_planner(planner)
            runs = [made.plan(Problem(entry.world), Budget(60.0)) for _ in range(args.repeats)]
            in_process[entry.world.name, planner] = [r.time_s for r in runs]
    print(f"\nMedian time_s in ms (and / astar's), in one process: {args.repeats} plans each\n")
    time_table(lattice, in_process)
    return 0


def time_table(planners: list[str] | tuple[str, ...], times: dict[tuple[str, str], list[float]]) -> None:
    print("| world | " + " | ".join(planners) + " |")
    print("|---|" + "---|" * len(planners))
    for name in WORLDS:
        base = statistics.median(times[name, "astar"])
        cells = []
        for planner in planners:
            median = statistics.median(times[name, planner]) if times[name, planner] else math.nan
            cells.append(f"{median * 1e3:.2f} ({median / base:.1f}x)")
        print(f"| {name} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    raise SystemExit(main())
