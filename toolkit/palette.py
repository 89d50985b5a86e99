"""The colours every picture and mesh uses, so a planner looks the same in all of them.

Colours are RGBA tuples of floats in [0, 1].  Planners get colours in the
order they are first named (the order of ``bench run --planners``), so the
plot and the mesh of one run give a planner the same colour.  The 16 planner
colours (as many as there are planners) differ from each other by CIEDE2000
17 or more, and from the start (green), goal (vermillion) and obstacle
(grey) colours by 20 or more; the first four are Okabe-Ito's, readable for
colour-blind viewers.

>>> colors = planner_colors(["astar", "rrtstar", "astar"])
>>> list(colors), colors["astar"] == PLANNER_PALETTE[0]
(['astar', 'rrtstar'], True)
"""

from __future__ import annotations

from collections.abc import Iterable


def _hex(code: str, alpha: float = 1.0) -> tuple[float, float, float, float]:
    code = code.lstrip("#")
    return (int(code[0:2], 16) / 255, int(code[2:4], 16) / 255, int(code[4:6], 16) / 255, alpha)


# Sources: Okabe & Ito, "Color Universal Design" (2008), less the start and
# goal colours, yellow (faint on white) and black (the box plots' outlines);
# then colorcet's glasbey_bw_minc_20_minl_30 (Glasbey, van der Heijden, Toh &
# Gray 2007, "Colour displays for categorical images") in its own order (index
# in brackets), keeping each entry with CIELAB L* <= 75 (a thin line stays
# visible on white) that is CIEDE2000 >= 17 from every colour kept before it
# and >= 20 from START_COLOR, GOAL_COLOR and OBSTACLE_COLOR.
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
    )
)
START_COLOR = _hex("#009E73")
GOAL_COLOR = _hex("#D55E00")
OBSTACLE_COLOR = _hex("#8F8F8F")
RIM_COLOR = _hex("#C8C8C8", 0.25)  # translucent: the obstacle shows through its rim shell
BOUNDARY_COLOR = _hex("#9EC3E6", 0.12)  # translucent: everything inside shows through


def planner_colors(planners: Iterable[str]) -> dict[str, tuple[float, float, float, float]]:
    """A colour for each distinct planner name, in first-seen order (the palette repeats after 16)."""
    colors: dict[str, tuple[float, float, float, float]] = {}
    for name in planners:
        if name not in colors:
            colors[name] = PLANNER_PALETTE[len(colors) % len(PLANNER_PALETTE)]
    return colors
