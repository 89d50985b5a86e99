"""The ``bench`` command line: a thin argparse layer over pure functions.

Each subcommand lives in ``benchmarks/commands/<name>.py`` with two functions,
``add_parser(subparsers)`` and ``main(args) -> int``; this module only builds
the parser and turns the toolkit's own errors into one line: exit status 2 for bad input, 1 for a
benchmark that cannot run or go on (``InfrastructureError``: a worker that cannot start, a lost cluster).
"""

from __future__ import annotations

import argparse
import importlib
import re
import sys
import warnings
from collections.abc import Mapping

from spherebench.errors import InfrastructureError, SpherebenchError, SpherebenchWarning, did_you_mean

# What each exit status of ``bench`` means (docs/running.md shows this table, generated from it)
EXIT_STATUSES = {
    0: "the command did what it was asked. For `bench run`: no run ended in `error`; a planner that finds "
    "no path (`timeout`, `infeasible`) is a result, not a failure",
    1: "`bench run` ran but some run ended in `error`: the table and every output file are still written, "
    "and stderr gets one line per planner with the count of errors and the first message. Also 1 when the "
    "benchmark could not run or go on (a worker process that cannot start or import what it needs, a lost "
    "Dask scheduler, a batch whose workers all died): one line naming the cause (`WorkerStartError` or "
    "`InfrastructureError`); runs that never ran are not recorded, the finished ones are kept in the "
    "journal, and the same command with `--resume` runs the rest",
    2: "bad input: an unreadable or invalid world, an unknown planner or parameter, a bad option, an output "
    "file that cannot be written. One line naming the file and the field (for a file that is not JSON, also "
    "its line with a caret and a hint), no traceback, before any planning, and no result file written",
    130: "interrupted with Ctrl-C: the runs that finished are written (to `--json FILE` with "
    '`"interrupted": {"runs_not_finished": N}`); `--resume` finishes the rest',
}
BAD_INPUT, CANNOT_RUN, INTERRUPTED = 2, 1, 130

# subcommand modules, in the order ``bench --help`` lists them
COMMANDS = (
    "run",
    "planners",
    "worlds",
    "generate",
    "reference",
    "paper",
    "report",
    "export",
    "plot",
    "import",
    "perf",
)
# the module of a subcommand whose name is a Python keyword
MODULES = {"import": "importing"}


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line (and exit status 2), not a usage block, and a mistyped
    subcommand, choice or option gets the closest valid names."""

    commands: Mapping[str, argparse.ArgumentParser]  # each subcommand's parser, by name (set by build_parser)

    def error(self, message: str):  # type: ignore[override]
        self.exit(BAD_INPUT, f"{self.prog}: error: {self._with_suggestions(message)} (see {self.prog} --help)\n")

    def _with_suggestions(self, message: str) -> str:
        choice = re.search(r"invalid choice: '(.*)' \(choose from (.*)\)$", message)
        if choice:
            found = did_you_mean(choice.group(1), re.findall(r"'([^']*)'", choice.group(2)))
            head = message[: choice.start()]
            return f"{head}invalid choice: {choice.group(1)!r}{found}; choose from {choice.group(2)}"
        return message + self._option_suggestion(message)

    def _option_suggestion(self, message: str) -> str:
        if message.startswith("unrecognized arguments: "):
            options = [o for action in self._actions for o in action.option_strings if o.startswith("--")]
            words = message.removeprefix("unrecognized arguments: ").split()
            for word in words:
                if word.startswith("-"):
                    found = did_you_mean(word.partition("=")[0], options)
                    if found:
                        return found
        return ""


def version_line() -> str:
    """``spherebench X.Y.Z (compiled core)``, or ``(pure-Python core)`` without it."""
    from spherebench.validity import CORE_NAME
    from spherebench.version import __version__

    return f"spherebench {__version__} ({CORE_NAME})"


def build_parser() -> _Parser:
    parser = _Parser(
        prog="bench", description="Spherebench: the paper's modified A* against OMPL's planners in 3D sphere worlds."
    )
    parser.add_argument(
        "--version", action="version", version=version_line(), help="print the version and which core is in use"
    )
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    subparsers.required = True
    for name in COMMANDS:
        module = importlib.import_module(f"spherebench.benchmarks.commands.{MODULES.get(name, name)}")
        module.add_parser(subparsers)
    parser.commands = subparsers.choices
    return parser


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    # the toolkit's own warnings are for the user: one line, no source location
    if issubclass(category, SpherebenchWarning):
        text = str(message).replace("\r", "\\r").replace("\n", "\\n")
        sys.stderr.write(f"warning: {text}\n")
    else:
        _python_show_warning(message, category, filename, lineno, file, line)


_python_show_warning = warnings.showwarning


def main(argv: list[str] | None = None) -> int:
    with warnings.catch_warnings():
        warnings.showwarning = _show_warning
        return _main(argv)


def _main(argv: list[str] | None) -> int:
    parser = build_parser()
    args, unknown = parser.parse_known_args(argv)
    if unknown:
        # refused by the subcommand's own parser, which knows the options a mistyped one may mean
        parser.commands[args.command].error(f"unrecognized arguments: {' '.join(unknown)}")
    try:
        return int(args.handler(args) or 0)
    except SpherebenchError as error:
        # one line, whatever the message holds; bad input is 2, a benchmark that cannot run is 1
        text = str(error).replace("\r", "\\r").replace("\n", "\\n")
        sys.stderr.write(f"{type(error).__name__}: {text}\n")
        for line in error.detail:  # what shows the mistake, e.g. a JSON file's line with a caret under it
            sys.stderr.write(line.replace("\r", "\\r").replace("\n", "\\n") + "\n")
        return CANNOT_RUN if isinstance(error, InfrastructureError) else BAD_INPUT
    except BrokenPipeError:
        return 0  # e.g. `bench run ... | head`
    except KeyboardInterrupt:
        sys.stderr.write("interrupted\n")
        return INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
