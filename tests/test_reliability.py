"""Faults and hostile input: nothing invalid is counted, nothing finished is lost."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import faulty_planners
import oracle
import pytest
from conftest import REPO, WORLDS, bench, make_world, refusal, sealed_world

from spherebench.benchmarks.running.journal import journal_path, read_journal
from spherebench.benchmarks.running.runner import run_benchmark
from spherebench.benchmarks.running.specs import WorldEntry
from spherebench.planner import register
from spherebench.world import load_world, world_from_dict

FAULTY = (
    faulty_planners.CheatingPlanner,
    faulty_planners.RaisingPlanner,
    faulty_planners.HangingPlanner,
    faulty_planners.DyingPlanner,
)


@pytest.fixture(scope="module", autouse=True)
def faulty_planners_registered():
    """Register the misbehaving planners for this module only (other suites list every planner)."""
    from spherebench import planner as registry

    for cls in FAULTY:
        register(cls.name, cls)
    yield
    for cls in FAULTY:
        registry._REGISTRY.pop(cls.name, None)


def records_for(planner, world=None, **kw):
    world = world or load_world(WORLDS / "single.json")
    return run_benchmark([WorldEntry(world, None)], [planner], runs=1, time_limit_s=0.2, **kw).records


def test_a_colliding_path_is_recorded_as_error_not_solved():
    [record] = records_for("cheater")
    assert record["status"] == "error" and record["solved"] is False
    assert record["path"] is None and record["path_length"] is None
    assert "failed the exact re-check" in record["message"] and "segment 0" in record["message"]


def test_a_planner_that_raises_is_an_error_and_the_benchmark_goes_on():
    world = load_world(WORLDS / "single.json")
    result = run_benchmark([WorldEntry(world, None)], ["raiser", "astar"], runs=2, time_limit_s=0.5)
    statuses = [(r["planner"], r["status"]) for r in result.records]
    assert statuses == [("raiser", "error")] * 2 + [("astar", "exact")] * 2
    assert "RuntimeError: planner bug on purpose" in result.records[0]["message"]


def test_a_planner_that_ignores_its_budget_is_killed():
    began = time.monotonic()
    [record] = records_for("hanger")
    assert record["status"] == "timeout"
    assert "killed at the hard limit" in record["message"]
    assert time.monotonic() - began < 10


def test_a_worker_that_dies_is_an_error_and_the_benchmark_goes_on():
    world = load_world(WORLDS / "single.json")
    result = run_benchmark([WorldEntry(world, None)], ["dier", "astar"], runs=1, time_limit_s=0.5, jobs=2)
    assert [r["status"] for r in result.records] == ["error", "exact"]
    assert "died" in result.records[0]["message"]


def test_sealed_goal_exit_0_and_the_table_says_no_path(tmp_path):
    world_file = tmp_path / "sealed.json"
    world_file.write_text(json.dumps(sealed_world().to_dict()))
    done = bench(
        "run",
        str(world_file),
        "--planners",
        "astar,rrtconnect,rrtstar",
        "--runs",
        "1",
        "--time-limit",
        "0.3",
        "--param",
        "astar.step=1.0",
        "--json",
        str(tmp_path / "r.json"),
    )
    assert done.returncode == 0, done.stderr
    statuses = {r["planner"]: r["status"] for r in json.loads((tmp_path / "r.json").read_text())["runs"]}
    assert statuses["rrtconnect"] == "timeout"
    assert statuses["rrtstar"] in ("timeout", "approximate")
    assert statuses["astar"] in ("infeasible", "timeout")
    assert "0/1 (1 timeout)" in done.stdout
    assert "note: rrtconnect found no path on sealed" in done.stderr


def test_sealed_goal_astar_infeasible_once_the_lattice_is_exhausted(tmp_path):
    world_file = tmp_path / "sealed.json"
    world_file.write_text(json.dumps(sealed_world().to_dict()))
    done = bench(
        "run",
        str(world_file),
        "--planners",
        "astar",
        "--runs",
        "1",
        "--time-limit",
        "30",
        "--param",
        "astar.step=1.0",
        "--json",
        str(tmp_path / "r.json"),
    )
    [record] = json.loads((tmp_path / "r.json").read_text())["runs"]
    assert record["status"] == "infeasible" and record["expanded"] > 1000
    assert "0/1 (1 infeasible)" in done.stdout


def _wait_for_journal_lines(path, count, timeout=60):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if path.exists() and len(read_journal(path)[1]) >= count:
            return
        time.sleep(0.05)
    raise AssertionError(f"journal {path} never reached {count} records")


@pytest.mark.parametrize("signal_number", [signal.SIGINT, signal.SIGKILL])
def test_interrupt_keeps_finished_runs_and_resume_finishes(tmp_path, signal_number):
    results = tmp_path / "r.json"
    args = [
        "run",
        str(WORLDS / "single.json"),
        "--planners",
        "astar,rrtconnect,rrtstar",
        "--runs",
        "3",
        "--time-limit",
        "0.3",
        "--seed",
        "4",
        "--json",
        str(results),
    ]
    process = subprocess.Popen(
        [sys.executable, "-m", "spherebench.benchmarks", *args],
        cwd=REPO,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    _wait_for_journal_lines(journal_path(results), 4)
    process.send_signal(signal_number)
    _, err = process.communicate(timeout=60)
    if signal_number == signal.SIGINT:
        assert process.returncode == 130
        assert "interrupted:" in err and "not run" in err and "Traceback" not in err
        kept = json.loads(results.read_text())
        assert kept["interrupted"]["runs_not_finished"] > 0
        assert 4 <= len(kept["runs"]) < 9
        assert not journal_path(results).exists()
        before = kept["runs"]
    else:
        assert not results.exists()  # bench died before writing: the journal has it all
        _, before = read_journal(journal_path(results))
        assert len(before) >= 4
    done = bench(*args, "--resume")
    assert done.returncode == 0, done.stderr
    assert "resumed:" in done.stderr
    final = json.loads(results.read_text())
    assert len(final["runs"]) == 9 and "interrupted" not in final
    by_key = {(r["planner"], r["run"]): r for r in final["runs"]}
    for old in before:
        assert by_key[(old["planner"], old["run"])] == old  # reused, not rerun
    assert not journal_path(results).exists()


def test_resume_refuses_different_settings(tmp_path):
    results = tmp_path / "r.json"
    args = ["run", str(WORLDS / "single.json"), "--planners", "astar", "--runs", "1", "--json", str(results)]
    assert bench(*args).returncode == 0
    done = bench(*args, "--seed", "9", "--resume")
    assert done.returncode == 2 and "was made with seed = 1, not 9" in done.stderr
    done = bench("run", str(WORLDS / "single.json"), "--resume")
    assert done.returncode == 2 and "--resume needs --json" in done.stderr


def _hostile(tmp_path, name):
    base = json.loads((WORLDS / "single.json").read_text())
    path = tmp_path / f"{name}.json"
    text = None
    if name == "truncated":
        text = json.dumps(base)[:57]
    elif name == "nan":
        text = json.dumps(base).replace('"safety_rim": 0.3', '"safety_rim": NaN')
    elif name == "infinity":
        text = json.dumps(base).replace('"radius": 10.0', '"radius": Infinity')
    elif name == "string":
        base["start"] = ["-7", -5, -2]
    elif name == "two_element":
        base["goal"] = [7.0, 5.0]
    elif name == "enormous":
        base["obstacles"] = [{"center": [0.0, 0.0, 0.0], "radius": 1.0 + i * 1e-6} for i in range(250_001)]
    elif name == "rim":
        base["safety_rim"] = 12.0
    elif name == "newline_name":
        base["name"] = "single\ncrowded  astar  10/10"  # would forge a row of the table
    elif name == "escape_name":
        base["name"] = "single\x1b[2J"  # an ANSI escape: clears the user's terminal
    elif name == "obstacle_name":
        base["obstacles"][0]["name"] = "rock\r"
    elif name == "bidi_description":
        base["description"] = "looks fine \u202e"  # a right-to-left override
    elif name == "outside":
        base["start"] = [-12.0, 0.0, 0.0]
    elif name == "duplicate":
        base["obstacles"] = base["obstacles"] * 2
    elif name == "directory":
        path = tmp_path / "a_directory.json"
        path.mkdir()
        return path
    elif name == "unreadable":
        return "/proc/self/mem"  # exists, but reading it fails with an I/O error
    elif name == "not_utf8":
        path.write_bytes(b'{"name": "\xff\xfe"}')
        return path
    elif name == "deep":
        text = "[" * 100_000
    path.write_text(text if text is not None else json.dumps(base))
    return path


HOSTILE = {
    "truncated": "not valid JSON",
    "nan": "NaN is not a number JSON allows",
    "infinity": "Infinity is not a number JSON allows",
    "string": "start[0]: must be a number, got string '-7'",
    "two_element": "goal: must be a list of 3 numbers [x, y, z], got a list of 2",
    "enormous": "obstacles: has 250001 entries; at most 250000 are supported",
    "rim": "safety_rim: 12.0 leaves no free space",
    "outside": "start: [-12.0, 0.0, 0.0] is outside the boundary",
    "duplicate": "obstacles[1]: duplicates obstacles[0]",
    "directory": "a folder with no world files (*.json) in it",  # a folder is read as a folder of worlds
    "newline_name": "name: must not hold control or invisible characters, found U+000A at position 6",
    "escape_name": "name: must not hold control or invisible characters, found U+001B at position 6",
    "obstacle_name": "obstacles[0].name: must not hold control or invisible characters, found U+000D",
    "bidi_description": "description: must not hold control or invisible characters, found U+202E",
    "unreadable": "cannot read",
    "not_utf8": "cannot read (UnicodeDecodeError",
    "deep": "not valid JSON",
}


@pytest.mark.parametrize("name", sorted(HOSTILE))
def test_hostile_world_files(tmp_path, name):
    path = _hostile(tmp_path, name)
    done = bench("run", str(path), "--runs", "1", "--json", str(tmp_path / "out.json"))
    assert done.returncode == 2, (done.stdout, done.stderr)
    line = refusal(done.stderr)
    assert str(path) in line and HOSTILE[name] in line
    assert not (tmp_path / "out.json").exists()


def test_overlapping_obstacles_and_empty_worlds_are_accepted():
    overlapping = make_world([((0.0, 0.0, 0.0), 1.0), ((0.5, 0.0, 0.0), 1.0)])
    assert len(overlapping.obstacles) == 2
    empty = world_from_dict(
        {"boundary": {"center": [0, 0, 0], "radius": 5}, "obstacles": [], "start": [0, 0, 0], "goal": [1, 1, 1]}
    )
    assert empty.obstacles == ()


def test_unwritable_outputs_fail_before_planning(tmp_path):
    folder = tmp_path / "a_folder"
    folder.mkdir()
    began = time.monotonic()
    done = bench("run", str(WORLDS / "crowded.json"), "--csv", str(folder))
    assert done.returncode == 2 and "is a directory" in done.stderr
    assert time.monotonic() - began < 20 and done.stdout == ""


def test_all_worlds_all_planners_several_seeds_zero_invalid_paths():
    from spherebench.planner import planner_names

    worlds = [WorldEntry(load_world(path), str(path)) for path in sorted(WORLDS.glob("*.json"))]
    planners = [name for name in planner_names() if name not in {cls.name for cls in FAULTY}]
    result = run_benchmark(worlds, planners, runs=2, time_limit_s=0.2, seed=7, jobs=2)
    assert len(result.records) == len(worlds) * len(planners) * 2
    errors = [(r["world"], r["planner"], r["message"]) for r in result.records if r["status"] == "error"]
    assert errors == []
    by_name = {e.world.name: e.world for e in worlds}
    solved = [r for r in result.records if r["solved"]]
    assert {r["world"] for r in solved} == set(by_name)  # every world solved by someone: paths were checked
    for record in solved:
        assert oracle.path_violation(by_name[record["world"]], record["path"]) is None


def test_outputs_get_the_ordinary_file_mode(tmp_path):
    from spherebench.files import write_atomic

    target = tmp_path / "out.json"
    write_atomic(target, "{}")
    mask = os.umask(0)
    os.umask(mask)
    assert (target.stat().st_mode & 0o777) == (0o666 & ~mask)
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


def test_the_api_works_from_a_script_read_on_stdin():
    # a worker must not try to re-run "<stdin>" as the main module's file
    script = (
        "from spherebench.world import load_world\n"
        "from spherebench.planner import Budget, Problem, make_planner\n"
        f"world = load_world({str(WORLDS / 'single.json')!r})\n"
        "print(make_planner('rrtconnect').plan(Problem(world), Budget(1.0), seed=1).status)\n"
    )
    done = subprocess.run([sys.executable, "-"], input=script, cwd=REPO, capture_output=True, text=True, timeout=120)
    assert done.stdout.strip() == "exact", done.stderr
    assert "Traceback" not in done.stderr
