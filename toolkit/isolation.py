"""Run ``plan()`` calls in worker processes, under a hard time limit.

Why processes:

* ``solve()`` holds the GIL, so parallel runs need processes;
* some OMPL planners can ignore their time limit, and a binding can crash: a
  worker can be killed, or die, without taking the benchmark with it.

Workers come from a ``forkserver``: a clean server process that has imported
what the callers asked for with ``preload`` (numpy, fcl and the checker here;
OMPL and the planners, whose package asks when it is imported) but never
built a planner.  A worker is reused for up to ``RUNS_PER_WORKER`` runs:
a fresh process pays about 0.7 ms of first touches (page faults, lazy binding)
on the clock of its first plan, a reused one does not.

Set-ups and seeding.  A worker keeps an OMPL planner's set-up (the checker and
the OMPL objects of one world and configuration) between runs, so a run goes to
the idle worker that last ran the same planner, parameters and world object
(``setup_key``; the worker itself compares the world's contents before reusing
anything).  Each run calls ``ou.RNG.setSeed(seed)`` before anything of the run
draws, so a run's path depends on its seed only, whichever runs the worker did
before: tested against fresh set-ups (``tests/test_setup_reuse.py``).  A worker
that times out, dies or is interrupted is never reused; its set-up goes with it.

Imports.  CPython's fork server runs ``python -c`` with the current directory
first on its path and ignores the parent's ``sys.path``, so a folder named
``spherebench`` where the user stands would shadow the installed package.  The
server is started with ``PYTHONSAFEPATH`` and the parent's own leading path
entries instead, and every new worker reports the files of the modules it
imported: a worker that imports something else, or cannot import at all,
raises ``WorkerStartError`` in the parent before any run is handed to it.
Workers never re-import the user's ``__main__``, so a script without an
``if __name__ == "__main__":`` guard works; a planner class defined in that
script cannot be sent to a worker (define it in a module).

Only plain data crosses the pipe: the planner object (parameters only), the
problem (a world dataclass), the budget, the seed, and back a ``PlanResult``.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import multiprocessing.forkserver
import os
import pickle
import signal
import sys
import time
import traceback
from dataclasses import dataclass
from multiprocessing.connection import Connection
from typing import TYPE_CHECKING

from spherebench.errors import UsageError, WorkerStartError
from spherebench.planner import Budget, PlanResult, Problem, Status

if TYPE_CHECKING:
    from spherebench.planner import Planner

# what the fork server imports before it forks (callers add theirs with ``preload``)
_PRELOAD = ["numpy", "fcl", "spherebench.validity"]
# A run keeps its OMPL objects alive (destroying some of them crashes OMPL 2.0.1), so a
# worker's memory grows with its runs: it is retired after this many.
RUNS_PER_WORKER = 50
# how long a new worker may take to import everything and say it is ready
READY_TIMEOUT_S = 120.0
_in_worker = False
_context = None
_idle: list[Worker] = []


def preload(*modules: str) -> None:
    """Have every worker import ``modules`` before it plans (the fork server too, if not yet started).

    A planner package calls this when it is imported, so that its imports
    (and any set-up they do) are paid once, not on a run's clock.
    """
    for name in modules:
        if name not in _PRELOAD:
            _PRELOAD.append(name)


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
        context = multiprocessing.get_context("forkserver")
        context.set_forkserver_preload(_PRELOAD)
        with _parent_import_path():
            multiprocessing.forkserver.ensure_running()
        _context = context
    return _context


def _leading_path() -> list[str]:
    """This process's ``sys.path`` entries before the standard library, as absolute paths.

    These are what a new interpreter would not find by itself (the script's
    folder, PYTHONPATH, entries a script inserted); site-packages and ``.pth``
    entries come after the standard library and a new interpreter rebuilds them.
    """
    stdlib = os.path.dirname(os.__file__)
    stdlib_zip = os.path.join(os.path.dirname(stdlib), f"python{sys.version_info[0]}{sys.version_info[1]}.zip")
    leading = []
    for entry in sys.path:
        if entry in (stdlib, stdlib_zip):
            break
        leading.append(os.path.abspath(entry or os.curdir))
    return leading


@contextlib.contextmanager
def _parent_import_path():
    """While the fork server starts: no current directory on its path, this process's entries instead."""
    saved = {name: os.environ.get(name) for name in ("PYTHONSAFEPATH", "PYTHONPATH")}
    os.environ["PYTHONSAFEPATH"] = "1"
    os.environ["PYTHONPATH"] = os.pathsep.join(_leading_path())
    try:
        yield
    finally:
        for name, value in saved.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value


