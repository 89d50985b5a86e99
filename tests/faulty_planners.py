"""Planners that misbehave on purpose, to test that a benchmark survives them.

They live in an importable module (not in a test function) because each run
is unpickled in a child process.
"""

from __future__ import annotations

import os
import time

import numpy as np

from spherebench.planner import Budget, Planner, PlanResult, Problem, Status


class CheatingPlanner(Planner):
    """Claims an exact solution: the straight line, through whatever is in the way."""

    name = "cheater"

    def plan(self, problem: Problem, budget: Budget, *, seed=None) -> PlanResult:
        path = np.array([problem.start, problem.goal])
        return PlanResult(Status.EXACT, path=path, time_s=0.001, first_solution_s=0.001)


class RaisingPlanner(Planner):
    name = "raiser"

    def plan(self, problem, budget, *, seed=None):
        raise RuntimeError("planner bug on purpose")


class HangingPlanner(Planner):
    """Ignores its budget entirely (as og.SORRTstar was seen to)."""

    name = "hanger"

    def plan(self, problem, budget, *, seed=None):
        time.sleep(3600)


class DyingPlanner(Planner):
    """The process dies under it (a segfault in a binding would look the same)."""

    name = "dier"

    def plan(self, problem, budget, *, seed=None):
        os.kill(os.getpid(), 9)
