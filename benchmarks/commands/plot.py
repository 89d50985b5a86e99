"""``bench plot RESULTS --out FILE``: the picture of a benchmark from its results file.

One row per world: the world in 3D with every solved path, box plots of
time, path length and clearance per configuration, the best cost over time
when anytime planners recorded it, the share of runs solved by each time
(with its Wilson band) and median time against median length ratio (with
their intervals).  PNG, SVG or PDF, from the extension.
"""

from __future__ import annotations

import argparse

from spherebench.benchmarks.results.load import load_results
from spherebench.errors import UsageError, did_you_mean
from spherebench.files import check_writable


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "plot",
        help="draw a results file: paths in 3D and box plots per planner",
        description="Draw RESULTS (from bench run --json): per world, the paths in 3D, box plots of time, "
        "path length and clearance per configuration, the best cost over time of anytime planners, the share "
        "of runs solved by each time and median time against median length ratio.",
    )
    parser.add_argument("results", metavar="RESULTS", help="results file from bench run --json")
    parser.add_argument("--out", metavar="FILE", required=True, help="picture to write: .png, .svg or .pdf")
    parser.add_argument(
        "--size",
        metavar="WxH",
        default=None,
        help="size in pixels, e.g. 1800x1000 (default: 1800x1000 per world at 150 dpi, wider for many planners)",
    )
    parser.add_argument(
        "--worlds",
        metavar="NAMES",
        default=None,
        help="comma-separated world names to draw (default: every world in RESULTS)",
    )
    parser.set_defaults(handler=main)


def main(args: argparse.Namespace) -> int:
    from spherebench.plot import parse_size, plot_format, write_benchmark_plot

    plot_format(args.out, "--out")
    size = parse_size(args.size) if args.size is not None else None
    check_writable(args.out, "--out")
    results = load_results(args.results)
    worlds = results.worlds
    if args.worlds is not None:
        wanted = [n.strip() for n in args.worlds.split(",") if n.strip()]
        known = {w.name: w for w in worlds}
        for name in wanted:
            if name not in known:
                raise UsageError(
                    f"--worlds: {args.results} has no world {name!r}{did_you_mean(name, known)} "
                    f"(it has: {', '.join(known) or 'none'})"
                )
        worlds = [known[n] for n in wanted]
    if not worlds:
        raise UsageError(f"{args.results}: holds no worlds to draw")
    # heavy: scipy and statsmodels (the Wilson bands and bootstrap intervals)
    from spherebench.benchmarks.results import aggregate

    summaries = aggregate.plot_summaries(aggregate.prepare([results]))
    write_benchmark_plot(args.out, worlds, results.runs, size=size, summaries=summaries)
    return 0
