"""What one run of the speed suite is asked to do: its command-line options and the settings they make.

``add_arguments`` declares the options of ``python -m spherebench.benchmarks.perf`` and
``bench perf``; ``Settings`` is what the sections read (how many repeats,
which sections, where the files go); ``say`` is their progress line on
stderr.  Only the standard library is imported here, so ``bench`` can build
its parser without loading the suite.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path

SECTIONS = ("end_to_end", "throughput", "scale", "ompl", "vamp", "checker_scaling", "import")


@dataclass
class Settings:
    out: Path
    quick: bool = False
    big_alternatives: bool = False
    alternative_limit_s: float = 60.0
    sections: tuple = SECTIONS

    @property
    def repeats(self) -> int:
        return 7 if self.quick else 30

    @property
    def alternative_repeats(self) -> int:
        return 1 if self.quick else 2


def say(message: str) -> None:
    sys.stderr.write(message + "\n")
    sys.stderr.flush()


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--out",
        default="perf-results",
        metavar="DIR",
        help="where perf.json, perf.png and perf.log go (default: perf-results)",
    )
    parser.add_argument("--quick", action="store_true", help="fewer repetitions (a rough run in about a minute)")
    parser.add_argument(
        "--big-alternatives",
        action="store_true",
        help="also run the alternatives on the radius-100 arena (each capped at --alternative-limit)",
    )
    parser.add_argument(
        "--alternative-limit",
        type=float,
        default=60.0,
        metavar="SECONDS",
        help="time limit of each alternative on the big arena (default 60)",
    )
    parser.add_argument(
        "--only", default=None, metavar="SECTIONS", help="comma-separated subset of " + ",".join(SECTIONS)
    )
