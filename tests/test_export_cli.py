"""``bench run --mesh/--plot/--ompl-log``, ``bench export`` and ``bench plot`` end to end."""

from __future__ import annotations

import json
import shutil
import sqlite3
import subprocess
import sys
from pathlib import Path

import oracle
import pytest

from spherebench.benchmarks.cli import main
from spherebench.mesh import load_scene
from spherebench.world import load_world

REPO = Path(__file__).resolve().parents[1]
SINGLE = str(REPO / "worlds" / "single.json")
MULTI = str(REPO / "worlds" / "multi.json")


def statistics_script() -> str:
    beside = Path(sys.executable).with_name("ompl_benchmark_statistics")
    return str(beside) if beside.exists() else shutil.which("ompl_benchmark_statistics") or "ompl_benchmark_statistics"


@pytest.fixture(scope="module")
def benchmark(tmp_path_factory):
    """One real `bench run` asking for every output at once (the issue's "done means" command)."""
    folder = tmp_path_factory.mktemp("run")
    out = {name: folder / name for name in ("results.json", "out.glb", "out.png", "out.log")}
    status = main(
        [
            "run",
            SINGLE,
            "--planners",
            "astar,rrtstar,rrtconnect",
            "--runs",
            "2",
            "--time-limit",
            "0.2",
            "--json",
            str(out["results.json"]),
            "--mesh",
            str(out["out.glb"]),
            "--plot",
            str(out["out.png"]),
            "--ompl-log",
            str(out["out.log"]),
            "--quiet",
        ]
    )
    assert status == 0
    out["document"] = json.loads(out["results.json"].read_text())
    return out


def test_run_writes_a_scene_with_every_solved_path(benchmark):
    world = load_world(SINGLE)
    solved = [r for r in benchmark["document"]["runs"] if r["solved"]]
    assert solved
    for record in solved:
        assert oracle.path_violation(world, record["path"]) is None
    scene = load_scene(benchmark["out.glb"].read_bytes(), ".glb")
    paths = sorted(name for name in scene.geometry if name.startswith("path "))
    assert paths == sorted(f"path {r['planner']} run {r['run']}" for r in solved)
    assert {"boundary", "start", "goal", "obstacle 0"} <= set(scene.geometry)


def test_run_writes_a_picture_and_a_log_ompls_script_reads(benchmark, tmp_path):
    assert benchmark["out.png"].read_bytes().startswith(b"\x89PNG")
    database = tmp_path / "arena.db"
    subprocess.run(
        [statistics_script(), str(benchmark["out.log"]), "-d", str(database)],
        check=True,
        capture_output=True,
        timeout=120,
    )
    with sqlite3.connect(database) as db:
        names = [row[0] for row in db.execute("SELECT name FROM plannerConfigs ORDER BY id")]
        runs = db.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
    assert names == ["astar", "rrtstar", "rrtconnect"] and runs == 6


def test_export_world_alone_and_with_its_paths(benchmark, tmp_path):
    alone, with_paths = tmp_path / "alone.glb", tmp_path / "paths.obj"
    assert main(["export", SINGLE, "--out", str(alone)]) == 0
    assert not any(n.startswith("path ") for n in load_scene(alone.read_bytes(), ".glb").geometry)
    assert (
        main(["export", SINGLE, "--results", str(benchmark["results.json"]), "--out", str(with_paths), "--rim-shells"])
        == 0
    )
    objects = [item[2:] for item in with_paths.read_text().splitlines() if item.startswith("o ")]
    assert "rim shell 0" in objects
    assert sorted(o for o in objects if o.startswith("path ")) == sorted(
        f"path {r['planner']} run {r['run']}" for r in benchmark["document"]["runs"] if r["solved"]
    )


def test_export_picture_and_log(benchmark, tmp_path):
    picture, log = tmp_path / "world.svg", tmp_path / "world.log"
    assert main(["export", SINGLE, "--out", str(picture)]) == 0
    assert picture.read_text().startswith("<?xml")
    assert main(["export", SINGLE, "--results", str(benchmark["results.json"]), "--out", str(log)]) == 0

    def lasting(text: str) -> list[str]:
        # the date and the total time are the run's, not the file's: the rest must be the same log
        return [
            item for item in text.splitlines() if not item.startswith("Starting at") and "seconds spent" not in item
        ]

    assert lasting(log.read_text()) == lasting(benchmark["out.log"].read_text())


def test_plot_results_to_each_format(benchmark, tmp_path):
    for suffix, magic in ((".png", b"\x89PNG"), (".pdf", b"%PDF")):
        target = tmp_path / f"bench{suffix}"
        assert main(["plot", str(benchmark["results.json"]), "--out", str(target)]) == 0
        assert target.read_bytes().startswith(magic)


@pytest.mark.parametrize(
    "argv, message",
    [
        (["export", SINGLE, "--out", "{tmp}/x.fbx"], "unknown format '.fbx'"),
        (["export", SINGLE, "--out", "{tmp}/x.log"], "give them with --results"),
        (["export", MULTI, "--results", "{results}", "--out", "{tmp}/x.glb"], "no runs of world 'multi'"),
        (["export", SINGLE, "--results", "{tmp}/missing.json", "--out", "{tmp}/x.glb"], "no such results file"),
        (["plot", "{bad}", "--out", "{tmp}/x.png"], "format: expected 'spherebench-results/1'"),
        (["plot", "{results}", "--out", "{tmp}/x.gif"], "unknown picture format '.gif'"),
        (["plot", "{results}", "--worlds", "nowhere", "--out", "{tmp}/x.png"], "has no world 'nowhere'"),
        (["run", SINGLE, "--mesh", "{tmp}/x.fbx", "--json", "{tmp}/r.json"], "unknown mesh format '.fbx'"),
        (["run", SINGLE, "--ompl-log", "{tmp}/no/such/folder/x.log", "--json", "{tmp}/r.json"], "does not exist"),
        (["run", SINGLE, "--mesh", "{tmp}/same.glb", "--ompl-log", "{tmp}/same.glb"], "must name different files"),
    ],
)
def test_bad_input_is_one_line_exit_2_and_writes_nothing(benchmark, tmp_path, capsys, argv, message):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"format": "something else"}))
    argv = [a.format(tmp=tmp_path, results=benchmark["results.json"], bad=bad) for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.json"]  # no output, not even the --json


def test_several_worlds_get_one_mesh_and_log_each(tmp_path, capsys):
    status = main(
        [
            "run",
            SINGLE,
            MULTI,
            "--planners",
            "astar",
            "--runs",
            "1",
            "--mesh",
            str(tmp_path / "w.glb"),
            "--ompl-log",
            str(tmp_path / "w.log"),
        ]
    )
    assert status == 0
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["w-multi.glb", "w-multi.log", "w-single.glb", "w-single.log"]
    assert "wrote " + str(tmp_path / "w-multi.glb") in capsys.readouterr().err
    assert (tmp_path / "w-multi.log").read_text().splitlines()[1] == "Experiment multi"
