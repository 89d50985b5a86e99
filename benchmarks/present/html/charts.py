"""The HTML report's charts: per configuration and family, success, times and length ratio; success over
time; time against length; best cost over time.

The summary charts draw the medians and intervals of ``aggregate.report_document``
(the same numbers as the tables); the time-against-length chart puts each
configuration at its median time (log axis) and median length ratio, with both
intervals.  Success over time is ``aggregate.success_over_time``: the share of
runs solved by each time, with its Wilson band.  Every configuration has its
planner's hue and a shade and marker of its own (``spherebench.palette.config_styles``).
The progress charts resample each anytime
run's step function (its first solution, then its ``cost_history``) onto a
grid common to the family, and draw the mean with a 95% band (Student's t
interval of the mean, ``scipy.stats``), as OMPL's Planner Arena draws its
progress plots; on two or more worlds the unit is the world, as in
``aggregate.units``.
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Sequence
from typing import Any

import numpy as np
import plotly.graph_objects as go
from scipy import stats

from spherebench.benchmarks.present.html.common import figure_json, hex_color, plotly_text, rgba
from spherebench.benchmarks.results import aggregate
from spherebench.palette import Style

# the best-cost-over-time charts sample every run's step function at this many times
PROGRESS_POINTS = 101
# a time axis spanning more than this ratio is drawn on a log scale (as in spherebench.plot)
LOG_TIME_RATIO = 50.0
CHART_HEIGHT = 360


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
        "legend": {"title": {"text": "configuration"}},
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


def summary_charts(document: dict[str, Any], styles: dict[str, Style]) -> list[dict[str, Any]]:
    """Success rate, time, first solution and length ratio: one trace per configuration, families along x;
    then time against length ratio, one point per configuration and family."""
    groups = document["groups"]
    families = list(dict.fromkeys(row["family"] for row in groups))
    planners = list(dict.fromkeys(row["config"] for row in groups))
    colors = {name: style.color for name, style in styles.items()}
    by_key = {(row["family"], row["config"]): row for row in groups}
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
            marker_color=hex_color(colors[planner]),
            hovertemplate="%{x}: %{y:.0f}% solved<br>%{customdata}",
            customdata=[f"{r['runs']} runs on {r['worlds']} world(s)" for _, r in present],
        )
    charts.append({"id": "chart-success", "figure": figure_json(success)})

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
                marker={"color": hex_color(colors[planner]), "size": 10, "symbol": styles[planner].plotly_marker},
                name=plotly_text(planner),
                hovertemplate="%{x}: median %{y:.4g}",
            )
        charts.append({"id": f"chart-{key.replace('_', '-')}", "figure": figure_json(figure)})
    charts.append({"id": "chart-tradeoff", "figure": figure_json(tradeoff_figure(groups, styles))})
    return charts


def tradeoff_figure(groups: list[dict[str, Any]], styles: dict[str, Style]) -> go.Figure:
    """Median time (log axis) against median length ratio, each with its interval: one point per
    configuration and family (the family in the hover text and, with several families, the legend)."""
    several = len({row["family"] for row in groups}) > 1
    figure = go.Figure(
        layout={
            "title": {"text": "time against path length, medians [95% bootstrap intervals]", "x": 0.02},
            "height": CHART_HEIGHT,
            "margin": {"l": 60, "r": 20, "t": 50, "b": 60},
            "xaxis": {"title": {"text": "time (ms), all runs"}, "type": "log"},
            "yaxis": {"title": {"text": "path length / reference"}},
            "legend": {"title": {"text": "configuration"}},
            "hovermode": "closest",
        }
    )
    for row in groups:
        time, ratio = row["time_s"], row["length_ratio"]
        if time["median"] is None or ratio["median"] is None or time["median"] <= 0:
            continue
        style = styles[row["config"]]
        name = row["config"] + (f" ({row['family']})" if several else "")
        figure.add_scatter(
            x=[time["median"] * 1000],
            y=[ratio["median"]],
            error_x=_error_bars([(time["median"], time["ci"])], 1000.0),
            error_y=_error_bars([(ratio["median"], ratio["ci"])], 1.0),
            mode="markers",
            marker={
                "color": hex_color(style.color),
                "size": 11,
                "symbol": style.plotly_marker,
                "line": {"color": "black", "width": 0.5},
            },
            name=plotly_text(name),
            hovertemplate=f"{plotly_text(row['config'])} on {plotly_text(row['family'])}: "
            "%{x:.4g} ms, length ratio %{y:.4g}<extra></extra>",
        )
    return figure


def success_charts(
    records: Sequence[dict[str, Any]], worlds: dict[str, dict[str, Any]], styles: dict[str, Style]
) -> list[dict[str, Any]]:
    """Per family: the share of runs solved by each time, per configuration, with its 95% Wilson band."""
    by_family: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for record in records:
        by_family[aggregate.family_of(worlds[record["world"]])].append(record)
    charts: list[dict[str, Any]] = []
    for family, runs in by_family.items():
        curves = aggregate.success_over_time(runs)
        if not curves:
            continue
        figure = go.Figure(
            layout={
                "title": {"text": f"{plotly_text(family)}: solved by time t [95% Wilson band]", "x": 0.02},
                "height": CHART_HEIGHT,
                "margin": {"l": 60, "r": 20, "t": 50, "b": 50},
                "xaxis": {"title": {"text": "time t (s), from each run's first solution"}, "type": "log"},
                "yaxis": {"title": {"text": "runs solved (%)"}, "range": [0, 105]},
                "legend": {"title": {"text": "configuration"}},
                "hovermode": "closest",
            }
        )
        for config, curve in curves.items():
            style = styles[config]
            name = plotly_text(config)
            figure.add_scatter(
                x=curve["t"] + curve["t"][::-1],
                y=[100 * v for v in curve["high"]] + [100 * v for v in curve["low"][::-1]],
                fill="toself",
                fillcolor=rgba((*style.color[:3], 0.15)),
                line={"width": 0},
                mode="lines",
                name=name,
                legendgroup=name,
                showlegend=False,
                hoverinfo="skip",
            )
            figure.add_scatter(
                x=curve["t"],
                y=[100 * v for v in curve["rate"]],
                mode="lines+markers",
                line={"color": hex_color(style.color), "width": 2, "shape": "hv"},
                marker={"symbol": style.plotly_marker, "size": 6, "maxdisplayed": 8},
                name=name,
                legendgroup=name,
                hovertemplate=f"t %{{x:.3g}} s: %{{y:.0f}}% of {curve['runs']} runs solved<extra>{name}</extra>",
            )
        charts.append({"id": f"success-{len(charts)}", "family": family, "figure": figure_json(figure)})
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
    styles: dict[str, Style],
    confidence: float,
) -> list[dict[str, Any]]:
    """One chart per family and objective with anytime runs: per configuration a mean line and its band."""
    colors = {name: style.color for name, style in styles.items()}
    yardstick = aggregate.reference_lengths(records, worlds)
    keyed: dict[tuple[str, str], dict[str, list[dict[str, Any]]]] = defaultdict(lambda: defaultdict(list))
    for record in records:
        if record.get("solved") and record.get("cost_history"):
            family = aggregate.family_of(worlds[record["world"]])
            keyed[(family, record.get("objective") or "length")][record["config"]].append(record)
    charts: list[dict[str, Any]] = []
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
                "legend": {"title": {"text": "configuration"}},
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
                    fillcolor=rgba((*color[:3], 0.2)),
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
                line={"color": hex_color(color), "width": 2, "shape": "hv"},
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
                "figure": figure_json(figure),
            }
        )
    return charts
