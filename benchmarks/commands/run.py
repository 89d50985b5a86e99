"""``bench run WORLD [WORLD...]``: every planner on every world, side by side."""

from __future__ import annotations

import argparse
import sys
import time
from datetime import datetime

from benchmarks import options, report
from benchmarks import outputs as extra_outputs
from benchmarks.progress import ProgressBar, wanted
from benchmarks.runner import DEFAULT_PLANNERS, plan_runs, run_benchmark
from toolkit.files import check_writable, write_atomic


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "run", help="benchmark planners on world files",
        description="Run each planner --runs times on each world and print a comparison table.")
    parser.add_argument("worlds", nargs="+", metavar="WORLD", help="world files (JSON, see CONTRACTS.md)")
    parser.add_argument("--planners", default=None,
                        help=f"comma-separated planner names, or 'all' (default: {','.join(DEFAULT_PLANNERS)})")
    parser.add_argument("--runs", type=options.positive_int, default=10, help="runs per planner and world (default 10)")
    parser.add_argument("--time-limit", type=options.positive_float, default=1.0, metavar="SECONDS",
                        help="time limit of each run in seconds (default 1)")
    parser.add_argument("--seed", type=options.positive_int, default=1,
                        help="seed of run 0; run r uses seed+r (default 1)")
    parser.add_argument("--jobs", type=options.positive_int, default=1, help="runs at once, each in its own process (default 1)")
    parser.add_argument("--param", action="append", metavar="PLANNER.NAME=VALUE",
                        help="set a planner parameter, e.g. astar.step=0.25 (repeatable; overrides the world file)")
    parser.add_argument("--json", metavar="FILE", help="write the results file (spherebench-results/1)")
    parser.add_argument("--csv", metavar="FILE", help="write one CSV row per run")
    extra_outputs.add_arguments(parser)
    parser.add_argument("--quiet", action="store_true", help="no progress bar (it is also off when stderr is not a terminal)")
    parser.set_defaults(handler=main)


def main(args: argparse.Namespace) -> int:
    # Everything that can be refused is refused before the first run.
    worlds = options.load_worlds(args.worlds)
    planners = options.parse_planner_list(args.planners, DEFAULT_PLANNERS)
    overrides = options.parse_param_overrides(args.param)
    options.check_planner_params(worlds, planners, overrides)
    outputs = {"--json": args.json, "--csv": args.csv}
    for flag, path in outputs.items():
        if path:
            check_writable(path, flag)
    extra = extra_outputs.plan_outputs(mesh=args.mesh, picture=args.plot, log=args.ompl_log,
                                 world_names=[e.world.name for e in worlds])

    order = [(s.world.world.name, s.planner) for s in plan_runs(worlds, planners, runs=args.runs, seed=args.seed)]
    started, clock = datetime.now(), time.monotonic()
    with ProgressBar(order, enabled=wanted(sys.stderr, quiet=args.quiet)) as progress:
        result = run_benchmark(worlds, planners, runs=args.runs, time_limit_s=args.time_limit, seed=args.seed,
                               jobs=args.jobs, overrides=overrides, on_record=progress.update)
    total_time_s = time.monotonic() - clock
    settings = {"runs": args.runs, "time_limit_s": args.time_limit, "seed": args.seed, "planners": planners,
                "jobs": args.jobs, "overrides": overrides}
    document = report.results_document(result.records, worlds, settings,
                                       interrupted=result.interrupted, not_run=result.not_run)
    if args.json:
        write_atomic(args.json, report.results_json(document))
    if args.csv:
        write_atomic(args.csv, report.results_csv(result.records))
    extra_outputs.write_outputs(extra, document, [e.world for e in worlds], started=started, total_time_s=total_time_s)
    if not args.quiet:
        for path in extra.derived():
            sys.stderr.write(f"wrote {path}\n")
    report.write_stdout(report.comparison_table(result.records))
    if result.interrupted:
        sys.stderr.write(f"interrupted: {len(result.records)} runs finished and kept, {result.not_run} not run\n")
        return 130
    return 0
