"""The worlds installed with the package: by name in bench run and export, listed by bench worlds."""

from __future__ import annotations

import json

import pytest
from conftest import WORLDS, bench

from spherebench.errors import WorldError
from spherebench.world import bundled_worlds, resolve_world

PAPER_WORLDS = ["crowded", "cup", "multi", "pocket", "single", "wall"]
# the paper's six and the box arena that shows the second kind of boundary
BUNDLED_WORLDS = sorted([*PAPER_WORLDS, "warehouse"])


def test_every_world_of_the_repository_is_bundled_and_identical():
    bundled = bundled_worlds()
    assert list(bundled) == BUNDLED_WORLDS == sorted(p.stem for p in WORLDS.glob("*.json"))
    for name, path in bundled.items():
        assert path.read_bytes() == (WORLDS / f"{name}.json").read_bytes()


def test_a_file_wins_over_a_bundled_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "crowded").write_text("{}")
    assert resolve_world("crowded") == tmp_path.joinpath("crowded").relative_to(tmp_path)
    assert resolve_world("single") == bundled_worlds()["single"]


def test_an_unknown_name_lists_the_bundled_ones():
    with pytest.raises(
        WorldError,
        match=r"^nosuchworld: no such file, and no bundled world of that name "
        r"\(bundled: crowded, cup, multi, pocket, single, wall, warehouse\)$",
    ):
        resolve_world("nosuchworld")


def test_bench_run_takes_a_bundled_name_from_any_directory(tmp_path):
    out = tmp_path / "r.json"
    done = bench("run", "single", "--planners", "astar", "--runs", "1", "--json", str(out), "--quiet", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    document = json.loads(out.read_text())
    assert document["runs"][0]["status"] == "exact"
    assert document["worlds"][0]["file"] == str(bundled_worlds()["single"])


def test_bench_run_with_an_unknown_world_is_one_line_and_exit_2(tmp_path):
    done = bench("run", "nosuchworld", "--json", str(tmp_path / "r.json"), cwd=tmp_path)
    assert done.returncode == 2
    assert done.stderr.splitlines() == [
        "WorldError: nosuchworld: no such file, and no bundled world of that name "
        "(bundled: crowded, cup, multi, pocket, single, wall, warehouse)"
    ]
    assert not (tmp_path / "r.json").exists()


def test_bench_worlds_lists_every_bundled_world(tmp_path):
    done = bench("worlds", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    names = [line.split()[0] for line in done.stdout.splitlines()[2:9]]
    assert names == BUNDLED_WORLDS
    assert "crowded    Paper Fig. 1(c)" in done.stdout
    assert "warehouse  A box arena" in done.stdout


def test_the_bundled_box_world_loads_as_a_box_and_every_paper_world_as_the_ball():
    from spherebench.world import Box, Sphere, load_world

    assert isinstance(load_world("warehouse").boundary, Box)
    assert all(type(load_world(name).boundary) is Sphere for name in PAPER_WORLDS)


def test_bench_paper_finds_its_worlds_from_any_directory(tmp_path):
    done = bench("paper", "--figures", "1-a", "--repeats", "1", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert "| 1-a | single |" in done.stdout


def test_bench_export_takes_a_bundled_name(tmp_path):
    done = bench("export", "multi", "--out", str(tmp_path / "multi.png"), cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "multi.png").read_bytes()[:4] == b"\x89PNG"
