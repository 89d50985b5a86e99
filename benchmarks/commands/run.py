"""``bench run WORLD [WORLD...]``: every planner (or named configuration) on every world, side by side."""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from datetime import datetime
from pathlib import Path
from typing import Any

from spherebench.benchmarks.commands import arguments as options
from spherebench.benchmarks.present import outputs as extra_outputs
from spherebench.benchmarks.present.formats import columns, write_stdout
from spherebench.benchmarks.present.progress import ProgressBar, wanted
from spherebench.benchmarks.present.run_table import comparison_table, error_lines, unsolved_notes
from spherebench.benchmarks.results.write import results_csv, results_document, results_json
from spherebench.benchmarks.running import configs as named
from spherebench.benchmarks.running import experiment as experiments
from spherebench.benchmarks.running import journal
from spherebench.benchmarks.running.cluster import connect as connect_cluster
from spherebench.benchmarks.running.runner import run_benchmark
from spherebench.benchmarks.running.sensing import runs as sensing_mode
from spherebench.benchmarks.running.sensing.robot import SensingOptions
from spherebench.benchmarks.running.simplify import SimplifyOptions
from spherebench.benchmarks.running.specs import (
    DEFAULT_PLANNERS,
    Config,
    WorldEntry,
    check_run_options,
    objective_spec,
    plan_runs,
    planner_params,
)
from spherebench.errors import InfrastructureError, UsageError
from spherebench.files import check_writable, format_of, write_atomic
from spherebench.planner import Problem, make_planner
from spherebench.validity import COMPILED, CORE_NAME, MISSING_CORE_NOTE
from spherebench.version import __version__


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "run",
        help="benchmark planners on world files",
        description="Run each planner --runs times on each world and print a comparison table.",
    )
    parser.add_argument(
        "worlds",
        nargs="+",
        metavar="WORLD",
        help="world files (JSON, see docs/world-format.md), folders of them, or bundled worlds' names "
        "(bench worlds); or one experiment file (EXPERIMENT.toml, docs/experiments.md), or one results file "
        "to run its recorded experiment again",
    )
    parser.add_argument(
        "--planners",
        default=None,
        help="comma-separated planner or configuration names, or 'all' (default: the --config and --sweep "
        f"configurations, else {','.join(DEFAULT_PLANNERS)})",
    )
    parser.add_argument(
        "--config",
        action="append",
        metavar="NAME=PLANNER[:KEY=VALUE,...]",
        help="name a configuration: a planner with parameters of its own, e.g. fine=astar:step=0.25 "
        "(repeatable; use the name in --planners)",
    )
    parser.add_argument(
        "--sweep",
        action="append",
        metavar="PLANNER.KEY=V1,V2,...",
        help="one configuration per value, named PLANNER[KEY=V], e.g. rrtstar.range=0.5,1,2 (repeatable; "
        "in --planners, PLANNER stands for all of them)",
    )
    parser.add_argument("--runs", type=options.positive_int, default=10, help="runs per planner and world (default 10)")
    parser.add_argument(
        "--time-limit",
        type=options.positive_float,
        default=1.0,
        metavar="SECONDS",
        help="time limit of each run in seconds (default 1)",
    )
    parser.add_argument(
        "--seed", type=options.positive_int, default=1, help="seed of run 0; run r uses seed+r (default 1)"
    )
    parser.add_argument(
        "--iterations",
        type=options.positive_int,
        default=None,
        metavar="N",
        help="anytime planners stop improving after N more iterations (or at the time limit): "
        "makes their paths reproducible for a seed; PRM and PRM* are multi-threaded and "
        "keep using the time limit",
    )
    parser.add_argument(
        "--jobs", type=options.positive_int, default=1, help="runs at once, in that many worker processes (default 1)"
    )
    parser.add_argument(
        "--param",
        action="append",
        metavar="PLANNER.NAME=VALUE",
        help="set a planner parameter, e.g. astar.step=0.25 (repeatable; overrides the world file)",
    )
    parser.add_argument(
        "--memory-limit",
        type=options.positive_int,
        default=None,
        metavar="MB",
        help="memory cap of every lattice planner's search in MiB (their parameter memory_limit_mb, default "
        "2048); a search that reaches it ends with status error. --param PLANNER.memory_limit_mb=... wins",
    )
    parser.add_argument(
        "--objective",
        choices=("length", "clearance"),
        default=None,
        help="what optimizing planners optimize: path length (default) or minimum clearance; "
        "the A* and planners that stop at their first path ignore it",
    )
    parser.add_argument(
        "--simplify",
        action="store_true",
        help="run OMPL's PathSimplifier on every planner's path (the A*'s too) and report raw and "
        "simplified length and clearance",
    )
    parser.add_argument("--smooth", action="store_true", help="with --simplify: add B-spline smoothing")
    parser.add_argument(
        "--sensing",
        type=options.positive_float,
        default=None,
        metavar="R",
        help="unknown environment: the robot knows only the boundary, learns each obstacle within R of its "
        "grown surface, moves at most R/2 between looks and replans when its path is blocked; the record's "
        "path is the travelled path (docs/sensing.md)",
    )
    parser.add_argument("--json", metavar="FILE", help="write the results file (spherebench-results/1)")
    parser.add_argument("--csv", metavar="FILE", help="write one CSV row per run")
    parser.add_argument(
        "--report",
        metavar="FILE.html",
        help="write the report of the run's results (bench report --html) as one self-contained HTML page",
    )
    parser.add_argument(
        "--resume",
        action="store_true",
        help="continue an interrupted benchmark: skip the runs already in --json FILE (or its journal)",
    )
    parser.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run on a Dask cluster: tcp://HOST:PORT of a running dask scheduler, or local:N to start N "
        "single-threaded Dask worker processes here (needs the dask extra; docs/cluster.md)",
    )
    extra_outputs.add_arguments(parser)
    parser.add_argument(
        "--quiet",
        action="store_true",
        help='no version line, no progress bar (it is also off when stderr is not a terminal), no "wrote" lines',
    )
    parser.set_defaults(handler=main)
    _DEFAULTS.update({dest: parser.get_default(dest) for dest in (*experiments.SETTINGS, *EXPERIMENT_OPTIONS)})


