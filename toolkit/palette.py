"""The colours every picture and mesh uses, so a planner looks the same in all of them.

Colours are RGBA tuples of floats in [0, 1].  Planners get colours in the
order they are first named (the order of ``bench run --planners``), from a
palette that stays readable for colour-blind viewers (Okabe-Ito first) and
avoids the start (green) and goal (vermillion) marker colours.

>>> colors = planner_colors(["astar", "rrtstar", "astar"])
>>> list(colors), colors["astar"] == PLANNER_PALETTE[0]
(['astar', 'rrtstar'], True)
"""

from __future__ import annotations

from typing import Iterable


def _hex(code: str, alpha: float = 1.0) -> tuple[float, float, float, float]:
    code = code.lstrip("#")
    return (int(code[0:2], 16) / 255, int(code[2:4], 16) / 255, int(code[4:6], 16) / 255, alpha)


PLANNER_PALETTE = tuple(_hex(c) for c in (
    "#0072B2",  # blue
    "#E69F00",  # orange
    "#CC79A7",  # reddish purple
    "#56B4E9",  # sky blue
    "#333333",  # near black
    "#8C564B",  # brown
    "#17BECF",  # cyan
    "#BCBD22",  # olive
    "#7F3C8D",  # violet
))
START_COLOR = _hex("#009E73")
GOAL_COLOR = _hex("#D55E00")
OBSTACLE_COLOR = _hex("#8F8F8F")
RIM_COLOR = _hex("#C8C8C8", 0.25)      # translucent: the obstacle shows through its rim shell
BOUNDARY_COLOR = _hex("#9EC3E6", 0.12)  # translucent: everything inside shows through


def planner_colors(planners: Iterable[str]) -> dict[str, tuple[float, float, float, float]]:
    """A colour for each distinct planner name, in first-seen order (the palette repeats after 9)."""
    colors: dict[str, tuple[float, float, float, float]] = {}
    for name in planners:
        if name not in colors:
            colors[name] = PLANNER_PALETTE[len(colors) % len(PLANNER_PALETTE)]
    return colors
