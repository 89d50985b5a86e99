"""Section 4 of the speed suite (target 4): OMPL's RRTConnect from Python against the same in C++.

Python side: the toolkit's ``rrtconnect`` planner as users run it (in the
isolation layer's reused worker processes, ``first_solution_s`` from the result), and the same
adapter in one warm process (``ompl_warm``), plus the naive variant whose
callbacks answer with numpy.  C++ side: ``ompl_rrtconnect.cpp`` over Debian's
libompl-dev, with csrc/sphere_checker.c as its checker (the same code behind
spherebench.validity), built here with g++ when the headers are present; warm
(consecutive runs in one process) and cold (the first run of fresh processes).
The warm sides time the same span: from before the checker is built to the end
of ``solve()`` (the Python warm process builds a fresh set-up per run for it);
as bench runs it, a worker keeps the set-up between runs, so that column is the
run's own span.  ``overheads`` measures every OMPL planner's time outside
``solve()`` on each world (issue 24's 30 us target).  ``section`` runs it all on the suite's worlds, with the
phase-by-phase breakdown of one world (``spherebench.benchmarks.perf.sections.ompl_phases``).
"""

from __future__ import annotations

import json
import shutil
import statistics
import subprocess
import sys
from pathlib import Path

from spherebench.benchmarks.perf.options import Settings, say
from spherebench.planner import Budget, Problem, make_planner
from spherebench.world import World, load_world

# the worlds the overhead is measured on: the six bundled worlds (worlds/)
BUNDLED_WORLDS = ("single", "multi", "crowded", "cup", "pocket", "wall")
# the time limit of the overhead runs (anytime planners use all of it, in 0.05 s slices)
OVERHEAD_LIMIT_S = 0.25
HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
SOURCE = HERE / "ompl_rrtconnect.cpp"
CHECKER_C = ROOT / "csrc" / "sphere_checker.c"


def ompl_include_dirs() -> list[str] | None:
    """Include flags for Debian's OMPL and Eigen, or None when libompl-dev is not installed."""
    try:
        flags = subprocess.run(
            ["pkg-config", "--cflags", "ompl"], capture_output=True, text=True, check=True
        ).stdout.split()
    except (OSError, subprocess.CalledProcessError):
        flags = [f"-I{p}" for p in sorted(Path("/usr/include").glob("ompl-*"))]
    eigen = Path("/usr/include/eigen3")
    if eigen.is_dir():
        flags.append(f"-I{eigen}")
    headers = [Path(f[2:]) / "ompl" / "base" / "Planner.h" for f in flags if f.startswith("-I")]
    return flags if any(h.is_file() for h in headers) else None


def debian_ompl_version() -> str | None:
    try:
        return (
            subprocess.run(
                ["dpkg-query", "-W", "-f=${Version}", "libompl-dev"], capture_output=True, text=True, check=True
            ).stdout.strip()
            or None
        )
    except (OSError, subprocess.CalledProcessError):
        return None


def build_harness(build_dir: Path) -> tuple[Path | None, str]:
    """Compile the C++ harness (if needed); (binary, "") or (None, why not)."""
    flags = ompl_include_dirs()
    if flags is None:
        return None, "libompl-dev not installed (apt-get install -y libompl-dev libeigen3-dev)"
    compiler = shutil.which("g++")
    if compiler is None:
        return None, "no g++"
    build_dir.mkdir(parents=True, exist_ok=True)
    binary = build_dir / "ompl_rrtconnect"
    sources = [SOURCE, CHECKER_C, ROOT / "csrc" / "sphere_checker.h"]
    if binary.exists() and all(binary.stat().st_mtime > s.stat().st_mtime for s in sources):
        return binary, ""
    checker_object = build_dir / "sphere_checker.o"
    steps = [
        ["gcc", "-O2", "-std=c99", "-ffp-contract=off", "-c", str(CHECKER_C), "-o", str(checker_object)],
        [
            compiler,
            "-O2",
            "-std=c++17",
            "-ffp-contract=off",
            f"-I{ROOT / 'csrc'}",
            *flags,
            str(SOURCE),
            str(checker_object),
            "-lompl",
            "-o",
            str(binary),
        ],
    ]
    for command in steps:
        done = subprocess.run(command, capture_output=True, text=True)
        if done.returncode:
            return (
                None,
                f"build failed: {done.stderr.strip().splitlines()[-1] if done.stderr.strip() else done.returncode}",
            )
    return binary, ""


def world_text(world: World) -> str:
    """The harness's input format (see ompl_rrtconnect.cpp), full double precision."""
    head = [
        *world.boundary.center,
        world.boundary.radius,
        world.safety_rim,
        *world.start,
        *world.goal,
        world.goal_tolerance,
        len(world.obstacles),
    ]
    lines = [" ".join(repr(float(v)) if not isinstance(v, int) else str(v) for v in head)]
    lines += [" ".join(repr(float(v)) for v in (*o.center, o.radius)) for o in world.obstacles]
    return "\n".join(lines) + "\n"


def run_harness(binary: Path, world: World, runs: int, seed: int = 1) -> list[dict]:
    done = subprocess.run(
        [str(binary), str(runs), str(seed), "5.0"], input=world_text(world), capture_output=True, text=True, check=True
    )
    rows = []
    for line in done.stdout.split("\n"):
        if line.strip():
            run, solved, first_us, solve_us, checks = line.split()
            rows.append(
                {
                    "solved": solved == "1",
                    "first_solution_s": float(first_us) * 1e-6,
                    "solve_s": float(solve_us) * 1e-6,
                    "checks": int(checks),
                }
            )
    return rows


