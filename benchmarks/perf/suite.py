"""The speed suites, side by side in one run.

``python -m spherebench.benchmarks.perf`` (or ``bench perf``, from a checkout of the
repository: the suite is not part of the installed package) measures, on this
machine, in one process run:

1. end to end (load the world file, set up, plan) for ``astar`` and
   ``astar-w1`` on the paper-sized worlds, against every installed
   alternative (spherebench.benchmarks.perf.sections.alternatives) on the same worlds;
2. search throughput of ``astar-w1`` (expansions per second) on worlds that
   need tens to hundreds of thousands of expansions, against a plain heapq
   loop with numpy checks and against the plain-Python reference search;
3. scale: ``astar`` on a radius-100 arena with 2000 spheres at step 1 (time
   and memory, in a fresh process), then sweeps of arena radius / step from
   20 to 400 and of obstacle count from 10 to 10,000, with the cost of one
   motion check;
4. OMPL RRTConnect's time to first solution from Python against the same
   planner and checker in C++ (benchmarks/perf/ompl_rrtconnect.cpp);
5. Spherebench's planners against VAMP's vectorized RRT-Connect on the six
   paper worlds, VAMP's paths re-checked exactly (when vamp can run here:
   spherebench.benchmarks.perf.sections.limits.vamp_headline);
6. the compiled checker's motion-check cost and build from 100 to 100,000
   spheres (spherebench.benchmarks.perf.sections.limits.checker_scaling).
7. ``bench import`` of a 200,000-triangle mesh and a 1,000,000-point cloud
   (spherebench.benchmarks.perf.sections.import_speed).

It prints the ratios, and writes ``perf.json``, ``perf.png`` (log-log) and
``perf.log`` to ``--out``.  Absolute times are for orientation only: the
machine is shared; the ratios compare figures measured minutes apart.  This
module runs the sections (``spherebench.benchmarks.perf.sections.astar_suite`` holds 1 to 3,
``spherebench.benchmarks.perf.sections.ompl_suite`` 4), judges them (``spherebench.benchmarks.perf.verdicts``)
and draws them (``spherebench.benchmarks.perf.figure``).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

from spherebench.benchmarks.perf.arenas import PAPER_WORLDS, paper_sized, write_world
from spherebench.benchmarks.perf.options import Settings, add_arguments, say
from spherebench.benchmarks.perf.sections import alternatives, import_speed, ompl_suite
from spherebench.benchmarks.perf.sections.astar_suite import end_to_end, paper_searches, scale, throughput
from spherebench.benchmarks.perf.sections.limits import checker_scaling, vamp_headline
from spherebench.benchmarks.perf.verdicts import report, targets

ROOT = Path(__file__).resolve().parents[2]
FORMAT = "spherebench-perf/1"


def environment() -> dict:
    from importlib.metadata import PackageNotFoundError, version

    import numpy

    try:
        ompl_version: str | None = version("ompl")
    except PackageNotFoundError:  # pragma: no cover - reported, not needed
        ompl_version = None
    cpu = ""
    try:
        cpu = next(line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo") if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    return {
        "python": platform.python_version(),
        "numpy": numpy.__version__,
        "ompl": ompl_version,
        "debian_libompl_dev": ompl_suite.debian_ompl_version(),
        "host": platform.node(),
        "cpu": cpu,
        "cores": os.cpu_count(),
        "load_average_at_start": list(os.getloadavg()),
        "alternatives_installed": {m: alternatives.available(m) for m in alternatives.RUNNERS},
    }


# ------------------------------------------------------------------ run


def run(settings: Settings) -> dict:
    settings.out.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    results: dict = {
        "format": FORMAT,
        "environment": environment(),
        "settings": {
            "quick": settings.quick,
            "big_alternatives": settings.big_alternatives,
            "sections": list(settings.sections),
        },
    }
    world_dir = settings.out / "worlds"
    world_files = {name: ROOT / "worlds" / f"{name}.json" for name in PAPER_WORLDS}
    for count, seed in ((60, 1), (120, 2), (240, 3)):
        world = paper_sized(count, seed)
        world_files[world.name] = write_world(world, world_dir)
    if "end_to_end" in settings.sections:
        say("1. end to end")
        results["end_to_end"] = end_to_end(settings, world_files)
    if "throughput" in settings.sections:
        say("2. throughput")
        results["throughput"] = throughput(settings)
        results["paper_searches"] = paper_searches(settings)
    if "scale" in settings.sections:
        say("3. scale")
        results["scale"] = scale(settings)
    if "ompl" in settings.sections:
        say("4. ompl")
        results["ompl"] = ompl_suite.section(settings, world_files)
    if "vamp" in settings.sections:
        say("5. vamp")
        results["vamp"] = vamp_headline.section(settings)
    if "checker_scaling" in settings.sections:
        say("6. checker scaling")
        results["checker_scaling"] = checker_scaling.section(settings)
    if "import" in settings.sections:
        say("7. import")
        results["import"] = import_speed.section(settings)
    results["targets"] = targets(results)
    results["environment"]["load_average_at_end"] = list(os.getloadavg())
    results["elapsed_s"] = time.perf_counter() - started
    return results


def main_with(args: argparse.Namespace) -> int:
    from spherebench.errors import UsageError
    from spherebench.files import check_writable, write_atomic

    sections = Settings.sections if args.only is None else tuple(s.strip() for s in args.only.split(","))
    unknown = set(sections) - set(Settings.sections)
    if unknown:
        raise UsageError(
            f"--only: unknown section(s) {', '.join(sorted(unknown))}; choose from {', '.join(Settings.sections)}"
        )
    if not args.alternative_limit > 0:
        raise UsageError(f"--alternative-limit must be > 0, got {args.alternative_limit}")
    out = Path(args.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise UsageError(f"--out {out}: cannot create the folder ({error.strerror})") from None
    check_writable(out / "perf.json", "--out")
    settings = Settings(
        out=out,
        quick=args.quick,
        big_alternatives=args.big_alternatives,
        alternative_limit_s=args.alternative_limit,
        sections=sections,
    )
    results = run(settings)
    text = report(results)
    if results.get("import"):
        text += "\n" + "\n".join(import_speed.lines(results["import"])) + "\n"
    write_atomic(out / "perf.json", json.dumps(results, indent=1, default=float) + "\n")
    write_atomic(out / "perf.log", text)
    try:
        from spherebench.benchmarks.perf.figure import write_perf_plot as plot

        plot(results, out / "perf.png")
    except ImportError as error:  # pragma: no cover - matplotlib is a dependency
        say(f"no plot: {error}")
    sys.stdout.write(text)
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m spherebench.benchmarks.perf", description=__doc__.split("\n\n")[0])
    add_arguments(parser)
    return main_with(parser.parse_args(argv))
