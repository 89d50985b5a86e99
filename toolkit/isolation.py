"""Run ``plan()`` calls in worker processes, under a hard time limit.

Why processes:

* ``solve()`` holds the GIL, so parallel runs need processes;
* some OMPL planners can ignore their time limit, and a binding can crash: a
  worker can be killed, or die, without taking the benchmark with it.

Workers come from a ``forkserver``: a clean server process that has imported
numpy, fcl, OMPL and the planners (and made the OMPL callback classes) but
never built a planner.  A worker is reused for up to ``RUNS_PER_WORKER`` runs:
a fresh process pays about 0.7 ms of first touches (page faults, lazy binding)
on the clock of its first plan, a reused one does not.

Seeding.  Each run calls ``ou.RNG.setSeed(seed)`` before it makes its planner.
OMPL then reseeds the generator that seeds every new random generator, so a
run's path depends on its seed only, whichever runs the worker did before:
tested against fresh processes (``tests/test_planner_contract.py``).  A worker
that times out, dies or is interrupted is never reused.

Only plain data crosses the pipe: the planner object (parameters only), the
problem (a world dataclass), the budget, the seed, and back a ``PlanResult``.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import sys
import time
import traceback
from dataclasses import dataclass
from multiprocessing.connection import Connection
from typing import TYPE_CHECKING

from toolkit.planner import Budget, PlanResult, Problem, Status

if TYPE_CHECKING:
    from toolkit.planner import Planner

_PRELOAD = ["numpy", "fcl", "ompl.base", "ompl.geometric", "ompl.util",
            "toolkit.validity", "planners.astar", "planners.ompl", "planners._preload"]
# A run keeps its OMPL objects alive (destroying some of them crashes OMPL 2.0.1), so a
# worker's memory grows with its runs: it is retired after this many.
RUNS_PER_WORKER = 50
_in_worker = False
_context = None
_idle: list["Worker"] = []


def in_worker() -> bool:
    """True inside a worker started by this module (plan here, do not isolate again)."""
    return _in_worker


def hard_limit_s(budget: Budget) -> float:
    """How long a run may take before its worker is killed: the budget plus a margin.

    The margin covers the checker's set-up and the planner's own overrun; planners
    that respect their budget never come near it.
    """
    return budget.time_limit_s + max(2.0, 0.5 * budget.time_limit_s)


def _get_context():
    global _context
    if _context is None:
        _context = multiprocessing.get_context("forkserver")
        _context.set_forkserver_preload(_PRELOAD)
    return _context


@dataclass
class Worker:
    """One worker process and the two-way pipe to it."""

    process: multiprocessing.process.BaseProcess
    connection: Connection
    runs: int = 0

    @classmethod
    def start(cls) -> "Worker":
        context = _get_context()
        ours, theirs = context.Pipe(duplex=True)
        process = context.Process(target=_worker_main, args=(theirs,), daemon=True)
        # A Ctrl-C in the middle of the hand-over to the fork server would leave it with half
        # a message (and a traceback on the user's terminal): hold SIGINT until it is done.
        held = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
        main = sys.modules.get("__main__")
        fake_main = getattr(main, "__file__", None)
        if fake_main is not None and getattr(main, "__spec__", None) is None and not os.path.isfile(fake_main):
            # e.g. `python - < script`: the worker would try to re-run "<stdin>" as a file
            del main.__file__
        else:
            fake_main = None
        try:
            process.start()
        finally:
            if fake_main is not None:
                main.__file__ = fake_main
            signal.pthread_sigmask(signal.SIG_SETMASK, held)
        theirs.close()
        return cls(process, ours)

    def kill(self) -> None:
        if self.process.is_alive():
            self.process.kill()
        self.process.join(5)
        self.connection.close()


def _take_worker() -> Worker:
    while _idle:
        worker = _idle.pop()
        if worker.process.is_alive():
            return worker
        worker.kill()
    return Worker.start()


def _give_back(worker: Worker) -> None:
    if worker.runs >= RUNS_PER_WORKER or not worker.process.is_alive():
        _retire(worker)
    else:
        _idle.append(worker)


def _retire(worker: Worker) -> None:
    try:
        worker.connection.send(None)  # asks the worker to exit
    except (OSError, ValueError):
        pass
    worker.process.join(1)
    worker.kill()


def shutdown() -> None:
    """Stop the idle workers (they also stop by themselves when this process exits)."""
    while _idle:
        _retire(_idle.pop())


@dataclass
class RunningPlan:
    """A worker busy with one plan; poll it or wait for it."""

    worker: Worker
    started: float
    limit_s: float

    @property
    def process(self):
        return self.worker.process

    @property
    def connection(self) -> Connection:
        return self.worker.connection

    def done(self) -> bool:
        return self.connection.poll() or not self.process.is_alive() or self.overdue()

    def overdue(self) -> bool:
        return time.monotonic() - self.started > self.limit_s

    def result(self) -> PlanResult:
        """Wait (at most until the hard limit) and return the worker's result."""
        remaining = max(0.0, self.limit_s - (time.monotonic() - self.started))
        try:
            if self.connection.poll(remaining):
                result = self.connection.recv()
                _give_back(self.worker)
                return result
        except (EOFError, OSError):
            self.process.join(2)  # the pipe closed without an answer: the worker is dying
        if self.process.is_alive():
            self.kill()
            return PlanResult(Status.TIMEOUT, time_s=self.limit_s,
                              message=f"killed at the hard limit of {self.limit_s:g} s: the planner did not stop itself")
        self.kill()
        return PlanResult(Status.ERROR, message=f"worker process died with exit code {self.process.exitcode}")

    def kill(self) -> None:
        """Stop the run now; its worker is not reused."""
        self.worker.kill()


def start_isolated(planner: "Planner", problem: Problem, budget: Budget, seed: int | None) -> RunningPlan:
    """Start ``planner.plan(problem, budget, seed=seed)`` in a worker."""
    worker = _take_worker()
    worker.runs += 1
    try:
        worker.connection.send((planner, problem, budget, seed))
    except (OSError, ValueError):
        worker.kill()  # it died while idle: start a fresh one
        worker = Worker.start()
        worker.runs = 1
        worker.connection.send((planner, problem, budget, seed))
    return RunningPlan(worker, time.monotonic(), hard_limit_s(budget))


def run_isolated(planner: "Planner", problem: Problem, budget: Budget, seed: int | None) -> PlanResult:
    """``planner.plan`` in a worker; waits for it (killing it at the hard limit)."""
    running = start_isolated(planner, problem, budget, seed)
    try:
        return running.result()
    except BaseException:
        running.kill()
        raise


def _worker_main(connection: Connection) -> None:
    global _in_worker
    _in_worker = True
    # Ctrl-C reaches the whole process group; the parent decides what stops.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    while True:
        try:
            job = connection.recv()
        except (EOFError, OSError):
            job = None
        if job is None:
            # Skip interpreter teardown: a run's OMPL objects are kept alive on purpose, and
            # exiting at once keeps nanobind's leak report and atexit hooks out of the way.
            os._exit(0)
        planner, problem, budget, seed = job
        try:
            result = planner.plan(problem, budget, seed=seed)
        except Exception as exc:  # a planner that raises is a result ("error"), not a crash
            result = PlanResult(Status.ERROR, message=f"{type(exc).__name__}: {exc}",
                                extras={"traceback": traceback.format_exc(limit=8)})
        try:
            connection.send(result)
        except (OSError, ValueError):
            os._exit(0)
