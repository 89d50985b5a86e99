"""What repairing the search saves: D* Lite against replanning the optimal lattice A* from scratch.

``python -m spherebench.benchmarks.perf.sections.sensing_speed`` runs sensing benchmarks (``bench run
--sensing R``) of ``dstarlite`` and ``astar-w1`` (weight 1: the optimal lattice
A*, replanning from scratch), with ``astar`` (the paper's F*) beside them, on
the paper's worlds for R in 1, 2 and 5, and prints two Markdown tables:

1. each planner's own sensing runs as ``bench run`` measures them (each run in
   a worker process; medians of ``--runs`` runs): replans, total and longest
   planning time;
2. the same planning problems for all: every planning call of the
   ``dstarlite`` run (the known world, the robot's lattice node) is solved
   again from scratch, by a new ``dstarlite`` search and by ``astar-w1`` with
   the same step, in this process; total planning time of each (medians of
   ``--repeats`` replays), the repairing search's ratio to ``astar-w1``, and
   the expansions and checks of each;
3. the same as 2 on larger generated worlds (``bench generate clutter`` and
   ``random`` in an arena of radius 20, three worlds each, seed 1).

The numbers in docs/sensing.md come from it.
"""

from __future__ import annotations

import argparse
import statistics
import time

from spherebench.benchmarks.running.runner import run_benchmark
from spherebench.benchmarks.running.sensing.robot import SensingOptions, run_sensing
from spherebench.benchmarks.running.specs import WorldEntry
from spherebench.benchmarks.worlds.families import family, resolve_params
from spherebench.benchmarks.worlds.families.build import generate
from spherebench.planner import Budget, Problem, Status, make_planner
from spherebench.planners.lattice.dstarlite import DStarLite
from spherebench.world import World, bundled_worlds_dir, load_world, world_from_dict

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
    """The dstarlite run's planning calls, then each again from scratch by a new dstarlite search and by
    astar-w1: total seconds (medians over ``repeats``), expansions and checks."""
    ours, fresh, theirs = [], [], []
    calls: list = []
    for _ in range(repeats):
        planner = _Recording()
        result = run_sensing(planner, Problem(world), Budget(120.0), 1, radius)
        assert result.status is Status.EXACT, result.message
        calls = planner.calls
        ours.append(sum(t for _, t, _, _ in calls))
        for times, plan_one in ((fresh, _fresh_dstarlite(world)), (theirs, make_planner("astar-w1").plan)):
            total = 0.0
            for known, _, _, _ in calls:
                began = time.perf_counter()
                again = plan_one(Problem(known), Budget(120.0))
                total += time.perf_counter() - began
                assert again.status is Status.EXACT, again.message
            times.append(total)
    scratch = [make_planner("astar-w1").plan(Problem(known), Budget(120.0)) for known, _, _, _ in calls]
    new = [_fresh_dstarlite(world)(Problem(known), Budget(120.0)) for known, _, _, _ in calls]
    return {
        "calls": len(calls),
        "dstarlite_s": statistics.median(ours),
        "fresh_s": statistics.median(fresh),
        "astar_s": statistics.median(theirs),
        "dstarlite_expanded": sum(e for _, _, e, _ in calls),
        "fresh_expanded": sum(r.expanded for r in new),
        "astar_expanded": sum(r.expanded for r in scratch),
        "dstarlite_checks": sum(c for _, _, _, c in calls),
        "fresh_checks": sum(r.collision_checks for r in new),
        "astar_checks": sum(r.collision_checks for r in scratch),
    }


def _fresh_dstarlite(world: World):
    """plan(problem, budget) by a new dstarlite search on ``world``'s lattice (anchored at its start)."""

    def plan(problem: Problem, budget: Budget):
        return DStarLite().sensing_session(Problem(world)).plan(problem.world, budget)

    return plan


def generated_worlds() -> list[World]:
    """Three clutter and three random worlds in an arena of radius 20 (bench generate, seed 1)."""
    worlds = []
    for name, assignments in (("clutter", ["arena=20", "fraction=0.1"]), ("random", ["arena=20", "spheres=200"])):
        params = resolve_params(name, assignments)
        for index in range(3):
            made = generate(family(name), params, 1, index)
            worlds.append(world_from_dict(made.data))
    return worlds


def replay_table(worlds: list[World], repeats: int) -> None:
    print(
        "| world | R | calls | dstarlite ms | dstarlite from scratch ms | astar-w1 ms | dstarlite / astar-w1 "
        "| expansions (dstarlite / from scratch / astar-w1) | checks (dstarlite / from scratch / astar-w1) |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    totals = [0.0, 0.0, 0.0]
    for radius in RADII:
        for world in worlds:
            row = replay(world, radius, repeats)
            totals = [totals[0] + row["dstarlite_s"], totals[1] + row["fresh_s"], totals[2] + row["astar_s"]]
            print(
                f"| {world.name} | {radius:g} | {row['calls']} | {row['dstarlite_s'] * 1000:.2f} "
                f"| {row['fresh_s'] * 1000:.2f} | {row['astar_s'] * 1000:.2f} "
                f"| {row['dstarlite_s'] / row['astar_s']:.2f} "
                f"| {row['dstarlite_expanded']} / {row['fresh_expanded']} / {row['astar_expanded']} "
                f"| {row['dstarlite_checks']} / {row['fresh_checks']} / {row['astar_checks']} |"
            )
    print(
        f"| **total** | | | {totals[0] * 1000:.1f} | {totals[1] * 1000:.1f} | {totals[2] * 1000:.1f} "
        f"| {totals[0] / totals[2]:.2f} | | |"
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m spherebench.benchmarks.perf.sections.sensing_speed", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("--runs", type=int, default=5, help="sensing runs per planner, world and R (default 5)")
    parser.add_argument("--repeats", type=int, default=5, help="replays of the same problems in this process")
    parser.add_argument("--time-limit", type=float, default=30.0, help="seconds per sensing run (default 30)")
    args = parser.parse_args(argv)
    entries = [WorldEntry(load_world(bundled_worlds_dir() / f"{w}.json")) for w in WORLDS]

    print("### Each planner's own sensing runs (bench run, worker processes, medians)\n")
    columns = " | ".join(f"{p}: replans, total ms, max ms" for p in PLANNERS)
    print(f"| world | R | {columns} | dstarlite / astar-w1 total |")
    print("|---|---|" + "---|" * (len(PLANNERS) + 1))
    grand = dict.fromkeys(PLANNERS, 0.0)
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
            for planner in PLANNERS:
                grand[planner] += totals[planner]
    cells = " | ".join(f"total {grand[p]:.1f}" for p in PLANNERS)
    print(f"| **total** | | {cells} | {grand['dstarlite'] / grand['astar-w1']:.2f} |")

    print("\n### The same planning problems (dstarlite's calls, each also from scratch; in this process)\n")
    replay_table([entry.world for entry in entries], args.repeats)
    print("\n### The same on generated worlds (arena of radius 20)\n")
    replay_table(generated_worlds(), args.repeats)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
