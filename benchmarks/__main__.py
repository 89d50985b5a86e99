import sys

from spherebench.benchmarks.cli import main

sys.exit(main())
