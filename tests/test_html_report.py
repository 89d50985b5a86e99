"""The HTML report (`bench report --html`, `bench run --report`): its file, its data, and the page in Chromium.

The browser tests drive Debian's Chromium (/usr/bin/chromium; .ci/run installs it) with Playwright, which
downloads no browser of its own here.  Without either they skip; under CI=true they fail instead.
"""

from __future__ import annotations

import copy
import io
import json
import os
import re
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
from conftest import WORLDS, bench
from plotly.offline import get_plotlyjs
from scipy import stats

from spherebench.benchmarks.present.html import charts as html_charts
from spherebench.benchmarks.present.html import common as html_common
from spherebench.benchmarks.present.html import page as html_report
from spherebench.benchmarks.present.html import world_view as html_scene
from spherebench.benchmarks.results import aggregate
from spherebench.benchmarks.results.load import load_results
from spherebench.palette import Style

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
PLANNERS = ("astar", "rrtconnect", "rrtstar")
EVIL = "<b>x</b>\"' &amp; </script><!--<script>"


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """A small real benchmark, its HTML report from `bench run --report` and from `bench report --html`."""
    out = tmp_path_factory.mktemp("html")
    done = bench(
        "run",
        str(WORLDS / "single.json"),
        str(WORLDS / "multi.json"),
        "--planners",
        ",".join(PLANNERS),
        "--runs",
        "2",
        "--time-limit",
        "0.3",
        "--json",
        str(out / "r.json"),
        "--report",
        str(out / "run.html"),
        "--quiet",
    )
    assert done.returncode == 0, done.stderr
    done = bench("report", str(out / "r.json"), "--html", str(out / "report.html"))
    assert done.returncode == 0, done.stderr
    return out


@pytest.fixture(scope="module")
def evil_page(run):
    """The same results with the world `single` renamed to a name full of markup and quotes."""
    document = json.loads((run / "r.json").read_text())
    for entry in document["worlds"]:
        if entry["name"] == "single":
            entry["name"] = entry["data"]["name"] = EVIL
            entry["data"]["description"] = "<i>not italic</i>"
    for record in document["runs"]:
        if record["world"] == "single":
            record["world"] = EVIL
    (run / "evil.json").write_text(json.dumps(document))
    done = bench("report", str(run / "evil.json"), "--html", str(run / "evil.html"))
    assert done.returncode == 0, done.stderr
    return run / "evil.html"


class Page(HTMLParser):
    """Every start tag with its attributes, each <script>'s text, and the text of each element with an id."""

    def __init__(self, text: str):
        super().__init__(convert_charrefs=True)
        self.tags: list[tuple[str, dict]] = []
        self.scripts: list[tuple[dict, str]] = []
        self.text_of: dict[str, str] = {}
        self._open: list[tuple[str, str | None]] = []
        self._script: dict | None = None
        self._chunks: dict[int, list[str]] = {}
        self.feed(text)
        self.close()

    def handle_starttag(self, tag, attrs):
        attributes = dict(attrs)
        self.tags.append((tag, attributes))
        if tag == "script":
            self._script, self._buffer = attributes, []
        elif tag not in ("meta", "br", "input"):
            self._open.append((tag, attributes.get("id")))
            self._chunks[len(self._open)] = []

    def handle_endtag(self, tag):
        if tag == "script":
            self.scripts.append((self._script, "".join(self._buffer)))
            self._script = None
        elif self._open and self._open[-1][0] == tag:
            name, element_id = self._open.pop()
            text = "".join(self._chunks.pop(len(self._open) + 1))
            if element_id:
                self.text_of[element_id] = text
            if self._open:
                self._chunks[len(self._open)].append(text)

    def handle_data(self, data):
        if self._script is not None:
            self._buffer.append(data)
        elif self._open:
            self._chunks[len(self._open)].append(data)


def data_block(text: str) -> dict:
    parsed = Page(text)
    (block,) = [body for attrs, body in parsed.scripts if attrs.get("type") == "application/json"]
    return json.loads(block)


