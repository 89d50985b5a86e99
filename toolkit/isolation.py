"""Run one ``plan()`` call in a fresh child process, under a hard time limit.

Why a process per run:

* OMPL's ``RNG.setSeed`` only fully takes effect before the first planner of a
  process exists, so a seeded run must be the first in its process;
* ``solve()`` holds the GIL, so parallel runs need processes;
* some OMPL planners can ignore their time limit; a child can be killed.

Children come from a ``forkserver``: a clean server process that has imported
numpy, fcl, OMPL and the planners but never built a planner, forked once per
run (about 10 ms, against about a second to spawn and import afresh).  Only
plain data crosses the pipe: the planner object (parameters only), the
problem (a world dataclass), the budget, the seed, and back a ``PlanResult``.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import time
import traceback
from dataclasses import dataclass
from multiprocessing.connection import Connection
from typing import TYPE_CHECKING

from toolkit.planner import Budget, PlanResult, Problem, Status

if TYPE_CHECKING:
    from toolkit.planner import Planner

_PRELOAD = ["numpy", "fcl", "ompl.base", "ompl.geometric", "ompl.util",
            "toolkit.validity", "planners.astar", "planners.ompl"]
_in_worker = False
_context = None


def in_worker() -> bool:
    """True inside a child started by this module (plan here, do not isolate again)."""
    return _in_worker


def hard_limit_s(budget: Budget) -> float:
    """How long a child may live before it is killed: the budget plus a margin.

    The margin covers process start, the checker's set-up and the planner's
    own overrun; planners that respect their budget never come near it.
    """
    return budget.time_limit_s + max(2.0, 0.5 * budget.time_limit_s)


def _get_context():
    global _context
    if _context is None:
        _context = multiprocessing.get_context("forkserver")
        _context.set_forkserver_preload(_PRELOAD)
    return _context


@dataclass
class RunningPlan:
    """A child process working on one plan; poll it or wait for it."""

    process: multiprocessing.process.BaseProcess
    connection: Connection
    started: float
    limit_s: float

    def done(self) -> bool:
        return self.connection.poll() or not self.process.is_alive() or self.overdue()

    def overdue(self) -> bool:
        return time.monotonic() - self.started > self.limit_s

    def result(self) -> PlanResult:
        """Wait (at most until the hard limit) and return the child's result."""
        remaining = max(0.0, self.limit_s - (time.monotonic() - self.started))
        try:
            if self.connection.poll(remaining):
                result = self.connection.recv()
                self.process.join(5)
                self.connection.close()
                return result
        except (EOFError, OSError):
            self.process.join(2)  # the pipe closed without an answer: the child is dying
        if self.process.is_alive():
            self.kill()
            return PlanResult(Status.TIMEOUT, time_s=self.limit_s,
                              message=f"killed at the hard limit of {self.limit_s:g} s: the planner did not stop itself")
        self.kill()
        return PlanResult(Status.ERROR, message=f"worker process died with exit code {self.process.exitcode}")

    def kill(self) -> None:
        if self.process.is_alive():
            self.process.kill()
        self.process.join(5)
        self.connection.close()


def start_isolated(planner: "Planner", problem: Problem, budget: Budget, seed: int | None) -> RunningPlan:
    """Start ``planner.plan(problem, budget, seed=seed)`` in a fresh child."""
    context = _get_context()
    receiver, sender = context.Pipe(duplex=False)
    process = context.Process(target=_worker_main, args=(sender, planner, problem, budget, seed), daemon=True)
    # A Ctrl-C in the middle of the hand-over to the fork server would leave it with half
    # a message (and a traceback on the user's terminal): hold SIGINT until it is done.
    held = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        process.start()
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, held)
    sender.close()
    return RunningPlan(process, receiver, time.monotonic(), hard_limit_s(budget))


def run_isolated(planner: "Planner", problem: Problem, budget: Budget, seed: int | None) -> PlanResult:
    """``planner.plan`` in a fresh child; waits for it (killing it at the hard limit)."""
    running = start_isolated(planner, problem, budget, seed)
    try:
        return running.result()
    except BaseException:
        running.kill()
        raise


def _worker_main(sender: Connection, planner: "Planner", problem: Problem, budget: Budget,
                 seed: int | None) -> None:
    global _in_worker
    _in_worker = True
    # Ctrl-C reaches the whole process group; the parent decides what stops.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        result = planner.plan(problem, budget, seed=seed)
    except Exception as exc:  # a planner that raises is a result ("error"), not a crash
        result = PlanResult(Status.ERROR, message=f"{type(exc).__name__}: {exc}",
                            extras={"traceback": traceback.format_exc(limit=8)})
    try:
        sender.send(result)
    finally:
        sender.close()
        # Skip interpreter teardown: OMPL objects are gone already, and exiting
        # at once keeps nanobind's leak report and atexit hooks out of the way.
        os._exit(0)
