"""The colours every picture and mesh uses, so a planner looks the same in all of them.

Colours are RGBA tuples of floats in [0, 1].  Each planner Spherebench ships
has its own colour (``PLANNER_ORDER``), whatever order planners are given in,
so a planner looks the same in every figure of every run; a planner from
another package takes one of the colours left, by a hash of its name.
Configurations of one planner (``bench run --config``, ``--sweep``) share its
hue and differ in shade and marker (``config_styles``).  There are 24
planner colours: the first 17 differ from each other by CIEDE2000 17 or more,
all 24 by 13 or more (the source list holds no more at a larger difference,
see below), and every one from the start (green), goal (vermillion) and
obstacle (grey) colours by 20 or more; the first four are Okabe-Ito's,
readable for colour-blind viewers.

>>> colors = planner_colors(["rrtstar", "astar", "rrtstar"])
>>> list(colors), colors["astar"] == PLANNER_PALETTE[0], colors["rrtstar"] == planner_colors(["rrtstar"])["rrtstar"]
(['rrtstar', 'astar'], True, True)
>>> styles = config_styles([("fine", "astar"), ("astar", "astar")])
>>> styles["astar"].color == PLANNER_PALETTE[0], styles["fine"].marker, styles["fine"].color != styles["astar"].color
(True, 1, True)
"""

from __future__ import annotations

import colorsys
import zlib
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any


def _hex(code: str, alpha: float = 1.0) -> tuple[float, float, float, float]:
    code = code.lstrip("#")
    return (int(code[0:2], 16) / 255, int(code[2:4], 16) / 255, int(code[4:6], 16) / 255, alpha)


# Sources: Okabe & Ito, "Color Universal Design" (2008), less the start and
# goal colours, yellow (faint on white) and black (the box plots' outlines);
# then colorcet's glasbey_bw_minc_20_minl_30 (Glasbey, van der Heijden, Toh &
# Gray 2007, "Colour displays for categorical images") in its own order (index
# in brackets), keeping each entry with CIELAB L* <= 75 (a thin line stays
# visible on white) that is CIEDE2000 >= 17 from every colour kept before it
# and >= 20 from START_COLOR, GOAL_COLOR and OBSTACLE_COLOR.  That pass keeps
# 17 colours and no more ([219] is the 17th), so colours 18 to 24 come from a
# second pass over the same list, in its order, with every rule kept but the
# pairwise one, relaxed to CIEDE2000 >= 13 from every colour kept before.  13
# is as little as 24 colours need: a second pass at 13.2 keeps 23, and with
# the first 16 kept (so existing pictures keep their colours) no choice of
# entries from the list reaches 24 at 13.4.  The closest pairs are [21]/[35]
# (13.2), [9]/[35] (13.3) and Okabe-Ito reddish purple/[241] (13.5).
PLANNER_PALETTE = tuple(
    _hex(c)
    for c in (
        "#0072B2",  # Okabe-Ito blue
        "#E69F00",  # Okabe-Ito orange
        "#CC79A7",  # Okabe-Ito reddish purple
        "#56B4E9",  # Okabe-Ito sky blue
        "#B600FF",  # glasbey [2] violet
        "#79525F",  # glasbey [7] mauve brown
        "#B0A5FF",  # glasbey [9] lavender
        "#376A62",  # glasbey [12] dark teal
        "#D3008C",  # glasbey [13] magenta
        "#B8BB02",  # glasbey [19] olive yellow
        "#56652B",  # glasbey [25] moss
        "#FF3465",  # glasbey [28] rose red
        "#AE093F",  # glasbey [32] crimson
        "#14CBD2",  # glasbey [129] turquoise
        "#EEA591",  # glasbey [195] salmon
        "#8C7800",  # glasbey [206] ochre
        "#32D500",  # glasbey [219] green, the first pass's last
        # the second pass, CIEDE2000 >= 13
        "#FF28FD",  # glasbey [21] fuchsia
        "#E58FFF",  # glasbey [35] light orchid
        "#765827",  # glasbey [63] umber
        "#AC1B13",  # glasbey [92] brick red
        "#814F3E",  # glasbey [113] chestnut
        "#B0BD83",  # glasbey [209] sage
        "#9D61A5",  # glasbey [241] plum
    )
)
START_COLOR = _hex("#009E73")
GOAL_COLOR = _hex("#D55E00")
OBSTACLE_COLOR = _hex("#8F8F8F")
SOURCE_MESH_COLOR = _hex("#CC79A7", 0.7)  # the mesh an imported world was made from (bench export --source-mesh)
RIM_COLOR = _hex("#C8C8C8", 0.25)  # translucent: the obstacle shows through its rim shell
BOUNDARY_COLOR = _hex("#9EC3E6", 0.12)  # translucent: everything inside shows through
# an obstacle no sensing run (bench run --sensing) ever learnt of: the same grey, faint
UNSENSED_OBSTACLE_COLOR = _hex("#8F8F8F", 0.15)


