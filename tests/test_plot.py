"""toolkit.plot: what is drawn (colours, markers, scaling, box plot statistics) and each format, headless."""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from toolkit import plot
from toolkit.errors import UsageError
from toolkit.geometry import check_path
from toolkit.palette import GOAL_COLOR, START_COLOR, planner_colors
from toolkit.world import world_from_dict

REPO = Path(__file__).resolve().parents[1]
SMALL = {"dpi": 30}


@pytest.fixture(scope="module")
def world():
    return world_from_dict({
        "name": "ball", "boundary": {"center": [1, 2, 3], "radius": 10}, "safety_rim": 0.3,
        "obstacles": [{"center": [1, 2, 3], "radius": 2}], "start": [-5, 2, 3], "goal": [7, 2, 3]})


def _record(world, planner, run, path, *, time_s, history=None):
    path = np.asarray(path, dtype=float)
    assert check_path(world, path).valid
    length = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())
    return {"world": world.name, "planner": planner, "run": run, "status": "exact", "solved": True,
            "time_s": time_s, "first_solution_s": time_s / 2, "path_length": length,
            "min_clearance": 0.5 + run / 10, "cost_history": history, "path": path.tolist()}


@pytest.fixture(scope="module")
def records(world):
    over = [[-5, 2, 3], [1, 6, 3], [7, 2, 3]]
    under = [[-5, 2, 3], [1, -2, 3], [7, 2, 3]]
    return [
        _record(world, "astar", 0, over, time_s=0.004),
        _record(world, "astar", 1, over, time_s=0.03),
        _record(world, "rrtstar", 0, under, time_s=0.5, history=[[0.1, 15.0], [0.3, 13.0], [0.5, 12.7]]),
        _record(world, "rrtstar", 1, under, time_s=0.5, history=[[0.2, 14.0], [0.5, 12.9]]),
        {"world": world.name, "planner": "prm", "run": 0, "status": "timeout", "solved": False, "time_s": 0.5,
         "first_solution_s": None, "path_length": None, "min_clearance": None, "cost_history": None, "path": None},
    ]


def test_world_view_has_equal_scaling_and_marked_start_and_goal(world, records):
    figure = plot.world_figure(world, records, size_in=3, **SMALL)
    axes = figure.axes[0]
    limits = [axes.get_xlim3d(), axes.get_ylim3d(), axes.get_zlim3d()]
    assert [tuple(np.round(l, 9)) for l in limits] == [(-9, 11), (-8, 12), (-7, 13)]  # centre +- radius
    assert np.allclose(axes.get_box_aspect() / axes.get_box_aspect()[0], 1)
    markers = {c.get_label(): c for c in axes.collections if c.get_label() in ("start", "goal")}
    for name, point, color in (("start", world.start, START_COLOR), ("goal", world.goal, GOAL_COLOR)):
        xs, ys, zs = markers[name]._offsets3d
        assert (xs[0], ys[0], zs[0]) == point
        assert np.allclose(markers[name].get_facecolor()[0][:3], color[:3])


def test_one_colour_per_planner_and_every_solved_path_drawn(world, records):
    axes = plot.world_figure(world, records, **SMALL).axes[0]
    lines = [l for l in axes.lines if len(l.get_xdata()) > 1]
    assert len(lines) == 4  # four solved runs; the unsolved prm run draws nothing
    colors = planner_colors(["astar", "rrtstar"])
    by_color = {}
    for line, record in zip(lines, records):
        assert np.allclose(line.get_xdata(), np.asarray(record["path"])[:, 0])
        by_color.setdefault(record["planner"], set()).add(tuple(np.round(line.get_color(), 6)))
    assert by_color == {p: {tuple(np.round(c, 6))} for p, c in colors.items()}
    assert [t.get_text() for t in axes.get_legend().get_texts()] == ["astar", "rrtstar", "start", "goal"]


def test_a_planner_keeps_its_colour_in_pictures_and_meshes_even_when_it_solved_nothing(world, records):
    from toolkit import mesh
    unsolved_first = [records[-1]] + records[:-1]  # prm (no path) is named first: it takes the first colour
    expected = planner_colors(["prm", "astar", "rrtstar"])
    lines = [l for l in plot.world_figure(world, unsolved_first, **SMALL).axes[0].lines if l.get_label() == "astar"]
    assert np.allclose(lines[0].get_color(), expected["astar"])
    parts = {p.name: p for p in mesh.scene_parts(world, unsolved_first)}
    assert parts["path astar run 0"].color == expected["astar"]
    assert parts["path rrtstar run 0"].color == expected["rrtstar"]


