"""The report as one self-contained HTML page: tables, charts and an interactive 3D view of every world.

``report_html`` turns loaded results files into a page that works from
``file://`` with no network: plotly.js (the offline bundle of the plotly
package, its MIT licence header kept) is inlined once, every number is in one
``<script type="application/json">`` block, and a few lines of inline script
draw the figures from it.  The page loads nothing (its Content-Security-Policy
forbids any fetch), and ``bench report --html`` and ``bench run --report``
write it through ``toolkit.files.write_atomic``.

What it shows:

* the tables of ``bench report``: the groups and the paired comparisons of
  ``aggregate.report_document``, each cell formatted by ``report_text``, so
  the terminal, Markdown and HTML agree;
* per planner and family: the success rate with its Wilson interval, and the
  medians of time, first-solution time and length ratio with their bootstrap
  intervals (the same numbers as the tables);
* per family, for anytime planners: the best cost over time as a mean with a
  95% band (Student's t interval of the mean, ``scipy.stats``), over the runs
  that have a solution by then, as OMPL's Planner Arena draws its progress
  plots.  Each run's step function (its first solution, then its
  ``cost_history``) is resampled onto a grid common to the family; under the
  length objective a cost is divided by its world's yardstick (the length
  ratio's), so the worlds of a family share one scale.  On two or more worlds
  the unit is the world (each world's mean first), as in ``aggregate.units``;
* one world at a time, picked from a list: the boundary faint, the obstacles
  as coarse spheres (inscribed polyhedra: a drawn path never seems to cut
  one), start and goal, and every solved path in its planner's colour
  (``toolkit.palette.planner_colors``, as in the pictures and meshes).

The obstacles travel as centres and radii: the page builds their meshes
from one coarse unit sphere, so a world of hundreds of obstacles adds tens of
kilobytes, not megabytes.

Every name (world, family, planner, file) is text, never markup: HTML
escaping in the page, entity escaping in plotly's strings (which would
otherwise read ``<b>`` as bold), and ``<``, ``>`` and ``&`` written as JSON
``\\u`` escapes in the data block.
"""

from __future__ import annotations

import html
import json
import math
from collections import defaultdict
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import plotly.graph_objects as go
from plotly.offline import get_plotlyjs
from scipy import stats

from benchmarks import aggregate, report_text
from benchmarks.results import Results
from toolkit.files import write_atomic
from toolkit.palette import BOUNDARY_COLOR, GOAL_COLOR, OBSTACLE_COLOR, START_COLOR, planner_colors
from toolkit.world import World

DATA_ID = "report-data"
# the page's own format, recorded in its data block beside the report document
HTML_FORMAT = "spherebench-html/1"
# longitudes x latitude bands of a drawn sphere: coarse, so a crowded world stays small
OBSTACLE_MESH = (12, 7)
BOUNDARY_MESH = (24, 12)
# the best-cost-over-time charts sample every run's step function at this many times
PROGRESS_POINTS = 101
# a time axis spanning more than this ratio is drawn on a log scale (as in toolkit.plot)
LOG_TIME_RATIO = 50.0
CHART_HEIGHT = 360
VIEW_HEIGHT = 620
# the page may run its own inline script and style and show data: images (plotly's downloads); nothing else
CSP = "default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data: blob:"


# --------------------------------------------------------------------------- escaping


def text(value: Any) -> str:
    """A value as HTML text (and attribute value): every ``<``, ``>``, ``&`` and quote escaped."""
    return html.escape(str(value), quote=True)


def plotly_text(value: Any) -> str:
    """A value for one of plotly's strings (titles, names, ticks, hover), which read pseudo-HTML.

    plotly turns ``&lt;``, ``&gt;`` and ``&amp;`` back into characters once, so
    the string is shown as written, tags and all.
    """
    return html.escape(str(value), quote=False)


def data_json(data: Any) -> str:
    """``data`` as JSON safe inside a ``<script>`` element: no ``<``, ``>`` or ``&`` (``\\u`` escapes).

    ``json.loads`` (or the page's ``JSON.parse``) of the result gives ``data`` back.
    """
    encoded = json.dumps(data, ensure_ascii=True, allow_nan=False, separators=(",", ":"))
    return encoded.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


