"""Reference lengths: found by the strongest planners, stored without touching the rest of the file."""

from __future__ import annotations

import json
import shutil

import pytest
from conftest import WORLDS, bench

from spherebench.benchmarks.worlds.reference import Reference, with_reference
from spherebench.errors import WorldError
from spherebench.world import load_world, world_from_dict

REFERENCE = Reference(length=19.5, planner="bitstar", time_limit_s=5.0, date="2026-01-02")


def test_adding_and_replacing_the_key_changes_nothing_else():
    text = (WORLDS / "single.json").read_text()
    added = with_reference(text, REFERENCE)
    assert added.startswith(text.rstrip()[:-1].rstrip())  # every byte before the closing brace kept
    assert json.loads(added)["reference"] == REFERENCE.as_dict()
    again = with_reference(added, Reference(18.0, "astar-sc", 1.0, "2026-02-03"))
    assert (
        again.replace(
            '"length": 18.0, "planner": "astar-sc", "time_limit_s": 1.0, "date": "2026-02-03"',
            '"length": 19.5, "planner": "bitstar", "time_limit_s": 5.0, "date": "2026-01-02"',
        )
        == added
    )
    compact = '{"a":1,"reference":{"length":1},"b":[2]}'
    assert with_reference(compact, REFERENCE) == compact.replace('{"length":1}', json.dumps(REFERENCE.as_dict()))


def test_bench_reference_writes_a_bound_every_planner_respects(tmp_path):
    path = tmp_path / "single.json"
    shutil.copy(WORLDS / "single.json", path)
    before = path.read_text()
    done = bench("reference", str(path), "--time-limit", "0.5", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    world = load_world(path)
    assert world.reference["time_limit_s"] == 0.5 and world.reference["planner"]
    assert path.read_text().startswith(before.rstrip()[:-1].rstrip())
    out = tmp_path / "r.json"
    done = bench(
        "run",
        str(path),
        "--planners",
        "astar,astar-w1,rrtconnect,rrtstar",  # none of them is one of the planners bench reference runs
        "--runs",
        "2",
        "--json",
        str(out),
        "--quiet",
        cwd=tmp_path,
    )
    assert done.returncode == 0, done.stderr
    assert "length / ref" in done.stdout
    lengths = [r["path_length"] for r in json.loads(out.read_text())["runs"] if r["solved"]]
    # the reference is the shortest path found by other planners (shortcut lattice planners, simplified
    # informed planners): none of these beats it
    assert min(lengths) >= world.reference["length"] - 1e-9


def test_a_bundled_name_is_not_a_file_to_write(tmp_path):
    done = bench("reference", "crowded", cwd=tmp_path)
    assert done.returncode == 2 and "no such world file" in done.stderr and done.stderr.count("\n") == 1


@pytest.mark.parametrize(
    "reference, message",
    [
        ({"length": -1, "planner": "x", "time_limit_s": 1, "date": "d"}, "reference.length: must be > 0"),
        ({"length": 1, "planner": "x", "time_limit_s": 1}, "reference.date: is required"),
        ({"length": 1, "planner": "x\n", "time_limit_s": 1, "date": "d"}, "reference.planner: must not hold control"),
        ({"length": 1, "planner": "x", "time_limit_s": 1, "date": "d", "by": "me"}, "reference.by: unknown key"),
    ],
)
def test_bad_reference_values_are_refused(reference, message):
    data = {**json.loads((WORLDS / "single.json").read_text()), "reference": reference}
    with pytest.raises(WorldError, match=message):
        world_from_dict(data)
