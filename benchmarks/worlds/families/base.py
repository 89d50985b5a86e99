"""What a family is, and what one draw of it gives."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from spherebench.benchmarks.worlds.families.params import Param

# every family's arena, unless a parameter changes it: the paper's
ARENA_RADIUS = 10.0
GOAL_TOLERANCE = 0.02
# free distance kept between the start or goal and every obstacle grown by the rim, so that
# neither sits in a crevice no lattice step can leave
ENDPOINT_CLEARANCE = 0.5
# free room left between a trap's or shell's grown spheres and the wall shrunk by the rim, so a way round exists
WAY_ROUND = 1.0


class DrawFailed(Exception):
    """One draw could not be completed (e.g. no room for the next sphere); the next draw tries again."""


@dataclass(frozen=True)
class Draw:
    """One drawn world, every number already rounded to 0.001.

    centers : (k, 3) float, obstacle centres.
    radii : (k,) float, obstacle radii (> 0).
    start, goal : (3,) float, valid points.
    arena : boundary radius (centre at the origin); rim : safety rim.
    box : for a box arena, its side lengths (3,) (centred at the origin: min = -box / 2,
        max = box / 2), and ``arena`` is unused; None for the paper's ball.
    witness : (n, 3) float or None, a path the construction promises is valid
        (it is proven with the exact check like any planner's path).
    description : one line for the world's ``description``.
    """

    centers: np.ndarray
    radii: np.ndarray
    start: np.ndarray
    goal: np.ndarray
    arena: float
    rim: float
    description: str
    witness: np.ndarray | None = None
    box: tuple[float, float, float] | None = None


@dataclass(frozen=True)
class Family:
    """A family of worlds.

    params : its parameters, in the order they are listed and recorded.
    check : raises UsageError for a combination of values that cannot be built.
    draw : one world from the random stream and the resolved parameters.
    """

    name: str
    summary: str
    params: tuple[Param, ...]
    check: Callable[[dict[str, Any]], None]
    draw: Callable[[np.random.Generator, dict[str, Any]], Draw]
