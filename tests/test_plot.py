"""spherebench.plot: what is drawn (colours, markers, scaling, box plot statistics) and each format, headless."""

from __future__ import annotations

import itertools
import os
import statistics
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from spherebench import plot
from spherebench.errors import UsageError
from spherebench.geometry import check_path
from spherebench.palette import GOAL_COLOR, OBSTACLE_COLOR, PLANNER_PALETTE, START_COLOR, planner_colors
from spherebench.planner import planner_names
from spherebench.world import world_from_dict

REPO = Path(__file__).resolve().parents[1]
SMALL = {"dpi": 30}


@pytest.fixture(scope="module")
def world():
    return world_from_dict(
        {
            "name": "ball",
            "boundary": {"center": [1, 2, 3], "radius": 10},
            "safety_rim": 0.3,
            "obstacles": [{"center": [1, 2, 3], "radius": 2}],
            "start": [-5, 2, 3],
            "goal": [7, 2, 3],
        }
    )


def _record(world, planner, run, path, *, time_s, history=None):
    path = np.asarray(path, dtype=float)
    assert check_path(world, path).valid
    length = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())
    return {
        "world": world.name,
        "planner": planner,
        "run": run,
        "status": "exact",
        "solved": True,
        "time_s": time_s,
        "first_solution_s": time_s / 2,
        "path_length": length,
        "min_clearance": 0.5 + run / 10,
        "cost_history": history,
        "path": path.tolist(),
    }


@pytest.fixture(scope="module")
def records(world):
    over = [[-5, 2, 3], [1, 6, 3], [7, 2, 3]]
    under = [[-5, 2, 3], [1, -2, 3], [7, 2, 3]]
    return [
        _record(world, "astar", 0, over, time_s=0.004),
        _record(world, "astar", 1, over, time_s=0.03),
        _record(world, "rrtstar", 0, under, time_s=0.5, history=[[0.1, 15.0], [0.3, 13.0], [0.5, 12.7]]),
        _record(world, "rrtstar", 1, under, time_s=0.5, history=[[0.2, 14.0], [0.5, 12.9]]),
        {
            "world": world.name,
            "planner": "prm",
            "run": 0,
            "status": "timeout",
            "solved": False,
            "time_s": 0.5,
            "first_solution_s": None,
            "path_length": None,
            "min_clearance": None,
            "cost_history": None,
            "path": None,
        },
    ]


def test_world_view_has_equal_scaling_and_marked_start_and_goal(world, records):
    figure = plot.world_figure(world, records, size_in=3, **SMALL)
    axes = figure.axes[0]
    limits = [axes.get_xlim3d(), axes.get_ylim3d(), axes.get_zlim3d()]
    assert [tuple(np.round(item, 9)) for item in limits] == [(-9, 11), (-8, 12), (-7, 13)]  # centre +- radius
    assert np.allclose(axes.get_box_aspect() / axes.get_box_aspect()[0], 1)
    markers = {c.get_label(): c for c in axes.collections if c.get_label() in ("start", "goal")}
    for name, point, color in (("start", world.start, START_COLOR), ("goal", world.goal, GOAL_COLOR)):
        xs, ys, zs = markers[name]._offsets3d
        assert (xs[0], ys[0], zs[0]) == point
        assert np.allclose(markers[name].get_facecolor()[0][:3], color[:3])


def test_one_colour_per_planner_and_every_solved_path_drawn(world, records):
    axes = plot.world_figure(world, records, **SMALL).axes[0]
    lines = [item for item in axes.lines if len(item.get_xdata()) > 1]
    assert len(lines) == 4  # four solved runs; the unsolved prm run draws nothing
    colors = planner_colors(["astar", "rrtstar"])
    by_color = {}
    for line, record in zip(lines, records):
        assert np.allclose(line.get_xdata(), np.asarray(record["path"])[:, 0])
        by_color.setdefault(record["planner"], set()).add(tuple(np.round(line.get_color(), 6)))
    assert by_color == {p: {tuple(np.round(c, 6))} for p, c in colors.items()}
    assert axes.get_legend() is None  # the legend is the figure's, outside the view
    assert [t.get_text() for t in axes.figure.legends[0].get_texts()] == ["astar", "rrtstar", "start", "goal"]


