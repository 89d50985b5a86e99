"""The report as one self-contained HTML page: tables, charts and an interactive 3D view of every world.

``report_html`` turns loaded results files into a page that works from
``file://`` with no network: plotly.js (the offline bundle of the plotly
package, its MIT licence header kept) is inlined once, every number is in one
``<script type="application/json">`` block, and a few lines of inline script
draw the figures from it.  The page loads nothing (its Content-Security-Policy
forbids any fetch), and ``bench report --html`` and ``bench run --report``
write it through ``spherebench.files.write_atomic``.

What it shows:

* the tables of ``bench report``: the groups, the per-world table and the
  comparisons of ``aggregate.report_document``, each cell formatted by
  ``report_text``, so the terminal, Markdown and HTML agree;
* per configuration and family: the success rate with its Wilson interval, and the
  medians of time, first-solution time and length ratio with their bootstrap
  intervals (the same numbers as the tables), and time against length ratio,
  one point per configuration;
* per family: the share of runs solved by each time (from each run's first
  solution), per configuration, with its Wilson band;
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
  one), start and goal, and every solved path in its configuration's colour
  (``spherebench.palette.config_styles``: the planner's hue, as in the pictures
  and meshes).

The obstacles travel as centres and radii: the page builds their meshes
from one coarse unit sphere, so a world of hundreds of obstacles adds tens of
kilobytes, not megabytes.

Every name (world, family, planner, file) is text, never markup: HTML
escaping in the page, entity escaping in plotly's strings (which would
otherwise read ``<b>`` as bold), and ``<``, ``>`` and ``&`` written as JSON
``\\u`` escapes in the data block.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from plotly.offline import get_plotlyjs

from spherebench.benchmarks.present import report_tables as report_text
from spherebench.benchmarks.present.html.charts import CHART_HEIGHT, progress_charts, success_charts, summary_charts
from spherebench.benchmarks.present.html.common import data_json, figure_json, hex_color, text
from spherebench.benchmarks.present.html.world_view import VIEW_HEIGHT, unit_meshes, world_figure
from spherebench.benchmarks.results import aggregate
from spherebench.benchmarks.results.load import Results
from spherebench.files import write_atomic
from spherebench.palette import config_styles

DATA_ID = "report-data"
# the page's own format, recorded in its data block beside the report document
HTML_FORMAT = "spherebench-html/1"
# the page may run its own inline script and style and show data: images (plotly's downloads); nothing else
CSP = "default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data: blob:"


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
  var drawn = data.charts.concat(data.success, data.progress).map(function (chart) {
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


def page_data(
    results: Sequence[Results], document: dict[str, Any], prepared: aggregate.Prepared | None = None
) -> dict[str, Any]:
    """Everything the page draws: the report document, the charts, the progress charts and the worlds.

    ``prepared`` is ``aggregate.prepare(results)`` (as the document was made) when the caller has it.
    """
    prepared = prepared or aggregate.prepare(results, dedupe=True)
    worlds, records = prepared.worlds, prepared.records
    styles = config_styles((r["config"], r["planner"]) for r in records)
    colors = {name: style.color for name, style in styles.items()}
    views = []
    for name, data in worlds.items():
        family = aggregate.family_of(data)
        world = prepared.built[name]
        runs = [r for r in records if r["world"] == name]
        figure, spheres = world_figure(world, family, runs, colors)
        views.append(
            {
                "name": name,
                "family": family,
                "description": world.description,
                "figure": figure_json(figure),
                "spheres": spheres,
            }
        )
    return {
        "format": HTML_FORMAT,
        "report": document,
        "colors": {config: hex_color(color) for config, color in colors.items()},
        "charts": summary_charts(document, styles) if document["groups"] else [],
        "success": success_charts(records, worlds, styles),
        "progress": progress_charts(records, worlds, styles, document["confidence"]),
        "meshes": unit_meshes(),
        "worlds": views,
    }


def report_html(
    results: Sequence[Results],
    *,
    against: str | None = None,
    document: dict[str, Any] | None = None,
    prepared: aggregate.Prepared | None = None,
) -> str:
    """The whole page for one or more loaded results files (``UsageError`` as ``report_document``).

    ``document`` is their ``aggregate.report_document`` and ``prepared`` their
    ``aggregate.prepare`` when the caller has them already.
    """
    if prepared is None:
        prepared = aggregate.prepare(results)
    if document is None:
        document = aggregate.report_document(results, against=against, prepared=prepared)
    data = page_data(results, document, prepared)
    swatches = data["colors"]
    sources = ", ".join(f"<code>{text(s)}</code>" for s in document["sources"])
    groups = _table(
        report_text.GROUP_HEADER,
        [report_text.group_cells(r) for r in document["groups"]],
        2,
        "groups",
        swatches,
    )
    per_world = _table(
        report_text.WORLD_HEADER,
        [report_text.world_cells(r) for r in document.get("worlds") or []],
        2,
        "per-world",
        swatches,
    )
    if document["comparisons"]:
        comparisons = _table(
            report_text.COMPARISON_HEADER,
            [report_text.comparison_cells(r) for r in document["comparisons"]],
            5,
            "comparisons",
            swatches,
        )
    else:
        comparisons = (
            f'<p class="note" id="comparisons">No comparisons: no family has runs of the reference configuration '
            f"<code>{text(document['against'])}</code>.</p>"
        )
    notes = "".join(f'<p class="note warning">{text(note)}</p>' for note in document.get("notes") or [])
    fixed = "".join(f'<p class="note">{text(line)}</p>' for line in report_text.deterministic_lines(document))
    charts = "".join(f'<div class="chart" id="{c["id"]}"></div>' for c in data["charts"])
    success = "".join(f'<div class="chart" id="{c["id"]}"></div>' for c in data["success"])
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
{notes}
</header>
<section id="summary">
<h2>Configurations by family</h2>
<div class="scroll">{groups}</div>
{fixed}
<h2>Per world</h2>
<div class="scroll">{per_world}</div>
<h2>Comparisons against <code>{text(document["against"])}</code></h2>
<p class="note">{text(report_text.COMPARISON_TEXT)}</p>
<div class="scroll">{comparisons}</div>
</section>
<section id="charts-section">
<h2>Success, time and path length</h2>
<p class="note">Per family and configuration: the success rate with its Wilson interval; the medians of time (every
run), first-solution time and length ratio (solved runs) with their bootstrap intervals: the numbers of the table
above; then time against length ratio, one point per configuration, with both intervals.</p>
<div class="charts">{charts}</div>
</section>
<section id="success-section">
<h2>Success over time</h2>
<p class="note">Per family: the share of runs solved by time t (a run counts from its first solution), per
configuration, with its {confidence} Wilson band; every run of every world counts once.</p>
<div class="charts">{success}</div>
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
polyhedra inside their spheres; the boundary is the faint ball, or the faint box of a box arena.</p>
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
    path: str | Path,
    results: Sequence[Results],
    *,
    against: str | None = None,
    document: dict[str, Any] | None = None,
    prepared: aggregate.Prepared | None = None,
) -> None:
    """Write ``report_html`` to ``path`` atomically."""
    write_atomic(path, report_html(results, against=against, document=document, prepared=prepared))
