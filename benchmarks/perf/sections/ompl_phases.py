"""Where an OMPL run's time goes: RRTConnect phase by phase, and every planner's overhead.

``python -m spherebench.benchmarks.perf.sections.ompl_phases WORLD.json RUNS`` runs the adapter's
own code path (``spherebench.planners.ompl.adapter.solve_here``, which times the phases of
``spherebench.planners.ompl.adapter.PHASES``) and keeps the set-up's phases and the run's up to the
first solution, in two settings: in children forked from a process that has imported and prepared
what spherebench.isolation's fork server does (``spherebench.planners.ompl.adapter.preload_ompl``)
but built no planner, which is what a fresh worker gets (it builds the set-up), and in one warm
process whose set-up is kept between runs (its set-up phases are 0).  Prints one JSON object:
phase -> median seconds, per setting, and the median number of validity callbacks.

``python -m spherebench.benchmarks.perf.sections.ompl_phases overhead WORLD.json RUNS LIMIT PLANNER...``
measures, for each planner, ``time_s - solve_time_s`` (what a run spends outside ``solve()``) of
RUNS runs on one kept set-up (as a worker under ``bench run`` runs them), and the same plus
``setup_s`` on a fresh set-up per run (what every run cost when nothing was kept); prints one JSON
list of rows with medians.
"""

from __future__ import annotations

import json
import os
import pickle
import statistics
import sys

from spherebench.planners.ompl.scene import RUN_PHASES, SETUP_PHASES

# the set-up's phases and the run's up to its first solution (first_solution_s is the run's part)
FIRST_SOLUTION_PHASES = SETUP_PHASES + RUN_PHASES[: RUN_PHASES.index("solve") + 1]
# the target of issue 24: a run spends at most this long outside solve() (median)
OVERHEAD_TARGET_S = 30e-6


def one_run(world, seed: int) -> tuple[dict, int]:
    """(phase -> seconds, validity callbacks) of one rrtconnect run in this process."""
    from spherebench.planner import Budget, Problem, make_planner
    from spherebench.planners.ompl.adapter import solve_here

    spent: dict[str, float] = {}
    result = solve_here(make_planner("rrtconnect"), Problem(world), Budget(5.0), seed=seed, phases=spent)
    # the callbacks OMPL made: every check but the start and goal checks before planning; a run on
    # a kept set-up has no set-up phases (0)
    return {name: spent.get(name, 0.0) for name in FIRST_SOLUTION_PHASES}, result.collision_checks - 2


def fresh_runs(world, runs: int) -> list[tuple[dict, int]]:
    blob = pickle.dumps(world)
    rows = []
    for seed in range(1, runs + 1):
        read, write = os.pipe()
        pid = os.fork()
        if pid == 0:  # the child: unpickle as a forkserver child would, run once, report
            os.close(read)
            os.write(write, pickle.dumps(one_run(pickle.loads(blob), seed)))
            os._exit(0)
        os.close(write)
        data = b""
        while chunk := os.read(read, 1 << 16):
            data += chunk
        os.close(read)
        os.waitpid(pid, 0)
        rows.append(pickle.loads(data))
    return rows


def summary(rows) -> dict:
    phases = {name: statistics.median(r[0][name] for r in rows) for name in FIRST_SOLUTION_PHASES}
    return {"phases_s": phases, "total_s": sum(phases.values()), "callbacks": statistics.median(r[1] for r in rows)}


def overheads(world_file: str, runs: int, time_limit_s: float, planners: list[str]) -> list[dict]:
    """Per planner: median time_s - solve_time_s on a kept set-up, and with a fresh set-up per run."""
    from spherebench.planner import Budget, Problem, make_planner
    from spherebench.planners.ompl.adapter import solve_here
    from spherebench.world import load_world

    problem = Problem(load_world(world_file))
    budget = Budget(time_limit_s)
    rows = []
    for name in planners:
        planner = make_planner(name)
        kept, setups, fresh = [], [], []
        solve_here(planner, problem, budget, seed=0, fresh=True)  # builds the set-up the runs keep
        for seed in range(1, runs + 1):
            result = solve_here(planner, problem, budget, seed=seed)
            if result.solve_time_s is not None:
                kept.append(result.time_s - result.solve_time_s)
        for seed in range(1, max(3, runs // 3) + 1):
            result = solve_here(planner, problem, budget, seed=seed, fresh=True)
            if result.solve_time_s is not None and result.setup_s is not None:
                setups.append(result.setup_s)
                fresh.append(result.setup_s + result.time_s - result.solve_time_s)
        overhead = statistics.median(kept) if kept else None
        rows.append(
            {
                "planner": name,
                "runs": len(kept),
                "overhead_s": overhead,
                "setup_s": statistics.median(setups) if setups else None,
                "fresh_overhead_s": statistics.median(fresh) if fresh else None,
                "met": overhead is not None and overhead <= OVERHEAD_TARGET_S,
            }
        )
    return rows


def main(argv: list[str]) -> None:
    if argv and argv[0] == "overhead":
        import spherebench.planners  # noqa: F401  (registers the planners)

        world_file, runs, limit = argv[1], int(argv[2]), float(argv[3])
        print(json.dumps(overheads(world_file, runs, limit, argv[4:])))
        sys.stdout.flush()
        os._exit(0)
    # what the fork server holds before it forks a worker (spherebench.isolation), nothing built yet
    import fcl  # noqa: F401
    import numpy  # noqa: F401

    import spherebench.planners  # noqa: F401  (registers the planners)
    import spherebench.planners.lattice.astar  # noqa: F401
    from spherebench.planners.ompl.adapter import preload_ompl
    from spherebench.world import load_world

    preload_ompl()
    world = load_world(argv[0])
    runs = int(argv[1])
    fresh = summary(fresh_runs(world, runs))
    warm_rows = [one_run(world, seed) for seed in range(1, runs + 2)][1:]
    print(json.dumps({"fresh": fresh, "warm": summary(warm_rows)}))
    sys.stdout.flush()
    os._exit(0)


if __name__ == "__main__":
    main(sys.argv[1:])