def _imported_files() -> dict[str, str | None]:
    """Where each preloaded module that this process has imported came from, and whether the core is compiled."""
    files = {name: getattr(sys.modules[name], "__file__", None) for name in _PRELOAD if name in sys.modules}
    validity = sys.modules.get("spherebench.validity")
    if validity is not None:
        files["compiled core"] = str(validity.COMPILED)
    return files


@contextlib.contextmanager
def _main_module_hidden():
    """Hide ``__main__``'s file and spec, so a new worker never re-imports the user's script."""
    main = sys.modules.get("__main__")
    saved = {
        name: main.__dict__[name] for name in ("__file__", "__spec__") if main is not None and name in main.__dict__
    }
    for name in saved:
        if name == "__file__":
            del main.__file__
        else:
            main.__spec__ = None
    try:
        yield
    finally:
        for name, value in saved.items():
            setattr(main, name, value)


@dataclass
class Worker:
    """One worker process and the two-way pipe to it."""

    process: multiprocessing.process.BaseProcess
    connection: Connection
    runs: int = 0
    # what it ran last (``setup_key``): a planner keeps its set-up for the same world and
    # configuration, so such a run goes to this worker first
    key: object = None

    @classmethod
    def start(cls) -> Worker:
        """A new worker, ready to plan: raises WorkerStartError if it cannot import what it needs."""
        context = _get_context()
        ours, theirs = context.Pipe(duplex=True)
        # the modules to import travel with the process: the fork server's own list may be older
        process = context.Process(target=_worker_main, args=(theirs, list(_PRELOAD)), daemon=True)
        # A Ctrl-C in the middle of the hand-over to the fork server would leave it with half
        # a message (and a traceback on the user's terminal): hold SIGINT until it is done.
        held = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
        try:
            with _main_module_hidden():
                process.start()
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, held)
        theirs.close()
        worker = cls(process, ours)
        try:
            worker._wait_until_ready()
        except BaseException:
            worker.kill()
            raise
        return worker

    def _wait_until_ready(self) -> None:
        """The worker's first message: the files it imported, or why it could not import."""
        deadline = time.monotonic() + READY_TIMEOUT_S
        while not self.connection.poll(0.05):
            if not self.process.is_alive():
                raise WorkerStartError(
                    f"a worker process exited with code {self.process.exitcode} before it "
                    "could plan (see the lines above for why)"
                )
            if time.monotonic() > deadline:
                raise WorkerStartError(f"a worker process was not ready after {READY_TIMEOUT_S:g} s")
        try:
            kind, detail = self.connection.recv()
        except (EOFError, OSError):
            raise WorkerStartError(
                "a worker process closed its pipe before it could plan (see the lines above for why)"
            ) from None
        if kind == "failed":
            raise WorkerStartError(f"a worker process cannot import the planners: {detail}")
        for name, ours in _imported_files().items():
            theirs = detail.get(name)
            if theirs != ours:
                raise WorkerStartError(
                    f"a worker process has {name} = {theirs}, this process {ours}: "
                    "workers must import what this process imports"
                )

    def kill(self) -> None:
        if self.process.is_alive():
            self.process.kill()
        self.process.join(5)
        self.connection.close()


def setup_key(planner: Planner, problem: Problem) -> tuple:
    """What a worker's kept set-up belongs to: the planner with its parameters, and the world (this object).

    Only a preference for choosing a worker: the worker itself compares the world's contents
    before it reuses a set-up, so a world object made anew costs a set-up, never a wrong one.
    """
    return (pickle.dumps(planner, protocol=pickle.HIGHEST_PROTOCOL), id(problem.world))