# what an experiment sets that the command line must then leave alone; outputs may be given (they win)
EXPERIMENT_OPTIONS = ("planners", "config", "sweep", "param")
_OUTPUT_DESTS = {
    "json": "--json",
    "csv": "--csv",
    "report": "--report",
    "plot": "--plot",
    "mesh": "--mesh",
    "ompl_log": "--ompl-log",
}
_DEFAULTS: dict[str, Any] = {}


def apply_experiment(args: argparse.Namespace) -> argparse.Namespace:
    """``args`` for ``bench run EXPERIMENT.toml`` (or ``RESULTS.json``): the experiment's settings and worlds.

    An option the experiment sets is refused on the command line (the file holds
    the experiment); outputs given on the command line replace the file's.
    """
    if not experiments.is_experiment_argument(args.worlds):
        return args
    source = args.worlds[0]
    for dest in (*experiments.SETTINGS, *EXPERIMENT_OPTIONS):
        if dest in _DEFAULTS and getattr(args, dest, None) != _DEFAULTS[dest]:
            flag = "--" + dest.replace("_", "-")
            raise UsageError(f"{flag}: set it in {source} (an experiment holds every setting; outputs may be given)")
    loaded = experiments.load(source, generated_worlds)
    values = dict(vars(args))
    values.update({k: v for k, v in loaded.values.items() if k not in _OUTPUT_DESTS})
    for dest in _OUTPUT_DESTS:
        if values.get(dest) is None:
            values[dest] = loaded.values.get(dest)
    values.update(worlds=loaded.worlds, experiment=loaded, experiment_source=loaded.source)
    return argparse.Namespace(**values)