def _hex(color: tuple[float, ...]) -> str:
    return "#" + "".join(f"{round(c * 255):02x}" for c in color[:3])


def _rgba(color: tuple[float, ...]) -> str:
    r, g, b = (round(c * 255) for c in color[:3])
    return f"rgba({r},{g},{b},{color[3] if len(color) > 3 else 1})"


def _figure_json(figure: go.Figure) -> dict[str, Any]:
    """A figure as plain JSON data; the default template is left to plotly.js (it is the same every time)."""
    data = json.loads(figure.to_json())
    data["layout"].pop("template", None)
    return data


# --------------------------------------------------------------------------- the summary charts


def _error_bars(blocks: list[tuple[float | None, list[float] | None]], scale: float) -> dict[str, Any]:
    plus = [None if m is None or ci is None else (ci[1] - m) * scale for m, ci in blocks]
    minus = [None if m is None or ci is None else (m - ci[0]) * scale for m, ci in blocks]
    return {"type": "data", "symmetric": False, "array": plus, "arrayminus": minus, "thickness": 1.5, "width": 4}


def _chart_layout(title: str, ytitle: str, *, log: bool = False, grouped: str = "bar") -> dict[str, Any]:
    layout: dict[str, Any] = {
        "title": {"text": title, "x": 0.02},
        "height": CHART_HEIGHT,
        "margin": {"l": 60, "r": 20, "t": 50, "b": 60},
        "xaxis": {"title": {"text": "family"}, "type": "category"},
        # a log axis labels its powers of ten only
        "yaxis": {"title": {"text": ytitle}, "type": "log", "dtick": 1} if log else {"title": {"text": ytitle}},
        "legend": {"title": {"text": "planner"}},
        "hovermode": "closest",
    }
    if grouped == "bar":
        layout["barmode"] = "group"
    else:
        layout["scattermode"] = "group"
    return layout


def _span_is_wide(values: list[float | None]) -> bool:
    present = [v for v in values if v is not None and v > 0]
    return bool(present) and max(present) / min(present) > LOG_TIME_RATIO


def summary_charts(document: dict[str, Any], colors: dict[str, tuple]) -> list[dict[str, Any]]:
    """Success rate, time, first solution and length ratio: one trace per planner, families along x."""
    groups = document["groups"]
    families = list(dict.fromkeys(row["family"] for row in groups))
    planners = list(dict.fromkeys(row["planner"] for row in groups))
    by_key = {(row["family"], row["planner"]): row for row in groups}
    ticks = [plotly_text(f) for f in families]
    charts = []

    success = go.Figure(layout=_chart_layout("success rate [95% Wilson interval]", "solved (%)"))
    success.update_yaxes(range=[0, 105])
    for planner in planners:
        rows = [by_key.get((f, planner)) for f in families]
        present = [(f, r) for f, r in zip(ticks, rows) if r is not None]
        success.add_bar(
            x=[f for f, _ in present],
            y=[r["success_rate"] * 100 for _, r in present],
            error_y=_error_bars([(r["success_rate"], r["success_ci"]) for _, r in present], 100),
            name=plotly_text(planner),
            marker_color=_hex(colors[planner]),
            hovertemplate="%{x}: %{y:.0f}% solved<br>%{customdata}",
            customdata=[f"{r['runs']} runs on {r['worlds']} world(s)" for _, r in present],
        )
    charts.append({"id": "chart-success", "figure": _figure_json(success)})

    for key, title, ytitle, scale in (
        ("time_s", "time, median [95% bootstrap interval]", "time (ms), all runs", 1000.0),
        ("first_solution_s", "first solution, median [95% bootstrap interval]", "time (ms), solved runs", 1000.0),
        ("length_ratio", "length ratio, median [95% bootstrap interval]", "path length / reference", 1.0),
    ):
        values = [row[key]["median"] for row in groups]
        figure = go.Figure(
            layout=_chart_layout(title, ytitle, log=scale != 1.0 and _span_is_wide(values), grouped="scatter")
        )
        for planner in planners:
            rows = [by_key.get((family, planner)) for family in families]
            present = [(f, r[key]) for f, r in zip(ticks, rows) if r is not None and r[key]["median"] is not None]
            figure.add_scatter(
                x=[f for f, _ in present],
                y=[b["median"] * scale for _, b in present],
                error_y=_error_bars([(b["median"], b["ci"]) for _, b in present], scale),
                mode="markers",
                marker={"color": _hex(colors[planner]), "size": 10, "symbol": "diamond"},
                name=plotly_text(planner),
                hovertemplate="%{x}: median %{y:.4g}",
            )
        charts.append({"id": f"chart-{key.replace('_', '-')}", "figure": _figure_json(figure)})
    return charts


