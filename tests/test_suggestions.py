"""Every refusal of an unknown name suggests the closest valid ones, case-insensitive matches first."""

import json

import pytest
from conftest import WORLDS, refusal
from test_cli import bench

from spherebench.errors import ParameterError, UsageError, WorldError, closest, did_you_mean
from spherebench.planner import make_planner
from spherebench.world import world_from_dict


def test_case_insensitive_matches_come_first():
    assert closest("RRT", ["rrtstar", "rrtconnect", "rrt", "prm"]) == ["rrt", "rrtstar"]
    assert closest("Astar", ["astar-w1", "astar", "thetastar"])[0] == "astar"
    assert did_you_mean("qqqq", ["astar", "rrt"]) == ""
    # the name itself is never suggested
    assert "astar" not in closest("astar", ["astar", "astar-w1"])


BASE = json.loads((WORLDS / "single.json").read_text())


@pytest.mark.parametrize(
    "change, expected",
    [
        (lambda d: d.__setitem__("obstacle", d.pop("obstacles")), "obstacle: unknown key (did you mean 'obstacles'?)"),
        (lambda d: d.__setitem__("Start", d.pop("start")), "Start: unknown key (did you mean 'start'?"),
        (lambda d: d["boundary"].__setitem__("raduis", d["boundary"].pop("radius")), "(did you mean 'radius'?)"),
        (
            lambda d: d["obstacles"][0].__setitem__("centre", d["obstacles"][0].pop("center")),
            "obstacles[0].centre: unknown key (did you mean 'center'?)",
        ),
        (
            lambda d: d.__setitem__("reference", {"lenght": 1, "planner": "x", "time_limit_s": 1, "date": "d"}),
            "reference.lenght: unknown key (did you mean 'length'?)",
        ),
        (
            lambda d: d.__setitem__(
                "generator", {"family": "x", "params": {}, "seed": 1, "index": 0, "solvable": True, "sead": 1}
            ),
            "generator.sead: unknown key (did you mean 'seed'?)",
        ),
    ],
)
def test_world_keys_at_every_level(change, expected):
    data = json.loads(json.dumps(BASE))
    change(data)
    with pytest.raises(WorldError) as caught:
        world_from_dict(data, source="w.json")
    assert expected in str(caught.value)


def test_planners_and_parameters_in_the_api():
    with pytest.raises(ParameterError, match=r"unknown planner 'RRTConnect' \(did you mean 'rrtconnect'\?\)"):
        make_planner("RRTConnect")
    with pytest.raises(ParameterError, match=r"unknown parameter 'stp' \(did you mean 'step'\?\)"):
        make_planner("astar", stp=0.5).get_params()
    with pytest.raises(ParameterError, match=r"did you mean 'range'\?"):
        make_planner("rrtconnect", Range=1.0).get_params()


def test_families_and_their_parameters():
    from spherebench.benchmarks.worlds.families import family, resolve_params

    with pytest.raises(UsageError, match=r"unknown family 'Narow' \(did you mean 'narrow'\?\)"):
        family("Narow")
    with pytest.raises(UsageError, match=r"unknown parameter 'clearence' \(did you mean 'clearance'\?\)"):
        resolve_params("narrow", ["clearence=0.3"])


def test_bundled_worlds_and_file_formats():
    from spherebench.files import format_of
    from spherebench.world import resolve_world

    with pytest.raises(WorldError, match=r"did you mean 'crowded'\?"):
        resolve_world("Crowded")
    with pytest.raises(UsageError, match=r"unknown picture format '\.pgn' \(did you mean '\.png'\?\)"):
        format_of("out.pgn", (".png", ".svg", ".pdf"), "--plot", "picture")


@pytest.mark.parametrize(
    "args, expected",
    [
        (["run", "single", "--planners", "RRTConnect"], "unknown planner 'RRTConnect' (did you mean 'rrtconnect'?)"),
        (["run", "single", "--param", "RRTConnect.range=1"], "(did you mean 'rrtconnect'?)"),
        (["run", "single", "--param", "astar.stepp=1"], "unknown parameter 'stepp' (did you mean 'step'?)"),
        (["run", "single", "--plannrs", "astar"], "(did you mean '--planners'"),
        (["run", "single", "--objective", "lenght"], "invalid choice: 'lenght' (did you mean 'length'?)"),
        (["run", "single", "--plot", "out.pgn"], "(did you mean '.png'?)"),
        (["rnu", "single"], "invalid choice: 'rnu' (did you mean 'run'?)"),
        (["run", "singel"], "no bundled world of that name (did you mean 'single'?)"),
        (["planners", "RRTstar"], "(did you mean 'rrtstar'"),
        (["generate", "radnom", "--out", "x"], "unknown family 'radnom' (did you mean 'random' or 'random-box'?)"),
        (["export", "single", "--out", "w.glbb"], "(did you mean '.glb'"),
        (["paper", "--figures", "1a"], "(did you mean '1-a'"),
    ],
)
def test_bench_suggests(tmp_path, args, expected):
    done = bench(*args, cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    assert expected in refusal(done.stderr)


def test_a_world_files_planner_names_are_checked_with_suggestions(tmp_path):
    data = dict(BASE, planners={"RRTStar": {}})
    path = tmp_path / "w.json"
    path.write_text(json.dumps(data))
    done = bench("run", str(path), "--planners", "astar", "--runs", "1")
    assert done.returncode == 2
    assert "planners: unknown planner 'RRTStar' (did you mean 'rrtstar'" in refusal(done.stderr)


def test_bench_report_suggests_a_reference_planner_it_has(tmp_path):
    out = tmp_path / "r.json"
    done = bench("run", "single", "--planners", "astar,rrtconnect", "--runs", "1", "--json", str(out), "--quiet")
    assert done.returncode == 0, done.stderr
    report = bench("report", str(out), "--against", "ASTAR")
    assert report.returncode == 0
    expected = "no comparisons: no family has runs of the reference configuration 'ASTAR' (did you mean 'astar'?)"
    assert expected in report.stdout
