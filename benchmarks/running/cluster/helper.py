"""The runner process of a Dask worker: runs batches of runs, each in its own isolated worker process.

``dask worker`` runs tasks in daemonic processes, and a daemonic process may
not start ``multiprocessing`` children, so a Dask worker cannot use
``spherebench.isolation`` itself.  Instead each Dask worker (``worker.RunnerPlugin``)
starts this module as a plain subprocess, ``python -m spherebench.benchmarks.running.cluster.helper``,
which is not daemonic, and talks to it over its stdin and stdout: length-prefixed
pickles of plain data.  Here every run goes through ``spherebench.isolation`` exactly
as ``bench run`` does locally: a worker process forked from the fork server,
keeping an OMPL set-up between the runs of one world and configuration (each
run seeded before anything of it draws), killed at the hard time limit, never
reused after it timed out or died.

The protocol, one frame each way at a time:

* the helper starts with ``("ready", versions)``;
* a batch arrives as ``(payload, skip)``: the client's pickled batch (bytes,
  unpickled only here) and the run indices already done;
* for each run the helper answers ``("result", index, pickled PlanResult)`` as it
  finishes, then ``("done", seconds)`` after the last one; a worker process that
  cannot start ends the batch with ``("failed", message)``, a payload that cannot
  be read with ``("unreadable", message)``.

The helper ignores Ctrl-C (the client decides what stops), stops its running
worker and exits on SIGTERM, and exits when its stdin closes (its Dask worker
is gone).  Nothing but frames is written to its stdout: file descriptor 1 is
pointed at stderr before anything is imported, so a library that prints cannot
corrupt the channel.
"""

from __future__ import annotations

import os
import pickle
import platform
import signal
import struct
import sys
import time
from typing import IO, Any

_HEADER = struct.Struct("!Q")


def write_frame(stream: IO[bytes], data: bytes) -> None:
    stream.write(_HEADER.pack(len(data)) + data)
    stream.flush()


def read_frame(stream: IO[bytes]) -> bytes | None:
    """The next frame, or None when the other end closed the pipe."""
    header = _read_exactly(stream, _HEADER.size)
    if header is None:
        return None
    (size,) = _HEADER.unpack(header)
    return _read_exactly(stream, size)


def _read_exactly(stream: IO[bytes], size: int) -> bytes | None:
    chunks = []
    while size:
        chunk = stream.read(size)
        if not chunk:
            return None
        chunks.append(chunk)
        size -= len(chunk)
    return b"".join(chunks)


def send(stream: IO[bytes], message: tuple) -> None:
    write_frame(stream, pickle.dumps(message, protocol=pickle.HIGHEST_PROTOCOL))


class _Stop(Exception):
    """SIGTERM: stop the run in progress and exit."""


def _on_sigterm(signum, frame):
    raise _Stop


def main() -> None:
    channel_in = os.fdopen(os.dup(0), "rb", buffering=0)
    channel_out = os.fdopen(os.dup(1), "wb")
    os.dup2(2, 1)  # stray prints (and C libraries writing to fd 1) go to stderr, never into the channel
    devnull = os.open(os.devnull, os.O_RDONLY)
    os.dup2(devnull, 0)
    os.close(devnull)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _on_sigterm)

    from spherebench import isolation
    from spherebench.benchmarks.running.cluster.protocol import versions
    from spherebench.benchmarks.running.specs import DEFAULT_PLANNERS  # noqa: F401  (registers the shipped planners)
    from spherebench.errors import WorkerStartError
    from spherebench.planner import Problem

    host = platform.node()
    running = None
    try:
        send(channel_out, ("ready", {**versions(), "host": host, "pid": os.getpid()}))
        while True:
            frame = read_frame(channel_in)
            if frame is None:
                break  # the Dask worker is gone
            payload, skip = pickle.loads(frame)
            clock = time.perf_counter()
            try:
                batch: dict[str, Any] = pickle.loads(payload)
            except Exception as exc:  # e.g. a planner class this machine cannot import
                send(channel_out, ("unreadable", f"{type(exc).__name__}: {exc}"))
                continue
            budget, worlds = batch["budget"], batch["worlds"]
            problems: dict[int, Problem] = {}
            failed = None
            for index, planner, world, seed in batch["runs"]:
                if index in skip:
                    continue
                problem = problems.get(world)
                if problem is None:
                    problem = problems[world] = Problem(worlds[world])
                try:
                    running = isolation.start_isolated(planner, problem, budget, seed)
                except WorkerStartError as exc:
                    failed = f"on {host}: {exc}"
                    break
                result = running.result()
                running = None
                send(channel_out, ("result", index, pickle.dumps(result, protocol=pickle.HIGHEST_PROTOCOL)))
            if failed is not None:
                send(channel_out, ("failed", failed))
            else:
                send(channel_out, ("done", time.perf_counter() - clock))
    except (_Stop, BrokenPipeError):
        pass
    finally:
        if running is not None:
            running.kill()
        isolation.shutdown()
    sys.exit(0)


if __name__ == "__main__":
    main()
