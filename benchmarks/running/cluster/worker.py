"""The Dask side: a plugin that owns each Dask worker's runner processes, and the batch task.

A Dask worker runs tasks in a daemonic process (``dask worker``'s default), which
may not start ``multiprocessing`` children.  So the plugin starts runner
processes (``spherebench.benchmarks.running.cluster.helper``) with ``subprocess``, one per worker
thread, keeps them for the worker's lifetime, and hands each batch to an idle
one over its pipes.  The task never unpickles a batch: the bytes the client made
go to the runner as they came, and each run's pickled ``PlanResult`` comes back
as bytes too.

A runner that dies in the middle of a batch (it should not: the planners run in
their own isolated processes below it) costs the run it was doing, recorded as
``error`` with the reason; a fresh runner does the rest of the batch.  When the
Dask worker itself dies, the runners see their stdin close and exit, and Dask
gives the batch to another worker.
"""

from __future__ import annotations

import logging
import os
import pickle
import platform
import signal
import subprocess
import sys
import threading
from collections.abc import Iterator
from typing import Any, cast

from distributed import WorkerPlugin, get_worker

from spherebench.benchmarks.running.cluster.helper import read_frame, write_frame
from spherebench.benchmarks.running.cluster.protocol import describe, versions
from spherebench.errors import UsageError, WorkerStartError

PLUGIN_NAME = "spherebench-runner"
logger = logging.getLogger("distributed.worker")  # where a Dask worker's own log goes


def _leading_path() -> list[str]:
    """This process's ``sys.path`` entries before the standard library (what PYTHONPATH or a script added)."""
    stdlib = os.path.dirname(os.__file__)
    leading = []
    for entry in sys.path:
        if entry == stdlib or entry.endswith(".zip"):
            break
        leading.append(os.path.abspath(entry or os.curdir))
    return leading


class Runner:
    """One runner process and its two pipes."""

    def __init__(self) -> None:
        env = dict(os.environ)
        env["PYTHONPATH"] = os.pathsep.join(_leading_path())
        # -P: no current directory on the path; the runner imports what this process imports
        self.process = subprocess.Popen(
            [sys.executable, "-P", "-m", "spherebench.benchmarks.running.cluster.helper"],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            env=env,
            close_fds=True,
        )
        self.token: str | None = None
        message = self._receive()
        if message is None:
            code = self.process.wait()
            raise WorkerStartError(
                f"the runner process on {platform.node()} exited with code {code} before it could plan "
                "(see the Dask worker's log for why)"
            )
        kind, info = message
        ours = versions()
        theirs = {key: info.get(key) for key in ours}
        if kind != "ready" or theirs != ours:
            self.kill()
            raise WorkerStartError(
                f"the runner process on {platform.node()} has {describe(theirs)}, its Dask worker {describe(ours)}: "
                "a runner must import what its Dask worker imports"
            )

    def _receive(self) -> Any:
        assert self.process.stdout is not None
        try:
            frame = read_frame(self.process.stdout)
        except OSError:
            return None
        return None if frame is None else pickle.loads(frame)

    def alive(self) -> bool:
        return self.process.poll() is None

    def run(self, payload: bytes, skip: set[int]) -> Iterator[tuple]:
        """The runner's messages for one batch, up to ``done``; ``("died", code)`` if it stops answering."""
        assert self.process.stdin is not None
        try:
            write_frame(self.process.stdin, pickle.dumps((payload, skip), protocol=pickle.HIGHEST_PROTOCOL))
        except OSError:
            yield ("died", self.process.wait())
            return
        while True:
            message = self._receive()
            if message is None:
                yield ("died", self.process.wait())
                return
            yield message
            if message[0] in ("done", "failed", "unreadable"):
                return

    def terminate(self) -> None:
        if self.alive():
            self.process.terminate()

    def kill(self) -> None:
        if self.alive():
            self.process.kill()
        self.process.wait()
        for stream in (self.process.stdin, self.process.stdout):
            if stream is not None:
                stream.close()


