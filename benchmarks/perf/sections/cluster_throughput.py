"""How ``bench run --scheduler`` scales, and what its scheduling costs per run.

``python -m spherebench.benchmarks.perf.sections.cluster_throughput`` starts a ``LocalCluster`` of
1, then 2 single-threaded Dask workers (``--scheduler local:N``), warms each
worker's runner process, and measures on the bundled ``crowded`` world:

1. the throughput (runs per second, wall clock) of a sweep of an anytime
   planner (``rrtstar`` under a short time limit) with 1 and with 2 workers,
   and their ratio (the target: at least 1.7);
2. the amortised scheduling cost per run of a sweep of fast planners
   (``astar``, ``rrtconnect``) on one worker: the benchmark's wall time less
   the time the runner processes spent running the batches, per run (the
   target: under 5 ms), beside the same sweep's time per run with
   ``run_benchmark`` on local workers.

Every record is checked to be ``exact``.  On a machine with fewer than two free
cores the ratio says more about the load than about Dask.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

from spherebench.benchmarks.running.cluster import connect
from spherebench.benchmarks.running.runner import run_benchmark
from spherebench.benchmarks.running.specs import WorldEntry
from spherebench.world import bundled_worlds, load_world

RATIO_TARGET = 1.7
COST_TARGET_MS = 5.0


def timed_sweep(worlds, planners, runs, time_limit_s, session=None, iterations=None) -> tuple[float, int]:
    """(wall seconds, runs) of one benchmark, locally (session None) or on the cluster."""
    began = time.perf_counter()
    result = run_benchmark(
        worlds, planners, runs=runs, time_limit_s=time_limit_s, seed=1, cluster=session, iterations=iterations
    )
    elapsed = time.perf_counter() - began
    bad = [r for r in result.records if r["status"] != "exact"]
    if bad or result.not_run:
        sys.exit(f"{len(bad)} runs did not solve ({bad[0]['status']}: {bad[0]['message']})" if bad else "runs missing")
    return elapsed, len(result.records)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m spherebench.benchmarks.perf.sections.cluster_throughput", description=__doc__
    )
    parser.add_argument("--anytime-runs", type=int, default=40, help="rrtstar runs of the throughput sweep (40)")
    parser.add_argument("--time-limit", type=float, default=0.2, help="their time limit in seconds (0.2)")
    parser.add_argument("--fast-runs", type=int, default=400, help="runs per fast planner of the cost sweep (400)")
    args = parser.parse_args(argv)
    world = WorldEntry(load_world(bundled_worlds()["crowded"]), "crowded")
    fast = ["astar", "rrtconnect"]
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f}")

    throughput = {}
    cost_ms = local_ms = cluster_ms = None
    for workers in (1, 2):
        with connect(f"local:{workers}") as session:
            timed_sweep([world], fast, 2 * workers, 1.0, session)  # every runner and its fork server started
            seconds, runs = timed_sweep([world], ["rrtstar"], args.anytime_runs, args.time_limit, session)
            throughput[workers] = runs / seconds
            print(
                f"rrtstar sweep, {workers} worker(s): {runs} runs of {args.time_limit:g} s in {seconds:.2f} s, "
                f"{throughput[workers]:.2f} runs/s"
            )
            if workers == 1:
                session.batches, session.batch_s = 0, 0.0
                seconds, runs = timed_sweep([world], fast, args.fast_runs, 1.0, session)
                cost_ms = 1000 * (seconds - session.batch_s) / runs
                cluster_ms = 1000 * seconds / runs
                print(
                    f"fast sweep ({', '.join(fast)}), 1 worker: {runs} runs in {seconds:.2f} s "
                    f"({cluster_ms:.2f} ms per run) in {session.batches} batches; "
                    f"the runner processes ran them in {session.batch_s:.2f} s"
                )
    seconds, runs = timed_sweep([world], fast, args.fast_runs, 1.0)
    local_ms = 1000 * seconds / runs
    print(f"fast sweep, local workers (--jobs 1): {runs} runs in {seconds:.2f} s ({local_ms:.2f} ms per run)")

    ratio = throughput[2] / throughput[1]
    print()
    print(f"throughput ratio, 2 workers / 1: {ratio:.2f}x (target >= {RATIO_TARGET:g}x)")
    print(f"scheduling cost per run, amortised: {cost_ms:.2f} ms (target < {COST_TARGET_MS:g} ms)")
    print(f"fast planners per run: cluster {cluster_ms:.2f} ms, local {local_ms:.2f} ms")
    return 0 if ratio >= RATIO_TARGET and cost_ms < COST_TARGET_MS else 1


if __name__ == "__main__":
    sys.exit(main())
