"""``python -m spherebench.benchmarks.perf``: the speed suites (see benchmarks/perf/suite.py)."""

import os
import sys

# One BLAS thread: numpy's idle OpenBLAS workers spin and steal the second core from
# whatever is being timed (set before numpy is imported, for every method alike).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from spherebench.benchmarks.cli import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main(["perf", *sys.argv[1:]]))
