"""``bench report RESULTS.json ...``: statistics over one or more results files."""

from __future__ import annotations

import argparse
import sys

from spherebench.benchmarks.present import report_tables as report_text
from spherebench.benchmarks.present.formats import write_stdout
from spherebench.benchmarks.results.load import load_results
from spherebench.files import check_writable, write_atomic


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "report",
        help="aggregate results files: success, times and lengths with intervals, tests",
        description="Group the runs of one or more results files (bench run --json) by family and configuration "
        "(never pooling runs of different settings or worlds), and by world: success rate with its 95% Wilson "
        "interval, median times and length ratio with 95% bootstrap intervals, median clearance, and a test of "
        "every configuration against --against (Wilcoxon over a family's worlds, Mann-Whitney over one world's "
        "runs; docs/statistics.md).",
    )
    parser.add_argument("results", nargs="+", metavar="RESULTS", help="results files (spherebench-results/1)")
    parser.add_argument(
        "--against",
        default=None,
        metavar="CONFIG",
        help="the reference configuration (or planner) of the comparisons (default astar)",
    )
    parser.add_argument(
        "--dedupe",
        action="store_true",
        help="keep one copy of a run given twice (same world, configuration, seed and time limit) instead of "
        "refusing; says how many were dropped",
    )
    parser.add_argument("--markdown", metavar="FILE", help="also write the report as Markdown")
    parser.add_argument("--json", metavar="FILE", help="also write the report as JSON (spherebench-report/1)")
    parser.add_argument(
        "--html",
        metavar="FILE",
        help="also write the report as one self-contained HTML page: the tables, charts and an interactive "
        "3D view of every world with its paths (works offline, docs/report.md)",
    )
    parser.set_defaults(handler=main)


def main(args: argparse.Namespace) -> int:
    outputs = {"--markdown": args.markdown, "--json": args.json, "--html": args.html}
    for flag, path in outputs.items():
        if path:
            check_writable(path, flag)
    # heavy: scipy and statsmodels take a second, which bench --help need not wait for
    from spherebench.benchmarks.results import aggregate

    results = [load_results(path) for path in args.results]
    prepared = aggregate.prepare(results, dedupe=args.dedupe)
    document = aggregate.report_document(results, against=args.against, prepared=prepared)
    if args.json:
        write_atomic(args.json, aggregate.report_json(document))
    if args.markdown:
        write_atomic(args.markdown, report_text.markdown(document))
    if args.html:
        from spherebench.benchmarks.present.html import page as html_report  # heavy: plotly takes a moment to import

        html_report.write_html_report(args.html, results, document=document, prepared=prepared)
    write_stdout(report_text.terminal_tables(document))
    for note in document["notes"]:
        sys.stderr.write(note + "\n")
    return 0