def _take_worker(key: object = None) -> Worker:
    """An idle worker, the one that ran ``key`` last if any (it keeps that set-up), or a new one."""
    for i in range(len(_idle) - 1, -1, -1):
        if _idle[i].key == key and key is not None:
            worker = _idle.pop(i)
            if worker.process.is_alive():
                return worker
            worker.kill()
            break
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
                if isinstance(result, tuple):  # ("unreadable", why): not the planner's doing
                    raise WorkerStartError(f"a worker process could not read its run ({result[1]})")
                return result
        except (EOFError, OSError):
            self.process.join(2)  # the pipe closed without an answer: the worker is dying
        if self.process.is_alive():
            self.kill()
            return PlanResult(
                Status.TIMEOUT,
                time_s=self.limit_s,
                message=f"killed at the hard limit of {self.limit_s:g} s: the planner did not stop itself",
            )
        self.kill()
        return PlanResult(Status.ERROR, message=f"worker process died with exit code {self.process.exitcode}")

    def kill(self) -> None:
        """Stop the run now; its worker is not reused."""
        self.worker.kill()


def start_isolated(planner: Planner, problem: Problem, budget: Budget, seed: int | None) -> RunningPlan:
    """Start ``planner.plan(problem, budget, seed=seed)`` in a worker."""
    check_sendable(planner, "worker processes do not import it: define the class in a module and import it")
    key = setup_key(planner, problem)
    worker = _take_worker(key)
    worker.runs += 1
    try:
        worker.connection.send((planner, problem, budget, seed))
    except (OSError, ValueError):
        worker.kill()  # it died while idle: start a fresh one
        worker = Worker.start()
        worker.runs = 1
        worker.connection.send((planner, problem, budget, seed))
    worker.key = key
    return RunningPlan(worker, time.monotonic(), hard_limit_s(budget))


def check_sendable(planner: Planner, advice: str) -> None:
    """Refuse a planner whose class another process could not import: it never runs the user's script.

    ``advice`` ends the one-line UsageError: who cannot import the class, and what to do.
    """
    for obj in (planner, getattr(planner, "planner", None)):
        if obj is not None and type(obj).__module__ == "__main__":
            raise UsageError(
                f"planner class {type(obj).__name__} is defined in the script being run (__main__); {advice}"
            )


def run_isolated(planner: Planner, problem: Problem, budget: Budget, seed: int | None) -> PlanResult:
    """``planner.plan`` in a worker; waits for it (killing it at the hard limit)."""
    running = start_isolated(planner, problem, budget, seed)
    try:
        return running.result()
    except BaseException:
        running.kill()
        raise


def _worker_main(connection: Connection, modules: list[str]) -> None:
    global _in_worker
    _in_worker = True
    # Ctrl-C reaches the whole process group; the parent decides what stops.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        for name in modules:
            __import__(name)
    except Exception as exc:  # reported to the parent, which stops the benchmark
        connection.send(("failed", f"{type(exc).__name__}: {exc}"))
        os._exit(1)
    connection.send(("ready", _imported_files()))
    while True:
        try:
            job = connection.recv()
        except (EOFError, OSError):
            job = None
        except Exception as exc:  # a job that cannot be unpickled here (e.g. a class this process lacks)
            connection.send(("unreadable", f"{type(exc).__name__}: {exc}"))  # the parent stops the benchmark
            continue
        if job is None:
            # Skip interpreter teardown: a run's OMPL objects are kept alive on purpose, and
            # exiting at once keeps nanobind's leak report and atexit hooks out of the way.
            os._exit(0)
        planner, problem, budget, seed = job
        try:
            result = planner.plan(problem, budget, seed=seed)
        except Exception as exc:  # a planner that raises is a result ("error"), not a crash
            result = PlanResult(
                Status.ERROR, message=f"{type(exc).__name__}: {exc}", traceback=traceback.format_exc(limit=8)
            )
        try:
            connection.send(result)
        except (OSError, ValueError):
            os._exit(0)
