"""Many RRTConnect runs in one warm process, through planners/ompl.py's own adapter.

``python -m benchmarks.perf.ompl_warm WORLD.json RUNS VARIANT`` prints a JSON
list of ``first_solution_s``.  VARIANT ``adapter`` runs the toolkit's adapter
as it is (its callbacks call the compiled checker); ``numpy`` swaps the two
callback classes for ones that answer with toolkit.geometry's numpy closed
form per call: the naive integration, for the before/after comparison.  Runs
after the first in a process are warm: no first-touch costs of a fresh fork.
"""

from __future__ import annotations

import json
import os
import sys


def numpy_callbacks(planners_ompl) -> None:
    """Replace the adapter's callbacks by per-call numpy ones (toolkit.geometry)."""
    from toolkit import geometry

    def make_state_checker(ob, si, checker):
        world = checker.world

        class NumpyStateChecker(ob.StateValidityChecker):
            def __init__(self):
                super().__init__(si)

            def isValid(self, state) -> bool:
                checker.counts.points += 1
                return geometry.point_valid(world, (state[0], state[1], state[2]))

        return NumpyStateChecker()

    def make_motion_checker(ob, si, checker):
        world = checker.world

        class NumpyMotionChecker(ob.MotionValidator):
            def __init__(self):
                super().__init__(si)

            def checkMotion(self, a, b, *last_valid) -> bool:
                checker.counts.motions += 1
                return geometry.motion_valid(world, (a[0], a[1], a[2]), (b[0], b[1], b[2]))

        return NumpyMotionChecker()

    planners_ompl._make_state_checker = make_state_checker
    planners_ompl._make_motion_checker = make_motion_checker


def main(argv: list[str]) -> None:
    import planners.ompl as planners_ompl
    from toolkit.planner import Budget, Problem
    from toolkit.world import load_world

    world_file, runs, variant = argv[0], int(argv[1]), argv[2]
    if variant == "numpy":
        numpy_callbacks(planners_ompl)
    info = planners_ompl.OMPL_PLANNERS["rrtconnect"]
    problem = Problem(load_world(world_file))
    times = []
    for seed in range(1, runs + 1):
        result = planners_ompl._solve_here(info, {"range": 0.0}, problem, Budget(5.0), seed)
        times.append(result.first_solution_s)
    sys.stdout.write(json.dumps(times) + "\n")
    sys.stdout.flush()
    os._exit(0)  # skip teardown: no nanobind leak report


if __name__ == "__main__":
    main(sys.argv[1:])
