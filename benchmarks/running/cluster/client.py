"""The client side of ``bench run --scheduler``: connect, check every worker, send batches, collect results.

``ClusterSession.open`` connects to a running scheduler (``tcp://HOST:PORT``)
or starts a ``LocalCluster`` of N single-threaded worker processes
(``local:N``), waits briefly for a worker, and compares each worker's versions
with this machine's (``client.run``): any problem is one UsageError before a
run starts.  ``dispatch`` is the hook ``run_benchmark(..., cluster=...)`` calls:
it sends the runs as batches (``spherebench.benchmarks.running.cluster.protocol.make_batches``) and yields
``(index, PlanResult, host)`` as batches come back, each index once.

Exactly once.  Dask reschedules the tasks of a worker that dies (even by
SIGKILL) on another worker; a batch that kills its workers
``distributed.scheduler.allowed-failures`` times over, or that cannot run for
another reason, gives each of its runs an ``error`` record with the reason.  A
batch's results arrive once, in its task's result, and an index already
yielded is never yielded again.  Ctrl-C (or any exception in the caller)
cancels the tasks not finished and stops the runners working on them.
"""

from __future__ import annotations

import atexit
import logging
import pickle
import socket
import sys
import uuid
from collections.abc import Iterator
from typing import Any

from distributed import Client, LocalCluster, as_completed
from distributed.scheduler import KilledWorker
from distributed.utils import CancelledError

from spherebench.benchmarks.running.cluster import active as cluster
from spherebench.benchmarks.running.cluster.protocol import Address, describe, make_batches, versions
from spherebench.benchmarks.running.cluster.worker import RunnerPlugin, abort, probe, run_batch
from spherebench.errors import InfrastructureError, UsageError
from spherebench.isolation import check_sendable
from spherebench.planner import Budget, PlanResult, Status

# how long to wait for a scheduler's answer, and for a first worker to join
CONNECT_TIMEOUT_S = 10.0
WORKER_WAIT_S = 3.0
# distributed's own log (a lost worker, a closed comm, a failed reconnect with its traceback) stays off the
# terminal: what matters of it reaches the user as one line from here (InfrastructureError, or a note)
_LOG_LEVEL = logging.CRITICAL


