"""``bench run --scheduler``: the runs of a benchmark on a Dask cluster (``dask.distributed``).

The pieces:

* this package's ``connect``: the open, checked connection (``--scheduler``);
* ``protocol``: the address (``tcp://HOST:PORT`` or ``local:N``), the versions every
  machine must share, and the batches; ``active``: the open connection, which
  ``spherebench.benchmarks.results.machine.environment`` reads; neither imports
  Dask, so the rest of Spherebench works without the ``dask`` extra;
* ``spherebench.benchmarks.running.cluster.client``: ``ClusterSession``, the client side: connects,
  checks every worker, sends the batches and yields the results as they come
  back (``run_benchmark(..., cluster=session)`` builds and re-proves the records
  from them, exactly as for local runs);
* ``spherebench.benchmarks.running.cluster.worker``: the Dask side: a worker plugin that owns one
  runner process per worker thread, and the batch task;
* ``spherebench.benchmarks.running.cluster.helper``: the runner process, where every run goes
  through ``spherebench.isolation`` as ``bench run`` does locally.

Only plain data travels: the budget, the worlds (``World`` dataclasses), the
planners (their parameters only), the seeds and the run indices; back come
``PlanResult`` values, the Dask worker's address and its host.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from spherebench.benchmarks.running.cluster.protocol import EXTRA_HINT, parse_scheduler
from spherebench.errors import UsageError

if TYPE_CHECKING:
    from spherebench.benchmarks.running.cluster.client import ClusterSession


def connect(text: str) -> ClusterSession:
    """An open, checked connection to the cluster ``text`` names (``--scheduler``).

    Raises UsageError (one line) for a malformed address, a scheduler that cannot
    be reached, a cluster without workers, a worker whose versions differ from
    this machine's, or a machine without the ``dask`` extra.
    """
    address = parse_scheduler(text)
    try:
        from spherebench.benchmarks.running.cluster.client import ClusterSession  # optional: the dask extra
    except ImportError as exc:
        raise UsageError(f"--scheduler: needs Dask's distributed scheduler ({exc}): {EXTRA_HINT}") from None
    return ClusterSession.open(address)
