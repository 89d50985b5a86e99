"""``bench run WORLD [WORLD...]``: every planner on every world, side by side."""

from __future__ import annotations

import argparse
import sys
import time
from datetime import datetime

from benchmarks import journal, options, report
from benchmarks import outputs as extra_outputs
from benchmarks.progress import ProgressBar, wanted
from benchmarks.runner import (DEFAULT_PLANNERS, SimplifyOptions, WorldEntry, objective_spec, plan_runs,
                               planner_params, run_benchmark)
from planners.astar import ModifiedAStar, safety_condition_violations
from toolkit.errors import UsageError
from toolkit.files import check_writable, write_atomic
from toolkit.planner import make_planner
from toolkit.validity import COMPILED, MISSING_CORE_NOTE


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "run", help="benchmark planners on world files",
        description="Run each planner --runs times on each world and print a comparison table.")
    parser.add_argument("worlds", nargs="+", metavar="WORLD", help="world files (JSON, see docs/world-format.md), or bundled worlds' names (bench worlds)")
    parser.add_argument("--planners", default=None,
                        help=f"comma-separated planner names, or 'all' (default: {','.join(DEFAULT_PLANNERS)})")
    parser.add_argument("--runs", type=options.positive_int, default=10, help="runs per planner and world (default 10)")
    parser.add_argument("--time-limit", type=options.positive_float, default=1.0, metavar="SECONDS",
                        help="time limit of each run in seconds (default 1)")
    parser.add_argument("--seed", type=options.positive_int, default=1,
                        help="seed of run 0; run r uses seed+r (default 1)")
    parser.add_argument("--iterations", type=options.positive_int, default=None, metavar="N",
                        help="anytime planners stop improving after N more iterations (or at the time limit): "
                             "makes their paths reproducible for a seed; PRM and PRM* are multi-threaded and "
                             "keep using the time limit")
    parser.add_argument("--jobs", type=options.positive_int, default=1, help="runs at once, each in its own process (default 1)")
    parser.add_argument("--param", action="append", metavar="PLANNER.NAME=VALUE",
                        help="set a planner parameter, e.g. astar.step=0.25 (repeatable; overrides the world file)")
    parser.add_argument("--objective", choices=("length", "clearance"), default=None,
                        help="what optimizing planners optimize: path length (default) or minimum clearance; "
                             "the A* and planners that stop at their first path ignore it")
    parser.add_argument("--simplify", action="store_true",
                        help="run OMPL's PathSimplifier on every planner's path (the A*'s too) and report raw and "
                             "simplified length and clearance")
    parser.add_argument("--smooth", action="store_true", help="with --simplify: add B-spline smoothing")
    parser.add_argument("--json", metavar="FILE", help="write the results file (spherebench-results/1)")
    parser.add_argument("--csv", metavar="FILE", help="write one CSV row per run")
    parser.add_argument("--resume", action="store_true",
                        help="continue an interrupted benchmark: skip the runs already in --json FILE (or its journal)")
    extra_outputs.add_arguments(parser)
    parser.add_argument("--quiet", action="store_true", help="no progress bar (it is also off when stderr is not a terminal)")
    parser.set_defaults(handler=main)


