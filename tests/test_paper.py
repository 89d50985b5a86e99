"""`bench paper`: the six worlds, Table 1 beside the paper's, the claims, the sweep, the safety warning."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest

from spherebench.benchmarks.cli import main as bench
from spherebench.benchmarks.commands.run import safety_warnings
from spherebench.benchmarks.paper import table1 as paper
from spherebench.benchmarks.running.specs import WorldEntry
from spherebench.geometry import check_path, motion_valid
from spherebench.metrics import path_length
from spherebench.planner import Budget, Problem, make_planner
from spherebench.planners.lattice.astar import safety_condition_violations
from spherebench.world import load_world, world_from_dict

WORLDS = Path(__file__).resolve().parent.parent / "worlds"
STEP = 0.5  # the A* default the paper's safety condition is judged against


@pytest.fixture(scope="module")
def rows():
    """One run of F and F* on all six worlds (deterministic: counts and paths do not depend on repeats)."""
    return paper.paper_rows(paper.load_cases(WORLDS), repeats=1)


def test_one_row_per_figure_in_the_papers_order(rows):
    assert [(r["figure"], r["world"]) for r in rows] == list(paper.FIGURE_WORLDS)


def test_fstar_expands_no_more_nodes_than_f_on_every_world(rows):
    more = {
        r["world"]: (r["F*"]["expanded"], r["F"]["expanded"])
        for r in rows
        if not r["F*"]["expanded"] <= r["F"]["expanded"]
    }
    assert not more, f"F* expanded more than F (F*, F): {more}"


def test_fstar_path_at_most_15_percent_longer_on_every_world(rows):
    too_long = {
        r["world"]: r["F*"]["path_length"] / r["F"]["path_length"]
        for r in rows
        if not r["F*"]["path_length"] <= 1.15 * r["F"]["path_length"]
    }
    assert not too_long, f"F* / F path length above 1.15: {too_long}"


@pytest.mark.parametrize("label", ["F", "F*"])
def test_every_path_in_the_rows_is_proven_valid_independently(rows, label):
    for row in rows:
        world = load_world(WORLDS / f"{row['world']}.json")
        result = row[label]
        assert result["status"] == "exact", (row["world"], result["message"])
        verdict = check_path(world, result["path"])
        assert verdict.valid, (row["world"], label, verdict.reason)
        assert result["collision_free"] is True
        assert result["final_goal_distance"] <= world.goal_tolerance
        assert result["final_goal_distance"] == pytest.approx(
            float(np.linalg.norm(np.asarray(result["path"][-1]) - world.goal))
        )
        assert result["path_length"] == pytest.approx(path_length(result["path"]))


def test_row_has_the_shape_the_issue_fixes(rows):
    row = rows[0]
    assert {"figure", "world", "F", "F*", "paper"} <= set(row)
    for label in ("F", "F*"):
        assert {"time_s", "path_length", "expanded", "final_goal_distance", "path"} <= set(row[label])
        assert set(row["paper"][label]) == {"time_s", "path_length"}
        assert np.asarray(row[label]["path"]).shape[1] == 3
    # the counts and the path are the planner's own: the same planner called directly gives them again
    world = load_world(WORLDS / f"{row['world']}.json")
    for label, planner in (("F", "astar-w1"), ("F*", "astar")):
        direct = make_planner(planner, **world.planners.get(planner, {})).plan(Problem(world), Budget(30.0))
        assert row[label]["expanded"] == direct.expanded, label
        assert np.array_equal(np.asarray(row[label]["path"]), direct.path), label
        assert 0 < row[label]["time_s"]
    assert row["paper"] == {k: v for k, v in paper.load_paper_table()["1-a"].items() if k in ("F", "F*")}
    json.dumps(rows, allow_nan=False)  # every value is plain JSON


def test_paper_table_holds_six_figures_and_its_own_worst_case_is_its_stated_bound():
    table = paper.load_paper_table()
    assert list(table) == [figure for figure, _ in paper.FIGURE_WORLDS]
    ratios = [row["F*"]["path_length"] / row["F"]["path_length"] for row in table.values()]
    assert max(ratios) == pytest.approx(1 + paper.PAPER_MAX_LENGTH_INCREASE, abs=5e-4)
    for row in table.values():
        for label in ("F", "F*"):
            assert row[label]["time_s"] > 0 and 15 < row[label]["path_length"] < 25


# --------------------------------------------------------------------------- the worlds


@pytest.mark.parametrize("figure,name", paper.FIGURE_WORLDS)
def test_world_models_a_paper_arena_with_the_straight_line_blocked(figure, name):
    world = load_world(WORLDS / f"{name}.json")
    assert world.boundary.center == (0, 0, 0) and world.boundary.radius == 10
    assert not motion_valid(world, world.start, world.goal), "the straight start-goal line must be blocked"
    assert safety_condition_violations(world, STEP) == []
    assert world.description.startswith(f"Paper Fig. {figure[0]}({figure[2]})")


def test_f_paths_are_as_long_as_the_papers(rows):
    lengths = {r["world"]: r["F"]["path_length"] for r in rows}
    assert all(17 <= length <= 22 for length in lengths.values()), lengths


def test_local_minima_worlds_trap_the_greedy_search(rows):
    # On a world without a trap F* expands about one node per step of the straight line.
    for row in rows:
        world = load_world(WORLDS / f"{row['world']}.json")
        straight_steps = float(np.linalg.norm(world.goal - np.asarray(world.start))) / STEP
        if row["figure"].startswith("2-"):
            assert row["F*"]["expanded"] > 5 * straight_steps, row["world"]


# --------------------------------------------------------------------------- claims


def test_claims_hold_on_the_real_rows_and_fail_on_doctored_ones(rows):
    claims = paper.check_claims(rows)
    assert len(claims) == 5
    deterministic = [claims[0]] + claims[2:]  # claims[1] is about time: never asserted
    assert all(c.holds for c in deterministic), [c for c in deterministic if not c.holds]

    worse = copy.deepcopy(rows)
    worse[3]["F*"]["expanded"] = worse[3]["F"]["expanded"] + 1
    worse[3]["F*"]["time_s"] = worse[3]["F"]["time_s"] * 2
    worse[4]["ratios"]["length_Fstar_over_F"]["here"] = 1.2
    worse[5]["F"]["final_goal_distance"] = 0.5
    worse[0]["F*"]["collision_free"] = False
    verdicts = [c.holds for c in paper.check_claims(worse)]
    assert verdicts == [False, False, False, False, False]
    assert "2-a cup" in paper.check_claims(worse)[0].detail


def test_a_failed_run_makes_every_claim_fail(rows):
    failed = copy.deepcopy(rows)
    failed[1]["F"].update(status="timeout", path=None, path_length=None, final_goal_distance=None, collision_free=False)
    failed[1]["ratios"]["length_Fstar_over_F"]["here"] = None
    failed[1]["ratios"]["time_F_over_Fstar"]["here"] = None
    claims = paper.check_claims(failed)
    assert not any(c.holds for c in claims)
    assert all("1-b multi" in c.detail for c in claims)


def test_markdown_table_has_one_line_per_row_with_here_and_paper(rows):
    table = paper.markdown_table(rows).splitlines()
    assert len(table) == 2 + len(rows)
    assert table[2].startswith("| 1-a | single | ") and "/ 3.916 |" in table[2]


# --------------------------------------------------------------------------- measuring and the sweep


def test_measure_repeats_agree_and_the_time_is_their_median():
    entry = WorldEntry(load_world(WORLDS / "crowded.json"), "crowded.json")
    m = paper.measure(entry, "astar", repeats=3)
    assert m.status == "exact" and len(m.times_s) == 3
    assert m.time_s == sorted(m.times_s)[1]


def test_sweep_weight_1_and_2_are_f_and_fstar(rows):
    cases = paper.load_cases(WORLDS, ["1-c"])
    sweep = paper.weight_sweep(cases, [1.0, 2.0])
    crowded = next(r for r in rows if r["world"] == "crowded")
    assert [s["expanded"] for s in sweep] == [crowded["F"]["expanded"], crowded["F*"]["expanded"]]
    assert sweep[1]["path_length"] == pytest.approx(crowded["F*"]["path_length"])
    text = paper.sweep_markdown(sweep)
    assert text.splitlines()[2].startswith("| 1 | ") and "+0.0%" in text.splitlines()[2]


# --------------------------------------------------------------------------- the safety condition


def _world(radii, rim):
    return world_from_dict(
        {
            "boundary": {"center": [0, 0, 0], "radius": 10},
            "safety_rim": rim,
            "obstacles": [{"center": [0, 3 * i - 3, 0], "radius": r} for i, r in enumerate(radii)],
            "start": [-5, 0, 0],
            "goal": [5, 0, 0],
        }
    )


def test_safety_condition_names_each_obstacle_below_the_step():
    world = _world([0.2, 0.25, 1.0, 0.1], 0.25)
    messages = safety_condition_violations(world, 0.5)
    assert [m.split(":")[0] for m in messages] == ["obstacles[0]", "obstacles[3]"]  # 0.25 + 0.25 == 0.5 is fine
    assert "< step 0.5" in messages[0]
    assert safety_condition_violations(world, 0.2) == []


def test_safety_warnings_only_for_astar_planners_one_line_per_step():
    entry = WorldEntry(_world([0.1], 0.1), "tiny.json")
    assert safety_warnings([entry], ["rrtconnect"]) == []
    lines = safety_warnings([entry], ["astar", "astar-w1"])
    assert lines == ["warning: tiny.json: astar, astar-w1: " + safety_condition_violations(entry.world, 0.5)[0]]
    assert len(safety_warnings([entry], ["astar", "astar-w1"], {"astar": {"step": 0.1}})) == 1


def test_bench_run_prints_the_warning_and_still_runs(tmp_path, capsys):
    world = tmp_path / "tiny.json"
    world.write_text(json.dumps(_world([0.1], 0.1).to_dict()))
    assert bench(["run", str(world), "--planners", "astar", "--runs", "1"]) == 0
    captured = capsys.readouterr()
    assert captured.err.count("warning:") == 1 and "obstacles[0]" in captured.err
    assert "1/1" in captured.out  # the run happened: a warning is not an error


# --------------------------------------------------------------------------- the command


def test_bench_paper_writes_json_rows_and_markdown(tmp_path, capsys):
    out_json, out_md = tmp_path / "rows.json", tmp_path / "table.md"
    code = bench(
        [
            "paper",
            "--figures",
            "1-c",
            "--repeats",
            "1",
            "--worlds",
            str(WORLDS),
            "--json",
            str(out_json),
            "--markdown",
            str(out_md),
        ]
    )
    captured = capsys.readouterr()
    assert code == 0 and captured.err == ""
    data = json.loads(out_json.read_text())
    assert [(r["figure"], r["world"]) for r in data] == [("1-c", "crowded")]
    assert check_path(load_world(WORLDS / "crowded.json"), data[0]["F*"]["path"]).valid
    assert out_md.read_text() == captured.out
    assert "| 1-c | crowded |" in captured.out and "**holds**" in captured.out


def test_bench_paper_warns_on_the_safety_condition(tmp_path, capsys):
    data = json.loads((WORLDS / "crowded.json").read_text())
    data["obstacles"].append({"center": [0.0, -8.0, 5.0], "radius": 0.1})
    (tmp_path / "crowded.json").write_text(json.dumps(data))
    assert bench(["paper", "--figures", "1-c", "--repeats", "1", "--worlds", str(tmp_path)]) == 0
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith("warning: ") and f"obstacles[{len(data['obstacles']) - 1}]" in err[0]


@pytest.mark.parametrize(
    "argv,needle",
    [
        (["--figures", "3-a"], "--figures"),
        (["--sweep", "0.5"], "--sweep"),
        (["--worlds", "/no/such/folder"], "--worlds"),
    ],
)
def test_bench_paper_refuses_bad_input_in_one_line_and_writes_nothing(tmp_path, capsys, argv, needle):
    out = tmp_path / "rows.json"
    assert bench(["paper", "--json", str(out), *argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and needle in err and "Traceback" not in err
    assert not out.exists()
