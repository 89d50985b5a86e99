"""``bench perf``: the speed suites of benchmarks/perf, side by side in one run."""

from __future__ import annotations

import argparse


def add_parser(subparsers) -> None:
    from benchmarks.perf.suite import add_arguments

    parser = subparsers.add_parser(
        "perf", help="measure speed and scale against the alternatives (run from a checkout)",
        description="Time the A* end to end and per expansion, its scaling, and OMPL from Python against C++; "
                    "print the ratios and write perf.json, perf.png and perf.log.")
    add_arguments(parser)
    parser.set_defaults(handler=main)


def main(args: argparse.Namespace) -> int:
    from benchmarks.perf.suite import main_with

    return main_with(args)
