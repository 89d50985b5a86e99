"""Where an RRTConnect run's time goes, phase by phase, fresh and warm.

``python -m benchmarks.perf.ompl_phases WORLD.json RUNS`` replays the steps of
``planners.ompl._solve_here`` up to the first solution (the span
``first_solution_s`` covers), timing each, in two settings: in children
forked from a process that has imported everything but built no planner
(what toolkit.isolation's forkserver hands each run), and in one warm process.
It uses the adapter's own callback factories, so the callback costs are the
real ones.  Prints one JSON object: phase -> median seconds, per setting, and
the median number of validity callbacks.
"""

from __future__ import annotations

import json
import math
import os
import pickle
import statistics
import sys
import time

PHASES = ("checker", "start and goal checks", "state space and SpaceInformation", "callback classes",
          "si.setup", "problem definition and objective", "planner and its setup", "solve")


def one_run(world, seed: int) -> tuple[dict, int]:
    from ompl import base as ob, geometric as og, util as ou

    import planners.ompl as adapter
    from toolkit.validity import ValidityChecker

    ou.setLogLevel(ou.LOG_NONE)
    ou.RNG.setSeed(seed)
    spent = {}
    clock = time.perf_counter()

    def phase(name):
        nonlocal clock
        now = time.perf_counter()
        spent[name] = now - clock
        clock = now

    checker = ValidityChecker(world)
    phase("checker")
    checker.point_valid(world.start)
    checker.point_valid(world.goal)
    phase("start and goal checks")
    space = ob.RealVectorStateSpace(3)
    bounds = ob.RealVectorBounds(3)
    for axis in range(3):
        bounds.setLow(axis, world.boundary.center[axis] - world.boundary.radius)
        bounds.setHigh(axis, world.boundary.center[axis] + world.boundary.radius)
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    phase("state space and SpaceInformation")
    state_checker = adapter._make_state_checker(ob, si, checker)
    motion_checker = adapter._make_motion_checker(ob, si, checker)
    phase("callback classes")
    si.setStateValidityChecker(state_checker)
    si.setMotionValidator(motion_checker)
    si.setup()
    phase("si.setup")
    pdef = ob.ProblemDefinition(si)
    start, goal = space.allocState(), space.allocState()
    for axis in range(3):
        start[axis] = float(world.start[axis])
        goal[axis] = float(world.goal[axis])
    pdef.setStartAndGoalStates(start, goal, float(world.goal_tolerance))
    objective = ob.PathLengthOptimizationObjective(si)
    objective.setCostThreshold(ob.Cost(math.inf))
    pdef.setOptimizationObjective(objective)
    phase("problem definition and objective")
    planner = og.RRTConnect(si)
    planner.setProblemDefinition(pdef)
    planner.setup()
    planner.getRange()
    phase("planner and its setup")
    planner.solve(ob.timedPlannerTerminationCondition(5.0))
    pdef.hasExactSolution()
    phase("solve")
    checks = checker.counts.total - 2
    del planner, pdef, objective, si, state_checker, motion_checker, space
    return spent, checks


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
    phases = {name: statistics.median(r[0][name] for r in rows) for name in PHASES}
    return {"phases_s": phases, "total_s": sum(phases.values()), "callbacks": statistics.median(r[1] for r in rows)}


def main(argv: list[str]) -> None:
    # what the forkserver preloads (toolkit.isolation), and nothing built yet
    import fcl  # noqa: F401
    import numpy  # noqa: F401
    from ompl import base, geometric, util  # noqa: F401

    import planners.astar  # noqa: F401
    import planners.ompl  # noqa: F401
    from toolkit.world import load_world

    world = load_world(argv[0])
    runs = int(argv[1])
    fresh = summary(fresh_runs(world, runs))
    warm_rows = [one_run(world, seed) for seed in range(1, runs + 2)][1:]
    print(json.dumps({"fresh": fresh, "warm": summary(warm_rows)}))
    sys.stdout.flush()
    os._exit(0)


if __name__ == "__main__":
    main(sys.argv[1:])
