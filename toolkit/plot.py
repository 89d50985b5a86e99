"""Pictures of worlds, paths and benchmark results, as PNG, SVG or PDF.

This is the only module of the package that imports ``matplotlib`` (the speed
suite, which is not installed, draws its own in benchmarks/perf/figure.py).  It
never touches ``pyplot`` or the global backend: every figure is a
``matplotlib.figure.Figure`` on its own Agg canvas, so rendering works
headless (no display, no GUI toolkit) and does not disturb a notebook that
uses pyplot itself.

* ``world_figure``: the world in 3D (obstacles as spheres, the boundary as a
  faint wire ball or the twelve edges of a box arena, start and goal marked, equal axis scaling) with each
  solved run's path, one colour per planner (``spherebench.palette``).
* ``benchmark_figure``: per world, that 3D view beside box plots of time,
  path length and clearance per configuration (as Planner Arena draws them) and,
  when any run carries a ``cost_history``, the best cost over time; given the
  statistics (``summaries``, from ``bench plot``), also the share of runs solved
  by each time with its Wilson band, and median time against median length
  ratio with their intervals, one point per configuration.  A configuration
  (``bench run --config``) is drawn in its planner's hue, in a shade (and, in
  those two charts, a marker) of its own (``spherebench.palette.config_styles``).  The
  charts widen with the number of planners, and the planners' names under
  them stand upright on one line each when side by side they would overlap.
* Legends sit outside every axes (right of the world view, below the
  benchmark figure), so they cover no data.
* ``write_figure`` / ``write_world_picture`` / ``write_benchmark_plot``: the
  format comes from the extension (``FORMATS``); files are written atomically.

>>> from spherebench.world import world_from_dict
>>> world = world_from_dict({"boundary": {"center": [0, 0, 0], "radius": 10},
...     "obstacles": [{"center": [0, 0, 0], "radius": 2}], "start": [-5, 0, 0], "goal": [5, 0, 0]})
>>> figure_bytes(world_figure(world, size=(200, 200), dpi=30), ".png")[:8]
b'\\x89PNG\\r\\n\\x1a\\n'
"""

from __future__ import annotations

import io
from collections.abc import Iterable
from pathlib import Path
from typing import Any, Literal

import numpy as np
from matplotlib import rc_context
from matplotlib.backends.backend_agg import FigureCanvasAgg, RendererAgg
from matplotlib.figure import Figure
from matplotlib.font_manager import FontProperties
from matplotlib.layout_engine import ConstrainedLayoutEngine
from matplotlib.lines import Line2D
from mpl_toolkits.mplot3d import Axes3D  # noqa: F401  (registers the "3d" projection)

from spherebench.errors import UsageError, did_you_mean
from spherebench.files import format_of, write_atomic
from spherebench.palette import (
    BOUNDARY_COLOR,
    GOAL_COLOR,
    OBSTACLE_COLOR,
    SOURCE_MESH_COLOR,
    START_COLOR,
    config_colors,
    config_styles,
    never_sensed,
)
from spherebench.world import Box, World

# extension -> matplotlib format name
FORMATS = {".png": "png", ".svg": "svg", ".pdf": "pdf"}
# Leave out the creation date (and fix SVG ids), so the same input gives the same file.
_METADATA = {"png": {"Software": None}, "svg": {"Date": None}, "pdf": {"CreationDate": None}}
# A time axis spanning more than this ratio is drawn on a log scale (A* in
# milliseconds next to anytime planners using their whole second).
LOG_TIME_RATIO = 50.0
SPHERE_GRID = (18, 10)  # longitude x latitude lines of each drawn sphere
VIEW_WIDTH = 1.5  # the benchmark figure's 3D view, in panel widths
CHART_IN_PER_PLANNER = 0.3  # a chart is at least this wide per planner (inches)
CHART_MARGIN_IN = 0.6  # of a chart's width, what its y axis takes
# Sizes in pixels at DPI: read at 100% zoom, the smallest text (TICK_FONT points) is 19 px tall.
DPI = 150
BENCHMARK_SIZE = (1800, 1000)  # the benchmark figure, per world (row); wider when many planners need it
WORLD_SIZE = (1200, 1000)  # one world alone (bench export, worlds/*.png)
TICK_FONT = 9
LEGEND_FONT = 10
LABEL_FONT = 10
TITLE_FONT = 11
# Constrained layout leaves a 3D axes' x/y/z labels out: this much room (inches) around it keeps them clear.
AXIS_LABEL_ROOM_IN = 0.15


