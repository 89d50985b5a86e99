"""How an OMPL anytime planner improves its first solution: one loop, three schedules.

OMPL's anytime planners report a solution only when ``solve()`` returns.  The
adapter (``spherebench.planners.ompl.adapter``) therefore runs one to its first solution, then
resumes it in slices, one ``solve()`` per slice, keeping the best path and
recording its cost; ``improve`` is that loop.  A schedule says how the slices
are cut, what is recorded after each and when to stop:

* ``time_slices``: slices that end on a fixed grid (every
  ``PROGRESS_INTERVAL_S`` seconds from the start of the run), the best cost
  sampled at each grid time, until the time limit (``stopped_by`` "time");
* ``iteration_slices``: an iteration budget in ``ITERATION_SLICES`` equal
  shares, the best cost recorded after each, so the result is the same under
  any load; the time limit still stops everything (then "time", else
  "iterations");
* ``one_call``: one uninterrupted call to the time limit, for a planner that
  cannot be resumed twice (AORRTC crashes in a ``solve()`` that follows one
  stopped mid-search) or that slices would change (PRM and PRM* re-enter
  their roadmap-growing phase at every ``solve()``): no cost history.

A slice is the seconds it may last (a timed condition) or a predicate "stop
now?" (a Python condition, which deadlocks PRM and PRM*: they keep the clock
under an iteration budget, see ``schedule``).  This module imports no OMPL:
``resumer`` turns each slice into OMPL's termination condition (with the
``ompl.base`` of the adapter's scene) and calls ``solve()``, timed by ``SolveClock``.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Generator
from typing import Any

from spherebench.planner import Status
from spherebench.planners.ompl.scene import Scene, path_array, status_of

# the granularity of the best-cost-over-time record of anytime planners
PROGRESS_INTERVAL_S = 0.05
# iterations per slice when an anytime planner improves under an iteration budget
# (the cost history is then sampled every this many iterations, not on the time grid)
ITERATION_SLICES = 20

History = list[tuple[float, Any]]
# a slice: seconds (a timed condition) or a predicate (a Python condition)
Slice = float | Callable[[], bool]
# yields slices, is sent the best cost after each, returns (history or None, stopped_by)
Schedule = Generator[Slice | None, Any, tuple[History | None, str]]


def progress_grid(time_limit_s: float) -> list[float]:
    """The times (s from the start of a run) at which an anytime planner's best cost is sampled.

    >>> progress_grid(0.2)
    [0.05, 0.1, 0.15, 0.2]
    """
    steps = int(time_limit_s / PROGRESS_INTERVAL_S + 1e-9)
    return [round(k * PROGRESS_INTERVAL_S, 9) for k in range(1, steps + 1)]


def time_slices(clock_start: float, deadline: float, first_solution_s: float) -> Schedule:
    """Slices ending on the progress grid.

    history: [(grid time, best cost)] for every grid time up to the limit, the
    cost None before the first solution existed.  A sample is taken when the
    slice scheduled to end at its grid time returns; a slice whose grid time
    has already passed is not run (it yields None).
    """
    grid = progress_grid(deadline - clock_start)
    history: History = [(t, None) for t in grid if t < first_solution_s]
    pending = [t for t in grid if t >= first_solution_s]
    while pending:
        slice_s = clock_start + pending[0] - time.perf_counter()
        best_cost = yield (slice_s if slice_s > 0 else None)
        now = time.perf_counter() - clock_start
        while pending and pending[0] <= now + 1e-9:
            history.append((pending.pop(0), best_cost))
    return history, "time"


def iteration_slices(clock_start: float, deadline: float, iterations: int, slices: int, first_cost: Any) -> Schedule:
    """``iterations`` more iterations in ``slices`` equal parts.

    An iteration is one look at the termination condition (the planner's own
    loop).  history: [(seconds, best cost)] at the start and after each part.
    """
    history: History = [(time.perf_counter() - clock_start, first_cost)]
    per_slice = [iterations // slices + (1 if k < iterations % slices else 0) for k in range(slices)]
    for allowance in (n for n in per_slice if n > 0):
        counter = [0]

        def exhausted(allowance=allowance, counter=counter) -> bool:
            counter[0] += 1
            return counter[0] > allowance or time.perf_counter() >= deadline

        best_cost = yield exhausted
        history.append((time.perf_counter() - clock_start, best_cost))
        if time.perf_counter() >= deadline:
            return history, "time"
    return history, "iterations"


def one_call(deadline: float) -> Schedule:
    """One more slice, to the time limit; no history."""
    remaining = deadline - time.perf_counter()
    if remaining > 0:
        yield remaining
    return None, "time"


def schedule(
    iterations: int | None,
    *,
    threaded: bool,
    resumable: bool,
    clock_start: float,
    deadline: float,
    first_solution_s: float,
    first_cost: Any,
) -> Schedule:
    """The schedule of one planner's improvement (``iterations``: the run's ``Budget.iterations``).

    Threaded planners (PRM, PRM*) get one uninterrupted call to the time limit:
    each ``solve()`` re-enters their roadmap-growing phase, so slices would
    change what they build (about 9% fewer roadmap states over a second in 0.05 s
    slices); they keep no cost history, and the clock (a Python termination
    condition deadlocks them).  Single-threaded planners are sliced: under an
    iteration budget their slices give the very graph and path of one
    uninterrupted call (tested), so slicing changes nothing but the clock time
    it costs.
    """
    if threaded:
        return one_call(deadline)
    if iterations is not None:
        return iteration_slices(clock_start, deadline, iterations, ITERATION_SLICES if resumable else 1, first_cost)
    if not resumable:
        return one_call(deadline)
    return time_slices(clock_start, deadline, first_solution_s)


def improve(
    slices: Schedule,
    resume: Callable[[Slice], tuple[Any, Any] | None],
    path: Any,
    cost: Any,
    better: Callable[[Any, Any], bool],
) -> tuple[Any, History | None, str]:
    """Run ``slices``, one ``resume(slice)`` each; return (best path, history or None, stopped_by).

    ``resume`` makes one more ``solve()`` under the slice and returns the new
    exact solution and its cost, or None; ``cost`` is that of ``path``, the
    first solution.  A candidate replaces the best only when strictly better.
    """
    best_cost, sent = cost, None
    while True:
        try:
            piece = slices.send(sent)  # send(None) starts the schedule
        except StopIteration as stop:
            history, stopped_by = stop.value
            return path, history, stopped_by
        if piece is not None:
            found = resume(piece)
            if found is not None and better(found[1], best_cost):
                path, best_cost = found
        sent = best_cost


class SolveClock:
    """The seconds spent inside ``solve()`` calls: OMPL's own measure of a planner's time."""

    def __init__(self):
        self.seconds = 0.0

    def solve(self, planner, condition):
        began = time.perf_counter()
        try:
            return planner.solve(condition)
        finally:
            self.seconds += time.perf_counter() - began


def resumer(planner, scene: Scene, cost, solving: SolveClock, *, clear_between: bool):
    """``resume`` for ``improve``: one more ``solve()`` of ``planner`` under a slice, timed by ``solving``."""
    ob, pdef = scene.ob, scene.pdef
    # the (state count, length) of the solution last looked at: a slice that ends with the same
    # path again (most do, once the planner has converged) is not read out, its cost is no better
    last = [_fingerprint(pdef.getSolutionPath()) if pdef.hasExactSolution() else None]

    def resume(piece):
        condition = (
            ob.PlannerTerminationCondition(piece) if callable(piece) else ob.timedPlannerTerminationCondition(piece)
        )
        if clear_between:
            # else the first solution, which met the threshold, keeps sorting first; AORRTC
            # needs its solutions kept (it crashes resuming without them)
            pdef.clearSolutionPaths()
        status = status_of(ob, solving.solve(planner, condition))
        if status is Status.EXACT and pdef.hasExactSolution():
            solution = pdef.getSolutionPath()
            seen = _fingerprint(solution)
            if seen == last[0]:
                return None
            last[0] = seen
            candidate = path_array(solution)
            return candidate, cost(candidate)
        return None

    return resume


def _fingerprint(solution) -> tuple[int, float]:
    """What tells an OMPL solution path from the last one read, without reading its states."""
    return solution.getStateCount(), solution.length()
