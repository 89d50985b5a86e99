"""The speed suite's VAMP section: its skip, its exact re-check of foreign paths, and its verdicts.

None of this needs VAMP: the skip is tested with modules that are missing or die as a build for
another processor does, the re-check with hand-made paths, the verdicts with numbers written
here, and the section's loop with a stand-in module that answers VAMP's calls (its paths are
straight lines, so the re-check has something to refute).  No speed is asserted.
"""

from __future__ import annotations

import math
import types

import numpy as np
import pytest
from conftest import WORLDS

from spherebench.benchmarks.perf.options import Settings
from spherebench.benchmarks.perf.sections import alternatives
from spherebench.benchmarks.perf.sections.limits import vamp_headline
from spherebench.benchmarks.perf.sections.limits.vamp_headline import (
    NOT_INSTALLED,
    RecheckTally,
    fastest_verdict,
    penetration,
    shortest_verdict,
)
from spherebench.planner import Budget, Problem, make_planner
from spherebench.validity import ValidityChecker
from spherebench.world import load_world, world_from_dict


@pytest.fixture(autouse=True)
def fresh_status():
    vamp_headline.vamp_status.cache_clear()
    yield
    vamp_headline.vamp_status.cache_clear()


# ------------------------------------------------------------------ the skip


def test_without_vamp_the_section_is_skipped_with_one_line(tmp_path, capsys):
    result = vamp_headline.section(Settings(out=tmp_path, quick=True), module="spherebench_no_such_vamp")
    assert result == {"skipped": NOT_INSTALLED}
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "vamp is not installed" in err[0] and "pip install vamp-planner" in err[0]
    lines = vamp_headline.report_lines(result)
    assert lines[1] == NOT_INSTALLED and lines[2:] == [""]  # the heading, the note, nothing else


def test_a_vamp_that_dies_with_illegal_instruction_is_skipped_and_the_suite_lives(tmp_path, monkeypatch):
    # a wheel built for another processor stops the importing process with SIGILL
    package = tmp_path / "sigill_vamp"
    package.mkdir()
    (package / "__init__.py").write_text("import os, signal\nos.kill(os.getpid(), signal.SIGILL)\n")
    monkeypatch.setenv("PYTHONPATH", str(tmp_path))
    ok, note = vamp_headline.vamp_status("sigill_vamp")
    assert not ok and "Illegal instruction" in note and "\n" not in note


def test_a_vamp_that_imports_but_breaks_is_named_in_one_line(tmp_path, monkeypatch):
    package = tmp_path / "broken_vamp"
    package.mkdir()
    (package / "__init__.py").write_text("raise ImportError('libfoo.so: cannot open shared object file')\n")
    monkeypatch.setenv("PYTHONPATH", str(tmp_path))
    ok, note = vamp_headline.vamp_status("broken_vamp")
    assert not ok and "libfoo.so" in note and "not installed" not in note and "\n" not in note


def test_the_alternatives_table_asks_the_same_probe(monkeypatch):
    monkeypatch.setattr(vamp_headline, "vamp_status", lambda module="vamp": (False, NOT_INSTALLED))
    assert not alternatives.available("vamp")
    assert alternatives.missing_note("vamp") == "vamp is not installed (pip install vamp-planner)"
    assert "vamp" in alternatives.RUNNERS and "vamp" not in alternatives.LATTICE_RUNNERS
    monkeypatch.setattr(vamp_headline, "vamp_status", lambda module="vamp": (True, ""))
    assert alternatives.available("vamp")


# ------------------------------------------------------------------ the exact re-check


def test_a_path_through_an_obstacle_is_counted_with_its_penetration():
    world = load_world(WORLDS / "single.json")  # one sphere (radius 3, rim 0.3) on the start-goal line
    straight = np.array([world.start, world.goal], dtype=np.float32)  # as VAMP would hand it back
    tally = RecheckTally()
    assert tally.add(world, straight) is False
    assert (tally.checked, tally.failed) == (1, 1)
    assert "segment 0" in tally.first_reason
    assert tally.worst_penetration == pytest.approx(3.3, abs=1e-12)  # the line meets the centre: 3 + 0.3