class ClusterSession:
    """An open connection to a Dask cluster whose workers all run this machine's versions."""

    def __init__(self, address: Address, client: Client, local: LocalCluster | None = None):
        self.address = address
        self.client = client
        self.local = local
        self.scheduler = client.scheduler.address if client.scheduler is not None else address.text
        self.workers: dict[str, dict[str, Any]] = {}
        self.batches = 0
        self.batch_s = 0.0
        self.closed = False

    # ------------------------------------------------------------------ opening

    @classmethod
    def open(cls, address: Address) -> ClusterSession:
        for name in ("distributed", "distributed.client", "distributed.scheduler", "distributed.worker"):
            logging.getLogger(name).setLevel(_LOG_LEVEL)
        if address.local_workers is not None:
            # Ctrl-C reaches the whole process group; the worker processes leave it to this one
            # (the preload makes them ignore it, restarted ones too)
            local = LocalCluster(
                n_workers=address.local_workers,
                threads_per_worker=1,
                processes=True,
                host="127.0.0.1",
                dashboard_address=":0",
                silence_logs=_LOG_LEVEL,
                preload=["spherebench.benchmarks.running.cluster.worker"],
            )
            session = cls(address, Client(local, set_as_default=False), local)
        else:
            _reachable(address)
            try:
                client = Client(address.text, timeout=CONNECT_TIMEOUT_S, set_as_default=False)
            except (OSError, TimeoutError) as exc:
                raise UsageError(
                    f"--scheduler {address.text}: no Dask scheduler answered there ({_cause(exc)})"
                ) from None
            session = cls(address, client)
        try:
            session._check()
        except BaseException:
            session.close()
            raise
        cluster.set_active(session)
        atexit.register(session.close)
        return session

    def _check(self) -> None:
        text = self.address.text
        try:
            self.client.wait_for_workers(1, timeout=WORKER_WAIT_S)
        except TimeoutError:
            raise UsageError(
                f"--scheduler {text}: the Dask cluster has no workers (none joined within {WORKER_WAIT_S:g} s); "
                f"start them with: dask worker {self.scheduler} --nthreads 1"
            ) from None
        ours = versions()
        found = self.client.run(probe, on_error="return")
        for worker, info in sorted(found.items()):
            if isinstance(info, BaseException):
                raise UsageError(
                    f"--scheduler {text}: worker {worker} cannot run Spherebench ({type(info).__name__}: {info}); "
                    "install the same Spherebench and OMPL on every machine"
                )
            theirs = {key: info.get(key) for key in ours}
            if theirs != ours:
                raise UsageError(
                    f"--scheduler {text}: worker {worker} on {info.get('host')} has {describe(theirs)}, "
                    f"this machine {describe(ours)}: install the same Spherebench and OMPL on every machine"
                )
            self.workers[worker] = {"address": worker, "host": info.get("host"), "nthreads": info.get("nthreads")}
        # idempotent: workers that already have the runner plugin keep their runner processes
        self.client.register_plugin(RunnerPlugin())

    # ------------------------------------------------------------------ reporting

    def threads(self) -> int:
        """Worker threads now in the cluster (how many runs it does at once)."""
        info = self.client.scheduler_info()
        return sum(w.get("nthreads", 1) for w in info.get("workers", {}).values()) or 1

    def notices(self) -> list[str]:
        hosts = sorted({str(w["host"]) for w in self.workers.values()})
        threads = sum(int(w["nthreads"] or 1) for w in self.workers.values())
        return [
            f"note: --scheduler {self.address.text}: {len(self.workers)} Dask workers, {threads} runs at once, "
            f"on {', '.join(hosts)}"
        ]

    def environment(self) -> dict[str, Any]:
        """The scheduler and every worker that was checked or ran a batch, for the results' environment."""
        return {
            "scheduler": self.address.text if self.local is not None else self.scheduler,
            "workers": [dict(w) for _, w in sorted(self.workers.items())],
        }

    # ------------------------------------------------------------------ running

    def dispatch(self, specs: list, budget: Budget) -> Iterator[tuple[int, PlanResult, str]]:
        """Run ``specs`` on the cluster; yield (index into specs, result, host) as batches come back."""
        if not specs:
            return
        token = uuid.uuid4().hex
        expected = versions()
        batches = make_batches(specs, budget, self.threads())
        payloads = [_payload(specs, indices, budget) for indices in batches]
        keys = [f"spherebench-batch-{token}-{n}" for n in range(len(batches))]
        futures = self.client.map(
            run_batch, [token] * len(batches), [expected] * len(batches), batches, payloads, key=keys, pure=False
        )
        del payloads
        batch_of = {future.key: indices for future, indices in zip(futures, batches)}
        yielded: set[int] = set()
        try:
            for future in as_completed(futures, loop=self.client.loop):
                indices = batch_of[future.key]
                for index, result, host in self._outcome(future, indices):
                    if index not in yielded:
                        yielded.add(index)
                        yield index, result, host
                future.release()
        finally:
            pending = [f for f in futures if not f.done()]
            if pending:
                self._cancel(token, pending)

    def _outcome(self, future, indices: list[int]) -> Iterator[tuple[int, PlanResult, str]]:
        """A finished batch's runs; InfrastructureError when the cluster could not run it.

        Runs that never ran because the cluster failed (its scheduler lost, every worker that took
        the batch dead, a task that raised) are not results: the benchmark stops with the cause,
        the runs already finished are kept, and ``--resume`` runs the rest.
        """
        where = f"--scheduler {self.address.text}"
        try:
            out = future.result()
        except KilledWorker as exc:
            last = getattr(exc.last_worker, "address", exc.last_worker)
            raise InfrastructureError(
                f"{where}: every Dask worker that ran a batch died ({exc.allowed_failures + 1} of them, the last "
                f"{last}; distributed.scheduler.allowed-failures limits the tries)"
            ) from exc
        except InfrastructureError:
            raise  # a worker process that cannot start stops the benchmark, as locally
        except CancelledError as exc:
            raise InfrastructureError(f"{where}: the Dask cluster cancelled a batch ({_cause(exc)})") from exc
        except Exception as exc:
            raise InfrastructureError(f"{where}: the Dask cluster could not run a batch ({_cause(exc)})") from exc
        self.batches += 1
        self.batch_s += out["batch_s"]
        self.workers.setdefault(
            out["worker"], {"address": out["worker"], "host": out["host"], "nthreads": out["nthreads"]}
        )
        for index in indices:
            if index in out["results"]:
                yield index, pickle.loads(out["results"][index]), out["host"]
            elif index in out["errors"]:
                yield index, PlanResult(Status.ERROR, message=out["errors"][index]), out["host"]
            else:
                raise RuntimeError(f"internal error: batch {future.key} came back without run {index}")

    def _cancel(self, token: str, pending: list) -> None:
        """Cancel the batches not finished and stop the runners already working on them."""
        try:
            self.client.cancel(pending, force=True)
            self.client.run(abort, token, on_error="ignore")
        except Exception as exc:  # a lost cluster cannot be asked to stop: say so, the runs are ended anyway
            _note(f"could not cancel the unfinished batches ({_cause(exc)})")

    # ------------------------------------------------------------------ closing

    def close(self) -> None:
        if self.closed:
            return
        self.closed = True
        if cluster.active() is self:
            cluster.set_active(None)
        try:
            self.client.close()
        except Exception as exc:  # closing a connection to a lost scheduler can fail; nothing is lost by it
            _note(f"closing the connection failed ({_cause(exc)})")
        if self.local is not None:
            try:
                self.local.close()
            except Exception as exc:
                _note(f"stopping the local Dask workers failed ({_cause(exc)})")

    def __enter__(self) -> ClusterSession:
        return self

    def __exit__(self, *exc_info: Any) -> None:
        self.close()