def generated_worlds(name: str, count: int, seed: int, params: dict[str, Any]) -> list[WorldEntry]:
    """An experiment's ``[[families]]`` table: ``count`` worlds of family ``name``, as ``bench generate`` makes them."""
    # imported here: the families pull in the proof planners, which only a generating experiment needs
    from spherebench.benchmarks.worlds.families import family, resolve_params
    from spherebench.benchmarks.worlds.families.build import generate
    from spherebench.world import world_from_dict

    chosen = family(name)
    resolved = resolve_params(chosen.name, [f"{k}={v}" for k, v in params.items()])
    return [WorldEntry(world_from_dict(generate(chosen, resolved, seed, index).data)) for index in range(count)]


def main(args: argparse.Namespace) -> int:
    request = build_request(args)  # everything that can be refused is refused here, before any run
    for line in notices(request):
        sys.stderr.write(line + "\n")
    try:
        outcome = execute(request, show_progress=wanted(sys.stderr, quiet=args.quiet))
    except InfrastructureError as error:
        kept = journal.journal_path(request.json_path) if request.json_path else None
        if kept is None or not kept.exists() or len(kept.read_text(encoding="utf-8").splitlines()) < 2:
            raise  # nothing finished: nothing to resume
        # the runs that finished are in the journal; the ones the failure stopped were never recorded
        raise type(error)(
            f"{error}; the finished runs are kept in {kept}: run the same command with --resume"
        ) from error
    for line in summary(request, outcome):
        sys.stderr.write(line + "\n")
    if outcome.interrupted:
        return 130
    return 1 if error_lines(outcome.records) else 0


@dataclass(frozen=True)
class RunRequest:
    """A validated ``bench run``: what to run, with which settings, and where the results go."""

    worlds: list[WorldEntry]
    configs: list[Config]
    overrides: dict[str, dict[str, Any]]
    runs: int
    time_limit_s: float
    seed: int
    jobs: int
    iterations: int | None
    objective: str | None
    simplify: SimplifyOptions | None
    json_path: str | None
    csv_path: str | None
    extra: extra_outputs.OutputPlan
    resume: bool
    quiet: bool
    report_path: str | None = None
    cluster: Any = None  # --scheduler: an open spherebench.benchmarks.running.cluster.client.ClusterSession
    sensing: SensingOptions | None = None  # --sensing R
    memory_limit_mb: int | None = None  # --memory-limit MB
    experiment: dict[str, Any] | None = None  # the experiment as run (experiments.recorded), for the results file

    @property
    def planners(self) -> list[str]:
        """The configurations' names, in order (a plain planner's is its own)."""
        return [c.name for c in self.configs]

    @property
    def planner_kinds(self) -> list[str]:
        """The registered planners the configurations use, each once, in first-use order."""
        return list(dict.fromkeys(c.planner for c in self.configs))

    @property
    def settings(self) -> dict[str, Any]:
        """The settings recorded in the results file and journal (and compared by --resume)."""
        return {
            "runs": self.runs,
            "time_limit_s": self.time_limit_s,
            "seed": self.seed,
            "planners": self.planners,
            "configs": named.configs_setting(self.configs),
            "jobs": self.jobs,
            "iterations": self.iterations,
            "overrides": self.overrides,
            "objective": self.objective or "length",
            "simplify": None if self.simplify is None else {"smooth": self.simplify.smooth},
            "sensing_radius": None if self.sensing is None else self.sensing.radius,
            "memory_limit_mb": self.memory_limit_mb,
        }


@dataclass
class RunOutcome:
    """What ``execute`` did: every record (reused ones included), and what was cut short."""

    records: list[dict[str, Any]]
    reused: int
    ran: int
    interrupted: bool
    not_run: int