def test_a_planner_keeps_its_colour_in_pictures_and_meshes_even_when_it_solved_nothing(world, records):
    from spherebench import mesh

    unsolved_first = [records[-1]] + records[:-1]  # prm (no path) is named first: it takes the first colour
    expected = planner_colors(["prm", "astar", "rrtstar"])
    lines = [
        item for item in plot.world_figure(world, unsolved_first, **SMALL).axes[0].lines if item.get_label() == "astar"
    ]
    assert np.allclose(lines[0].get_color(), expected["astar"])
    parts = {p.name: p for p in mesh.scene_parts(world, unsolved_first)}
    assert parts["path astar run 0"].color == expected["astar"]
    assert parts["path rrtstar run 0"].color == expected["rrtstar"]


def test_benchmark_figure_box_plots_hold_the_records(world, records):
    figure = plot.benchmark_figure([world], records, **SMALL)
    view, time_axes, length_axes, clearance_axes, cost_axes = figure.axes
    assert view.name == "3d"
    assert [t.get_text() for t in time_axes.get_xticklabels()] == ["astar\n2 runs", "rrtstar\n2 runs", "prm\n1 run"]
    assert [t.get_text().split("\n")[1] for t in length_axes.get_xticklabels()] == ["2/2", "2/2", "0/1"]
    # every run is a dot: the time panel's dots are the records' times
    dots = np.concatenate([c.get_offsets()[:, 1] for c in time_axes.collections])
    assert sorted(dots) == sorted(r["time_s"] for r in records)
    assert time_axes.get_yscale() == "log"  # 4 ms next to 0.5 s
    # the median line of each box is the median of that planner's solved lengths
    medians = [item.get_ydata()[0] for item in length_axes.lines if item.get_gid() == "median"]
    expected = [
        statistics.median(r["path_length"] for r in records if r["planner"] == p and r["solved"])
        for p in ("astar", "rrtstar")
    ]
    assert np.allclose(medians, expected)
    # the rim is drawn on the clearance panel: valid paths stay above it
    assert any(np.allclose(item.get_ydata(), 0.3) for item in clearance_axes.lines)
    # best cost over time: a step line per anytime run (its history), a dot per one-shot astar run
    steps = [item for item in cost_axes.lines if len(item.get_xdata()) > 1]
    assert [list(item.get_xdata()) for item in steps] == [[0.1, 0.3, 0.5], [0.2, 0.5]]
    assert sum(len(c.get_offsets()) for c in cost_axes.collections) == 2
    assert cost_axes.get_xscale() == "log"  # 2 ms first solutions next to 0.5 s histories


def test_without_anytime_runs_there_is_no_cost_panel_and_rows_follow_worlds(world, records):
    other = world_from_dict({**world.to_dict(), "name": "again"})
    one_shot = [r for r in records if not r["cost_history"]] + [{**records[0], "world": "again"}]
    figure = plot.benchmark_figure([world, other], one_shot, **SMALL)
    assert len(figure.axes) == 8  # two rows of four
    assert [a.get_title() for a in figure.axes if a.name == "3d"] == ["ball", "again"]


@pytest.mark.parametrize("suffix, magic", [(".png", b"\x89PNG"), (".svg", b"<?xml"), (".pdf", b"%PDF")])
def test_formats_by_extension_and_the_same_input_gives_the_same_file(tmp_path, world, records, suffix, magic):
    first, second = tmp_path / f"a{suffix}", tmp_path / f"b{suffix}"
    plot.write_world_picture(first, world, records, size=(200, 200), **SMALL)
    plot.write_world_picture(second, world, records, size=(200, 200), **SMALL)
    assert first.read_bytes().startswith(magic)
    assert first.read_bytes() == second.read_bytes()  # no dates, fixed SVG ids


def test_png_has_the_requested_size(world):
    data = plot.figure_bytes(plot.world_figure(world, size_in=5, dpi=40), ".png")
    width, height = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    assert (width, height) == (200, 200)


def test_unknown_format_is_refused(tmp_path, world):
    with pytest.raises(UsageError, match=r"'\.jpg'.*\.png, \.svg, \.pdf"):
        plot.write_world_picture(tmp_path / "x.jpg", world)
    assert not (tmp_path / "x.jpg").exists()


