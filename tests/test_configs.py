"""Named configurations: ``bench run --config``, ``--sweep``, and ``--param`` given twice."""

from __future__ import annotations

import csv
import hashlib
import json

import pytest
from conftest import WORLDS, bench

from spherebench.benchmarks.running.configs import parse_config, resolve_configs, split_names, sweep_configs
from spherebench.benchmarks.running.specs import Config
from spherebench.errors import UsageError

CROWDED = str(WORLDS / "crowded.json")


@pytest.fixture(scope="module")
def configured_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("configs")
    done = bench(
        "run",
        CROWDED,
        "--config",
        "fine=astar:step=0.25",
        "--sweep",
        "rrtconnect.range=0.5,2",
        "--planners",
        "astar,fine,rrtconnect",
        "--runs",
        "2",
        "--time-limit",
        "0.5",
        "--iterations",
        "50",
        "--json",
        str(out / "r.json"),
        "--csv",
        str(out / "r.csv"),
    )
    assert done.returncode == 0, done.stderr
    return done, json.loads((out / "r.json").read_text()), list(csv.DictReader((out / "r.csv").open()))


def test_records_name_their_configuration_and_settings(configured_run):
    _, document, _ = configured_run
    runs = document["runs"]
    by_config = {}
    for record in runs:
        by_config.setdefault(record["config"], []).append(record)
    assert list(by_config) == ["astar", "fine", "rrtconnect[range=0.5]", "rrtconnect[range=2]"]
    assert {r["planner"] for r in by_config["fine"]} == {"astar"}
    assert all(r["params"]["step"] == 0.25 for r in by_config["fine"])
    assert all(r["params"]["step"] != 0.25 for r in by_config["astar"])
    assert [r["params"]["range"] for r in by_config["rrtconnect[range=2]"]] == [2, 2]
    assert [r["params"]["range"] for r in by_config["rrtconnect[range=0.5]"]] == [0.5, 0.5]
    # the world's identity: the SHA-256 of its canonical JSON, computed here independently
    data = document["worlds"][0]["data"]
    expected = hashlib.sha256(json.dumps(data, sort_keys=True, separators=(",", ":")).encode()).hexdigest()
    for record in runs:
        assert record["world_sha256"] == expected
        assert record["time_limit_s"] == 0.5 and record["iterations"] == 50
        assert "objective" in record
    assert document["settings"]["planners"] == list(by_config)
    assert document["settings"]["configs"]["fine"] == {"planner": "astar", "params": {"step": 0.25}}


def test_csv_and_table_show_configurations(configured_run):
    done, _, rows = configured_run
    assert [row["config"] for row in rows[::2]] == ["astar", "fine", "rrtconnect[range=0.5]", "rrtconnect[range=2]"]
    assert {row["time_limit_s"] for row in rows} == {"0.5"} and {row["iterations"] for row in rows} == {"50"}
    assert all(len(row["world_sha256"]) == 64 for row in rows)
    names = [line.split()[1] for line in done.stdout.splitlines()[2:] if line.strip()]
    assert names == ["astar", "fine", "rrtconnect[range=0.5]", "rrtconnect[range=2]"]


def test_resume_keys_runs_by_configuration(configured_run, tmp_path):
    # the same command with --resume reuses every run: configurations of one planner are not confused
    _, document, _ = configured_run
    target = tmp_path / "r.json"
    target.write_text(json.dumps(document))
    done = bench(
        "run",
        CROWDED,
        "--config",
        "fine=astar:step=0.25",
        "--sweep",
        "rrtconnect.range=0.5,2",
        "--planners",
        "astar,fine,rrtconnect",
        "--runs",
        "2",
        "--time-limit",
        "0.5",
        "--iterations",
        "50",
        "--json",
        str(target),
        "--resume",
    )
    assert done.returncode == 0, done.stderr
    assert "resumed: 8 runs reused" in done.stderr and "0 run now" in done.stderr
    # another configuration's parameters are other settings: refused
    changed = bench(
        "run",
        CROWDED,
        "--config",
        "fine=astar:step=0.3",
        "--sweep",
        "rrtconnect.range=0.5,2",
        "--planners",
        "astar,fine,rrtconnect",
        "--runs",
        "2",
        "--time-limit",
        "0.5",
        "--iterations",
        "50",
        "--json",
        str(target),
        "--resume",
    )
    assert changed.returncode == 2 and "configs" in changed.stderr


