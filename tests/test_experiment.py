"""Experiment files (`bench run experiment.toml`): the documented example runs, a results file reruns its
experiment, and bad keys are refused with one line naming the file and the key."""

from __future__ import annotations

import json
import re

import pytest
from conftest import REPO, bench

DOC = REPO / "docs" / "experiments.md"


def doc_example() -> str:
    """The complete example of docs/experiments.md: its first ```toml block."""
    return re.search(r"```toml\n(.*?)```", DOC.read_text(encoding="utf-8"), re.S).group(1)


@pytest.fixture(scope="module")
def example(tmp_path_factory):
    folder = tmp_path_factory.mktemp("experiment")
    (folder / "experiment.toml").write_text(doc_example())
    done = bench("run", "experiment.toml", "--quiet", cwd=folder)
    assert done.returncode == 0, done.stderr
    return folder, json.loads((folder / "results.json").read_text())


def test_the_documented_example_runs_and_writes_its_outputs(example):
    folder, document = example
    assert (folder / "results.csv").is_file() and (folder / "report.html").is_file()
    assert [w["name"] for w in document["worlds"]] == ["single", "random-7-000", "random-7-001"]
    assert document["worlds"][1]["data"]["generator"]["family"] == "random"
    assert document["settings"]["runs"] == 4 and document["settings"]["time_limit_s"] == 0.5
    configs = list(dict.fromkeys(r["config"] for r in document["runs"]))
    assert configs == ["astar", "fine", "rrtconnect[range=1.0]", "rrtconnect[range=3.0]"]
    for record in document["runs"]:
        if record["planner"] == "astar":
            assert record["params"]["weight"] == 2.0  # [params.astar], under every astar configuration
            assert record["params"]["step"] == (0.25 if record["config"] == "fine" else 0.5)
        assert record["iterations"] == 100 and record["time_limit_s"] == 0.5
    assert len(document["runs"]) == 3 * 4 * 4
    experiment = document["experiment"]
    assert experiment["format"] == "spherebench-experiment/1"
    assert experiment["configs"]["rrtconnect[range=3.0]"] == {"planner": "rrtconnect", "params": {"range": 3.0}}
    assert experiment["params"] == {"astar": {"weight": 2.0}}


def test_bench_run_on_the_results_file_reproduces_the_experiment(example):
    folder, document = example
    done = bench("run", "results.json", "--json", "again.json", "--quiet", cwd=folder)
    assert done.returncode == 0, done.stderr
    again = json.loads((folder / "again.json").read_text())

    def identity(record):
        return (record["world_sha256"], record["config"], record["seed"], json.dumps(record["params"], sort_keys=True))

    assert [identity(r) for r in again["runs"]] == [identity(r) for r in document["runs"]]
    assert again["settings"] == document["settings"]
    # the A* is deterministic: the same worlds and parameters give the same paths
    astar = [(r["path_length"], r["path"]) for r in document["runs"] if r["planner"] == "astar"]
    assert astar == [(r["path_length"], r["path"]) for r in again["runs"] if r["planner"] == "astar"]
    # the results file read was not overwritten, and its own outputs were not reused
    assert json.loads((folder / "results.json").read_text())["runs"] == document["runs"]


@pytest.mark.parametrize(
    "change, message",
    [
        ("runz = 3\n", "experiment.toml: runz: unknown key; the keys allowed here are worlds, families, planners"),
        ("runs = 0\n", "experiment.toml: runs: must be a whole number >= 1, got 0"),
        ('sensing = "far"\n', "experiment.toml: sensing: must be a finite number > 0, got 'far'"),
        ('objective = "speed"\n', "experiment.toml: objective: must be one of length, clearance"),
        ("[outputs]\njsn = 'x.json'\n", "experiment.toml: outputs.jsn: unknown key; the keys allowed here are json"),
        ("[configs.fine]\nplannr = 'astar'\n", "experiment.toml: configs.fine.plannr: unknown key"),
        ("[configs.fine]\nplanner = 'astar'\nparams = {stepp = 1}\n", "unknown parameter 'stepp'"),
        ("[[families]]\nfamly = 'random'\n", "experiment.toml: families[0].famly: unknown key"),
        ("[sweep.rrtconnect]\nrange = 2\n", "experiment.toml: sweep.rrtconnect.range: must be a non-empty list"),
        ("runs = [\n", "experiment.toml: not valid TOML"),
    ],
)
def test_bad_keys_are_refused_with_one_line(tmp_path, change, message):
    base = 'worlds = ["single"]\ntime_limit = 0.2\nplanners = ["astar"]\n'
    text = change + base if not change.startswith("[") else base + change
    (tmp_path / "experiment.toml").write_text(text)
    done = bench("run", "experiment.toml", "--json", "out.json", cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    assert done.stderr.count("\n") == 1 and message in done.stderr, done.stderr
    assert not (tmp_path / "out.json").exists()


def test_no_world_and_options_the_file_holds_are_refused(tmp_path):
    (tmp_path / "experiment.toml").write_text("runs = 2\n")
    done = bench("run", "experiment.toml", cwd=tmp_path)
    assert done.returncode == 2 and "experiment.toml: worlds: no world named" in done.stderr
    (tmp_path / "experiment.toml").write_text('worlds = ["single"]\n')
    done = bench("run", "experiment.toml", "--runs", "3", cwd=tmp_path)
    assert done.returncode == 2 and "--runs: set it in experiment.toml" in done.stderr


def test_a_results_file_without_an_experiment_is_refused(tmp_path):
    old = {"format": "spherebench-results/1", "settings": {}, "worlds": [], "runs": []}
    (tmp_path / "old.json").write_text(json.dumps(old))
    done = bench("run", "old.json", cwd=tmp_path)
    assert done.returncode == 2 and "old.json: records no experiment" in done.stderr