def test_a_grazing_vamp_like_path_is_counted_and_its_depth_measured():
    world = world_from_dict(
        {
            "boundary": {"center": [0, 0, 0], "radius": 10},
            "obstacles": [{"center": [0, 0, 0], "radius": 1}],
            "start": [-2, 1 - 4.5e-5, 0],
            "goal": [2, 1 - 4.5e-5, 0],
        }
    )
    tally = RecheckTally()
    valid = tally.add(world, np.array([world.start, world.goal]))
    assert not valid and tally.failed == 1
    assert tally.worst_penetration == pytest.approx(4.5e-5, rel=1e-9)  # 1 - (1 - 4.5e-5)
    around = np.array([world.start, [0.0, 1.5, 0.0], world.goal])
    assert tally.add(world, around) is True
    assert (tally.checked, tally.failed) == (2, 1)


def test_the_float32_start_is_taken_as_the_start_and_the_wall_is_checked():
    world = world_from_dict(
        {
            "boundary": {"center": [0, 0, 0], "radius": 5},
            "obstacles": [],
            "start": [0.1, 0.2, 0.3],
            "goal": [3.3, 0.2, 0.1],
        }
    )
    rounded = np.array([world.start, world.goal], dtype=np.float32)
    assert not np.array_equal(rounded[0].astype(float), world.start)
    assert RecheckTally().add(world, rounded) is True
    outside = np.array([world.start, [0.0, 5.1, 0.0], world.goal])
    tally = RecheckTally()
    assert tally.add(world, outside) is False
    assert tally.worst_penetration == pytest.approx(0.1, abs=1e-12)
    assert penetration(world, rounded) == 0.0


# ------------------------------------------------------------------ the verdicts


def ours(**rows):
    return {name.replace("_", "-"): row for name, row in rows.items()}


def test_the_fastest_verdict_needs_strictly_less_time_and_a_re_proven_path():
    faster = ours(astar={"solve_s": 19e-6, "all_valid": True}, rrtconnect={"solve_s": 30e-6, "all_valid": True})
    got = fastest_verdict(20e-6, faster)
    assert got["met"] and got["planner"] == "astar" and got["ratio"] == pytest.approx(0.95)
    assert not fastest_verdict(19e-6, faster)["met"]  # equal time is not less time
    # the quickest run whose path failed the re-check does not count
    invalid = ours(astar={"solve_s": 1e-6, "all_valid": False}, rrtconnect={"solve_s": 30e-6, "all_valid": True})
    got = fastest_verdict(20e-6, invalid)
    assert not got["met"] and got["planner"] == "rrtconnect" and got["ratio"] == pytest.approx(1.5)
    assert not fastest_verdict(None, faster)["met"]


def test_the_shortest_verdict_takes_lattice_paths_within_half_a_percent_and_three_times():
    reference = 18.0
    rows = ours(
        astar={"solve_s": 10e-6, "all_valid": True, "length": reference * 1.03},  # fast but long
        astar_sc={"solve_s": 90e-6, "all_valid": True, "length": reference * 1.0049},
        thetastar_sc={"solve_s": 200e-6, "all_valid": True, "length": reference * 1.0001},
        rrtconnect={"solve_s": 5e-6, "all_valid": True, "length": reference},  # not a lattice path
    )
    got = shortest_verdict(30e-6, rows, reference)
    assert got["planner"] == "astar-sc" and got["ratio"] == pytest.approx(3.0) and got["met"]
    assert not shortest_verdict(29.9e-6, rows, reference)["met"]  # 3.01x
    rows["astar-sc"]["length"] = reference * 1.0051
    got = shortest_verdict(30e-6, rows, reference)
    assert got["planner"] == "thetastar-sc" and not got["met"]  # 6.7x
    rows["thetastar-sc"]["all_valid"] = False
    got = shortest_verdict(1.0, rows, reference)
    assert not got["met"] and got["planner"] is None and "not within 0.5%" in got["note"]
    assert not shortest_verdict(30e-6, rows, None)["met"]


# ------------------------------------------------------------------ the section's loop, with a stand-in