# --------------------------------------------------------------------------- the file


def test_bench_run_report_is_bench_report_of_its_results_file(run):
    assert (run / "run.html").read_bytes() == (run / "report.html").read_bytes()


def test_the_page_references_nothing_external(run):
    text = (run / "report.html").read_text(encoding="utf-8")
    page = Page(text)
    # three scripts, all inline: plotly.js (verbatim, its MIT licence header first), the data, the page's own
    assert [attrs for attrs, _ in page.scripts] == [{}, {"type": "application/json", "id": "report-data"}, {}]
    bundle = page.scripts[0][1]
    assert bundle == get_plotlyjs()
    assert re.match(
        r"/\*\*\n\* plotly\.js v[\d.]+\n\* Copyright .*\n\* All rights reserved\.\n\* Licensed under the MIT", bundle
    )
    assert text.count(bundle) == 1
    # no element loads anything: no src, href, srcset, poster or data attribute, no link, img, iframe ...
    loading = {"src", "href", "srcset", "poster", "data", "action", "formaction", "background"}
    assert [(tag, a) for tag, attrs in page.tags for a in attrs if a in loading] == []
    assert not {tag for tag, _ in page.tags} & {"link", "img", "iframe", "object", "embed", "base", "video", "audio"}
    # and nothing outside the bundle names a URL (the bundle's own are for map tiles and links it does not use)
    rest = text.replace(bundle, "")
    assert not re.search(r"https?:|//cdn|url\(|@import|@font-face", rest, re.IGNORECASE)
    csp = [attrs["content"] for tag, attrs in page.tags if tag == "meta" and "http-equiv" in attrs]
    assert csp == [html_report.CSP] and "default-src 'none'" in csp[0]


def test_the_data_block_round_trips_and_holds_the_report_document(run):
    data = data_block((run / "report.html").read_text(encoding="utf-8"))
    assert data["format"] == html_report.HTML_FORMAT
    assert data["report"] == aggregate.report_document([load_results(run / "r.json")])
    assert data["report"]["format"] == "spherebench-report/1"
    assert [w["name"] for w in data["worlds"]] == ["single", "multi"]
    assert list(data["colors"]) == list(PLANNERS)
    # four summary charts, one trace per planner; one progress chart per family with anytime runs (rrtstar)
    assert [c["id"] for c in data["charts"]] == [
        "chart-success",
        "chart-time-s",
        "chart-first-solution-s",
        "chart-length-ratio",
        "chart-tradeoff",
    ]
    assert all(len(c["figure"]["data"]) == len(PLANNERS) for c in data["charts"][:4])
    # time against length: one point per configuration and family that solved (two families here)
    assert len(data["charts"][4]["figure"]["data"]) == len(data["report"]["groups"])
    # success over time: per family, a band and a line per configuration
    assert [(c["family"], len(c["figure"]["data"])) for c in data["success"]] == [
        ("single", 2 * len(PLANNERS)),
        ("multi", 2 * len(PLANNERS)),
    ]
    assert [(c["family"], c["objective"], len(c["figure"]["data"])) for c in data["progress"]] == [
        ("single", "length", 2),
        ("multi", "length", 2),
    ]


def test_data_json_escapes_what_could_end_a_script_and_round_trips():
    tricky = {"name": "</script><!--<script>&amp;\"'\u2028\u00e9", "n": [1.5, None, True]}
    encoded = html_common.data_json(tricky)
    assert not set(encoded) & set("<>&") and encoded.isascii()
    assert json.loads(encoded) == tricky