def _payload(specs: list, indices: list[int], budget: Budget) -> bytes:
    """One batch as plain data: the budget, its worlds once each, and per run (index, planner, world, seed)."""
    worlds: list[Any] = []
    position: dict[int, int] = {}
    runs = []
    for index in indices:
        spec = specs[index]
        world = spec.world.world
        if id(world) not in position:
            position[id(world)] = len(worlds)
            worlds.append(world)
        planner = spec.make_planner()
        check_sendable(
            planner, "Dask workers do not import it: define the class in a module installed on every machine"
        )
        runs.append((index, planner, position[id(world)], spec.seed))
    return pickle.dumps({"budget": budget, "worlds": worlds, "runs": runs}, protocol=pickle.HIGHEST_PROTOCOL)


def _cause(exc: BaseException) -> str:
    """``Type: message`` on one line (distributed's messages can hold line breaks)."""
    return " ".join(f"{type(exc).__name__}: {exc}".split())


def _note(text: str) -> None:
    sys.stderr.write(f"note: --scheduler: {text}\n")


def _reachable(address: Address) -> None:
    """A plain TCP connect first, so that a wrong host or port is one quick, precise line."""
    try:
        with socket.create_connection((address.host, address.port), timeout=CONNECT_TIMEOUT_S):
            pass
    except ConnectionRefusedError:
        raise UsageError(f"--scheduler {address.text}: connection refused (no Dask scheduler listens there)") from None
    except socket.gaierror as exc:
        raise UsageError(f"--scheduler {address.text}: unknown host {address.host} ({exc.strerror})") from None
    except TimeoutError:
        raise UsageError(f"--scheduler {address.text}: no answer within {CONNECT_TIMEOUT_S:g} s") from None
    except OSError as exc:
        raise UsageError(f"--scheduler {address.text}: cannot connect ({exc.strerror or exc})") from None