def python_isolated(world: World, runs: int) -> list[float]:
    """first_solution_s of the toolkit's rrtconnect as bench runs it: reused workers (seeds 1..runs).

    The workers keep the set-up between runs, so this span holds no set-up (the C++ side's does).
    """
    planner = make_planner("rrtconnect")
    times = []
    for seed in range(1, runs + 1):
        result = planner.plan(Problem(world), Budget(5.0), seed=seed)
        if result.first_solution_s is not None:
            times.append(result.first_solution_s)
    return times


def python_warm(world_file: Path, runs: int, variant: str) -> list[float]:
    done = subprocess.run(
        [sys.executable, "-m", "spherebench.benchmarks.perf.sections.ompl_warm", str(world_file), str(runs), variant],
        capture_output=True,
        text=True,
        check=True,
        cwd=ROOT,
    )
    return [t for t in json.loads(done.stdout.strip().splitlines()[-1]) if t is not None]


def phases(world_file: Path, runs: int) -> dict:
    """Where the time goes: spherebench.benchmarks.perf.sections.ompl_phases in its own process."""
    done = subprocess.run(
        [sys.executable, "-m", "spherebench.benchmarks.perf.sections.ompl_phases", str(world_file), str(runs)],
        capture_output=True,
        text=True,
        check=True,
        cwd=ROOT,
    )
    return json.loads(done.stdout.strip().splitlines()[-1])


def overheads(world_file: Path, runs: int, time_limit_s: float) -> list[dict]:
    """Every OMPL planner's time outside solve() on one world (ompl_phases ``overhead``, its own process)."""
    from spherebench.planners.ompl.table import OMPL_PLANNERS

    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "spherebench.benchmarks.perf.sections.ompl_phases",
            "overhead",
            str(world_file),
            str(runs),
            str(time_limit_s),
            *OMPL_PLANNERS,
        ],
        capture_output=True,
        text=True,
        check=True,
        cwd=ROOT,
    )
    return json.loads(done.stdout.strip().splitlines()[-1])


def median(values) -> float | None:
    values = list(values)
    return statistics.median(values) if values else None


def measure(
    world: World, world_file: Path, binary: Path | None, *, runs: int, warm_runs: int, cold_processes: int
) -> dict:
    """Every figure of target 4 for one world (seconds, medians)."""
    row = {"world": world.name, "obstacles": len(world.obstacles)}
    row["python_isolated_s"] = median(python_isolated(world, runs))
    warm = python_warm(world_file, warm_runs + 1, "adapter")[1:]  # the first run of the process is cold
    row["python_warm_s"] = median(warm)
    row["python_numpy_warm_s"] = median(python_warm(world_file, max(10, warm_runs // 4) + 1, "numpy")[1:])
    if binary is not None:
        runs_cpp = run_harness(binary, world, warm_runs + 1)[1:]
        row["cpp_warm_s"] = median(r["first_solution_s"] for r in runs_cpp if r["solved"])
        row["cpp_solve_only_s"] = median(r["solve_s"] for r in runs_cpp if r["solved"])
        cold = [run_harness(binary, world, 1, seed=k)[0] for k in range(1, cold_processes + 1)]
        row["cpp_cold_s"] = median(r["first_solution_s"] for r in cold if r["solved"])
        for name, value in (
            ("isolated_vs_cpp_warm", row["python_isolated_s"]),
            ("warm_vs_cpp_warm", row["python_warm_s"]),
            ("numpy_warm_vs_cpp_warm", row["python_numpy_warm_s"]),
        ):
            row[name] = value / row["cpp_warm_s"] if value and row["cpp_warm_s"] else None
        row["isolated_vs_cpp_cold"] = (
            row["python_isolated_s"] / row["cpp_cold_s"] if row["python_isolated_s"] and row["cpp_cold_s"] else None
        )
    return row


def section(settings: Settings, world_files: dict[str, Path]) -> dict:
    """Section 4: every world measured, and where the time goes on crowded."""
    binary, why = build_harness(settings.out / "build")
    rows = []
    for name, path in world_files.items():
        say(f"  ompl: {name}")
        rows.append(
            measure(
                load_world(path),
                path,
                binary,
                runs=10 if settings.quick else 30,
                warm_runs=30 if settings.quick else 100,
                cold_processes=5 if settings.quick else 15,
            )
        )
    say("  ompl: where the time goes (crowded)")
    breakdown = phases(world_files["crowded"], 10 if settings.quick else 40)
    overhead = {}
    for name in BUNDLED_WORLDS:  # issue 24's target is on the six bundled worlds
        path = ROOT.parent / "worlds" / f"{name}.json"
        say(f"  ompl: every planner's time outside solve() ({name})")
        overhead[name] = overheads(path, 4 if settings.quick else 12, OVERHEAD_LIMIT_S)
    return {
        "cpp_harness": str(binary) if binary else None,
        "cpp_missing": why,
        "worlds": rows,
        "phases_crowded": breakdown,
        "overhead_limit_s": OVERHEAD_LIMIT_S,
        "overhead": overhead,
    }