def test_names_are_text_never_markup(evil_page):
    text = evil_page.read_text(encoding="utf-8")
    body = text.replace(get_plotlyjs(), "")
    assert "<b>" not in body and "<i>" not in body and "<!--" not in body
    page = Page(text)
    assert [tag for tag, _ in page.tags if tag in ("b", "i")] == []
    cells = page.text_of["groups"]
    assert EVIL in cells  # the table shows the name as written
    assert EVIL in page.text_of["world-select"]
    data = data_block(text)
    assert data["worlds"][0]["name"] == EVIL and data["worlds"][0]["description"] == "<i>not italic</i>"
    # plotly reads pseudo-HTML in its strings: there the name is entity-escaped (plotly shows it as written)
    escaped = "&lt;b&gt;x&lt;/b&gt;\"' &amp;amp; &lt;/script&gt;&lt;!--&lt;script&gt;"
    assert data["worlds"][0]["figure"]["layout"]["title"]["text"] == escaped
    assert data["progress"][0]["figure"]["layout"]["title"]["text"].startswith(escaped + ":")
    assert escaped in data["charts"][0]["figure"]["data"][0]["x"]


def test_bench_run_refuses_a_report_it_cannot_write(tmp_path):
    single = str(WORLDS / "single.json")
    for extra, expected in (
        (["--report", str(tmp_path / "r.json")], "unknown report format '.json'"),
        (["--report", str(tmp_path / "r.html"), "--json", str(tmp_path / "r.html")], "names the same file"),
        (["--report", str(tmp_path / "missing" / "r.html")], "does not exist"),
    ):
        done = bench("run", single, "--planners", "astar", "--runs", "1", *extra)
        assert done.returncode == 2 and expected in done.stderr and done.stderr.count("\n") == 1, done.stderr
        assert not (tmp_path / "r.html").exists()


# --------------------------------------------------------------------------- the numbers behind the charts


def test_step_values_hold_each_cost_until_the_next():
    grid = np.array([0.0, 0.05, 0.1, 0.12, 0.3, 1.0])
    values = html_charts.step_values([(0.1, 4.0), (0.05, 5.0), (0.3, 3.5)], grid)
    assert np.isnan(values[0]) and values[1:].tolist() == [5.0, 4.0, 4.0, 3.5, 3.5]
    assert np.isnan(html_charts.step_values([], grid)).all()


def test_mean_band_is_scipys_t_interval_over_the_runs_solved_so_far():
    values = np.array([[np.nan, 2.0, 2.0, 1.0], [np.nan, np.nan, 4.0, 3.0], [np.nan, np.nan, 3.0, 2.0]])
    counts, means, low, high = html_charts.mean_band(values, 0.95)
    assert counts.tolist() == [0, 1, 3, 3]
    assert np.isnan(means[0]) and means[1:].tolist() == [2.0, 3.0, 2.0]
    assert np.isnan(low[:2]).all() and np.isnan(high[:2]).all()  # no band below two runs
    expected = stats.t.interval(0.95, 2, loc=3.0, scale=stats.sem([2.0, 4.0, 3.0]))
    assert (low[2], high[2]) == pytest.approx(expected)
    assert low[2] < 3.0 < high[2]
    _, _, low, high = html_charts.mean_band(np.array([[5.0], [5.0]]), 0.95)
    assert low[0] == high[0] == 5.0  # equal runs: a band of no width