def never_sensed(world_name: str, obstacle_count: int, records: Iterable[dict[str, Any]]) -> set[int]:
    """Indices of the obstacles that none of this world's sensing runs ever knew (empty without sensing runs).

    A sensing run's record lists what the robot knew at the end (``known_obstacles``);
    pictures and meshes draw the others faint, so a reader sees what the robot saw.
    """
    sensing = [r for r in records if r.get("world", world_name) == world_name and r.get("known_obstacles") is not None]
    if not sensing:
        return set()
    known = {int(k) for r in sensing for k in r["known_obstacles"]}
    return set(range(obstacle_count)) - known


# The planners Spherebench ships, each with the palette's colour of its position: the default
# benchmark's five first, in the colours they always had, then the others.
PLANNER_ORDER = (
    "astar",
    "astar-w1",
    "rrtstar",
    "prm",
    "rrtconnect",
    "astar-sc",
    "thetastar",
    "thetastar-sc",
    "dstarlite",
    "rrt",
    "informedrrtstar",
    "sorrtstar",
    "prmstar",
    "bitstar",
    "fmt",
    "bfmt",
    "kpiece1",
    "bkpiece1",
    "lbkpiece1",
    "aorrtc",
)


def planner_color(planner: str) -> tuple[float, float, float, float]:
    """The fixed colour of a registered planner: its own for a shipped one, else one of the rest by name."""
    if planner in PLANNER_ORDER:
        return PLANNER_PALETTE[PLANNER_ORDER.index(planner)]
    spare = len(PLANNER_PALETTE) - len(PLANNER_ORDER)
    return PLANNER_PALETTE[len(PLANNER_ORDER) + zlib.crc32(planner.encode("utf-8")) % spare]


def planner_colors(planners: Iterable[str]) -> dict[str, tuple[float, float, float, float]]:
    """Each distinct planner name, in first-seen order, with its fixed colour (``planner_color``)."""
    return {name: planner_color(name) for name in dict.fromkeys(planners)}


# a configuration's shade: lightness moved by these amounts (HLS), in turn; and its marker's index
SHADES = (0.0, -0.16, 0.16, -0.28, 0.28, -0.08, 0.08, -0.22, 0.22)
MARKERS = ("circle", "diamond", "square", "triangle-up", "cross", "x", "pentagon", "star", "hexagon")
MATPLOTLIB_MARKERS = ("o", "D", "s", "^", "P", "X", "p", "*", "h")


@dataclass(frozen=True)
class Style:
    """How a configuration is drawn: its colour and its marker (an index into ``MARKERS``)."""

    color: tuple[float, float, float, float]
    marker: int

    @property
    def plotly_marker(self) -> str:
        return MARKERS[self.marker]

    @property
    def matplotlib_marker(self) -> str:
        return MATPLOTLIB_MARKERS[self.marker]


def shade(color: tuple[float, float, float, float], step: int) -> tuple[float, float, float, float]:
    """``color`` lighter or darker by ``SHADES[step]`` (the hue kept; step 0 is ``color`` itself)."""
    if SHADES[step % len(SHADES)] == 0.0:
        return color
    hue, lightness, saturation = colorsys.rgb_to_hls(*color[:3])
    lightness = min(0.85, max(0.15, lightness + SHADES[step % len(SHADES)]))
    return (*colorsys.hls_to_rgb(hue, lightness, saturation), color[3])


def config_styles(configs: Iterable[tuple[str, str]]) -> dict[str, Style]:
    """A style for each (configuration, planner): the planner's hue, a shade and a marker of its own.

    Within a planner, the configuration named as the planner comes first (its
    plain colour and a circle), then the others by name, so a configuration's
    style does not depend on the order configurations are given in.
    """
    pairs = dict.fromkeys(configs)
    by_planner: dict[str, list[str]] = {}
    for config, planner in pairs:
        by_planner.setdefault(planner, [])
        if config not in by_planner[planner]:
            by_planner[planner].append(config)
    styles: dict[str, Style] = {}
    for planner, names in by_planner.items():
        ordered = sorted(names, key=lambda name: (name != planner, name))
        for step, name in enumerate(ordered):
            styles[name] = Style(shade(planner_color(planner), step), step % len(MARKERS))
    return {config: styles[config] for config, _ in pairs}


def config_colors(records: Iterable[dict[str, Any]]) -> dict[str, tuple[float, float, float, float]]:
    """Each configuration of ``records`` (``config``, else ``planner``) with its colour (``config_styles``)."""
    styles = config_styles((r.get("config") or r["planner"], r["planner"]) for r in records)
    return {name: style.color for name, style in styles.items()}