def test_benchmark_figure_box_plots_hold_the_records(world, records):
    figure = plot.benchmark_figure([world], records, **SMALL)
    view, time_axes, length_axes, clearance_axes, cost_axes = figure.axes
    assert view.name == "3d"
    assert [t.get_text() for t in time_axes.get_xticklabels()] == ["astar\n2 runs", "rrtstar\n2 runs",
                                                                   "prm\n1 run"]
    assert [t.get_text().split("\n")[1] for t in length_axes.get_xticklabels()] == [
        "2/2", "2/2", "0/1"]
    # every run is a dot: the time panel's dots are the records' times
    dots = np.concatenate([c.get_offsets()[:, 1] for c in time_axes.collections])
    assert sorted(dots) == sorted(r["time_s"] for r in records)
    assert time_axes.get_yscale() == "log"  # 4 ms next to 0.5 s
    # the median line of each box is the median of that planner's solved lengths
    medians = [l.get_ydata()[0] for l in length_axes.lines if l.get_gid() == "median"]
    expected = [statistics.median(r["path_length"] for r in records if r["planner"] == p and r["solved"])
                for p in ("astar", "rrtstar")]
    assert np.allclose(medians, expected)
    # the rim is drawn on the clearance panel: valid paths stay above it
    assert any(np.allclose(l.get_ydata(), 0.3) for l in clearance_axes.lines)
    # best cost over time: a step line per anytime run (its history), a dot per one-shot astar run
    steps = [l for l in cost_axes.lines if len(l.get_xdata()) > 1]
    assert [list(l.get_xdata()) for l in steps] == [[0.1, 0.3, 0.5], [0.2, 0.5]]
    assert sum(len(c.get_offsets()) for c in cost_axes.collections) == 2


def test_without_anytime_runs_there_is_no_cost_panel_and_rows_follow_worlds(world, records):
    other = world_from_dict({**world.to_dict(), "name": "again"})
    one_shot = [r for r in records if not r["cost_history"]] + [{**records[0], "world": "again"}]
    figure = plot.benchmark_figure([world, other], one_shot, **SMALL)
    assert len(figure.axes) == 8  # two rows of four
    assert [a.get_title() for a in figure.axes if a.name == "3d"] == ["ball", "again"]


@pytest.mark.parametrize("suffix, magic", [(".png", b"\x89PNG"), (".svg", b"<?xml"), (".pdf", b"%PDF")])
def test_formats_by_extension_and_the_same_input_gives_the_same_file(tmp_path, world, records, suffix, magic):
    first, second = tmp_path / f"a{suffix}", tmp_path / f"b{suffix}"
    plot.write_world_picture(first, world, records, size_in=2, **SMALL)
    plot.write_world_picture(second, world, records, size_in=2, **SMALL)
    assert first.read_bytes().startswith(magic)
    assert first.read_bytes() == second.read_bytes()  # no dates, fixed SVG ids


def test_png_has_the_requested_size(world):
    data = plot.figure_bytes(plot.world_figure(world, size_in=2, dpi=40), ".png")
    width, height = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    assert (width, height) == (80, 80)


def test_unknown_format_is_refused(tmp_path, world):
    with pytest.raises(UsageError, match=r"'\.jpg'.*\.png, \.svg, \.pdf"):
        plot.write_world_picture(tmp_path / "x.jpg", world)
    assert not (tmp_path / "x.jpg").exists()


def test_renders_headless_without_pyplot(tmp_path):
    # a display-less machine with an interactive backend asked for: still renders, never imports pyplot
    script = ("import sys; from toolkit import plot; from toolkit.world import load_world; "
              f"plot.write_world_picture(sys.argv[1], load_world({str(REPO / 'worlds' / 'single.json')!r}), "
              "size_in=1, dpi=20); assert 'matplotlib.pyplot' not in sys.modules")
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env["MPLBACKEND"] = "TkAgg"
    done = subprocess.run([sys.executable, "-c", script, str(tmp_path / "w.png")], env=env, cwd=REPO,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "w.png").read_bytes().startswith(b"\x89PNG")