def build_request(args: argparse.Namespace) -> RunRequest:
    """Parse and check every option and world (one ``SpherebenchError`` for the first problem)."""
    args = apply_experiment(args)
    loaded = getattr(args, "experiment", None)
    worlds = options.load_worlds(args.worlds)
    if loaded is not None:
        worlds = options.unique_names(worlds + loaded.entries)
        defined, swept, overrides = loaded.defined, loaded.swept, loaded.overrides
        configs = named.resolve_configs(
            loaded.planners, defined, swept, DEFAULT_PLANNERS, source=f"{loaded.source}: planners"
        )
    else:
        defined = [named.parse_config(item) for item in getattr(args, "config", None) or []]
        swept = named.sweep_configs([named.parse_sweep(item) for item in getattr(args, "sweep", None) or []])
        configs = named.resolve_configs(args.planners, defined, swept, DEFAULT_PLANNERS)
        overrides = options.parse_param_overrides(args.param)
    memory_limit_mb = getattr(args, "memory_limit", None)
    if memory_limit_mb is not None:
        overrides = with_memory_limit(list(dict.fromkeys(c.planner for c in configs)), overrides, memory_limit_mb)
    options.check_planner_params(worlds, configs, overrides)
    if args.smooth and not args.simplify:
        raise UsageError("--smooth: only with --simplify")
    for flag, path in {"--json": args.json, "--csv": args.csv}.items():
        if path:
            check_writable(path, flag)
    extra = extra_outputs.plan_outputs(
        mesh=args.mesh,
        picture=args.plot,
        log=args.ompl_log,
        world_names=[e.world.name for e in worlds],
        picture_size=getattr(args, "plot_size", None),
    )
    if args.report:
        format_of(args.report, (".html", ".htm"), "--report", "report")
        check_writable(args.report, "--report")
        others = [args.json, args.csv, extra.picture, *extra.meshes.values(), *extra.ompl_logs.values()]
        if any(other is not None and Path(other) == Path(args.report) for other in others):
            raise UsageError(f"--report {args.report}: names the same file as another output")
    if args.resume and not args.json:
        raise UsageError("--resume needs --json FILE: the results file (or its journal) to continue")
    sensing = None
    if getattr(args, "sensing", None) is not None:
        check_run_options(args.simplify, args.sensing)
        if getattr(args, "scheduler", None) is not None:
            raise UsageError("--scheduler: not with --sensing (sensing runs use this machine's worker processes)")
        sensing = SensingOptions(args.sensing)
    if args.resume:
        sensing_mode.check_resume(args.json, None if sensing is None else sensing.radius)
    cluster = None
    if args.scheduler is not None:
        if args.jobs != 1:
            raise UsageError("--jobs: not with --scheduler (the cluster's worker threads decide how many runs at once)")
        cluster = connect_cluster(args.scheduler)  # last: every other refusal comes before connecting
    request = RunRequest(
        worlds=worlds,
        configs=configs,
        overrides=overrides,
        runs=args.runs,
        time_limit_s=args.time_limit,
        seed=args.seed,
        jobs=args.jobs,
        iterations=args.iterations,
        objective=args.objective,
        simplify=SimplifyOptions(smooth=args.smooth) if args.simplify else None,
        json_path=args.json,
        csv_path=args.csv,
        extra=extra,
        resume=args.resume,
        quiet=args.quiet,
        report_path=args.report,
        cluster=cluster,
        sensing=sensing,
        memory_limit_mb=memory_limit_mb,
    )
    outputs = {key: getattr(args, key, None) for key in _OUTPUT_DESTS}
    request_experiment = experiments.recorded(
        request.settings,
        configs,
        overrides,
        worlds,
        outputs,
        objective=args.objective,
        scheduler=args.scheduler,
        source=getattr(args, "experiment_source", None),
    )
    return replace(request, experiment=request_experiment)


def with_memory_limit(
    planners: list[str], overrides: dict[str, dict[str, Any]], limit_mb: int
) -> dict[str, dict[str, Any]]:
    """``overrides`` with memory_limit_mb=limit_mb for every planner of the run that has that parameter
    (the lattice planners), unless ``--param`` set it for that planner."""
    updated = {name: dict(values) for name, values in overrides.items()}
    for name in planners:
        if any(spec.name == "memory_limit_mb" for spec in make_planner(name).PARAMS):
            updated.setdefault(name, {}).setdefault("memory_limit_mb", limit_mb)
    return updated


