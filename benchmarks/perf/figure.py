"""The speed suite's figure (perf.png): log-log scaling panels, the end-to-end and the OMPL comparison.

``write_perf_plot`` draws whichever of four panels the results hold: the A*'s
time and memory against lattice size (arena radius / step), the cost of a
motion check and of a plan against the obstacle count, end-to-end times per
world and method, and RRTConnect's time to first solution from Python and
C++.  As ``spherebench.plot`` does, it never touches ``pyplot`` or the global
backend: the figure is a plain ``matplotlib.figure.Figure`` on its own Agg
canvas, so it renders headless.  It lives with the suite, in the checkout,
not in the installed package.
"""

from __future__ import annotations

from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.ticker import NullFormatter


def write_perf_plot(results: dict, path: str | Path) -> None:
    """The speed suite's figure of ``results`` (perf.json's content) at ``path``; nothing if no panel has data."""
    panels = [p for p in ("scale_radius", "scale_obstacles", "end_to_end", "ompl") if _perf_has(results, p)]
    if not panels:
        return
    columns = 2 if len(panels) > 1 else 1
    rows = (len(panels) + columns - 1) // columns
    figure = Figure(figsize=(6.4 * columns, 4.8 * rows))
    FigureCanvasAgg(figure)
    axes = figure.subplots(rows, columns, squeeze=False)
    for axis, panel in zip(axes.flat, panels):
        _PERF_PANELS[panel](axis, results)
    for axis in list(axes.flat)[len(panels) :]:
        axis.set_visible(False)
    figure.tight_layout()
    figure.savefig(path, dpi=110)


def _perf_has(results: dict, panel: str) -> bool:
    if panel.startswith("scale"):
        return bool(results.get("scale"))
    return bool(results.get(panel if panel != "ompl" else "ompl", None))


def _perf_scale_radius(axis, results):
    section = results["scale"]
    for name, marker in (("step_sweep", "o"), ("arena_sweep", "s")):
        rows = [r for r in section[name] if r.get("time_s")]
        label = (
            "R 100, step 100/x" if name == "step_sweep" else "step 1, R = x, same density (set-up grows with spheres)"
        )
        axis.plot(
            [r["radius_over_step"] for r in rows],
            [1e3 * r["time_s"] for r in rows],
            marker + "-",
            label=f"time (ms), {label}",
        )
        axis.plot(
            [r["radius_over_step"] for r in rows],
            [max(r["process_peak_mb"], 1e-3) for r in rows],
            marker + "--",
            label=f"process peak (MB), {label}",
        )
    axis.set(xscale="log", yscale="log", xlabel="arena radius / step", title="astar: time and memory vs lattice size")
    ticks = sorted({r["radius_over_step"] for name in ("step_sweep", "arena_sweep") for r in section[name]})
    axis.set_xticks(ticks, [f"{t:g}" for t in ticks])
    axis.xaxis.set_minor_formatter(NullFormatter())
    axis.legend(fontsize=7)
    axis.grid(True, which="both", alpha=0.3)


def _perf_scale_obstacles(axis, results):
    rows = results["scale"]["obstacle_sweep"]
    counts = [r["obstacles"] for r in rows]
    axis.plot(counts, [r["ns_per_motion_check"] for r in rows], "o-", label="ns per motion check")
    axis.plot(counts, [1e3 * r["time_s"] for r in rows if r.get("time_s")], "s-", label="astar plan (ms)")
    axis.plot(counts, [max(r["candidates_per_query"], 1e-2) for r in rows], "^-", label="candidates per query")
    axis.set(xscale="log", yscale="log", xlabel="obstacles (radius 100, step 1)", title="cost vs obstacle count")
    axis.legend(fontsize=7)
    axis.grid(True, which="both", alpha=0.3)


def _perf_end_to_end(axis, results):
    rows = [r for r in results["end_to_end"] if r.get("total_s")]
    methods = list(dict.fromkeys(r["method"] for r in rows))
    worlds = list(dict.fromkeys(r["world"] for r in rows))
    width = 0.8 / len(methods)
    for m, method in enumerate(methods):
        values = [
            next((1e3 * r["total_s"] for r in rows if r["world"] == w and r["method"] == method), 0) for w in worlds
        ]
        axis.bar([i + m * width for i in range(len(worlds))], values, width, label=method)
    axis.set_xticks([i + 0.4 - width / 2 for i in range(len(worlds))], worlds, rotation=30, fontsize=7)
    axis.set(yscale="log", ylabel="ms, end to end", title="load + set up + plan")
    axis.legend(fontsize=7, ncol=2)


def _perf_ompl(axis, results):
    rows = results["ompl"]["worlds"]
    worlds = [r["world"] for r in rows]
    series = [
        ("python_isolated_s", "Python, as bench runs it"),
        ("python_warm_s", "Python, warm"),
        ("python_numpy_warm_s", "Python, numpy callbacks"),
        ("cpp_warm_s", "C++ warm"),
        ("cpp_cold_s", "C++ first run"),
    ]
    series = [(k, label) for k, label in series if any(r.get(k) for r in rows)]
    width = 0.8 / len(series)
    for s, (key, label) in enumerate(series):
        axis.bar(
            [i + s * width for i in range(len(worlds))], [1e6 * (r.get(key) or 0) for r in rows], width, label=label
        )
    axis.set_xticks([i + 0.4 - width / 2 for i in range(len(worlds))], worlds, rotation=30, fontsize=7)
    axis.set(yscale="log", ylabel="us to first solution", title="RRTConnect: Python vs C++")
    axis.legend(fontsize=7, ncol=2)


_PERF_PANELS = {
    "scale_radius": _perf_scale_radius,
    "scale_obstacles": _perf_scale_obstacles,
    "end_to_end": _perf_end_to_end,
    "ompl": _perf_ompl,
}