class RunnerPlugin(WorkerPlugin):
    """Owns the runner processes of one Dask worker: started with it, ended with it."""

    name = PLUGIN_NAME
    idempotent = True  # registered again by the next ``bench run``: keep the runners already there

    def setup(self, worker) -> None:
        self._cond = threading.Condition()
        self._idle: list[Runner] = []
        self._busy: list[Runner] = []
        self._starting = 0
        self._aborted: set[str] = set()
        self._closed = False
        # start one runner per worker thread now, so the first batches find them ready
        for _ in range(max(1, worker.state.nthreads)):
            self._starting += 1
            threading.Thread(target=self._prestart, daemon=True, name="spherebench-runner-start").start()

    def _prestart(self) -> None:
        runner = None
        try:
            runner = Runner()
        except Exception as exc:  # the first batch starts its own runner and stops the benchmark with why
            logger.warning("spherebench: a runner process could not start in advance (%s: %s)", type(exc).__name__, exc)
        with self._cond:
            self._starting -= 1
            if runner is not None:
                if self._closed:
                    runner.kill()
                else:
                    self._idle.append(runner)
            self._cond.notify_all()

    def take(self, token: str) -> Runner:
        """An idle runner (waiting for one being started), or a new one."""
        with self._cond:
            while True:
                while self._idle:
                    runner = self._idle.pop()
                    if runner.alive():
                        runner.token = token
                        self._busy.append(runner)
                        return runner
                    runner.kill()
                if not self._starting:
                    break
                self._cond.wait()
        runner = Runner()
        runner.token = token
        with self._cond:
            self._busy.append(runner)
        return runner

    def give_back(self, runner: Runner) -> None:
        with self._cond:
            if runner in self._busy:
                self._busy.remove(runner)
            runner.token = None
            if runner.alive() and not self._closed:
                self._idle.append(runner)
                return
        runner.kill()

    def abort(self, token: str) -> int:
        """Stop the runners busy with benchmark ``token`` (its client cancelled it)."""
        with self._cond:
            self._aborted.add(token)
            busy = [r for r in self._busy if r.token == token]
        for runner in busy:
            runner.terminate()
        return len(busy)

    def aborted(self, token: str) -> bool:
        return token in self._aborted

    def teardown(self, worker) -> None:
        with self._cond:
            self._closed = True
            runners = self._idle + self._busy
            self._idle, self._busy = [], []
        for runner in runners:
            runner.terminate()
        for runner in runners:
            try:
                runner.process.wait(5)
            except subprocess.TimeoutExpired:
                pass
            runner.kill()


def dask_setup(worker) -> None:
    """Preload of ``local:N``'s worker processes: Ctrl-C, which reaches the whole process group, is the client's."""
    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    except ValueError:
        pass  # not the process's main thread: nothing to change there


def probe(dask_worker=None) -> dict[str, Any]:
    """This Dask worker's versions and host (``client.run`` calls it on every worker before a benchmark)."""
    info: dict[str, Any] = {**versions(), "host": platform.node(), "python": platform.python_version()}
    if dask_worker is not None:
        info["nthreads"] = dask_worker.state.nthreads
        info["plugin"] = PLUGIN_NAME in dask_worker.plugins
    return info


def abort(token: str, dask_worker=None) -> int:
    """Stop this worker's runs of benchmark ``token`` (``client.run`` calls it after Ctrl-C)."""
    plugin = dask_worker.plugins.get(PLUGIN_NAME) if dask_worker is not None else None
    return plugin.abort(token) if plugin is not None else 0


def run_batch(token: str, expected: dict[str, str], indices: list[int], payload: bytes) -> dict[str, Any]:
    """The task: one batch through this worker's runner; every run's pickled result, or why it has none."""
    worker = get_worker()
    host = platform.node()
    here = versions()
    if here != expected:
        raise UsageError(
            f"worker {worker.address} on {host} has {describe(here)}, the client {describe(expected)}: "
            "install the same Spherebench and OMPL on every machine"
        )
    plugin = cast(RunnerPlugin, worker.plugins[PLUGIN_NAME])
    results: dict[int, bytes] = {}
    errors: dict[int, str] = {}
    batch_s = 0.0
    while len(results) + len(errors) < len(indices):
        runner = plugin.take(token)
        try:
            for message in runner.run(payload, set(results) | set(errors)):
                kind = message[0]
                if kind == "result":
                    results[message[1]] = message[2]
                elif kind == "done":
                    batch_s += message[1]
                elif kind == "failed":
                    raise WorkerStartError(message[1])
                elif kind == "unreadable":
                    # the worker cannot import what the runs need: not the planners' fault
                    raise WorkerStartError(f"the runner on {host} could not read a batch: {message[1]}")
                elif kind == "died":
                    if plugin.aborted(token):
                        return {"aborted": True}
                    lost = next(i for i in indices if i not in results and i not in errors)
                    errors[lost] = f"the runner process on {host} died with exit code {message[1]} during this run"
        finally:
            plugin.give_back(runner)
    return {
        "worker": worker.address,
        "host": host,
        "nthreads": worker.state.nthreads,
        "results": results,
        "errors": errors,
        "batch_s": batch_s,
    }
