"""Where an RRTConnect run's time goes, phase by phase, fresh and warm.

``python -m spherebench.benchmarks.perf.sections.ompl_phases WORLD.json RUNS`` runs the adapter's
own code path (``spherebench.planners.ompl.adapter.solve_here``, which times the phases of
``spherebench.planners.ompl.adapter.PHASES``) and keeps the phases up to the first solution (the
span ``first_solution_s`` covers), in two settings: in children forked from a
process that has imported and prepared what spherebench.isolation's fork server
does (``spherebench.planners.ompl.adapter.preload_ompl``) but built no planner, which is what a
fresh worker gets, and in one warm process.  Prints one JSON object: phase ->
median seconds, per setting, and the median number of validity callbacks.
"""

from __future__ import annotations

import json
import os
import pickle
import statistics
import sys

from spherebench.planners.ompl.adapter import PHASES

# the phases that make up first_solution_s (what follows is the improvement and the records)
FIRST_SOLUTION_PHASES = PHASES[: PHASES.index("solve") + 1]


def one_run(world, seed: int) -> tuple[dict, int]:
    """(phase -> seconds, validity callbacks) of one rrtconnect run in this process."""
    from spherebench.planner import Budget, Problem, make_planner
    from spherebench.planners.ompl.adapter import solve_here

    spent: dict[str, float] = {}
    result = solve_here(make_planner("rrtconnect"), Problem(world), Budget(5.0), seed=seed, phases=spent)
    # the callbacks OMPL made: every check but the start and goal checks before planning
    return {name: spent[name] for name in FIRST_SOLUTION_PHASES}, result.collision_checks - 2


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


def main(argv: list[str]) -> None:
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