# --------------------------------------------------------------------------- formats and files


def plot_format(path: str | Path, what: str = "picture") -> str:
    """The extension of ``path`` if it is a picture format, else UsageError naming the ones there are."""
    return format_of(path, FORMATS, what, "picture")


def figure_bytes(figure: Figure, file_format: str = ".png", *, dpi: float | None = None) -> bytes:
    """``figure`` encoded as ``file_format`` (a key of ``FORMATS``)."""
    if file_format not in FORMATS:
        hint = did_you_mean(file_format, FORMATS)
        raise UsageError(f"unknown picture format {file_format!r}{hint}; use one of {', '.join(FORMATS)}")
    name = FORMATS[file_format]
    buffer = io.BytesIO()
    with rc_context({"svg.hashsalt": "spherebench"}):
        figure.savefig(buffer, format=name, dpi=dpi if dpi is not None else figure.dpi, metadata=_METADATA[name])
    return buffer.getvalue()


def write_figure(path: str | Path, figure: Figure, *, dpi: float | None = None) -> None:
    """Write ``figure`` to ``path`` (format from the extension), atomically."""
    write_atomic(path, figure_bytes(figure, plot_format(path), dpi=dpi))


def _new_figure(width_in: float, height_in: float, dpi: float, layout: Literal["constrained"] | None = None) -> Figure:
    figure = Figure(figsize=(width_in, height_in), dpi=dpi, layout=layout)
    FigureCanvasAgg(figure)  # headless: the figure renders through Agg, never a GUI
    return figure


# --------------------------------------------------------------------------- the 3D view


