"""What the client, the Dask workers and the runner processes agree on: addresses, versions, batches.

Imports no Dask.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from importlib import metadata
from typing import TYPE_CHECKING

from spherebench.errors import UsageError
from spherebench.planner import Budget, make_planner
from spherebench.validity import COMPILED
from spherebench.version import __version__

if TYPE_CHECKING:
    from spherebench.benchmarks.running.specs import RunSpec

EXTRA_HINT = "python -m pip install 'spherebench[dask]'"
# a batch holds about this many seconds of work (estimated) ...
TARGET_BATCH_S = 1.0
# ... and at most this many runs, and no more than 1/BATCHES_PER_THREAD of the runs per worker thread
MAX_BATCH_RUNS = 64
BATCHES_PER_THREAD = 4
# the estimate of a run that stops at its first path (most take milliseconds)
FAST_RUN_S = 0.02

_ADDRESS = re.compile(r"^tcp://(?P<host>\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.\-]+):(?P<port>[0-9]{1,5})/?$")
_LOCAL = re.compile(r"^local:(?P<n>[0-9]+)$")


@dataclass(frozen=True)
class Address:
    """A parsed ``--scheduler``: a scheduler's ``tcp://HOST:PORT``, or ``local:N`` worker processes."""

    text: str
    host: str | None = None
    port: int | None = None
    local_workers: int | None = None


def parse_scheduler(text: str) -> Address:
    """The ``--scheduler`` value checked, or a one-line UsageError.

    >>> parse_scheduler("tcp://10.0.0.5:8786").port
    8786
    >>> parse_scheduler("local:2").local_workers
    2
    """
    usage = (
        f"--scheduler {text}: expected tcp://HOST:PORT (a running Dask scheduler) or local:N (N worker processes here)"
    )
    local = _LOCAL.match(text)
    if local:
        count = int(local["n"])
        if count < 1:
            raise UsageError(f"--scheduler {text}: local:N needs N >= 1 worker processes")
        return Address(text, local_workers=count)
    match = _ADDRESS.match(text)
    if not match:
        raise UsageError(usage)
    port = int(match["port"])
    if not 1 <= port <= 65535:
        raise UsageError(f"--scheduler {text}: port {port} is not between 1 and 65535")
    return Address(text, host=match["host"].strip("[]"), port=port)


def versions() -> dict[str, str]:
    """What every machine of a cluster must share: Spherebench, OMPL, and whether the core is compiled."""
    try:
        ompl = metadata.version("ompl")
    except metadata.PackageNotFoundError:
        ompl = "not installed"
    return {"spherebench": __version__, "ompl": ompl, "core": "compiled" if COMPILED else "pure Python"}


def describe(found: dict[str, str]) -> str:
    """``spherebench 0.2.0, ompl 2.0.1, compiled core``."""
    return f"spherebench {found.get('spherebench')}, ompl {found.get('ompl')}, {found.get('core')} core"


def estimated_s(planner: str, budget: Budget) -> float:
    """A guess of one run's duration, for sizing batches: anytime planners under the clock use all of it."""
    made = make_planner(planner)
    if made.anytime and (budget.iterations is None or made.threaded):
        return budget.time_limit_s
    if made.anytime:
        return budget.time_limit_s / 4
    return min(FAST_RUN_S, budget.time_limit_s)


def make_batches(specs: list[RunSpec], budget: Budget, threads: int) -> list[list[int]]:
    """The runs' indices cut into batches, in plan order.

    A batch holds about ``TARGET_BATCH_S`` of estimated work, at most
    ``MAX_BATCH_RUNS`` runs, and at most 1/``BATCHES_PER_THREAD`` of each worker
    thread's share, so every thread gets work and a lost worker loses little.

    >>> from spherebench.benchmarks.running.runner import RunSpec, WorldEntry
    >>> specs = [RunSpec(WorldEntry(None), "astar", {}, r, r) for r in range(300)]
    >>> [len(b) for b in make_batches(specs, Budget(1.0), 2)]
    [38, 38, 38, 38, 38, 38, 38, 34]
    >>> specs = [RunSpec(WorldEntry(None), "rrtstar", {}, r, r) for r in range(3)]
    >>> make_batches(specs, Budget(0.4), 2)
    [[0], [1], [2]]
    """
    cap = max(1, min(MAX_BATCH_RUNS, math.ceil(len(specs) / (BATCHES_PER_THREAD * max(1, threads)))))
    estimates: dict[str, float] = {}
    batches: list[list[int]] = []
    current: list[int] = []
    work = 0.0
    for index, spec in enumerate(specs):
        estimate = estimates.get(spec.planner)
        if estimate is None:
            estimate = estimates[spec.planner] = estimated_s(spec.planner, budget)
        if current and (len(current) >= cap or work + estimate > TARGET_BATCH_S + 1e-9):
            batches.append(current)
            current, work = [], 0.0
        current.append(index)
        work += estimate
    if current:
        batches.append(current)
    return batches
