"""How ``bench report`` scales: 100,000 run records (200 worlds x 5 planners x 100 runs).

``python -m spherebench.benchmarks.perf.sections.report_scale`` writes a synthetic results file
(the report reads records, so they need not come from real runs: each world
is a copy of the bundled ``single`` world in family ``random`` or
``narrow``, each record has a short path and plausible numbers), then runs
``bench report --json`` on it in a child process and prints the wall-clock
time and the child's peak memory (its maximum resident set size).
"""

from __future__ import annotations

import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from spherebench.files import write_atomic
from spherebench.world import bundled_worlds

WORLDS, PLANNERS, RUNS = 200, ("astar", "astar-w1", "rrtconnect", "rrtstar", "prm"), 100


def synthetic_results(seed: int = 0) -> dict:
    """A results document of WORLDS x PLANNERS x RUNS records."""
    rng = np.random.default_rng(seed)
    base = json.loads(bundled_worlds()["single"].read_text())
    worlds, runs = [], []
    for w in range(WORLDS):
        family = "random" if w % 2 else "narrow"
        data = {
            **base,
            "name": f"{family}-{w:03d}",
            "generator": {"family": family, "params": {}, "seed": 1, "index": w, "solvable": True},
        }
        worlds.append({"name": data["name"], "file": None, "data": data})
        for p, planner in enumerate(PLANNERS):
            for r in range(RUNS):
                solved = bool(rng.random() < 0.9)
                time_s = float(rng.lognormal(-6 + p, 0.5))
                runs.append(
                    {
                        "world": data["name"],
                        "planner": planner,
                        "run": r,
                        "seed": r + 1,
                        "status": "exact" if solved else "timeout",
                        "solved": solved,
                        "time_s": time_s,
                        "first_solution_s": time_s if solved else None,
                        "path_length": float(20 + rng.random()) if solved else None,
                        "min_clearance": float(0.3 + rng.random()) if solved else None,
                        "path": [base["start"], base["goal"]] if solved else None,
                        "cost_history": None,
                    }
                )
    return {"format": "spherebench-results/1", "settings": {}, "environment": {}, "worlds": worlds, "runs": runs}


def main() -> int:
    folder = Path(tempfile.mkdtemp(prefix="report-scale-"))
    results = folder / "results.json"
    write_atomic(results, json.dumps(synthetic_results()))
    began = time.perf_counter()
    child = subprocess.run(
        [sys.executable, "-m", "spherebench.benchmarks", "report", str(results), "--json", str(folder / "report.json")],
        capture_output=True,
        text=True,
    )
    elapsed = time.perf_counter() - began
    if child.returncode != 0:
        print(child.stderr, file=sys.stderr)
        return 1
    peak_mb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    records = WORLDS * len(PLANNERS) * RUNS
    print(
        f"bench report on {records:,} records ({WORLDS} worlds x {len(PLANNERS)} planners x {RUNS} runs, "
        f"{results.stat().st_size / 1e6:.0f} MB): {elapsed:.1f} s, peak memory {peak_mb:.0f} MB "
        f"(targets: under 10 s and 1 GB)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