def test_renders_headless_without_pyplot(tmp_path):
    # a display-less machine with an interactive backend asked for: still renders, never imports pyplot
    script = (
        "import sys; from spherebench import plot; from spherebench.world import load_world; "
        f"plot.write_world_picture(sys.argv[1], load_world({str(REPO / 'worlds' / 'single.json')!r}), "
        "size_in=1, dpi=20); assert 'matplotlib.pyplot' not in sys.modules"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env["MPLBACKEND"] = "TkAgg"
    done = subprocess.run(
        [sys.executable, "-c", script, str(tmp_path / "w.png")],
        env=env,
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "w.png").read_bytes().startswith(b"\x89PNG")


# --------------------------------------------------------------------------- telling planners apart

# Two planner colours closer than this (CIEDE2000) count as the same: the least
# difference 24 colours from spherebench.palette's source list allow (its comments say
# why).  The first 17 colours, from the unrelaxed rule, keep MIN_FIRST_DELTA_E.  The
# 9-colour palette this replaced fails both: two of its colours are 13.7 apart, less
# than 17, and with more planners than colours it gives planners one colour.
MIN_PLANNER_DELTA_E = 13.0
MIN_FIRST_DELTA_E = 17.0
FIRST_KEPT = 17  # how many colours the unrelaxed rule (CIEDE2000 >= 17) keeps
MIN_MARKER_DELTA_E = 20.0  # a path never takes the start, goal or obstacle colour
OLD_PALETTE = ("#0072B2", "#E69F00", "#CC79A7", "#56B4E9", "#333333", "#8C564B", "#17BECF", "#BCBD22", "#7F3C8D")
# the colours pictures made before the palette grew gave the first 16 planners: kept
FIRST_16 = (
    "#0072B2", "#E69F00", "#CC79A7", "#56B4E9", "#B600FF", "#79525F", "#B0A5FF", "#376A62",
    "#D3008C", "#B8BB02", "#56652B", "#FF3465", "#AE093F", "#14CBD2", "#EEA591", "#8C7800",
)  # fmt: skip


def srgb_to_lab(rgb) -> np.ndarray:
    """CIELAB (D65) of sRGB colours in [0, 1], shape (..., 3 or 4); alpha is ignored."""
    rgb = np.asarray(rgb, dtype=float)[..., :3]
    linear = np.where(rgb <= 0.04045, rgb / 12.92, ((rgb + 0.055) / 1.055) ** 2.4)
    xyz = (
        linear
        @ np.array(
            [[0.4124564, 0.3575761, 0.1804375], [0.2126729, 0.7151522, 0.0721750], [0.0193339, 0.1191920, 0.9503041]]
        ).T
        / [0.95047, 1.0, 1.08883]
    )
    f = np.where(xyz > (6 / 29) ** 3, np.cbrt(xyz), xyz / (3 * (6 / 29) ** 2) + 4 / 29)
    return np.stack([116 * f[..., 1] - 16, 500 * (f[..., 0] - f[..., 1]), 200 * (f[..., 1] - f[..., 2])], axis=-1)


def delta_e_2000(lab1, lab2) -> float:
    """CIEDE2000 colour difference (Sharma, Wu & Dalal 2005) of two CIELAB colours."""
    (l1, a1, b1), (l2, a2, b2) = lab1, lab2
    c_mean = (np.hypot(a1, b1) + np.hypot(a2, b2)) / 2
    g = 0.5 * (1 - np.sqrt(c_mean**7 / (c_mean**7 + 25**7)))
    a1, a2 = (1 + g) * a1, (1 + g) * a2
    c1, c2 = np.hypot(a1, b1), np.hypot(a2, b2)
    h1, h2 = np.degrees(np.arctan2(b1, a1)) % 360, np.degrees(np.arctan2(b2, a2)) % 360
    dh = 0.0 if c1 * c2 == 0 else (h2 - h1 + 180) % 360 - 180
    dl, dc, dh_big = l2 - l1, c2 - c1, 2 * np.sqrt(c1 * c2) * np.sin(np.radians(dh / 2))
    l_mean, c_mean = (l1 + l2) / 2, (c1 + c2) / 2
    if c1 * c2 == 0:
        h_mean = h1 + h2
    elif abs(h1 - h2) <= 180:
        h_mean = (h1 + h2) / 2
    else:
        h_mean = (h1 + h2 + 360) / 2 if h1 + h2 < 360 else (h1 + h2 - 360) / 2
    t = (
        1
        - 0.17 * np.cos(np.radians(h_mean - 30))
        + 0.24 * np.cos(np.radians(2 * h_mean))
        + 0.32 * np.cos(np.radians(3 * h_mean + 6))
        - 0.20 * np.cos(np.radians(4 * h_mean - 63))
    )
    s_l = 1 + 0.015 * (l_mean - 50) ** 2 / np.sqrt(20 + (l_mean - 50) ** 2)
    s_c, s_h = 1 + 0.045 * c_mean, 1 + 0.015 * c_mean * t
    r_t = -np.sin(np.radians(60 * np.exp(-(((h_mean - 275) / 25) ** 2)))) * 2 * np.sqrt(c_mean**7 / (c_mean**7 + 25**7))
    return float(np.sqrt((dl / s_l) ** 2 + (dc / s_c) ** 2 + (dh_big / s_h) ** 2 + r_t * (dc / s_c) * (dh_big / s_h)))


def closest_pair(colors: dict) -> tuple[float, str, str]:
    """The smallest CIEDE2000 difference between two of ``colors`` (name -> RGB(A)) and their names."""
    labs = {name: srgb_to_lab(c) for name, c in colors.items()}
    names = list(labs)
    return min((delta_e_2000(labs[p], labs[q]), p, q) for i, p in enumerate(names) for q in names[i + 1 :])


def _hex_rgb(code: str) -> tuple[float, float, float]:
    return tuple(int(code[i : i + 2], 16) / 255 for i in (1, 3, 5))


def test_the_colour_difference_is_ciede2000():
    # pairs 1, 7, 17, 25 and 12 of Sharma, Wu & Dalal's CIEDE2000 test data, and sRGB red's CIELAB
    for lab1, lab2, expected in (
        ((50, 2.6772, -79.7751), (50, 0, -82.7485), 2.0425),
        ((50, 0, 0), (50, -1, 2), 2.3669),
        ((50, 2.5, 0), (73, 25, -18), 27.1492),
        ((60.2574, -34.0099, 36.2677), (60.4626, -34.1751, 39.4387), 1.2644),
        ((50, 2.5, 0), (50, 0, -2.5), 4.3065),
    ):
        assert delta_e_2000(lab1, lab2) == pytest.approx(expected, abs=1e-4)
    assert np.allclose(srgb_to_lab([1, 0, 0]), [53.2408, 80.0925, 67.2032], atol=1e-3)


def test_every_registered_planner_gets_a_clearly_different_colour():
    names = planner_names()
    assert len(names) <= len(PLANNER_PALETTE), "more planners than colours: grow spherebench.palette"
    colors = planner_colors(names)
    assert list(colors) == names
    distance, first, second = closest_pair(colors)
    assert distance >= MIN_PLANNER_DELTA_E, f"{first} and {second} are only {distance:.1f} apart"
    # the check bites: the old palette, handed out the same way, gives two planners one colour
    old = {name: _hex_rgb(code) for name, code in zip(names, itertools.cycle(OLD_PALETTE))}
    assert closest_pair(old)[0] < MIN_PLANNER_DELTA_E


def test_the_whole_palette_is_clearly_different_so_the_registry_can_grow_into_it():
    assert len(PLANNER_PALETTE) >= 24
    distance, first, second = closest_pair(dict(enumerate(PLANNER_PALETTE)))
    assert distance >= MIN_PLANNER_DELTA_E, f"colours {first} and {second} are only {distance:.1f} apart"
    distance, first, second = closest_pair(dict(enumerate(PLANNER_PALETTE[:FIRST_KEPT])))
    assert distance >= MIN_FIRST_DELTA_E, f"colours {first} and {second} are only {distance:.1f} apart"
    # the stricter check bites: the old palette's nine colours fail it
    assert closest_pair(dict(enumerate(map(_hex_rgb, OLD_PALETTE))))[0] < MIN_FIRST_DELTA_E
    # growing the palette kept the colours earlier pictures gave their planners
    assert [_hex_rgb(code) for code in FIRST_16] == [color[:3] for color in PLANNER_PALETTE[:16]]


def test_planner_colours_are_not_the_markers_or_obstacles_and_show_on_white():
    for color in PLANNER_PALETTE:
        for other in (START_COLOR, GOAL_COLOR, OBSTACLE_COLOR):
            assert delta_e_2000(srgb_to_lab(color), srgb_to_lab(other)) >= MIN_MARKER_DELTA_E, (color, other)
        assert srgb_to_lab(color)[0] <= 75  # CIELAB lightness: a thin line stays visible on white


# --------------------------------------------------------------------------- every planner: labels and legends


def _every_planner(world) -> list[dict]:
    """Three solved runs of every registered planner, times spread over three decades."""
    over = [[-5, 2, 3], [1, 6, 3], [7, 2, 3]]
    under = [[-5, 2, 3], [1, -2, 3], [7, 2, 3]]
    last = max(len(planner_names()) - 1, 1)
    return [
        _record(
            world,
            name,
            run,
            over if (k + run) % 2 else under,
            time_s=0.001 * 10 ** (3 * k / last) * (1 + run),
            history=[[0.1, 15.0], [0.4, 13.0]] if k % 3 == 0 else None,
        )
        for k, name in enumerate(planner_names())
        for run in range(3)
    ]


def _drawn(figure):
    figure.canvas.draw()
    return figure.canvas.get_renderer()


def _overlapping(boxes) -> list[tuple[int, int]]:
    return [(i, j) for i in range(len(boxes)) for j in range(i + 1, len(boxes)) if boxes[i].overlaps(boxes[j])]


DEFAULT_PLANNERS = ["astar", "astar-w1", "rrtstar", "prm", "rrtconnect"]
LONG_NAMES = ["informedrrtstar", "sorrtstar", "lbkpiece1", "bkpiece1", "rrtconnect"]


@pytest.mark.parametrize(
    "planners, upright",
    # orientation None: whichever the layout picks, the same for every label
    [(["astar", "astar-w1", "rrt"], False), (DEFAULT_PLANNERS, None), (LONG_NAMES, True), (None, True)],
)
def test_planner_names_under_the_charts_never_overlap(world, planners, upright):
    planners = planners or planner_names()  # None: every registered planner
    records = [r for r in _every_planner(world) if r["planner"] in planners]
    figure = plot.benchmark_figure([world], records)
    renderer = _drawn(figure)
    charts = [a for a in figure.axes if a.name != "3d" and a.get_title() != "best cost over time"]
    assert len(charts) == 3
    for axes in charts:
        labels = axes.get_xticklabels()
        assert len(labels) == len(planners)
        boxes = [label.get_window_extent(renderer) for label in labels]
        assert _overlapping(boxes) == [], (axes.get_title(), [labels[i].get_text() for i, _ in _overlapping(boxes)])
        assert all(figure.bbox.containsx(b.x0) and figure.bbox.containsx(b.x1) for b in boxes)
        # side by side while they fit (two lines: name above count), else upright on one line
        rotations = {label.get_rotation() for label in labels}
        assert len(rotations) == 1 and (upright is None or rotations == {90.0 if upright else 0.0})
        standing = rotations == {90.0}
        assert all(("\n" in label.get_text()) != standing for label in labels)


def _legend_clear_of_every_axes(figure) -> list[str]:
    """One figure legend, inside the figure, meeting no axes (its frame or anything drawn for it)."""
    renderer = _drawn(figure)
    assert len(figure.legends) == 1 and all(a.get_legend() is None for a in figure.axes)
    legend = figure.legends[0].get_window_extent(renderer)
    assert figure.bbox.containsx(legend.x0) and figure.bbox.containsx(legend.x1)
    assert figure.bbox.containsy(legend.y0) and figure.bbox.containsy(legend.y1)
    for axes in figure.axes:
        for extent in (axes.get_window_extent(renderer), axes.get_tightbbox(renderer)):
            assert not legend.overlaps(extent), axes.get_title()
        for artist in axes.get_children():
            if artist.get_visible() and artist.get_in_layout():
                extent = artist.get_window_extent(renderer)
                assert not (extent.width > 0 and legend.overlaps(extent)), (axes.get_title(), artist)
    return [t.get_text() for t in figure.legends[0].get_texts()]


def test_the_legend_covers_no_data_with_every_planner(world):
    records = _every_planner(world)
    names = planner_names()
    figure = plot.benchmark_figure([world], records)
    assert _legend_clear_of_every_axes(figure) == names + ["start", "goal", "safety rim"]
    colors = planner_colors(names)
    for handle, name in zip(figure.legends[0].legend_handles, names):
        assert np.allclose(handle.get_color(), colors[name])
    assert _legend_clear_of_every_axes(plot.world_figure(world, records, size_in=5)) == names + ["start", "goal"]


def test_a_few_planners_keep_their_legend_outside_too(world, records):
    assert _legend_clear_of_every_axes(plot.benchmark_figure([world], records)) == [
        "astar",
        "rrtstar",
        "prm",
        "start",
        "goal",
        "safety rim",  # the dashed line of the clearance chart: named here, where it covers nothing
    ]
    assert _legend_clear_of_every_axes(plot.world_figure(world, records, size_in=3)) == [
        "astar",
        "rrtstar",
        "start",
        "goal",
    ]


def _drawn_texts(figure):
    """Every piece of text drawn, with its extent on the canvas (ticks outside the view are not drawn)."""
    from matplotlib.text import Text

    renderer = _drawn(figure)
    hidden = set()
    for axes in figure.axes:
        axises = [axes.xaxis, axes.yaxis] + ([axes.zaxis] if axes.name == "3d" else [])
        for axis in axises:
            low, high = sorted(axis.get_view_interval())
            span = high - low
            for tick in axis.get_major_ticks() + axis.get_minor_ticks():
                if not low - 1e-9 * span <= tick.get_loc() <= high + 1e-9 * span:
                    hidden |= {id(tick.label1), id(tick.label2)}
    texts = [
        t
        for t in figure.findobj(Text)
        if t.get_visible() and t.get_text().strip() and id(t) not in hidden and t.get_alpha() != 0
    ]
    return renderer, [(t.get_text(), t.get_window_extent(renderer)) for t in texts]


def _no_text_meets_text_or_boxes(figure):
    from matplotlib.patches import PathPatch
    from matplotlib.transforms import Bbox

    renderer, texts = _drawn_texts(figure)
    assert texts
    inside = figure.bbox
    for text, box in texts:  # every label on the canvas, whole
        assert inside.x0 - 1 <= box.x0 and box.x1 <= inside.x1 + 1 and inside.y0 - 1 <= box.y0, text
        assert box.y1 <= inside.y1 + 1, text
    shrunk = [(text, box.padded(-0.5)) for text, box in texts]
    meeting = [(a, b) for i, (a, p) in enumerate(shrunk) for b, q in shrunk[i + 1 :] if p.overlaps(q)]
    assert meeting == []
    # what the charts draw: the boxes, their whiskers, medians and caps, the dots of the runs, the rim's line
    boxes = [p.get_window_extent(renderer) for p in figure.findobj(PathPatch) if p.get_visible()]
    assert boxes or not any(a.name != "3d" for a in figure.axes)
    for axes in figure.axes:
        if axes.name != "3d":
            boxes += [line.get_window_extent(renderer) for line in axes.lines]  # whiskers have no width
            for dots in axes.collections:  # each run's dot, as the small square it covers
                for x, y in axes.transData.transform(dots.get_offsets()):
                    boxes.append(Bbox.from_extents(x - 3, y - 3, x + 3, y + 3))
    covering = [(text, b) for text, box in shrunk for b in boxes if np.all(np.isfinite(b)) and box.overlaps(b)]
    assert covering == []


@pytest.mark.parametrize("planners", [DEFAULT_PLANNERS, LONG_NAMES, None])
def test_by_default_no_label_meets_another_or_a_box(world, planners):
    planners = planners or planner_names()
    records = [r for r in _every_planner(world) if r["planner"] in planners]
    for r in records:  # boxes reach down to the safety rim's line, where its label used to be
        r["min_clearance"] = world.safety_rim + 0.001 * r["run"]
    figure = plot.benchmark_figure([world], records)
    assert figure.dpi == 150 and tuple(figure.bbox.size) >= (1800, 1000)
    _no_text_meets_text_or_boxes(figure)
    assert "safety rim" in [t.get_text() for t in figure.legends[0].get_texts()]


def test_two_worlds_and_a_world_alone_have_no_label_meeting_another(world, records):
    import json

    from spherebench.world import load_world

    crowded = load_world(REPO / "worlds" / "crowded.json")
    figure = plot.benchmark_figure([world, crowded], records)
    assert tuple(figure.bbox.size) == (1800, 2000)
    _no_text_meets_text_or_boxes(figure)
    _no_text_meets_text_or_boxes(plot.world_figure(crowded, json.loads(json.dumps(records))))
    assert tuple(plot.world_figure(crowded).bbox.size) == plot.WORLD_SIZE


def test_size_sets_the_pixels(tmp_path, world, records):
    data = plot.figure_bytes(plot.benchmark_figure([world], records, size=(1000, 700)), ".png")
    assert int.from_bytes(data[16:20], "big") == 1000 and int.from_bytes(data[20:24], "big") == 700
    assert plot.parse_size("1800x1000") == (1800, 1000)
    for bad in ("1800", "0x100", "axb", "1800x100000"):
        with pytest.raises(UsageError, match="WIDTHxHEIGHT"):
            plot.parse_size(bad)


# --------------------------------------------------------------------------- configurations and the new charts


def test_a_planner_has_the_same_colour_whatever_the_order(world, records):
    from spherebench.palette import PLANNER_ORDER, planner_color

    first = plot.world_figure(world, records, **SMALL).axes[0]
    reversed_order = plot.world_figure(world, records[::-1], **SMALL).axes[0]
    colour = {line.get_label(): tuple(line.get_color()) for line in first.lines if not line.get_label().startswith("_")}
    again = {
        line.get_label(): tuple(line.get_color())
        for line in reversed_order.lines
        if not line.get_label().startswith("_")
    }
    assert colour and colour == again
    for name in colour:
        assert np.allclose(colour[name], planner_color(name))
    assert planner_color("rrtconnect") == PLANNER_PALETTE[PLANNER_ORDER.index("rrtconnect")]
    assert planner_colors(["rrtconnect"])["rrtconnect"] == planner_colors(["astar", "rrtconnect"])["rrtconnect"]


def test_configurations_of_one_planner_share_its_hue_in_other_shades_and_markers():
    import colorsys

    from spherebench.palette import config_styles, planner_color

    styles = config_styles(
        [("astar[step=0.25]", "astar"), ("rrtstar", "rrtstar"), ("astar", "astar"), ("fine", "astar")]
    )
    again = config_styles([("fine", "astar"), ("astar", "astar"), ("astar[step=0.25]", "astar")])
    assert styles["astar"].color == planner_color("astar") and styles["rrtstar"].color == planner_color("rrtstar")
    shades = [styles[name] for name in ("astar", "astar[step=0.25]", "fine")]
    assert all(again[name] == styles[name] for name in again)  # the order given changes nothing
    hues = {round(colorsys.rgb_to_hls(*style.color[:3])[0], 3) for style in shades}
    lightness = {round(colorsys.rgb_to_hls(*style.color[:3])[1], 3) for style in shades}
    assert len(hues) == 1 and len(lightness) == 3
    assert len({style.marker for style in shades}) == 3


def test_the_benchmark_figure_adds_success_over_time_and_time_against_length(world, records):
    from spherebench.benchmarks.results import aggregate
    from spherebench.benchmarks.results.load import Results

    configured = [{**r, "config": r["planner"] + "-x"} if r["planner"] == "astar" else r for r in records]
    document = {
        "format": "spherebench-results/1",
        "worlds": [{"name": world.name, "file": None, "data": world.to_dict()}],
        "runs": configured + records,
    }
    # the same records twice would be refused: give the copies other seeds
    document["runs"] = [{**r, "seed": i} for i, r in enumerate(document["runs"])]
    prepared = aggregate.prepare([Results(document, [world], "r.json")])
    summaries = aggregate.plot_summaries(prepared)
    figure = plot.benchmark_figure([world], document["runs"], summaries=summaries, **SMALL)
    titles = [axes.get_title() for axes in figure.axes]
    assert "solved over time [95% Wilson band]" in titles and "time against length [95% intervals]" in titles
    success = figure.axes[titles.index("solved over time [95% Wilson band]")]
    configs = list(summaries[world.name]["success"])
    assert len(success.lines) == len(configs) and len(success.collections) == 2 * len(configs)  # band, markers
    tradeoff = figure.axes[titles.index("time against length [95% intervals]")]
    assert tradeoff.get_xscale() == "log"
    drawn = [r for r in summaries[world.name]["tradeoff"] if r["length_ratio"]["median"] is not None]
    assert 0 < len(drawn) == len(tradeoff.containers)  # a configuration that solved nothing has no point
    # the last point of each success curve: the share of its runs solved
    for config, curve in summaries[world.name]["success"].items():
        runs = [r for r in prepared.records if r["config"] == config]
        assert curve["rate"][-1] == sum(r["solved"] for r in runs) / len(runs)
    without = plot.benchmark_figure([world], document["runs"], **SMALL)
    assert "solved over time [95% Wilson band]" not in [axes.get_title() for axes in without.axes]
