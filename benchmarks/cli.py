"""The ``bench`` command line: a thin argparse layer over pure functions.

Each subcommand lives in ``benchmarks/commands/<name>.py`` with two functions,
``add_parser(subparsers)`` and ``main(args) -> int``; this module only builds
the parser and turns the toolkit's own errors into one line: exit status 2 for bad input, 1 for a
benchmark that cannot run or go on (``InfrastructureError``: a worker that cannot start, a lost cluster).
"""

from __future__ import annotations

import argparse
import importlib
import sys

from spherebench.errors import InfrastructureError, SpherebenchError

# subcommand modules, in the order ``bench --help`` lists them
COMMANDS = ("run", "planners", "worlds", "generate", "reference", "paper", "report", "export", "plot", "perf")


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line (and exit status 2), not a usage block."""

    def error(self, message: str):  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="bench", description="Spherebench: the paper's modified A* against OMPL's planners in 3D sphere worlds."
    )
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    subparsers.required = True
    for name in COMMANDS:
        module = importlib.import_module(f"spherebench.benchmarks.commands.{name}")
        module.add_parser(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.handler(args) or 0)
    except SpherebenchError as error:
        # one line, whatever the message holds; bad input is 2, a benchmark that cannot run is 1
        text = str(error).replace("\r", "\\r").replace("\n", "\\n")
        sys.stderr.write(f"{type(error).__name__}: {text}\n")
        return 1 if isinstance(error, InfrastructureError) else 2
    except BrokenPipeError:
        return 0  # e.g. `bench run ... | head`
    except KeyboardInterrupt:
        sys.stderr.write("interrupted\n")
        return 130


if __name__ == "__main__":
    sys.exit(main())
