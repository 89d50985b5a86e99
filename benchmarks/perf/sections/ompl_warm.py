"""Many RRTConnect runs in one warm process, through planners/ompl/adapter.py's own adapter.

``python -m spherebench.benchmarks.perf.sections.ompl_warm WORLD.json RUNS VARIANT`` prints a JSON
list of ``first_solution_s``.  Each run is ``spherebench.planners.ompl.adapter.solve_here``, the
code path of a worker.  VARIANT ``adapter`` runs the adapter as it is (its
callbacks call the compiled checker); ``numpy`` hands ``solve_here`` two
callback classes that answer with spherebench.geometry's numpy closed form per
call (its ``validators`` hook): the naive integration, for the before/after
comparison.  Runs after the first in a process are warm: no first-touch costs
of a fresh fork.  Each run builds a fresh set-up (``solve_here(fresh=True)``)
and reports ``first_solution_s + setup_s``, the span the C++ harness times.
"""

from __future__ import annotations

import json
import os
import sys


def numpy_validators(ob, si, checker):
    """Per-call numpy callbacks (spherebench.geometry), each class built on every run as a naive adapter would."""
    from spherebench import geometry

    world = checker.world

    class NumpyStateChecker(ob.StateValidityChecker):
        def __init__(self):
            super().__init__(si)

        def isValid(self, state) -> bool:
            checker.counts.points += 1
            return geometry.point_valid(world, (state[0], state[1], state[2]))

    class NumpyMotionChecker(ob.MotionValidator):
        def __init__(self):
            super().__init__(si)

        def checkMotion(self, a, b, *last_valid) -> bool:
            checker.counts.motions += 1
            return geometry.motion_valid(world, (a[0], a[1], a[2]), (b[0], b[1], b[2]))

    return NumpyStateChecker(), NumpyMotionChecker()


def main(argv: list[str]) -> None:
    from spherebench.planner import Budget, Problem, make_planner
    from spherebench.planners.ompl.adapter import solve_here
    from spherebench.world import load_world

    world_file, runs, variant = argv[0], int(argv[1]), argv[2]
    validators = numpy_validators if variant == "numpy" else None
    planner = make_planner("rrtconnect")
    problem = Problem(load_world(world_file))
    times = []
    for seed in range(1, runs + 1):
        # a fresh set-up every run, its seconds added: the span the C++ harness times (checker and
        # OMPL set-up + solve), which a run on a kept set-up would not include
        result = solve_here(planner, problem, Budget(5.0), seed=seed, validators=validators, fresh=True)
        fresh = result.first_solution_s is not None and result.setup_s is not None
        times.append(result.first_solution_s + result.setup_s if fresh else None)
    sys.stdout.write(json.dumps(times) + "\n")
    sys.stdout.flush()
    os._exit(0)  # skip teardown: no nanobind leak report


if __name__ == "__main__":
    main(sys.argv[1:])
