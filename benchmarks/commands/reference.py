"""``bench reference WORLD...``: find each world's shortest valid path and store its length in the file."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from spherebench.benchmarks.commands import arguments as options
from spherebench.benchmarks.present.formats import columns, write_stdout
from spherebench.benchmarks.running.specs import WorldEntry
from spherebench.benchmarks.worlds.reference import REFERENCE_PLANNERS, find_reference, with_reference
from spherebench.errors import UsageError
from spherebench.files import check_writable, write_atomic
from spherebench.world import load_world, start_to_goal


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "reference",
        help="store each world's reference length (the shortest valid path found) in its file",
        description="Run " + ", ".join(REFERENCE_PLANNERS) + " (the sampling planners followed by OMPL's "
        "simplifier) on each world, keep the shortest re-proven path, and write its length into the "
        'world file as the key "reference", changing nothing else in the file. bench run and bench '
        "report then measure every planner's length against it. It is an upper bound on the true "
        "shortest length.",
    )
    parser.add_argument("worlds", nargs="+", metavar="WORLD", help="world files to update (JSON)")
    parser.add_argument(
        "--time-limit",
        type=options.positive_float,
        default=5.0,
        metavar="SECONDS",
        help="time limit of each planner's run (default 5)",
    )
    parser.add_argument("--seed", type=options.positive_int, default=1, help="seed of the runs (default 1)")
    parser.set_defaults(handler=main)


def main(args: argparse.Namespace) -> int:
    entries: list[WorldEntry] = []
    files: dict[str, str] = {}  # world name -> the file to write its reference into
    for argument in args.worlds:
        path = Path(argument)
        if not path.is_file():
            raise UsageError(
                f"{argument}: no such world file (bench reference writes into the file, so a bundled "
                "world's name will not do: copy it first)"
            )
        check_writable(path, "WORLD")
        entry = WorldEntry(load_world(path), argument)
        entries.append(entry)
        files[entry.world.name] = argument
    rows = [("world", "reference length", "found by")]
    for entry in entries:
        if start_to_goal(entry.world) <= entry.world.goal_tolerance:
            sys.stderr.write(
                f"note: {entry.file}: the start is at the goal, no reference is needed; the file is left as it was\n"
            )
            rows.append((entry.world.name, "-", "-"))
            continue
        reference = find_reference(entry, time_limit_s=args.time_limit, seed=args.seed)
        if reference is None:
            sys.stderr.write(f"note: {entry.file}: no planner found a path; the file is left as it was\n")
            rows.append((entry.world.name, "-", "-"))
            continue
        file = files[entry.world.name]
        text = Path(file).read_text(encoding="utf-8")
        write_atomic(file, with_reference(text, reference, file))
        rows.append((entry.world.name, f"{reference.length:.6g}", reference.planner))
    write_stdout(columns(rows, left=1))
    return 0