# --------------------------------------------------------------------------- best cost over time


def step_values(points: Sequence[tuple[float, float]], grid: np.ndarray) -> np.ndarray:
    """A run's best cost (a step function through ``points``) at each time of ``grid``; NaN before the first.

    >>> step_values([(0.1, 5.0), (0.3, 4.0)], np.array([0.0, 0.1, 0.2, 0.3, 0.4])).tolist()
    [nan, 5.0, 5.0, 4.0, 4.0]
    """
    if not points:
        return np.full(grid.shape, np.nan)
    times, costs = np.asarray(sorted(points), dtype=float).T
    index = np.searchsorted(times, grid, side="right") - 1
    return np.where(index >= 0, costs[np.clip(index, 0, None)], np.nan)


def mean_band(values: np.ndarray, confidence: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per column of ``values`` (runs x times, NaN = no solution yet): count, mean and the t interval's bounds.

    The interval is Student's t interval of the mean (``scipy.stats.t.interval``
    with the standard error of ``scipy.stats.sem``); NaN below two runs.
    """
    counts = np.sum(~np.isnan(values), axis=0)
    low = np.full(values.shape[1], np.nan)
    high = np.full(values.shape[1], np.nan)
    means = np.full(values.shape[1], np.nan)
    for column in range(values.shape[1]):
        present = values[~np.isnan(values[:, column]), column]
        if present.size == 0:
            continue
        means[column] = float(np.mean(present))
        if present.size < 2:
            continue
        error = float(stats.sem(present))
        if error == 0.0:
            low[column] = high[column] = means[column]
            continue
        low[column], high[column] = stats.t.interval(confidence, present.size - 1, loc=means[column], scale=error)
    return counts, means, low, high


def _run_steps(record: dict[str, Any], yardstick: float | None) -> list[tuple[float, float]]:
    points = []
    if record.get("first_solution_s") is not None and record.get("first_solution_cost") is not None:
        points.append((float(record["first_solution_s"]), float(record["first_solution_cost"])))
    points += [(float(t), float(c)) for t, c in record["cost_history"] if c is not None and math.isfinite(c)]
    if yardstick:
        points = [(t, c / yardstick) for t, c in points]
    return points


def unit_values(worlds: Sequence[str], values: np.ndarray) -> tuple[np.ndarray, str]:
    """The rows the mean and its interval are taken over, and what they are (as ``aggregate.units``).

    ``values`` holds one row per run (NaN: no solution yet), ``worlds`` each
    run's world.  On runs of two or more worlds the unit is the world: each
    world's mean over its runs that have a solution by then, because the runs
    of one world are not independent draws from the family.  On a single world
    the unit is the run.

    >>> unit_values(["a", "a", "b"], np.array([[1.0, 2.0], [np.nan, 4.0], [5.0, 6.0]]))[0].tolist()
    [[1.0, 3.0], [5.0, 6.0]]
    """
    names = list(dict.fromkeys(worlds))
    if len(names) < 2:
        return values, "solved runs"
    rows = []
    for name in names:
        mine = values[[i for i, world in enumerate(worlds) if world == name]]
        counts = np.sum(~np.isnan(mine), axis=0)
        totals = np.nansum(mine, axis=0)
        rows.append(np.where(counts > 0, totals / np.maximum(counts, 1), np.nan))
    return np.vstack(rows), "worlds"


def progress_charts(
    records: Sequence[dict[str, Any]],
    worlds: dict[str, dict[str, Any]],
    colors: dict[str, tuple],
    confidence: float,
) -> list[dict[str, Any]]:
    """One chart per family and objective with anytime runs: per planner a mean line and its band."""
    yardstick = aggregate.reference_lengths(records, worlds)
    keyed: dict[tuple[str, str], dict[str, list[dict[str, Any]]]] = defaultdict(lambda: defaultdict(list))
    for record in records:
        if record.get("solved") and record.get("cost_history"):
            family = aggregate.family_of(worlds[record["world"]])
            keyed[(family, record.get("objective") or "length")][record["planner"]].append(record)
    charts = []
    for (family, objective), by_planner in keyed.items():
        relative = objective == "length"
        steps = {
            planner: [_run_steps(r, yardstick.get(r["world"]) if relative else None) for r in runs]
            for planner, runs in by_planner.items()
        }
        end = max((t for runs in steps.values() for run in runs for t, _ in run), default=0.0)
        if end <= 0.0:
            continue
        grid = np.linspace(0.0, end, PROGRESS_POINTS)
        ytitle = "best path length / reference" if relative else f"best cost ({objective} objective)"
        figure = go.Figure(
            layout={
                "title": {"text": f"{plotly_text(family)}: best cost over time, mean [95% t interval]", "x": 0.02},
                "height": CHART_HEIGHT,
                "margin": {"l": 60, "r": 20, "t": 50, "b": 50},
                "xaxis": {"title": {"text": "time (s)"}},
                "yaxis": {"title": {"text": ytitle}},
                "legend": {"title": {"text": "planner"}},
                "hovermode": "closest",
            }
        )
        for planner, runs in steps.items():
            color = colors[planner]
            sampled = np.vstack([step_values(run, grid) for run in runs])
            values, unit = unit_values([r["world"] for r in by_planner[planner]], sampled)
            counts, means, low, high = mean_band(values, confidence)
            banded = counts >= 2  # a suffix of the grid: a run that has a solution keeps one
            if banded.any():
                figure.add_scatter(
                    x=np.concatenate([grid[banded], grid[banded][::-1]]),
                    y=np.concatenate([high[banded], low[banded][::-1]]),
                    fill="toself",
                    fillcolor=_rgba((*color[:3], 0.2)),
                    line={"width": 0},
                    mode="lines",
                    name=plotly_text(planner),
                    legendgroup=plotly_text(planner),
                    showlegend=False,
                    hoverinfo="skip",
                )
            shown = counts > 0
            figure.add_scatter(
                x=grid[shown],
                y=means[shown],
                mode="lines",
                line={"color": _hex(color), "width": 2, "shape": "hv"},
                name=plotly_text(planner),
                legendgroup=plotly_text(planner),
                customdata=np.stack([counts[shown], low[shown], high[shown]], axis=1),
                hovertemplate="t %{x:.3g} s: mean %{y:.4g} [%{customdata[1]:.4g}, %{customdata[2]:.4g}]"
                f"<br>%{{customdata[0]}} of {len(values)} {unit} have a path",
            )
        charts.append(
            {
                "id": f"progress-{len(charts)}",
                "family": family,
                "objective": objective,
                "figure": _figure_json(figure),
            }
        )
    return charts


# --------------------------------------------------------------------------- the 3D view


def sphere_mesh(center: Sequence[float], radius: float, longitudes: int, bands: int) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (V x 3) and triangles (F x 3) of a polyhedron inscribed in a sphere: poles and latitude rings.

    >>> vertices, faces = sphere_mesh((0, 0, 0), 2.0, 4, 2)
    >>> vertices.shape, faces.shape, bool(np.allclose(np.linalg.norm(vertices, axis=1), 2.0))
    ((6, 3), (8, 3), True)
    """
    theta = np.linspace(0.0, np.pi, bands + 1)[1:-1]
    phi = np.linspace(0.0, 2.0 * np.pi, longitudes, endpoint=False)
    ring = np.stack(
        [
            np.outer(np.sin(theta), np.cos(phi)),
            np.outer(np.sin(theta), np.sin(phi)),
            np.outer(np.cos(theta), np.ones_like(phi)),
        ],
        axis=-1,
    )
    unit = np.vstack([[0.0, 0.0, 1.0], ring.reshape(-1, 3), [0.0, 0.0, -1.0]])
    vertices = np.asarray(center, dtype=float) + radius * unit
    south = len(unit) - 1
    faces = []
    for j in range(longitudes):
        k = (j + 1) % longitudes
        faces.append((0, 1 + j, 1 + k))
        for band in range(len(theta) - 1):
            a, b = 1 + band * longitudes + j, 1 + band * longitudes + k
            c, d = a + longitudes, b + longitudes
            faces += [(a, c, b), (b, c, d)]
        last = 1 + (len(theta) - 1) * longitudes
        faces.append((last + j, south, last + k))
    return vertices, np.asarray(faces)


