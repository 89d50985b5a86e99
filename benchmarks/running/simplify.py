"""``bench run --simplify``: OMPL's PathSimplifier on a planner's path, in the run's own process."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from spherebench.isolation import in_worker, run_isolated
from spherebench.planner import Budget, Planner, PlanResult, Problem, Status


@dataclass(frozen=True)
class SimplifyOptions:
    """``--simplify``: OMPL's PathSimplifier on every path; ``smooth`` adds B-spline smoothing."""

    smooth: bool = False


class SimplifyingPlanner(Planner):
    """A planner whose path is then simplified by OMPL's PathSimplifier, in the same process.

    ``plan`` returns the inner planner's result untouched (its path, times and
    counts are the planner's own) with the simplification in ``simplified``.
    The simplifier is seeded with the run's seed and has no time limit, so its
    outcome depends on the path and the seed only.  The runner re-proves the
    simplified path before recording it.
    """

    def __init__(self, planner: Planner, *, objective: str = "length", smooth: bool = False):
        super().__init__()
        self.planner = planner
        self.objective = objective
        self.smooth = smooth

    @property
    def name(self) -> str:  # type: ignore[override]
        return self.planner.name

    def get_params(self) -> dict[str, Any]:
        return self.planner.get_params()

    def plan(self, problem: Problem, budget: Budget, *, seed: int | None = None) -> PlanResult:
        if not in_worker():
            return run_isolated(self, problem, budget, seed)  # plan and simplify in one worker
        from spherebench.planners.ompl.adapter import simplify_path  # heavy: OMPL, in the worker only

        result = self.planner.plan(problem, budget, seed=seed)
        if result.status is Status.EXACT and result.path is not None:
            result.simplified = simplify_path(
                problem, result.path, objective=self.objective, smooth=self.smooth, seed=seed
            )
        return result