def main(args: argparse.Namespace) -> int:
    # Everything that can be refused is refused before the first run.
    worlds = options.load_worlds(args.worlds)
    planners = options.parse_planner_list(args.planners, DEFAULT_PLANNERS)
    overrides = options.parse_param_overrides(args.param)
    options.check_planner_params(worlds, planners, overrides)
    if args.smooth and not args.simplify:
        raise UsageError("--smooth: only with --simplify")
    simplify = SimplifyOptions(smooth=args.smooth) if args.simplify else None
    if args.objective is not None:
        _note_objective(planners, args.objective)
    threaded = [name for name in planners if name in ("prm", "prmstar")]
    if args.iterations is not None and threaded:
        sys.stderr.write(f"--iterations: {', '.join(threaded)} grow their roadmap in a second thread and keep "
                         "using the time limit; their paths are not reproducible\n")
    outputs = {"--json": args.json, "--csv": args.csv}
    for flag, path in outputs.items():
        if path:
            check_writable(path, flag)
    extra = extra_outputs.plan_outputs(mesh=args.mesh, picture=args.plot, log=args.ompl_log,
                                 world_names=[e.world.name for e in worlds])

    if args.resume and not args.json:
        raise UsageError("--resume needs --json FILE: the results file (or its journal) to continue")
    for line in safety_warnings(worlds, planners, overrides):
        sys.stderr.write(line + "\n")
    if not COMPILED:
        sys.stderr.write(MISSING_CORE_NOTE + "\n")
    settings = {"runs": args.runs, "time_limit_s": args.time_limit, "seed": args.seed, "planners": planners,
                "jobs": args.jobs, "iterations": args.iterations, "overrides": overrides,
                "objective": args.objective or "length",
                "simplify": None if simplify is None else {"smooth": simplify.smooth}}
    previous = journal.finished_runs(args.json, settings) if args.resume else []
    skip = {journal.run_key(r) for r in previous}
    log = None
    if args.json:
        log = journal.Journal(journal.journal_path(args.json), settings,
                              [{"name": e.world.name, "file": e.file} for e in worlds], previous)

    def on_record(record, done, total):
        if log is not None:
            log.append(record)
        progress.update(record, done, total)

    order = [(s.world.world.name, s.planner)
             for s in plan_runs(worlds, planners, runs=args.runs, seed=args.seed) if s.key not in skip]
    saved = False
    try:
        started, clock = datetime.now(), time.monotonic()
        with ProgressBar(order, enabled=wanted(sys.stderr, quiet=args.quiet)) as progress:
            result = run_benchmark(worlds, planners, runs=args.runs, time_limit_s=args.time_limit, seed=args.seed,
                                   jobs=args.jobs, overrides=overrides, objective=args.objective,
                                   simplify=simplify, iterations=args.iterations, skip=skip,
                                   on_record=on_record)
        total_time_s = time.monotonic() - clock
        records = _in_plan_order(previous + result.records, worlds, planners)
        document = report.results_document(records, worlds, settings,
                                           interrupted=result.interrupted, not_run=result.not_run)
        if args.json:
            write_atomic(args.json, report.results_json(document))
            saved = True
        if args.csv:
            write_atomic(args.csv, report.results_csv(records))
        extra_outputs.write_outputs(extra, document, [e.world for e in worlds], started=started,
                                    total_time_s=total_time_s)
    finally:
        if log is not None:
            # the results file now holds every finished run; the journal is only needed after a crash
            log.close(remove=saved)
    if not args.quiet:
        for path in extra.derived():
            sys.stderr.write(f"wrote {path}\n")
    report.write_stdout(report.comparison_table(records))
    if simplify is not None:
        report.write_stdout("\n" + simplification_table(records))
    for note in report.unsolved_notes(records):
        sys.stderr.write(note + "\n")
    errors = report.error_lines(records)
    for line in errors:
        sys.stderr.write(line + "\n")
    if previous:
        sys.stderr.write(f"resumed: {len(previous)} runs reused from {args.json}, {len(result.records)} run now\n")
    if result.interrupted:
        kept = f" and kept in {args.json}" if args.json else ""
        sys.stderr.write(f"interrupted: {len(records)} runs finished{kept}; {result.not_run} not run"
                         f"{' (rerun with --resume to finish)' if args.json else ''}\n")
        return 130
    return 1 if errors else 0


def _in_plan_order(records: list[dict], worlds, planners: list[str]) -> list[dict]:
    world_rank = {e.world.name: i for i, e in enumerate(worlds)}
    planner_rank = {name: i for i, name in enumerate(planners)}
    return sorted(records, key=lambda r: (world_rank.get(r["world"], len(world_rank)),
                                          planner_rank.get(r["planner"], len(planner_rank)), r["run"]))


def safety_warnings(worlds: list[WorldEntry], planners: list[str], overrides=None) -> list[str]:
    """One ``warning:`` line per world, A* step and obstacle with radius + rim < step (the paper's condition).

    Only the A* planners are concerned; planners sharing a step share the line.
    """
    lines = []
    for entry in worlds:
        by_step: dict[float, list[str]] = {}
        for name in planners:
            planner = make_planner(name, **planner_params(entry.world, name, overrides))
            if isinstance(planner, ModifiedAStar):
                by_step.setdefault(planner.get_params()["step"], []).append(name)
        for step, names in by_step.items():
            where = entry.file or entry.world.name
            lines += [f"warning: {where}: {', '.join(names)}: {message}"
                      for message in safety_condition_violations(entry.world, step)]
    return lines


def _note_objective(planners: list[str], objective: str) -> None:
    """Say on stderr which planners do not optimize ``objective`` (they are still run)."""
    ignoring = [name for name in planners if objective_spec(name) is None]
    length_only = [name for name in planners if name not in ignoring
                   and objective not in getattr(objective_spec(name), "choices", (objective,))]
    if ignoring:
        sys.stderr.write(f"--objective {objective}: {', '.join(ignoring)} optimize no objective (ignored)\n")
    if length_only:
        sys.stderr.write(f"--objective {objective}: {', '.join(length_only)} optimize length only "
                         "(see bench planners)\n")


def simplification_table(records: list[dict]) -> str:
    """Medians over solved runs of raw against simplified length and clearance, and the time it took."""
    import statistics

    def median(values):
        values = [v for v in values if v is not None]
        return f"{statistics.median(values):.4g}" if values else "-"

    groups: dict[tuple[str, str], list[dict]] = {}
    for record in records:
        if record["solved"]:
            groups.setdefault((record["world"], record["planner"]), []).append(record)
    lines = [("world", "planner", "simplified", "length raw", "length simpl", "clearance raw", "clearance simpl",
              "simplify ms")]
    for (world, planner), group in groups.items():
        done = [r for r in group if r.get("simplified_path_length") is not None]
        lines.append((world, planner, f"{len(done)}/{len(group)}", median(r["path_length"] for r in group),
                      median(r["simplified_path_length"] for r in done), median(r["min_clearance"] for r in group),
                      median(r["simplified_min_clearance"] for r in done),
                      median((r["simplify_time_s"] or 0) * 1000 for r in done)))
    return report.columns(lines, left=2)
