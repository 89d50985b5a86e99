"""Worker processes import what the parent imports, start loudly or not at all, never rerun a script."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import sysconfig
import textwrap

from conftest import REPO, WORLDS, installed_copy

CROWDED = str(WORLDS / "crowded.json")


def run_python(code: str, cwd, *args, timeout=300):
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code), *args], cwd=cwd, capture_output=True, text=True, timeout=timeout
    )


def test_a_folder_named_like_the_package_in_the_current_directory_is_not_imported(tmp_path):
    site = installed_copy(tmp_path)
    here = tmp_path / "checkout"  # e.g. a checkout without the compiled core
    for package in ("spherebench", "toolkit", "planners"):
        (here / package).mkdir(parents=True)
        (here / package / "__init__.py").write_text("SHADOW = True\n")
    runner = tmp_path / "bench_script.py"
    runner.write_text("import sys\nfrom spherebench.benchmarks.cli import main\nsys.exit(main())\n")
    out = tmp_path / "r.json"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(site), sysconfig.get_paths()["purelib"]])}
    done = subprocess.run(
        [
            sys.executable,
            "-S",
            str(runner),
            "run",
            CROWDED,
            "--planners",
            "astar,rrtconnect",
            "--runs",
            "2",
            "--time-limit",
            "0.5",
            "--json",
            str(out),
            "--quiet",
        ],
        cwd=here,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    statuses = [r["status"] for r in json.loads(out.read_text())["runs"]]
    assert statuses == ["exact"] * 4, done.stderr


def test_a_worker_that_cannot_import_stops_the_benchmark_with_one_line_and_exit_1(tmp_path):
    out = tmp_path / "r.json"
    done = run_python(
        f"""
        import sys
        from spherebench import isolation
        isolation.preload("spherebench_no_such_module")
        from spherebench.benchmarks.cli import main
        sys.exit(main(["run", {CROWDED!r}, "--planners", "astar", "--runs", "3", "--json", {str(out)!r}, "--quiet"]))
    """,
        tmp_path,
    )
    assert done.returncode == 1, done.stderr
    lines = done.stderr.strip().splitlines()
    assert lines == [
        "WorkerStartError: a worker process cannot import the planners: "
        "ModuleNotFoundError: No module named 'spherebench_no_such_module'"
    ], done.stderr
    assert "Traceback" not in done.stderr and not out.exists()


def test_a_script_without_a_main_guard_runs_once_and_plans(tmp_path):
    script = tmp_path / "study.py"
    script.write_text(
        textwrap.dedent(f"""
        from spherebench.benchmarks.running.specs import WorldEntry
        from spherebench.benchmarks.running.runner import run_benchmark
        from spherebench.world import load_world
        result = run_benchmark([WorldEntry(load_world({CROWDED!r}))], ["astar", "rrtconnect"], runs=2,
                               time_limit_s=0.5, jobs=2)
        print("statuses", sorted({{r["status"] for r in result.records}}), len(result.records))
    """)
    )
    done = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines() == ["statuses ['exact'] 4"]  # printed once: no worker reran the script


def test_a_planner_class_defined_in_the_script_is_refused_with_a_clear_message(tmp_path):
    script = tmp_path / "custom.py"
    script.write_text(
        textwrap.dedent(f"""
        from spherebench.planners.lattice.astar import ModifiedAStar
        from spherebench.errors import UsageError
        from spherebench.isolation import run_isolated
        from spherebench.planner import Budget, Problem
        from spherebench.world import load_world

        class MyAStar(ModifiedAStar):
            name = "mine"

        try:
            run_isolated(MyAStar(), Problem(load_world({CROWDED!r})), Budget(1.0), 1)
        except UsageError as error:
            print(error)
    """)
    )
    done = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert "MyAStar is defined in the script being run (__main__)" in done.stdout
    assert "define the class in a module" in done.stdout


def test_runs_that_end_in_error_still_write_everything_and_exit_1(tmp_path):
    out, table = tmp_path / "r.json", tmp_path / "r.csv"
    done = run_python(
        f"""
        import sys
        sys.path.insert(0, {str(REPO / "tests")!r})
        import faulty_planners
        from spherebench.planner import register
        register("raiser", faulty_planners.RaisingPlanner)
        from spherebench.benchmarks.cli import main
        sys.exit(main(["run", {str(WORLDS / "single.json")!r}, "--planners", "raiser,astar", "--runs", "2",
                       "--json", {str(out)!r}, "--csv", {str(table)!r}, "--quiet"]))
    """,
        tmp_path,
    )
    assert done.returncode == 1, done.stderr
    assert "raiser" in done.stdout and "astar" in done.stdout  # the table is printed
    statuses = [(r["planner"], r["status"]) for r in json.loads(out.read_text())["runs"]]
    assert statuses == [("raiser", "error")] * 2 + [("astar", "exact")] * 2
    assert table.read_text().count("\n") == 5  # header and four rows
    errors = [line for line in done.stderr.splitlines() if line.startswith("error:")]
    assert errors == [
        "error: raiser: 2 of 2 runs ended in error; first (single, run 0): RuntimeError: planner bug on purpose"
    ], done.stderr
