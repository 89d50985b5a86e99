"""``bench paper``: the paper's Table 1 (F against F* on its six scenarios), reproduced here."""

from __future__ import annotations

import argparse
import json
import sys

from spherebench.benchmarks.commands import arguments as options
from spherebench.benchmarks.commands.run import safety_warnings
from spherebench.benchmarks.paper import table1 as paper
from spherebench.benchmarks.results.machine import environment
from spherebench.errors import UsageError
from spherebench.files import check_writable, write_atomic

DEFAULT_SWEEP = ",".join(f"{w:g}" for w in paper.SWEEP_WEIGHTS)


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "paper",
        help="reproduce the paper's Table 1: F against F* on its six scenarios",
        description="Run astar-w1 (the original F) and astar (the paper's F*) on the worlds that model the "
        "paper's Fig. 1(a)-(c) and 2(a)-(c), print them beside the paper's Table 1 and judge "
        "the paper's claims.",
    )
    parser.add_argument(
        "--repeats",
        type=options.positive_int,
        default=paper.DEFAULT_REPEATS,
        help=f"runs per planner and world; the time is their median (default {paper.DEFAULT_REPEATS})",
    )
    parser.add_argument("--markdown", metavar="FILE", help="write the report (table, claims, sweep) as Markdown")
    parser.add_argument("--json", metavar="FILE", help="write the rows as JSON: a list, one row per figure")
    parser.add_argument(
        "--sweep",
        nargs="?",
        const=DEFAULT_SWEEP,
        default=None,
        metavar="WEIGHTS",
        help=f"also run astar at each weight (comma-separated, default {DEFAULT_SWEEP}) "
        "and show expansions and path length against the weight",
    )
    parser.add_argument(
        "--figures", default=None, metavar="LIST", help="only these figures, e.g. 1-a,2-c (default: all six)"
    )
    parser.add_argument(
        "--worlds",
        default=None,
        metavar="DIR",
        help="folder holding single, multi, crowded, cup, wall and pocket.json (default: the bundled worlds)",
    )
    parser.add_argument(
        "--time-limit",
        type=options.positive_float,
        default=paper.DEFAULT_TIME_LIMIT_S,
        metavar="SECONDS",
        help=f"time limit of each run (default {paper.DEFAULT_TIME_LIMIT_S:g})",
    )
    parser.set_defaults(handler=main)


def parse_weights(text: str) -> list[float]:
    """``1,1.5,2`` into weights >= 1 (UsageError otherwise)."""
    weights = []
    for item in (t.strip() for t in text.split(",")):
        try:
            weight = float(item)
        except ValueError:
            raise UsageError(f"--sweep: expected comma-separated numbers, got {item!r}") from None
        if not (1 <= weight < float("inf")):
            raise UsageError(f"--sweep: a weight must be a finite number >= 1, got {item!r}")
        weights.append(weight)
    return weights


def main(args: argparse.Namespace) -> int:
    # Everything that can be refused is refused before the first run.
    figures = paper.select_figures(args.figures)
    weights = parse_weights(args.sweep) if args.sweep is not None else None
    for flag, path in {"--markdown": args.markdown, "--json": args.json}.items():
        if path:
            check_writable(path, flag)
    worlds_dir = args.worlds or paper.default_worlds_dir()
    cases = paper.load_cases(worlds_dir, figures)
    planners = [planner for _, planner in paper.EVALUATIONS]
    for line in safety_warnings([case.entry for case in cases], planners):
        sys.stderr.write(line + "\n")

    progress = sys.stderr.isatty()

    def on_row(row) -> None:
        if progress:
            sys.stderr.write(
                f"{row['figure']} {row['world']}: F {row['F']['time_s']:.3g} s, F* {row['F*']['time_s']:.3g} s\n"
            )

    rows = paper.paper_rows(cases, repeats=args.repeats, time_limit_s=args.time_limit, on_row=on_row)
    sweep = paper.weight_sweep(cases, weights, time_limit_s=args.time_limit) if weights else None
    claims = paper.check_claims(rows)
    text = paper.report_markdown(rows, claims, repeats=args.repeats, cpu=environment()["cpu"], sweep=sweep)
    if args.json:
        write_atomic(args.json, json.dumps(rows, indent=1, allow_nan=False) + "\n")
    if args.markdown:
        write_atomic(args.markdown, text)
    sys.stdout.write(text)
    return 0