def fake_vamp():
    """A module answering VAMP's calls: RRT-Connect returns the straight start-goal line, in float32."""
    calls = {"lows": None, "highs": None, "radius": None}

    class Path:
        def __init__(self, points):
            self.points = np.asarray(points, dtype=np.float32)

        def numpy(self):
            return self.points

    class Result:
        def __init__(self, points, nanoseconds):
            self.solved, self.path, self.nanoseconds = True, Path(points), nanoseconds

    class Rng:
        def __init__(self):
            self.skipped = 0

        def skip(self, n):
            self.skipped += n

    class Environment:
        def __init__(self):
            self.spheres = []

        def add_sphere(self, sphere):
            self.spheres.append(sphere)

    sphere = types.SimpleNamespace(
        set_lows=lambda v: calls.__setitem__("lows", list(v)),
        set_highs=lambda v: calls.__setitem__("highs", list(v)),
        set_radius=lambda r: calls.__setitem__("radius", r),
        halton=Rng,
        rrtc=lambda start, goal, env, settings, rng: Result([start, goal], 20_000 + rng.skipped // 10_000),
        simplify=lambda path, env, settings, rng: Result(path.numpy(), 10_000),
    )
    module = types.SimpleNamespace(
        Environment=Environment,
        Sphere=lambda centre, radius: (tuple(centre), radius),
        sphere=sphere,
        configure_robot_and_planner_with_kwargs=lambda robot, planner: (
            None,
            None,
            types.SimpleNamespace(),
            types.SimpleNamespace(),
        ),
    )
    return module, calls


def test_the_loop_maps_the_world_counts_vamp_failures_and_judges(monkeypatch):
    world = load_world(WORLDS / "single.json")
    vamp, calls = fake_vamp()
    # lattice planners only: rrtconnect's in-process OMPL objects outlive the test process's teardown
    row = vamp_headline.measure_world(vamp, world, 3, reference=17.5, planners=("astar", "astar-sc"))
    assert calls == {"lows": [-10.0, -10.0, -10.0], "highs": [10.0, 10.0, 10.0], "radius": 0.3}
    v = row["vamp"]
    assert (v["runs"], v["solved"]) == (3, 3)
    assert v["recheck_raw"]["failed"] == 3 and v["recheck_simplified"]["failed"] == 3
    assert v["recheck_raw"]["worst_penetration"] == pytest.approx(3.3, abs=1e-12)
    assert v["solve_s"] == pytest.approx(20_002e-9)  # the stand-in's own clock: streams 1, 2, 3 skipped apart
    assert v["total_s"] == pytest.approx(30_002e-9)
    for name in ("astar", "astar-sc"):
        mine = row["ours"][name]
        assert mine["all_valid"] and mine["runs"] == 3 and mine["solve_s"] > 0 and mine["wall_s"] > 0
        assert mine["solve_vs_vamp"] == pytest.approx(mine["solve_s"] / v["solve_s"])
    assert row["fastest"] == fastest_verdict(v["solve_s"], row["ours"])
    assert row["shortest"] == shortest_verdict(v["total_s"], row["ours"], 17.5)
    text = "\n".join(vamp_headline.report_lines({"worlds": [row], "met_fastest": 0, "met_shortest": 0}))
    assert "| single |" in text and "3 / 3 of 3" in text


@pytest.mark.parametrize("name", ["astar", "astar-sc", "thetastar-sc", "astar-w1"])
@pytest.mark.parametrize("world_name", ["single", "cup"])
def test_the_timed_solve_finds_plans_path(name, world_name):
    # lattice_solve repeats plan()'s steps without building the checker: it must find the same path
    world = load_world(WORLDS / f"{world_name}.json")
    planner = make_planner(name)
    outcome, path, seconds = vamp_headline.lattice_solve(planner, Problem(world), ValidityChecker(world))
    planned = planner.plan(Problem(world), Budget(10.0))
    assert outcome == planned.status.value == "exact" and seconds > 0
    assert np.array_equal(path, planned.path)


def test_the_bounding_box_of_a_ball():
    world = load_world(WORLDS / "cup.json")
    low, high = vamp_headline.bounding_box(world)
    assert low == [-10.0] * 3 and high == [10.0] * 3
    assert math.isclose(vamp_headline.REFERENCE_SLACK, 0.005)


def test_target_1_compares_with_lattice_alternatives_only():
    from spherebench.benchmarks.perf.verdicts import targets

    rows = [
        {"world": "crowded", "method": "astar", "total_s": 0.001},
        {"world": "crowded", "method": "astar-w1", "total_s": 0.002},
        {"world": "crowded", "method": "heapq", "total_s": 0.5},
        {"world": "crowded", "method": "vamp", "total_s": 0.0002},  # faster, but not a lattice planner
    ]
    got = targets({"end_to_end": rows})["1"]["ratios"]["astar"]["crowded"]
    assert got["fastest"] == "heapq" and got["ratio"] == pytest.approx(500.0)