def test_progress_chart_resamples_first_solution_and_history_relative_to_the_yardstick(run):
    results = load_results(run / "r.json")
    worlds = aggregate.world_data([results])
    records = [copy.deepcopy(r) for r in results.runs if r["world"] == "single"]
    anytime = [r for r in records if r["planner"] == "rrtstar"]
    styles = {p: Style((0.0, 0.0, 0.0, 1.0), 0) for p in PLANNERS}
    (chart,) = html_charts.progress_charts(records, worlds, styles, 0.95)
    band, mean = chart["figure"]["data"]
    yardstick = aggregate.reference_lengths(records, worlds)["single"]
    ends = [min(c for _, c in r["cost_history"] if c is not None) / yardstick for r in anytime]
    assert decode(mean["y"])[-1] == pytest.approx(np.mean(ends))
    # the band closes on itself: upper bounds forward in time, lower bounds back
    x = decode(band["x"])
    assert np.array_equal(x[: len(x) // 2], x[len(x) // 2 :][::-1]) and x[0] < x[len(x) // 2 - 1]
    assert "of 2 solved runs have a path" in mean["hovertemplate"]  # one world: the unit is the run


def test_on_a_family_of_worlds_the_progress_band_is_over_worlds(run):
    results = load_results(run / "r.json")
    worlds = copy.deepcopy(aggregate.world_data([results]))
    for data in worlds.values():
        data["generator"] = {"family": "pair"}
    styles = {p: Style((0.0, 0.0, 0.0, 1.0), 0) for p in PLANNERS}
    (chart,) = html_charts.progress_charts(results.runs, worlds, styles, 0.95)
    assert chart["family"] == "pair"
    band, mean = chart["figure"]["data"]
    assert "of 2 worlds have a path" in mean["hovertemplate"]
    # the last mean: the mean over the two worlds of each world's mean final ratio
    yardstick = aggregate.reference_lengths(results.runs, worlds)
    finals = {
        world: np.mean(
            [
                min(c for _, c in r["cost_history"] if c is not None) / yardstick[world]
                for r in results.runs
                if r["world"] == world and r["planner"] == "rrtstar"
            ]
        )
        for world in ("single", "multi")
    }
    assert decode(mean["y"])[-1] == pytest.approx(np.mean(list(finals.values())))
    expected = stats.t.interval(0.95, 1, loc=np.mean(list(finals.values())), scale=stats.sem(list(finals.values())))
    upper = decode(band["y"])[: len(decode(band["y"])) // 2]
    assert upper[-1] == pytest.approx(expected[1])


def decode(array):
    """A plotly JSON array (a list, or base64 ``bdata`` of a numpy dtype) as a numpy array."""
    if isinstance(array, dict):
        import base64

        return np.frombuffer(base64.b64decode(array["bdata"]), dtype=np.dtype(array["dtype"]))
    return np.asarray(array, dtype=float)


def test_worlds_travel_as_spheres_the_page_builds_meshes_from(run):
    data = data_block((run / "report.html").read_text(encoding="utf-8"))
    for entry, world in zip(data["worlds"], load_results(run / "r.json").worlds):
        boundary, obstacles = entry["spheres"]
        assert boundary == {
            "trace": 0,
            "mesh": "boundary",
            "centers": [list(world.boundary.center)],
            "radii": [world.boundary.radius],
        }
        assert obstacles["trace"] == 1 and obstacles["mesh"] == "obstacle"
        assert obstacles["centers"] == [list(o.center) for o in world.obstacles]
        assert obstacles["radii"] == [o.radius for o in world.obstacles]
        traces = entry["figure"]["data"]
        assert [t["name"] for t in traces[:2]] == ["boundary", "obstacles"] and traces[1]["x"] == []
    vertices, faces = html_scene.sphere_mesh((0, 0, 0), 1.0, *html_scene.OBSTACLE_MESH)
    assert data["meshes"]["obstacle"]["faces"] == faces.ravel().tolist()
    assert data["meshes"]["obstacle"]["vertices"] == pytest.approx(vertices.ravel().tolist(), abs=1e-6)


def test_sphere_mesh_is_closed_and_inscribed():
    vertices, faces = html_scene.sphere_mesh((1.0, 2.0, 3.0), 2.5, *html_scene.OBSTACLE_MESH)
    assert np.allclose(np.linalg.norm(vertices - (1.0, 2.0, 3.0), axis=1), 2.5)
    edges = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    _, uses = np.unique(edges, axis=0, return_counts=True)
    assert (uses == 2).all()  # every edge between two triangles: a closed surface
    assert len(vertices) - len(uses) + len(faces) == 2  # Euler: a sphere


# --------------------------------------------------------------------------- in Chromium


def _browser_or_skip():
    problems = []
    if not Path(CHROMIUM).is_file():
        problems.append(f"{CHROMIUM} (apt-get install chromium)")
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        problems.append("playwright (pip install -e '.[test]'; never `playwright install`)")
    if problems:
        message = "the browser tests need " + " and ".join(problems)
        if os.environ.get("CI", "").lower() == "true":
            pytest.fail(message)  # CI installs both (.ci/run): missing there is a broken set-up, not a skip
        pytest.skip(message)


@pytest.fixture(scope="module")
def browser():
    _browser_or_skip()
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        launched = playwright.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS, headless=True)
        try:
            yield launched
        finally:
            launched.close()


class Opened:
    """A report opened from file:// with every console message, page error and request recorded."""

    def __init__(self, browser, path: Path):
        self.url = path.resolve().as_uri()
        self.context = browser.new_context(viewport={"width": 1400, "height": 1000}, device_scale_factor=1)
        self.page = self.context.new_page()
        self.console: list[tuple[str, str]] = []
        self.requests: list[str] = []
        self.blocked: list[str] = []
        self.page.on("console", lambda message: self.console.append((message.type, message.text)))
        self.page.on("pageerror", lambda error: self.console.append(("pageerror", str(error))))
        self.page.on("request", lambda request: self.requests.append(request.url))
        self.page.route("**/*", self._only_the_file)
        self.page.goto(self.url)
        self.page.wait_for_selector("body[data-ready=true]", timeout=60_000)

    def _only_the_file(self, route):
        if route.request.url == self.url:
            route.continue_()
        else:
            self.blocked.append(route.request.url)
            route.abort()

    def errors(self) -> list[tuple[str, str]]:
        return [(kind, text) for kind, text in self.console if kind in ("error", "pageerror")]

    def view_pixels(self) -> np.ndarray:
        """The 3D view's WebGL drawing alone (title and legend hidden), as an H x W x 3 array."""
        self.page.evaluate("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")
        self.page.add_style_tag(content="#world-view svg.main-svg { visibility: hidden; }")
        try:
            shot = self.page.locator("#world-view").screenshot()
        finally:
            self.page.evaluate(
                "document.querySelectorAll('style').forEach(s => s.textContent.includes("
                "'visibility: hidden') && s.remove())"
            )
        from PIL import Image

        return np.asarray(Image.open(io.BytesIO(shot)).convert("RGB"), dtype=int)

    def close(self):
        self.context.close()


def _background(pixels: np.ndarray) -> np.ndarray:
    return pixels[2, 2]  # a corner of the view: the page's white


def _near(pixels: np.ndarray, hex_color: str, tolerance: int = 40) -> int:
    color = np.array([int(hex_color[i : i + 2], 16) for i in (1, 3, 5)])
    return int((np.abs(pixels - color).max(axis=2) <= tolerance).sum())


@pytest.fixture(scope="module")
def opened(browser, run):
    page = Opened(browser, run / "report.html")
    yield page
    page.close()


def test_the_page_loads_with_no_error_and_no_request_but_its_own_file(opened):
    assert opened.errors() == []
    assert opened.requests == [opened.url] and opened.blocked == []
    assert "WebGL is not supported" not in opened.page.inner_text("body")


def test_the_charts_render_their_traces(opened, run):
    data = data_block((run / "report.html").read_text(encoding="utf-8"))
    groups = data["report"]["groups"]
    page = opened.page
    for chart in data["charts"] + data["progress"]:
        selector = f"#{chart['id']}"
        assert page.locator(f"{selector} svg.main-svg").count() >= 1, chart["id"]
        assert page.evaluate(f"document.querySelector('{selector}').data.length") == len(chart["figure"]["data"])
        assert page.locator(f"{selector} .scatterlayer .trace, {selector} .barlayer .trace").count() == len(
            chart["figure"]["data"]
        ), chart["id"]
    # a bar per family and planner, and as many error bars
    assert page.locator("#chart-success .barlayer .point").count() == len(groups)
    assert page.locator("#chart-success .errorbar").count() == len(groups)
    # the progress charts: a filled band and a line per anytime planner
    assert page.locator("#progress-0 .scatterlayer .trace path.js-fill").count() == 1
    assert page.locator("#progress-0 .scatterlayer .trace path.js-line").count() >= 1
    # the tables agree with the terminal's cells
    first = page.locator("#groups tbody tr").first.locator("td").all_inner_texts()
    from spherebench.benchmarks.present import report_tables as report_text

    assert [t.strip() for t in first] == [str(c) for c in report_text.group_cells(groups[0])]


def test_the_3d_view_draws_the_world_and_its_paths_and_follows_the_list(opened, run):
    data = data_block((run / "report.html").read_text(encoding="utf-8"))
    page = opened.page
    assert page.locator("#world-select option").all_inner_texts() == ["single", "multi"]
    assert page.get_attribute("#world-view", "data-shown") == "0"
    assert page.locator("#world-view .gl-container canvas").count() >= 1
    first = opened.view_pixels()
    drawn = (np.abs(first - _background(first)).max(axis=2) > 16).mean()
    assert drawn > 0.05, f"the 3D view is nearly blank ({drawn:.1%} drawn)"
    for planner, color in data["colors"].items():  # each planner's paths, in its colour
        assert _near(first, color) >= 20, planner
    assert page.text_content("#world-view .gtitle") == "single"

    page.select_option("#world-select", "1")
    page.wait_for_selector("#world-view[data-shown='1']")
    second = opened.view_pixels()
    changed = (np.abs(second - first).max(axis=2) > 16).mean()
    assert changed > 0.002, f"choosing another world barely changed the view ({changed:.2%})"
    assert page.text_content("#world-view .gtitle") == "multi"
    # the view now holds multi's obstacle mesh, built by the page: its six spheres (single has one)
    longitudes, bands = html_scene.OBSTACLE_MESH
    sizes = page.evaluate("['x', 'i'].map(a => document.getElementById('world-view').data[1][a].length)")
    assert sizes == [6 * (longitudes * (bands - 1) + 2), 6 * 2 * longitudes * (bands - 1)]
    corner = page.evaluate("Array.from(document.getElementById('world-view').data[1].z.slice(0, 1))")
    (obstacle, *_) = load_results(run / "r.json").worlds[1].obstacles
    assert corner == [pytest.approx(obstacle.center[2] + obstacle.radius, abs=1e-5)]  # the first one's north pole
    assert page.inner_text("#world-about").startswith(load_results(run / "r.json").worlds[1].description[:20])
    assert opened.errors() == [] and opened.blocked == []


def test_names_with_markup_show_as_text_in_the_browser(browser, evil_page):
    opened = Opened(browser, evil_page)
    try:
        page = opened.page
        assert opened.errors() == [] and opened.blocked == []
        assert page.evaluate("document.querySelectorAll('b, i').length") == 0
        assert page.locator("#groups tbody tr").first.locator("td").first.inner_text() == EVIL
        assert page.locator("#world-select option").first.inner_text() == EVIL
        assert page.inner_text("#world-about") == "<i>not italic</i>"
        title = page.locator("#world-view .gtitle")
        assert title.text_content() == EVIL
        assert page.evaluate("document.querySelector('#world-view .gtitle').querySelectorAll('tspan').length") in (0, 1)
        ticks = page.locator("#chart-success .xtick text").all_text_contents()
        assert EVIL in ticks
    finally:
        opened.close()


def test_the_3d_view_tick_labels_do_not_overlap(browser, run):
    """Every tick label of the 3D view drawn apart from the others, inside the view.

    The labels are drawn in WebGL, so the test looks at pixels: with the traces
    transparent and the grid, axis lines, titles and legend off, only the tick
    labels leave ink; each label (its characters joined by a 3-pixel dilation)
    must be one blob of its own, so there are as many blobs as ticks.  Two
    labels that touch or overlap make one blob; one cut off by the view's edge
    makes none.
    """
    from PIL import Image
    from scipy import ndimage

    opened = Opened(browser, run / "report.html")
    try:
        page = opened.page
        for index in (0, 1):
            page.select_option("#world-select", str(index))
            page.wait_for_selector(f"#world-view[data-shown='{index}']")
            ticks = page.evaluate(
                "() => ['xaxis', 'yaxis', 'zaxis'].map(a => "
                "(document.getElementById('world-view')._fullLayout.scene[a].tickvals || []).length)"
            )
            assert all(1 <= n <= html_scene.MAX_TICKS for n in ticks), ticks
            page.evaluate(
                """() => { const v = document.getElementById('world-view');
                const off = {showgrid: false, showline: false, zeroline: false, showbackground: false,
                             showspikes: false, title: {text: ''}};
                const axes = {};
                ['xaxis', 'yaxis', 'zaxis'].forEach(a => {
                  axes['scene.' + a] = Object.assign({}, v.layout.scene[a], off);
                });
                return Plotly.relayout(v, Object.assign(axes, {showlegend: false, 'title.text': ''}))
                  .then(() => Plotly.restyle(v, {opacity: 0})); }"""
            )
            page.evaluate("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")
            shot = page.locator("#world-view").screenshot()
            ink = np.asarray(Image.open(io.BytesIO(shot)).convert("L"), dtype=int)[2:-2, 2:-2] < 200
            _, blobs = ndimage.label(ndimage.binary_dilation(ink, iterations=3))
            assert blobs == sum(ticks), f"world {index}: {blobs} separate tick labels drawn for {sum(ticks)} ticks"
            page.reload()
            page.wait_for_selector("body[data-ready=true]", timeout=60_000)
    finally:
        opened.close()


@pytest.fixture(scope="module")
def box_run(tmp_path_factory):
    """A report over a ball world and the bundled box world (warehouse)."""
    out = tmp_path_factory.mktemp("html-box")
    done = bench(
        "run", str(WORLDS / "single.json"), str(WORLDS / "warehouse.json"), "--planners", "astar,rrtconnect",
        "--runs", "1", "--time-limit", "1", "--json", str(out / "r.json"), "--report", str(out / "report.html"),
        "--quiet",
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    return out


def test_the_3d_view_draws_a_box_arena_as_a_box(browser, box_run):
    data = data_block((box_run / "report.html").read_text(encoding="utf-8"))
    opened = Opened(browser, box_run / "report.html")
    try:
        page = opened.page
        assert page.locator("#world-select option").all_inner_texts() == ["single", "warehouse"]
        ball = opened.view_pixels()
        page.select_option("#world-select", "1")
        page.wait_for_selector("#world-view[data-shown='1']")
        assert page.text_content("#world-view .gtitle") == "warehouse"
        # the boundary trace is the box itself: 8 corners, 12 triangles, at the box's corners
        boundary = page.evaluate(
            "(() => { const t = document.getElementById('world-view').data[0];"
            " return {name: t.name, x: Array.from(t.x), y: Array.from(t.y), z: Array.from(t.z), i: t.i.length}; })()"
        )
        assert boundary["name"] == "boundary" and boundary["i"] == 12
        corners = sorted(zip(boundary["x"], boundary["y"], boundary["z"]))
        assert corners == sorted(load_results(box_run / "r.json").worlds[1].boundary.corners())
        layout = page.evaluate(
            "(() => { const s = document.getElementById('world-view')._fullLayout.scene;"
            " return {mode: s.aspectmode, x: s.xaxis.range, z: s.zaxis.range}; })()"
        )
        assert layout == {"mode": "data", "x": [0, 30], "z": [0, 8]}
        box = opened.view_pixels()
        drawn = (np.abs(box - _background(box)).max(axis=2) > 16).mean()
        assert drawn > 0.05, f"the box world's view is nearly blank ({drawn:.1%} drawn)"
        assert (np.abs(box - ball).max(axis=2) > 16).mean() > 0.01
        # the warehouse's paths, each in its configuration's colour (rrtconnect's range, a fifth of the
        # state space's diagonal, differs from the ball world's, so the report names it with its range)
        traces = data["worlds"][1]["figure"]["data"]
        configs = {t["name"] for t in traces if t.get("mode") == "lines"}
        assert len(configs) == 2 and "rrtconnect (range=7.386474125047755)" in configs
        for config in configs:
            assert _near(box, data["colors"][config]) >= 20, config
        assert opened.errors() == [] and opened.blocked == []
    finally:
        opened.close()
