"""``bench perf``: the speed suites of benchmarks/perf, side by side in one run.

The suite lives in the repository, not in the installed package (it needs the
checkout's worlds, C++ harness and optional alternatives): from a checkout,
``bench perf`` and ``python -m spherebench.benchmarks.perf`` run it; in an installed
package without ``spherebench.benchmarks.perf``, ``bench perf`` says so in one line and
exits with status 2.  Building the parser imports only the suite's options
(``spherebench.benchmarks.perf.options``, standard library only), never the suite.
"""

from __future__ import annotations

import argparse

from spherebench.errors import UsageError

ABSENT = "bench perf runs from a checkout of the repository: python -m spherebench.benchmarks.perf"


def _suite_options():
    """``spherebench.benchmarks.perf.options.add_arguments``, or None when the speed suite is not installed."""
    try:
        from spherebench.benchmarks.perf.options import add_arguments
    except ModuleNotFoundError as error:
        if error.name in ("spherebench.benchmarks.perf", "spherebench.benchmarks.perf.options"):
            return None
        raise  # something the suite needs is missing: say so
    return add_arguments


def add_parser(subparsers) -> None:
    add_arguments = _suite_options()
    description = (
        "Time the A* end to end and per expansion, its scaling, and OMPL from Python against C++; "
        "print the ratios and write perf.json, perf.png and perf.log."
    )
    help_text = "measure speed and scale against the alternatives (run from a checkout)"
    if add_arguments is None:
        # any arguments at all, so that the one-line answer below is what the user sees
        parser = subparsers.add_parser(
            "perf", help=help_text, description=description, prefix_chars="\0", add_help=False
        )
        parser.add_argument("arguments", nargs="*", help=argparse.SUPPRESS)
        parser.set_defaults(handler=absent)
        return
    parser = subparsers.add_parser("perf", help=help_text, description=description)
    add_arguments(parser)
    parser.set_defaults(handler=main)


def absent(args: argparse.Namespace) -> int:
    raise UsageError(ABSENT)


def main(args: argparse.Namespace) -> int:
    from spherebench.benchmarks.perf.suite import main_with

    return main_with(args)