def notices(request: RunRequest) -> list[str]:
    """What the user should know before the runs start: warnings and notes, one line each."""
    lines = []
    if request.objective is not None:
        lines += objective_notes(request.planner_kinds, request.objective)
    threaded = [name for name in request.planner_kinds if make_planner(name).threaded]
    if request.iterations is not None and threaded:
        lines.append(
            f"--iterations: {', '.join(threaded)} grow their roadmap in a second thread and keep "
            "using the time limit; their paths are not reproducible"
        )
    lines += safety_warnings(request.worlds, request.configs, request.overrides)
    if not request.quiet:
        lines.insert(0, f"spherebench {__version__} ({CORE_NAME})")
    if not COMPILED:
        lines.append(MISSING_CORE_NOTE)
    if request.cluster is not None:
        lines += request.cluster.notices()
    if request.sensing is not None:
        lines += sensing_mode.notices(request.planner_kinds, request.sensing, request.iterations, request.time_limit_s)
    return lines


def execute(request: RunRequest, *, show_progress: bool) -> RunOutcome:
    """Run the benchmark (journaled when it has a results file) and write every output file."""
    settings = request.settings
    previous = journal.finished_runs(request.json_path, settings) if request.resume and request.json_path else []
    skip = {journal.run_key(r) for r in previous}
    run_journal = None
    if request.json_path:
        run_journal = journal.Journal(
            journal.journal_path(request.json_path),
            settings,
            [{"name": e.world.name, "file": e.file} for e in request.worlds],
            previous,
        )
    order = [
        (s.world.world.name, s.config_name)
        for s in plan_runs(request.worlds, request.configs, runs=request.runs, seed=request.seed)
        if s.key not in skip
    ]
    saved = False
    try:
        started, clock = datetime.now(), time.monotonic()
        with ProgressBar(order, enabled=show_progress) as progress:

            def on_record(record, done, total):
                if run_journal is not None:
                    run_journal.append(record)
                progress.update(record, done, total)

            result = run_benchmark(
                request.worlds,
                request.configs,
                runs=request.runs,
                time_limit_s=request.time_limit_s,
                seed=request.seed,
                jobs=request.jobs,
                overrides=request.overrides,
                objective=request.objective,
                simplify=request.simplify,
                iterations=request.iterations,
                skip=skip,
                on_record=on_record,
                cluster=request.cluster,
                sensing=request.sensing,
            )
        records = _in_plan_order(previous + result.records, request.worlds, request.planners)
        document = results_document(
            records,
            request.worlds,
            settings,
            interrupted=result.interrupted,
            not_run=result.not_run,
            experiment=request.experiment,
        )
        if request.json_path:
            write_atomic(request.json_path, results_json(document))
            saved = True
        if request.csv_path:
            write_atomic(request.csv_path, results_csv(records))
        extra_outputs.write_outputs(
            request.extra,
            document,
            [e.world for e in request.worlds],
            started=started,
            total_time_s=time.monotonic() - clock,
        )
        if request.report_path:
            write_run_report(request, document)
    finally:
        if run_journal is not None:
            # the results file now holds every finished run; the journal is only needed after a crash
            run_journal.close(remove=saved)
        if request.cluster is not None:
            request.cluster.close()
    return RunOutcome(
        records, reused=len(previous), ran=len(result.records), interrupted=result.interrupted, not_run=result.not_run
    )


def write_run_report(request: RunRequest, document: dict[str, Any]) -> None:
    """``--report``: the HTML report of this run's results document (as ``bench report --html`` of its file)."""
    if request.report_path is None:
        return
    # imported here: plotly takes a moment to import, and most runs ask for no report
    from spherebench.benchmarks.present.html.page import write_html_report
    from spherebench.benchmarks.results.load import Results

    source = request.json_path or "this run (no --json file)"
    write_html_report(request.report_path, [Results(document, [e.world for e in request.worlds], source)])