def unit_meshes() -> dict[str, dict[str, list]]:
    """The unit spheres the page scales and moves into every boundary and obstacle: flat vertex and face lists."""
    meshes = {}
    for name, (longitudes, bands) in (("boundary", BOUNDARY_MESH), ("obstacle", OBSTACLE_MESH)):
        vertices, faces = sphere_mesh((0.0, 0.0, 0.0), 1.0, longitudes, bands)
        meshes[name] = {"vertices": np.round(vertices, 6).ravel().tolist(), "faces": faces.ravel().tolist()}
    return meshes


def _sphere_spec(trace: int, mesh: str, spheres: Sequence[tuple[Sequence[float], float]]) -> dict[str, Any]:
    return {
        "trace": trace,
        "mesh": mesh,
        "centers": [[float(v) for v in center] for center, _ in spheres],
        "radii": [float(radius) for _, radius in spheres],
    }


def side_view(start: Sequence[float], goal: Sequence[float]) -> dict[str, float]:
    """A camera position (plotly's ``eye``) looking across the start-goal line from a little above.

    >>> side_view((-1, 0, 0), (1, 0, 0))
    {'x': 0.0, 'y': -1.85, 'z': 0.65}
    """
    along = np.asarray(goal, dtype=float) - np.asarray(start, dtype=float)
    up = np.array([0.0, 0.0, 1.0])
    side = np.cross(along, up)
    if np.linalg.norm(side) < 1e-9 * max(np.linalg.norm(along), 1.0):  # a vertical line: look along y
        side = np.array([0.0, -1.0, 0.0])
    side = side / np.linalg.norm(side)
    eye = 1.85 * side + 0.65 * up
    return {axis: round(float(v), 3) + 0.0 for axis, v in zip("xyz", eye)}