@pytest.mark.parametrize(
    "args, message",
    [
        (["--param", "astar.step=0.25", "--param", "astar.step=0.5"], "astar.step: given twice"),
        (["--planners", "astar,astar"], "'astar' is listed twice"),
        (["--config", "astar=astar:step=0.25"], "that is a planner's name"),
        (["--config", "fine=astar:stepp=0.25"], "unknown parameter 'stepp'"),
        (["--config", "fine=astar:step=0.25", "--planners", "astar"], "--config fine: defined but not in --planners"),
        (["--config", "fine=nosuch:step=1"], "unknown planner 'nosuch'"),
        (["--sweep", "astar.step=0.25,0.25"], "a value is given twice"),
        (["--sweep", "astar.step"], "expected PLANNER.KEY=V1,V2"),
    ],
)
def test_bad_configurations_are_refused(args, message, tmp_path):
    done = bench("run", CROWDED, "--runs", "1", "--time-limit", "0.1", *args, "--json", str(tmp_path / "x.json"))
    assert done.returncode == 2, done.stderr
    assert message in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "x.json").exists()


def test_same_param_twice_with_the_same_value_is_accepted():
    done = bench(
        "run",
        CROWDED,
        "--planners",
        "astar",
        "--runs",
        "1",
        "--time-limit",
        "0.5",
        "--param",
        "astar.step=0.5",
        "--param",
        "astar.step=0.5",
    )
    assert done.returncode == 0, done.stderr


def test_parsing_and_resolution():
    assert parse_config("fine=astar:step=0.25,weight=3") == Config("fine", "astar", {"step": 0.25, "weight": 3})
    assert split_names("a,b[k=1,j=2],c") == ["a", "b[k=1,j=2]", "c"]
    swept = sweep_configs([("rrtstar", "range", [("1", 1), ("2", 2)]), ("rrtstar", "goal_bias", [("0.1", 0.1)])])
    assert [c.name for c in swept] == ["rrtstar[range=1,goal_bias=0.1]", "rrtstar[range=2,goal_bias=0.1]"]
    assert swept[1].params == {"range": 2, "goal_bias": 0.1}
    fine = Config("fine", "astar", {"step": 0.25})
    chosen = resolve_configs("rrtstar,fine,astar", [fine], swept, ("astar",))
    assert [c.name for c in chosen] == [*(c.name for c in swept), "fine", "astar"]
    assert [c.name for c in resolve_configs(None, [fine], [], ("astar", "prm"))] == ["fine"]
    assert [c.name for c in resolve_configs(None, [], [], ("astar", "prm"))] == ["astar", "prm"]
    with pytest.raises(UsageError, match="defined twice"):
        resolve_configs(None, [fine, fine], [], ())


def test_sensing_runs_and_the_ompl_log_keep_configurations_apart(tmp_path):
    log = tmp_path / "x.log"
    done = bench(
        "run",
        "single",
        "--config",
        "fine=astar:step=0.25",
        "--planners",
        "astar,fine",
        "--runs",
        "1",
        "--sensing",
        "3",
        "--json",
        str(tmp_path / "s.json"),
        "--ompl-log",
        str(log),
        "--quiet",
    )
    assert done.returncode == 0, done.stderr
    runs = {r["config"]: r for r in json.loads((tmp_path / "s.json").read_text())["runs"]}
    assert set(runs) == {"astar", "fine"} and runs["fine"]["params"]["step"] == 0.25
    # each configuration's full-knowledge plan is its own (its own step), not the planner's
    assert runs["astar"]["full_knowledge_length"] != runs["fine"]["full_knowledge_length"]
    lines = log.read_text().splitlines()
    assert "2 planners" in lines
    start = lines.index("2 planners")
    assert lines[start + 1] == "astar" and "fine" in lines[start + 2 :]
    assert "step = 0.25" in lines[lines.index("fine") :]