def summary(request: RunRequest, outcome: RunOutcome) -> list[str]:
    """Print the tables on stdout; return the lines for stderr (files written, notes, errors)."""
    references = {e.world.name: e.world.reference["length"] for e in request.worlds if e.world.reference}
    write_stdout(comparison_table(outcome.records, references))
    if request.simplify is not None:
        write_stdout("\n" + simplification_table(outcome.records))
    lines = [] if request.quiet else [f"wrote {path}" for path in request.extra.derived()]
    lines += unsolved_notes(outcome.records) + error_lines(outcome.records)
    if outcome.reused:
        lines.append(f"resumed: {outcome.reused} runs reused from {request.json_path}, {outcome.ran} run now")
    if outcome.interrupted:
        kept = f" and kept in {request.json_path}" if request.json_path else ""
        rerun = " (rerun with --resume to finish)" if request.json_path else ""
        lines.append(f"interrupted: {len(outcome.records)} runs finished{kept}; {outcome.not_run} not run{rerun}")
    return lines


def _in_plan_order(records: list[dict], worlds, planners: list[str]) -> list[dict]:
    world_rank = {e.world.name: i for i, e in enumerate(worlds)}
    planner_rank = {name: i for i, name in enumerate(planners)}
    return sorted(
        records,
        key=lambda r: (
            world_rank.get(r["world"], len(world_rank)),
            planner_rank.get(journal.config_of(r), len(planner_rank)),
            r["run"],
        ),
    )


def safety_warnings(worlds: list[WorldEntry], planners: Sequence[str | Config], overrides=None) -> list[str]:
    """One ``warning:`` line per world and message a configuration's planner has about its parameters there.

    Each planner says what it finds wrong (``Planner.warnings``; the A*: obstacles
    with radius + rim < step, the paper's condition); configurations with the same
    message share its line.
    """
    lines = []
    for entry in worlds:
        by_message: dict[str, list[str]] = {}
        for item in planners:
            config = item if isinstance(item, Config) else Config(item, item)
            planner = make_planner(config.planner, **planner_params(entry.world, config, overrides))
            for message in planner.warnings(Problem(entry.world)):
                by_message.setdefault(message, []).append(config.name)
        where = entry.file or entry.world.name
        lines += [f"warning: {where}: {', '.join(names)}: {message}" for message, names in by_message.items()]
    return lines


def objective_notes(planners: list[str], objective: str) -> list[str]:
    """Which planners do not optimize ``objective`` (they are still run)."""
    ignoring = [name for name in planners if objective_spec(name) is None]
    length_only = [
        name
        for name in planners
        if name not in ignoring and objective not in getattr(objective_spec(name), "choices", (objective,))
    ]
    lines = []
    if ignoring:
        lines.append(f"--objective {objective}: {', '.join(ignoring)} optimize no objective (ignored)")
    if length_only:
        lines.append(f"--objective {objective}: {', '.join(length_only)} optimize length only (see bench planners)")
    return lines


def simplification_table(records: list[dict]) -> str:
    """Medians over solved runs of raw against simplified length and clearance, and the time it took."""
    import statistics

    def median(values):
        values = [v for v in values if v is not None]
        return f"{statistics.median(values):.4g}" if values else "-"

    groups: dict[tuple[str, str], list[dict]] = {}
    for record in records:
        if record["solved"]:
            groups.setdefault((record["world"], journal.config_of(record)), []).append(record)
    lines = [
        (
            "world",
            "planner",
            "simplified",
            "length raw",
            "length simpl",
            "clearance raw",
            "clearance simpl",
            "simplify ms",
        )
    ]
    for (world, planner), group in groups.items():
        done = [r for r in group if r.get("simplified_path_length") is not None]
        lines.append(
            (
                world,
                planner,
                f"{len(done)}/{len(group)}",
                median(r["path_length"] for r in group),
                median(r["simplified_path_length"] for r in done),
                median(r["min_clearance"] for r in group),
                median(r["simplified_min_clearance"] for r in done),
                median((r["simplify_time_s"] or 0) * 1000 for r in done),
            )
        )
    return columns(lines, left=2)
