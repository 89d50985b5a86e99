"""What the pure-Python fallback costs: each planner with and without the compiled core.

``python -m spherebench.benchmarks.perf.sections.fallback`` plans ``astar``, ``astar-w1`` and
``rrtconnect`` on the six paper worlds in two child processes, one with the
compiled core and one with ``SPHEREBENCH_PURE_PYTHON=1``, run one after the
other on the same machine, and prints each median ``time_s`` and the ratio.
The paths are the same in both (``tests/test_pure_python.py``); only the time
differs.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

from spherebench.world import bundled_worlds_dir

WORLDS = ("single", "multi", "crowded", "cup", "wall", "pocket")
PLANNERS = ("astar", "astar-w1", "rrtconnect")
REPEATS = 5

_CHILD = r"""
import json, statistics, sys
import spherebench.planners  # registers the planners
from spherebench.planner import Budget, Problem, make_planner
from spherebench.world import load_world
folder, worlds, names, repeats = sys.argv[1], sys.argv[2].split(","), sys.argv[3].split(","), int(sys.argv[4])
times = {}
for w in worlds:
    world = load_world(f"{folder}/{w}.json")
    for name in names:
        runs = [make_planner(name).plan(Problem(world), Budget(60.0), seed=s + 1) for s in range(repeats)]
        assert all(r.status.value == "exact" for r in runs), name
        times[f"{w} {name}"] = statistics.median(r.time_s for r in runs)
print(json.dumps(times))
"""


def measure(pure: bool) -> dict[str, float]:
    """Median time_s of each (world, planner) in a child process with or without the core."""
    env = {**os.environ, "SPHEREBENCH_PURE_PYTHON": "1" if pure else "0"}
    done = subprocess.run(
        [sys.executable, "-c", _CHILD, str(bundled_worlds_dir()), ",".join(WORLDS), ",".join(PLANNERS), str(REPEATS)],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(done.stdout)


def main() -> int:
    compiled, pure = measure(pure=False), measure(pure=True)
    print(f"{'world planner':22s} {'compiled ms':>12s} {'fallback ms':>12s} {'ratio':>7s}")
    for key, seconds in compiled.items():
        print(f"{key:22s} {seconds * 1e3:12.2f} {pure[key] * 1e3:12.2f} {pure[key] / seconds:7.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