def world_figure(
    world: World, family: str, records: Sequence[dict[str, Any]], colors: dict[str, tuple]
) -> tuple[go.Figure, list[dict[str, Any]]]:
    """The world, its start and goal, and every solved run's path in its planner's colour.

    The boundary's and the obstacles' mesh traces come without vertices: the
    second value lists their spheres (``{"trace", "mesh", "centers", "radii"}``),
    from which the page's script builds each mesh out of a ``unit_meshes``
    sphere; a crowded world's file stays small that way.
    """
    boundary = world.boundary
    figure = go.Figure()
    empty = {axis: [] for axis in ("x", "y", "z", "i", "j", "k")}
    figure.add_mesh3d(**empty, color=_hex(BOUNDARY_COLOR), opacity=0.12, name="boundary", hoverinfo="skip")
    spheres = [_sphere_spec(0, "boundary", [(boundary.center, boundary.radius)])]
    if world.obstacles:
        figure.add_mesh3d(
            **empty,
            color=_hex(OBSTACLE_COLOR),
            opacity=1.0,
            name="obstacles",
            hoverinfo="skip",
            lighting={"ambient": 0.55, "diffuse": 0.7, "specular": 0.15},
        )
        spheres.append(_sphere_spec(1, "obstacle", [(o.center, o.radius) for o in world.obstacles]))
    legend: set[str] = set()
    for record in records:
        if not record.get("solved") or not record.get("path"):
            continue
        planner = record["planner"]
        path = np.asarray(record["path"], dtype=float).reshape(-1, 3)
        length = record.get("path_length")
        figure.add_scatter3d(
            x=path[:, 0],
            y=path[:, 1],
            z=path[:, 2],
            mode="lines",
            line={"color": _hex(colors[planner]), "width": 5},
            name=plotly_text(planner),
            legendgroup=plotly_text(planner),
            showlegend=planner not in legend,
            hovertemplate=f"run {record['run']}"
            + (f", length {length:.4g}" if isinstance(length, (int, float)) else "")
            + "<br>(%{x:.3g}, %{y:.3g}, %{z:.3g})",
        )
        legend.add(planner)
    for point, color, symbol, name in (
        (world.start, START_COLOR, "circle", "start"),
        (world.goal, GOAL_COLOR, "diamond", "goal"),
    ):
        figure.add_scatter3d(
            x=[point[0]],
            y=[point[1]],
            z=[point[2]],
            mode="markers",
            marker={"color": _hex(color), "size": 7, "symbol": symbol, "line": {"color": "black", "width": 1}},
            name=name,
            hovertemplate=f"{name} (%{{x:.3g}}, %{{y:.3g}}, %{{z:.3g}})<extra></extra>",
        )
    low, high = np.asarray(boundary.center) - boundary.radius, np.asarray(boundary.center) + boundary.radius
    title = plotly_text(world.name) + ("" if family == world.name else f" (family {plotly_text(family)})")
    figure.update_layout(
        title={"text": title, "x": 0.02},
        height=VIEW_HEIGHT,
        margin={"l": 0, "r": 0, "t": 50, "b": 0},
        legend={"title": {"text": "click to hide"}},
        scene={
            "aspectmode": "cube",
            "camera": {"eye": side_view(world.start, world.goal)},
            "xaxis": {"range": [low[0], high[0]], "title": {"text": "x"}},
            "yaxis": {"range": [low[1], high[1]], "title": {"text": "y"}},
            "zaxis": {"range": [low[2], high[2]], "title": {"text": "z"}},
        },
    )
    return figure, spheres


