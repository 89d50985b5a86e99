"""What repairing the search saves: D* Lite against replanning the optimal lattice A* from scratch.

``python -m benchmarks.perf.sensing`` runs sensing benchmarks (``bench run
--sensing R``) of ``dstarlite`` and ``astar-w1`` (weight 1: the optimal lattice
A*, replanning from scratch), with ``astar`` (the paper's F*) beside them, on
the paper's worlds for R in 1, 2 and 5, and prints two Markdown tables:

1. each planner's own sensing runs as ``bench run`` measures them (each run in
   a worker process; medians of ``--runs`` runs): replans, total and longest
   planning time;
2. the same planning problems for both: every planning call of the
   ``dstarlite`` run (the known world, the robot's lattice node) is solved
   again from scratch by ``astar-w1`` with the same step, in this process;
   total planning time of each (medians of ``--repeats`` replays) and their
   ratio, with the expansions and checks of each.

The numbers in docs/sensing.md come from it.
"""

from __future__ import annotations

import argparse
import statistics
import time

from benchmarks.bundled import worlds_dir
from benchmarks.runner import WorldEntry, run_benchmark
from benchmarks.sensing import SensingOptions, run_sensing
from planners.dstarlite import DStarLite
from toolkit.planner import Budget, Problem, Status, make_planner
from toolkit.world import World, load_world

WORLDS = ("crowded", "cup", "wall", "pocket", "single", "multi")
RADII = (1.0, 2.0, 5.0)
PLANNERS = ("dstarlite", "astar-w1", "astar")


class _Recording(DStarLite):
    """``dstarlite`` that keeps every planning call's known world and result (in this process)."""

    def __init__(self, **params):
        super().__init__(**params)
        self.calls: list[tuple[World, float, int, int]] = []

    def sensing_session(self, problem, *, reference=False):
        session = super().sensing_session(problem, reference=reference)
        plan = session.plan

        def recorded(known, budget, seed=None):
            began = time.perf_counter()
            result = plan(known, budget, seed)
            self.calls.append((known, time.perf_counter() - began, result.expanded, result.collision_checks))
            return result

        session.plan = recorded
        return session


def replay(world: World, radius: float, repeats: int) -> dict:
    """The dstarlite run's planning calls, and astar-w1 from scratch on each: medians over ``repeats``."""
    ours, theirs = [], []
    calls: list = []
    for _ in range(repeats):
        planner = _Recording()
        result = run_sensing(planner, Problem(world), Budget(120.0), 1, radius)
        assert result.status is Status.EXACT, result.message
        calls = planner.calls
        ours.append(sum(t for _, t, _, _ in calls))
        total = 0.0
        astar = make_planner("astar-w1")
        for known, _, _, _ in calls:
            began = time.perf_counter()
            again = astar.plan(Problem(known), Budget(120.0))
            total += time.perf_counter() - began
            assert again.status is Status.EXACT, again.message
        theirs.append(total)
    scratch = [make_planner("astar-w1").plan(Problem(known), Budget(120.0)) for known, _, _, _ in calls]
    return {
        "calls": len(calls),
        "dstarlite_s": statistics.median(ours),
        "astar_s": statistics.median(theirs),
        "dstarlite_expanded": sum(e for _, _, e, _ in calls),
        "astar_expanded": sum(r.expanded for r in scratch),
        "dstarlite_checks": sum(c for _, _, _, c in calls),
        "astar_checks": sum(r.collision_checks for r in scratch),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.perf.sensing", description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=5, help="sensing runs per planner, world and R (default 5)")
    parser.add_argument("--repeats", type=int, default=5, help="replays of the same problems in this process")
    parser.add_argument("--time-limit", type=float, default=30.0, help="seconds per sensing run (default 30)")
    args = parser.parse_args(argv)
    entries = [WorldEntry(load_world(worlds_dir() / f"{w}.json")) for w in WORLDS]

    print("### Each planner's own sensing runs (bench run, worker processes, medians)\n")
    columns = " | ".join(f"{p}: replans, total ms, max ms" for p in PLANNERS)
    print(f"| world | R | {columns} | dstarlite / astar-w1 total |")
    print("|---|---|" + "---|" * (len(PLANNERS) + 1))
    for radius in RADII:
        sensing = SensingOptions(radius)
        result = run_benchmark(entries, PLANNERS, runs=args.runs, time_limit_s=args.time_limit, seed=1, sensing=sensing)
        for entry in entries:
            cells, totals = [], {}
            for planner in PLANNERS:
                group = [r for r in result.records if r["world"] == entry.world.name and r["planner"] == planner]
                reached = sum(r["reached_goal"] for r in group)
                replans = statistics.median(r["replans"] for r in group)
                total = statistics.median(r["planning_time_total_s"] for r in group) * 1000
                longest = statistics.median(r["planning_time_max_s"] for r in group) * 1000
                totals[planner] = total
                note = "" if reached == len(group) else f" ({reached}/{len(group)} reached)"
                cells.append(f"{replans:g}, {total:.2f}, {longest:.2f}{note}")
            ratio = totals["dstarlite"] / totals["astar-w1"]
            print(f"| {entry.world.name} | {radius:g} | " + " | ".join(cells) + f" | {ratio:.2f} |")

    print("\n### The same planning problems (dstarlite's calls, astar-w1 from scratch on each; in this process)\n")
    print(
        "| world | R | calls | dstarlite ms | astar-w1 ms | ratio | expansions (dstarlite / astar-w1) "
        "| checks (dstarlite / astar-w1) |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for radius in RADII:
        for entry in entries:
            row = replay(entry.world, radius, args.repeats)
            print(
                f"| {entry.world.name} | {radius:g} | {row['calls']} | {row['dstarlite_s'] * 1000:.2f} "
                f"| {row['astar_s'] * 1000:.2f} | {row['dstarlite_s'] / row['astar_s']:.2f} "
                f"| {row['dstarlite_expanded']} / {row['astar_expanded']} "
                f"| {row['dstarlite_checks']} / {row['astar_checks']} |"
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