def _sphere_grid(center, radius: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    longitude = np.linspace(0.0, 2.0 * np.pi, SPHERE_GRID[0])
    latitude = np.linspace(0.0, np.pi, SPHERE_GRID[1])
    x = center[0] + radius * np.outer(np.cos(longitude), np.sin(latitude))
    y = center[1] + radius * np.outer(np.sin(longitude), np.sin(latitude))
    z = center[2] + radius * np.outer(np.ones_like(longitude), np.cos(latitude))
    return x, y, z


def draw_world(
    axes, world: World, records: Iterable[dict[str, Any]] = (), *, colors: dict[str, tuple] | None = None
) -> list[str]:
    """Draw ``world`` and the paths of its solved ``records`` into 3D ``axes``.

    Returns the planners whose paths were drawn, in order, for the legend the
    caller places outside the axes (``_outside_legend``).
    """
    records = list(records)
    faint = never_sensed(world.name, len(world.obstacles), records)  # unknown to every sensing run
    for k, obstacle in enumerate(world.obstacles):
        axes.plot_surface(
            *_sphere_grid(obstacle.center, obstacle.radius),
            color=OBSTACLE_COLOR[:3],
            alpha=0.06 if k in faint else 0.3,
            linewidth=0,
            edgecolor="none",
            shade=True,
        )
    boundary = world.boundary
    if isinstance(boundary, Box):
        corners = boundary.corners()
        for i, j in boundary.edges():
            axes.plot(*zip(corners[i], corners[j]), color=BOUNDARY_COLOR[:3], alpha=0.5, linewidth=0.6)
    else:
        axes.plot_wireframe(
            *_sphere_grid(boundary.center, boundary.radius),
            color=BOUNDARY_COLOR[:3],
            alpha=0.5,
            linewidth=0.4,
            rstride=3,
            cstride=3,
        )
    records = [r for r in records if r.get("world", world.name) == world.name]
    # colours from every run, solved or not, as in the mesh and the benchmark charts
    colors = colors or config_colors(records)
    records = by_config(records)
    solved = [r for r in records if r.get("path")]
    labelled: set[str] = set()
    for record in solved:
        path = np.asarray(record["path"], dtype=float).reshape(-1, 3)
        planner = record["planner"]
        axes.plot(
            path[:, 0],
            path[:, 1],
            path[:, 2],
            color=colors[planner],
            linewidth=1.4,
            label=None if planner in labelled else planner,
        )
        labelled.add(planner)
    for point, color, marker, label in (
        (world.start, START_COLOR, "o", "start"),
        (world.goal, GOAL_COLOR, "*", "goal"),
    ):
        axes.scatter(
            [point[0]],
            [point[1]],
            [point[2]],
            color=color,
            marker=marker,
            s=60,
            depthshade=False,
            label=label,
            edgecolors="black",
            linewidths=0.5,
        )
    if isinstance(boundary, Box):
        low, high = boundary.min, boundary.max
        for setter, a, b in zip((axes.set_xlim, axes.set_ylim, axes.set_zlim), low, high):
            setter(a, b)
        axes.set_box_aspect(tuple(b - a for a, b in zip(low, high)))  # equal scaling, the box's proportions
        for setter, a, b in zip((axes.set_xticks, axes.set_yticks, axes.set_zticks), low, high):
            setter([a, (a + b) / 2, b])
    else:
        centre, radius = np.asarray(boundary.center, dtype=float), boundary.radius
        axes.set_xlim(centre[0] - radius, centre[0] + radius)
        axes.set_ylim(centre[1] - radius, centre[1] + radius)
        axes.set_zlim(centre[2] - radius, centre[2] + radius)
        axes.set_box_aspect((1, 1, 1))  # equal scaling: a sphere looks like a sphere
        # three ticks per axis (the ends and the centre): with more, the labels of two axes meet at a corner
        for setter, c in zip((axes.set_xticks, axes.set_yticks, axes.set_zticks), centre):
            setter([c - radius, c, c + radius])
    axes.set_xlabel("x", fontsize=LABEL_FONT)
    axes.set_ylabel("y", fontsize=LABEL_FONT)
    axes.set_zlabel("z", fontsize=LABEL_FONT)
    axes.tick_params(labelsize=TICK_FONT - 1)
    return list(dict.fromkeys(r["planner"] for r in solved))


def _legend_entries(planners: Iterable[str], colors: dict[str, tuple], *, rim: bool = False) -> tuple[list, list[str]]:
    """Handles and labels: a line per planner in its colour, the start and goal markers, and the
    dashed safety-rim line of the clearance charts when ``rim`` (named here, not beside the line,
    where a label would cover the boxes)."""
    planners = list(planners)
    handles = [Line2D([], [], color=colors[p], linewidth=2.5) for p in planners]
    for color, marker in ((START_COLOR, "o"), (GOAL_COLOR, "*")):
        handles.append(
            Line2D(
                [],
                [],
                color=color,
                marker=marker,
                markersize=7,
                linestyle="none",
                markeredgecolor="black",
                markeredgewidth=0.5,
            )
        )
    labels = planners + ["start", "goal"]
    if rim:
        handles.append(Line2D([], [], color="black", linestyle="--", linewidth=0.8))
        labels.append("safety rim")
    return handles, labels


def _outside_legend(
    figure: Figure, planners: Iterable[str], colors: dict[str, tuple], loc: str, ncols: int = 1, *, rim: bool = False
):
    """A figure legend outside all axes (``loc`` is one of constrained layout's "outside ..." places)."""
    handles, labels = _legend_entries(planners, colors, rim=rim)
    # loc: one of constrained layout's "outside ..." words, which the stubs list as literals
    options: dict[str, Any] = {"loc": loc, "ncols": ncols, "fontsize": LEGEND_FONT, "frameon": False}
    return figure.legend(handles, labels, **options)


def parse_size(text: str, what: str = "--size") -> tuple[int, int]:
    """``WIDTHxHEIGHT`` in pixels, e.g. ``1800x1000`` (UsageError otherwise).

    >>> parse_size("1800x1000")
    (1800, 1000)
    """
    width, sep, height = text.lower().partition("x")
    try:
        size = (int(width), int(height))
    except ValueError:
        size = (0, 0)
    if not sep or not all(MIN_PIXELS <= s <= MAX_PIXELS for s in size):
        raise UsageError(
            f"{what} {text!r}: expected WIDTHxHEIGHT in pixels, each {MIN_PIXELS} to {MAX_PIXELS}, e.g. 1800x1000"
        )
    return size


MIN_PIXELS, MAX_PIXELS = 200, 20000


def world_figure(
    world: World,
    records: Iterable[dict[str, Any]] = (),
    *,
    size: tuple[int, int] | None = None,
    size_in: float | None = None,
    dpi: float = DPI,
    title: str | None = None,
    source_triangles: np.ndarray | None = None,
    source_name: str = "source mesh",
) -> Figure:
    """One world in 3D with the paths of its solved ``records`` (if any).

    size : (width, height) in pixels at ``dpi`` (default ``WORLD_SIZE``); ``size_in``: a square of
    that many inches instead.  ``source_triangles`` (m, 3, 3): the mesh the world was imported from,
    drawn with the same paths in a panel of its own left of the spheres (twice as wide a picture).
    """
    records = list(records)
    width_in, height_in = (size_in, size_in) if size_in is not None else _inches(size or WORLD_SIZE, dpi)
    if source_triangles is not None and size is None and size_in is None:
        width_in *= 2
    figure = _new_figure(width_in, height_in, dpi, layout="constrained")
    engine = figure.get_layout_engine()
    assert isinstance(engine, ConstrainedLayoutEngine)
    engine.set(w_pad=AXIS_LABEL_ROOM_IN, h_pad=AXIS_LABEL_ROOM_IN)
    colors = config_colors(r for r in records if r.get("world", world.name) == world.name)
    if source_triangles is None:
        axes = figure.add_subplot(projection="3d")
    else:
        mesh_axes = figure.add_subplot(1, 2, 1, projection="3d")
        axes = figure.add_subplot(1, 2, 2, projection="3d")
    drawn = draw_world(axes, world, records, colors=colors)
    axes.set_title(world.name if title is None else title, fontsize=TITLE_FONT)
    if source_triangles is not None:
        draw_source_mesh(mesh_axes, np.asarray(source_triangles, dtype=float), world, records, colors, axes)
        mesh_axes.set_title(f"{source_name}: {len(source_triangles)} triangles", fontsize=TITLE_FONT)
    _outside_legend(figure, drawn, colors, "outside right upper")
    return figure


def draw_source_mesh(axes, triangles: np.ndarray, world: World, records, colors, beside) -> None:
    """The mesh a world was imported from, its solved paths, start and goal, in the view and limits of ``beside``."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    axes.add_collection3d(
        Poly3DCollection(triangles, facecolor=SOURCE_MESH_COLOR[:3], alpha=SOURCE_MESH_COLOR[3], edgecolor="none")
    )
    for record in by_config([r for r in records if r.get("world", world.name) == world.name]):
        if record.get("path"):
            path = np.asarray(record["path"], dtype=float).reshape(-1, 3)
            axes.plot(path[:, 0], path[:, 1], path[:, 2], color=colors[record["planner"]], linewidth=1.4)
    for point, color, marker in ((world.start, START_COLOR, "o"), (world.goal, GOAL_COLOR, "*")):
        axes.scatter(*([c] for c in point), color=color, marker=marker, s=60, depthshade=False, edgecolors="black")
    axes.set_xlim(beside.get_xlim())
    axes.set_ylim(beside.get_ylim())
    axes.set_zlim(beside.get_zlim())
    # the spheres' proportions (a box arena is no cube): equal scaling on both panels
    axes.set_box_aspect(tuple(high - low for low, high in (beside.get_xlim(), beside.get_ylim(), beside.get_zlim())))
    for setter, getter in ((axes.set_xticks, beside.get_xticks), (axes.set_yticks, beside.get_yticks)):
        setter(getter())
    axes.set_zticks(beside.get_zticks())
    axes.tick_params(labelsize=TICK_FONT - 1)


def _inches(size: tuple[int, int], dpi: float) -> tuple[float, float]:
    return size[0] / dpi, size[1] / dpi


def write_world_picture(
    path: str | Path,
    world: World,
    records: Iterable[dict[str, Any]] = (),
    *,
    size: tuple[int, int] | None = None,
    size_in: float | None = None,
    dpi: float = DPI,
    source_triangles: np.ndarray | None = None,
    source_name: str = "source mesh",
) -> None:
    """The picture of one world (e.g. for worlds/README.md), format from the extension; with
    ``source_triangles``, the mesh it was imported from beside it."""
    plot_format(path)
    figure = world_figure(
        world, records, size=size, size_in=size_in, dpi=dpi, source_triangles=source_triangles, source_name=source_name
    )
    write_figure(path, figure)


# --------------------------------------------------------------------------- benchmark panels


def by_config(records: Iterable[dict[str, Any]]) -> list[dict[str, Any]]:
    """The records with ``planner`` set to their configuration's name: every panel groups by that name."""
    return [r if not r.get("config") or r["config"] == r["planner"] else {**r, "planner": r["config"]} for r in records]


def _planner_order(records: list[dict[str, Any]]) -> list[str]:
    return list(dict.fromkeys(r["planner"] for r in records))


def _box_panel(
    axes,
    planners: list[str],
    values: dict[str, list[float]],
    colors: dict[str, tuple],
    *,
    ylabel: str,
    tick_labels: list[str],
    upright: bool,
) -> None:
    positions = np.arange(1, len(planners) + 1)
    present = [i for i, p in enumerate(planners) if values[p]]
    if present:
        boxes = axes.boxplot(
            [values[planners[i]] for i in present],
            positions=positions[present],
            widths=0.6,
            patch_artist=True,
            showfliers=False,
            medianprops={"color": "black", "gid": "median"},
        )
        for box, i in zip(boxes["boxes"], present):
            box.set_facecolor((*colors[planners[i]][:3], 0.55))
        for i in present:
            # every run as a dot, spread evenly so none hides another (Planner Arena-like boxes say little for few runs)
            points = values[planners[i]]
            offsets = np.linspace(-0.18, 0.18, len(points)) if len(points) > 1 else np.zeros(1)
            axes.scatter(
                positions[i] + offsets,
                points,
                s=8,
                color=colors[planners[i]][:3],
                edgecolors="black",
                linewidths=0.3,
                zorder=3,
            )
    axes.set_xticks(positions)
    axes.set_xticklabels(tick_labels, fontsize=TICK_FONT, rotation=90 if upright else 0)
    axes.set_xlim(0.4, len(planners) + 0.6)
    axes.set_ylabel(ylabel, fontsize=LABEL_FONT)
    axes.tick_params(axis="y", labelsize=TICK_FONT)
    axes.grid(axis="y", alpha=0.3)


def _text_widths_in(texts: Iterable[str], size: float, dpi: float) -> list[float]:
    """How wide each of ``texts`` is drawn at ``size`` points, in inches (measured by Agg, as it will be drawn)."""
    renderer, font = RendererAgg(1, 1, dpi), FontProperties(size=size)
    return [renderer.get_text_width_height_descent(text, font, ismath=False)[0] / dpi for text in texts]


def _upright(dpi: float, planners: list[str], notes: list[str], chart_in: float) -> bool:
    """Whether the tick labels must stand: side by side, two neighbours would meet.

    Upright, a one-line label is one line wide, and each planner has at least
    ``CHART_IN_PER_PLANNER``, so upright labels never meet.
    """
    widths = [
        max(pair) for pair in zip(_text_widths_in(planners, TICK_FONT, dpi), _text_widths_in(notes, TICK_FONT, dpi))
    ]
    slot = (chart_in - CHART_MARGIN_IN) / max(len(planners), 1)
    return any((a + b) / 2 > slot for a, b in zip(widths, widths[1:]))


def _notes(planners: list[str], runs: list[dict[str, Any]]) -> list[str]:
    """The wider of each planner's two notes (run count, solved count): one orientation serves a row's charts."""
    return [max(pair, key=len) for pair in zip(_run_counts(planners, runs), _solved_counts(planners, runs))]


def _tick_labels(planners: list[str], notes: list[str], upright: bool) -> list[str]:
    """Name above note, or on one line when upright."""
    return [f"{p}  {n}" if upright else f"{p}\n{n}" for p, n in zip(planners, notes)]


def _run_counts(planners, runs) -> list[str]:
    counts = [sum(1 for r in runs if r["planner"] == p) for p in planners]
    return [f"{c} run{'' if c == 1 else 's'}" for c in counts]


def _solved_counts(planners, runs) -> list[str]:
    return [
        f"{sum(1 for r in runs if r['planner'] == p and r.get('solved'))}/{sum(1 for r in runs if r['planner'] == p)}"
        for p in planners
    ]


def _time_panel(axes, planners, runs, colors, upright: bool) -> None:
    values = {p: [r["time_s"] for r in runs if r["planner"] == p and r.get("time_s") is not None] for p in planners}
    _box_panel(
        axes,
        planners,
        values,
        colors,
        ylabel="time (s), all runs",
        tick_labels=_tick_labels(planners, _run_counts(planners, runs), upright),
        upright=upright,
    )
    every = [v for vs in values.values() for v in vs if v > 0]
    if every and max(every) / min(every) > LOG_TIME_RATIO:
        axes.set_yscale("log")
    axes.set_title("time", fontsize=TITLE_FONT)


def _solved_panel(axes, planners, runs, colors, field: str, ylabel: str, title: str, upright: bool) -> None:
    values = {
        p: [r[field] for r in runs if r["planner"] == p and r.get("solved") and r.get(field) is not None]
        for p in planners
    }
    _box_panel(
        axes,
        planners,
        values,
        colors,
        ylabel=ylabel,
        tick_labels=_tick_labels(planners, _solved_counts(planners, runs), upright),
        upright=upright,
    )
    axes.set_xlabel("planner, solved/runs", fontsize=LABEL_FONT)
    axes.set_title(title, fontsize=TITLE_FONT)


def _cost_panel(axes, planners, runs, colors) -> None:
    """Best path length over time: a step line per anytime run, a dot per one-shot solution.

    The planners' colours are named by the figure's legend.  Times spanning more
    than ``LOG_TIME_RATIO`` go on a log axis, so one-shot solutions do not pile up at 0.
    """
    every: list[float] = []
    for record in runs:
        planner = record["planner"]
        history = record.get("cost_history")
        if history:
            times, costs = np.asarray(history, dtype=float).reshape(-1, 2).T
            finite = np.isfinite(costs)
            axes.step(times[finite], costs[finite], where="post", color=colors[planner], linewidth=1.0, alpha=0.8)
            every.extend(times[finite])
        elif record.get("solved") and record.get("path_length") is not None:
            when = record.get("first_solution_s") or record.get("time_s")
            axes.scatter(
                [when],
                [record["path_length"]],
                color=colors[planner],
                s=14,
                edgecolors="black",
                linewidths=0.3,
                zorder=3,
            )
            if when is not None:
                every.append(float(when))
    if every and min(every) > 0 and max(every) / min(every) > LOG_TIME_RATIO:
        axes.set_xscale("log")
    axes.set_xlabel("time (s)", fontsize=LABEL_FONT)
    axes.set_ylabel("best path length", fontsize=LABEL_FONT)
    axes.tick_params(labelsize=TICK_FONT)
    axes.grid(alpha=0.3)
    axes.set_title("best cost over time", fontsize=TITLE_FONT)


def benchmark_size(
    worlds: list[World], records: list[dict[str, Any]], dpi: float = DPI, *, extra_columns: int = 0
) -> tuple[int, int]:
    """The default size in pixels: ``BENCHMARK_SIZE`` per world, wider when the charts need room for many
    planners or ``extra_columns`` more charts, taller by what upright planner names under the charts and a
    legend of several lines take."""
    most = max((len(_planner_order([r for r in records if r.get("world") == w.name])) for w in worlds), default=0)
    width, height = BENCHMARK_SIZE
    panel_in = width / dpi / (VIEW_WIDTH + 2)
    width += round(extra_columns * panel_in * dpi)
    chart_in = max(panel_in, CHART_IN_PER_PLANNER * most)
    total = 0.0
    for world in worlds:
        runs = [r for r in records if r.get("world") == world.name]
        planners = _planner_order(runs)
        total += height
        if planners and _upright(dpi, planners, _notes(planners, runs), chart_in):
            labels = [f"{p}  {n}" for p, n in zip(planners, _notes(planners, runs))]
            total += 2 * max(_text_widths_in(labels, TICK_FONT, dpi)) * dpi  # one column of names per chart row
    entries = len({r.get("config") or r["planner"] for r in records}) + 3
    legend_lines = -(-entries // 9)
    total += (legend_lines - 1) * 2 * LEGEND_FONT * dpi / 72
    return max(width, round((panel_in * VIEW_WIDTH + (2 + extra_columns) * chart_in) * dpi)), round(total)


def benchmark_figure(
    worlds: list[World],
    records: list[dict[str, Any]],
    *,
    size: tuple[int, int] | None = None,
    dpi: float = DPI,
    summaries: dict[str, dict[str, Any]] | None = None,
) -> Figure:
    """Per world: the 3D view (left, two panels tall), then time and path length above,
    clearance and the best cost over time (when runs carry ``cost_history``) below;
    one legend of every configuration below it all.

    records : contract run records; each configuration has its planner's fixed
    colour in a shade of its own (``config_styles``), the same in every row.
    size : (width, height) of the whole figure in pixels at ``dpi``; default
    ``benchmark_size``. The 3D view is ``VIEW_WIDTH`` panels wide, each chart a
    panel, or ``CHART_IN_PER_PLANNER`` per planner if that is wider.
    summaries : per world name, ``{"success": curves, "tradeoff": rows}`` (the
    statistics are computed by the caller, ``aggregate.plot_summaries``): adds a
    column with the share of runs solved by each time and time against length.
    """
    if not worlds:
        raise UsageError("nothing to plot: no worlds")
    styles = config_styles((r.get("config") or r["planner"], r["planner"]) for r in records)
    colors = {name: style.color for name, style in styles.items()}
    records = by_config(records)
    with_costs = any(r.get("cost_history") for r in records)
    most = max((len(_planner_order([r for r in records if r.get("world") == w.name])) for w in worlds), default=0)
    extra = 1 if summaries else 0  # the column of success over time and time against length
    width_in, height_in = _inches(size or benchmark_size(worlds, records, dpi, extra_columns=extra), dpi)
    panel_in = width_in / (VIEW_WIDTH + 2 + extra)
    chart_in = min(max(panel_in, CHART_IN_PER_PLANNER * most), width_in / (VIEW_WIDTH / 2 + 2 + extra))
    view_in = width_in - (2 + extra) * chart_in
    # constrained layout: keeps tick labels of the upper charts off the titles of the lower ones,
    # and makes room for the legend outside the axes
    figure = _new_figure(width_in, height_in, dpi, layout="constrained")
    rows = figure.add_gridspec(len(worlds), 1)
    rim_drawn = False
    for row, world in enumerate(worlds):
        grid = rows[row].subgridspec(2, 3 + extra, width_ratios=[view_in, chart_in, chart_in] + [chart_in] * extra)
        runs = [r for r in records if r.get("world") == world.name]
        planners = _planner_order(runs)
        view = figure.add_subplot(grid[:, 0], projection="3d")
        draw_world(view, world, runs, colors=colors)
        view.set_title(
            world.name + (f": {world.description}" if world.description else ""), fontsize=TITLE_FONT, wrap=True
        )
        if not runs:
            continue
        # one orientation for the row's three charts: the widest notes decide
        upright = _upright(dpi, planners, _notes(planners, runs), chart_in)
        _time_panel(figure.add_subplot(grid[0, 1]), planners, runs, colors, upright)
        _solved_panel(
            figure.add_subplot(grid[0, 2]),
            planners,
            runs,
            colors,
            "path_length",
            "path length, solved runs",
            "path length",
            upright,
        )
        clearance = figure.add_subplot(grid[1, 1])
        _solved_panel(
            clearance, planners, runs, colors, "min_clearance", "min clearance, solved runs", "clearance", upright
        )
        if world.safety_rim > 0:
            clearance.axhline(world.safety_rim, color="black", linestyle="--", linewidth=0.8)
            rim_drawn = True
        if with_costs:
            _cost_panel(figure.add_subplot(grid[1, 2]), planners, runs, colors)
        summary = (summaries or {}).get(world.name)
        if summary:
            _success_panel(figure.add_subplot(grid[0, 3]), summary["success"], styles)
            _tradeoff_panel(figure.add_subplot(grid[1, 3]), summary["tradeoff"], styles)
    if colors:
        entries = len(colors) + 2 + rim_drawn
        _outside_legend(figure, colors, colors, "outside lower center", ncols=min(entries, 9), rim=rim_drawn)
    return figure


def _success_panel(axes, curves: dict[str, dict[str, list[float]]], styles) -> None:
    """The share of runs solved by each time (log axis), per configuration, with its Wilson band."""
    for config, curve in curves.items():
        style = styles[config]
        t = np.asarray(curve["t"])
        axes.fill_between(
            t,
            np.asarray(curve["low"]) * 100,
            np.asarray(curve["high"]) * 100,
            step="post",
            color=style.color[:3],
            alpha=0.15,
            linewidth=0,
        )
        axes.step(t, np.asarray(curve["rate"]) * 100, where="post", color=style.color[:3], linewidth=1.4)
        marks = np.linspace(0, len(t) - 1, 6).astype(int)
        axes.scatter(
            t[marks],
            np.asarray(curve["rate"])[marks] * 100,
            marker=style.matplotlib_marker,
            s=14,
            color=style.color[:3],
            edgecolors="black",
            linewidths=0.3,
            zorder=3,
        )
    axes.set_xscale("log")
    axes.set_ylim(0, 105)
    axes.set_xlabel("time t (s), from each run's first solution", fontsize=LABEL_FONT)
    axes.set_ylabel("runs solved by t (%)", fontsize=LABEL_FONT)
    axes.tick_params(labelsize=TICK_FONT)
    axes.grid(alpha=0.3)
    axes.set_title("solved over time [95% Wilson band]", fontsize=TITLE_FONT)


def _tradeoff_panel(axes, rows: list[dict[str, Any]], styles) -> None:
    """Median time (log axis) against median length ratio, with both intervals: a point per configuration."""
    for row in rows:
        time, ratio = row["time_s"], row["length_ratio"]
        if time["median"] is None or ratio["median"] is None or time["median"] <= 0:
            continue
        style = styles[row["config"]]

        def spread(block):
            return (
                None
                if block["ci"] is None
                else [[block["median"] - block["ci"][0]], [block["ci"][1] - block["median"]]]
            )

        axes.errorbar(
            [time["median"]],
            [ratio["median"]],
            xerr=spread(time),
            yerr=spread(ratio),
            fmt=style.matplotlib_marker,
            color=style.color[:3],
            markeredgecolor="black",
            markeredgewidth=0.4,
            markersize=6,
            elinewidth=1.0,
            capsize=2,
        )
    axes.set_xscale("log")
    axes.set_xlabel("median time (s), all runs", fontsize=LABEL_FONT)
    axes.set_ylabel("median path length / reference", fontsize=LABEL_FONT)
    axes.tick_params(labelsize=TICK_FONT)
    axes.grid(alpha=0.3)
    axes.set_title("time against length [95% intervals]", fontsize=TITLE_FONT)


def write_benchmark_plot(
    path: str | Path,
    worlds: list[World],
    records: list[dict[str, Any]],
    *,
    size: tuple[int, int] | None = None,
    dpi: float = DPI,
    summaries: dict[str, dict[str, Any]] | None = None,
) -> None:
    """``benchmark_figure`` written to ``path`` (format from the extension), atomically."""
    plot_format(path)
    write_figure(path, benchmark_figure(worlds, records, size=size, dpi=dpi, summaries=summaries))