# --------------------------------------------------------------------------- the page


def _table(header: Sequence[str], rows: list[tuple], numeric_from: int, element_id: str, swatches=None) -> str:
    head = "".join(f"<th{' class=num' if i >= numeric_from else ''}>{text(h)}</th>" for i, h in enumerate(header))
    body = []
    for row in rows:
        cells = []
        for i, cell in enumerate(row):
            content = text(cell)
            if swatches is not None and i == 1 and cell in swatches:
                content = f'<span class="swatch" style="background:{swatches[cell]}"></span>' + content
            cells.append(f"<td{' class=num' if i >= numeric_from else ''}>{content}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    return f'<table id="{element_id}"><thead><tr>{head}</tr></thead><tbody>{"".join(body)}</tbody></table>'


def _sources_table(results: Sequence[Results]) -> str:
    header = ("results file", "runs", "runs per planner", "time limit s", "seed", "planners", "spherebench", "ompl")
    rows = []
    for result in results:
        settings = result.document.get("settings") or {}
        environment = result.document.get("environment") or {}
        rows.append(
            (
                result.source,
                len(result.runs),
                settings.get("runs", "-"),
                settings.get("time_limit_s", "-"),
                settings.get("seed", "-"),
                ", ".join(map(str, settings.get("planners") or [])),
                environment.get("spherebench", "-"),
                environment.get("ompl", "-"),
            )
        )
    return _table(header, rows, numeric_from=99, element_id="sources")


STYLE = """
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, Helvetica, Arial, sans-serif; margin: 0 auto;
       max-width: 1400px; padding: 0 20px 40px; color: #1d2330; background: #ffffff; }
h1 { font-size: 1.6em; margin: 0.8em 0 0.2em; }
h2 { font-size: 1.2em; margin: 1.6em 0 0.4em; border-bottom: 1px solid #d6dbe4; padding-bottom: 0.2em; }
p.note { color: #4a5366; margin: 0.3em 0 0.8em; max-width: 75em; }
table { border-collapse: collapse; font-size: 0.86em; margin: 0.4em 0; }
th, td { padding: 3px 10px; border-bottom: 1px solid #e3e7ee; text-align: left; white-space: nowrap; }
th { background: #f1f4f8; font-weight: 600; }
td.num, th.num { text-align: right; font-variant-numeric: tabular-nums; }
.swatch { display: inline-block; width: 0.8em; height: 0.8em; margin-right: 0.4em; border-radius: 2px;
          vertical-align: -0.05em; }
.scroll { overflow-x: auto; }
.charts { display: grid; grid-template-columns: repeat(auto-fit, minmax(560px, 1fr)); gap: 8px 20px; }
.chart { min-height: CHART_HEIGHTpx; }
#world-view { height: VIEW_HEIGHTpx; border: 1px solid #e3e7ee; }
label { font-weight: 600; }
select { font-size: 1em; margin-left: 0.4em; }
""".replace("CHART_HEIGHT", str(CHART_HEIGHT)).replace("VIEW_HEIGHT", str(VIEW_HEIGHT))

# Draws every figure of the data block; marks <body data-ready> once all are drawn, and the view's
# data-shown with the index of the world it shows (the browser test waits on both).
SCRIPT = """
(function () {
  "use strict";
  var data = JSON.parse(document.getElementById("DATA_ID").textContent);
  var config = {displaylogo: false, responsive: true, showLink: false, showSendToCloud: false,
                showEditInChartStudio: false};
  var drawn = data.charts.concat(data.progress).map(function (chart) {
    return Plotly.newPlot(document.getElementById(chart.id), chart.figure.data, chart.figure.layout, config);
  });
  var view = document.getElementById("world-view");
  var select = document.getElementById("world-select");
  var about = document.getElementById("world-about");
  // each sphere of a world: the unit mesh, scaled by its radius and moved to its centre, into its trace
  function build(world) {
    world.spheres.forEach(function (spec) {
      var unit = data.meshes[spec.mesh], points = unit.vertices, faces = unit.faces;
      var nv = points.length / 3, nf = faces.length / 3, n = spec.radii.length;
      var x = new Float32Array(n * nv), y = new Float32Array(n * nv), z = new Float32Array(n * nv);
      var i = new Int32Array(n * nf), j = new Int32Array(n * nf), k = new Int32Array(n * nf);
      for (var s = 0; s < n; s++) {
        var c = spec.centers[s], r = spec.radii[s];
        for (var v = 0; v < nv; v++) {
          x[s * nv + v] = c[0] + r * points[3 * v];
          y[s * nv + v] = c[1] + r * points[3 * v + 1];
          z[s * nv + v] = c[2] + r * points[3 * v + 2];
        }
        for (var f = 0; f < nf; f++) {
          i[s * nf + f] = s * nv + faces[3 * f];
          j[s * nf + f] = s * nv + faces[3 * f + 1];
          k[s * nf + f] = s * nv + faces[3 * f + 2];
        }
      }
      var trace = world.figure.data[spec.trace];
      trace.x = x; trace.y = y; trace.z = z; trace.i = i; trace.j = j; trace.k = k;
    });
    world.built = true;
  }
  function show(index) {
    var world = data.worlds[index];
    if (!world) { return Promise.resolve(); }
    if (!world.built) { build(world); }
    about.textContent = world.description;
    return Plotly.react(view, world.figure.data, world.figure.layout, config).then(function () {
      view.setAttribute("data-shown", String(index));
    });
  }
  if (select) {
    select.addEventListener("change", function () { show(Number(select.value)); });
    drawn.push(show(Number(select.value)));
  }
  Promise.all(drawn).then(function () { document.body.setAttribute("data-ready", "true"); });
})();
""".replace("DATA_ID", DATA_ID)


def page_data(results: Sequence[Results], document: dict[str, Any]) -> dict[str, Any]:
    """Everything the page draws: the report document, the charts, the progress charts and the worlds."""
    worlds = aggregate.world_data(results)
    records = [record for result in results for record in result.runs]
    colors = planner_colors(r["planner"] for r in records)
    built: dict[str, World] = {}
    for result in results:
        for world in result.worlds:
            built.setdefault(world.name, world)
    views = []
    for name, data in worlds.items():
        family = aggregate.family_of(data)
        world = built[name]
        runs = [r for r in records if r["world"] == name]
        figure, spheres = world_figure(world, family, runs, colors)
        views.append(
            {
                "name": name,
                "family": family,
                "description": world.description,
                "figure": _figure_json(figure),
                "spheres": spheres,
            }
        )
    return {
        "format": HTML_FORMAT,
        "report": document,
        "colors": {planner: _hex(color) for planner, color in colors.items()},
        "charts": summary_charts(document, colors) if document["groups"] else [],
        "progress": progress_charts(records, worlds, colors, document["confidence"]),
        "meshes": unit_meshes(),
        "worlds": views,
    }


def report_html(results: Sequence[Results], *, against: str = "astar", document: dict[str, Any] | None = None) -> str:
    """The whole page for one or more loaded results files (``UsageError`` as ``report_document``).

    ``document`` is their ``aggregate.report_document`` when the caller has it already.
    """
    if document is None:
        document = aggregate.report_document(results, against=against)
    data = page_data(results, document)
    swatches = data["colors"]
    sources = ", ".join(f"<code>{text(s)}</code>" for s in document["sources"])
    groups = _table(
        report_text.GROUP_HEADER,
        [report_text.group_cells(r) for r in document["groups"]],
        2,
        "groups",
        swatches,
    )
    if document["comparisons"]:
        comparisons = _table(
            report_text.COMPARISON_HEADER,
            [report_text.comparison_cells(r) for r in document["comparisons"]],
            4,
            "comparisons",
            swatches,
        )
    else:
        comparisons = (
            f'<p class="note" id="comparisons">No paired comparisons: no family has runs of the reference planner '
            f"<code>{text(document['against'])}</code>.</p>"
        )
    charts = "".join(f'<div class="chart" id="{c["id"]}"></div>' for c in data["charts"])
    progress = "".join(f'<div class="chart" id="{c["id"]}"></div>' for c in data["progress"])
    if not progress:
        progress = '<p class="note">No run in these results carries a cost history (no anytime planner solved).</p>'
    options = "".join(
        f'<option value="{i}">{text(w["name"])}'
        + ("" if w["family"] == w["name"] else f" (family {text(w['family'])})")
        + "</option>"
        for i, w in enumerate(data["worlds"])
    )
    confidence = f"{document['confidence']:.0%}"
    body = f"""<header>
<h1>Spherebench report</h1>
<p class="note">From {sources}. Intervals are {confidence}: Wilson score intervals for success rates,
percentile-bootstrap intervals for medians, Student's t intervals for the mean best cost over time. Length ratio: a
run's path length over its world's reference length (or the best length any planner found there).</p>
</header>
<section id="summary">
<h2>Planners by family</h2>
<div class="scroll">{groups}</div>
<h2>Paired comparisons against <code>{text(document["against"])}</code></h2>
<p class="note">On the worlds both planners solved: Wilcoxon's signed-rank test on the per-world medians; median
ratio = median over those worlds of this planner's median over the reference's; p (Holm) corrects for testing every
planner of a family on the same metric.</p>
<div class="scroll">{comparisons}</div>
</section>
<section id="charts-section">
<h2>Success, time and path length</h2>
<p class="note">Per family and planner: the success rate with its Wilson interval; the medians of time (every run),
first-solution time and length ratio (solved runs) with their bootstrap intervals: the numbers of the table above.</p>
<div class="charts">{charts}</div>
</section>
<section id="progress-section">
<h2>Best cost over time</h2>
<p class="note">Anytime planners: at each time, the mean best cost over the solved runs that have a path by then,
with the {confidence} t interval of that mean (from two such runs on). Each run's best cost is a step function (its
first solution, then its cost history), sampled on a time grid common to the family. Under the length objective the
cost is divided by its world's yardstick, as for the length ratio. On a family of two or more worlds the unit is the
world: each world's mean over its runs first, then the mean and interval over the worlds.</p>
<div class="charts">{progress}</div>
</section>
<section id="view-section">
<h2>Worlds and paths</h2>
<p class="note">Drag to rotate, scroll to zoom, click a legend entry to hide it. Obstacles are drawn as coarse
polyhedra inside their spheres; the boundary is the faint ball.</p>
<p><label for="world-select">World</label><select id="world-select">{options}</select></p>
<p class="note" id="world-about"></p>
<div id="world-view"></div>
</section>
<section id="sources-section">
<h2>Results files</h2>
<div class="scroll">{_sources_table(results)}</div>
</section>"""
    return f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta http-equiv="Content-Security-Policy" content="{CSP}">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>Spherebench report</title>
<style>{STYLE}</style>
<script>{get_plotlyjs()}</script>
</head>
<body>
{body}
<script type="application/json" id="{DATA_ID}">{data_json(data)}</script>
<script>{SCRIPT}</script>
</body>
</html>
"""


def write_html_report(
    path: str | Path, results: Sequence[Results], *, against: str = "astar", document: dict[str, Any] | None = None
) -> None:
    """Write ``report_html`` to ``path`` atomically."""
    write_atomic(path, report_html(results, against=against, document=document))
