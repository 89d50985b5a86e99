"""Exact, deterministic shortcutting of a lattice planner's path.

``shortcut_path(world, checker, path)`` shortens a valid path and returns it
as an (m, 3) array.  Every new segment is asked of the run's
``ValidityChecker`` (its exact segment test, so the checks are counted with
the planner's) and nothing is random: the same input gives the same path, bit
for bit.  Three steps (details and constants: ``planners/spec/shortcut.py``):

1. **String pulling**: from each kept vertex, jump to the farthest later vertex
   in exact line of sight.  In free space this leaves the straight segment.
2. **Relaxation**: sweeps that move each interior vertex toward the point that
   makes its two segments shortest (the nearest point of the segment between
   its neighbours when that is clear, else the apex where the tangents from
   the neighbours to the blocking ball meet), as far as the exact check allows
   (bisection), keeping a move only if both new segments pass and get shorter,
   and merging two neighbouring vertices into one apex when that is valid and
   shorter; until no vertex moves by more than 1e-9 times the arena
   radius, a sweep gains less than 1e-7 of the length, or 20 sweeps.
3. **Refinement**: up to 6 passes that cut every corner as deep as the exact
   check allows (two points instead of one, so that the polyline can follow an
   arc round a ball), relax for up to 3 sweeps and pull the string again; a
   pass gaining less than 1e-4 of the length is the last.

The first point stays exactly the start and the last point stays where the
search put it, within the goal tolerance.  No step lengthens the path.

The steps run in C (``csrc/shortcut.c``, built as ``spherebench._core``), a port of
the plain-Python specification ``planners/spec/shortcut.py``; without the
compiled core the specification itself runs: the same path and counts, slower.

>>> from spherebench.world import world_from_dict
>>> from spherebench.validity import ValidityChecker
>>> w = world_from_dict({"boundary": {"center": [0, 0, 0], "radius": 10},
...     "obstacles": [], "start": [0, 0, 0], "goal": [3, 1, 0]})
>>> zigzag = np.array([[0, 0, 0], [1, 1, 0], [2, 1, 0], [3, 1, 0.0]])
>>> shortcut_path(w, ValidityChecker(w), zigzag).tolist()
[[0.0, 0.0, 0.0], [3.0, 1.0, 0.0]]
"""

from __future__ import annotations

import math
import time

import numpy as np

from spherebench.planners.spec import shortcut as spec
from spherebench.validity import COMPILED, CORE, ValidityChecker
from spherebench.world import World, arena_radius


def shortcut_path(world: World, checker: ValidityChecker, path: np.ndarray) -> np.ndarray:
    """``path`` (n, 3), a valid path in ``world``, shortcut: (m, 3) float."""
    return shortcut_within(world, checker, path, None)[0]


def shortcut_within(
    world: World, checker: ValidityChecker, path: np.ndarray, deadline: float | None
) -> tuple[np.ndarray, bool]:
    """``shortcut_path`` stopped at ``deadline`` (a ``time.perf_counter()`` value; None: no limit).

    Returns (path, finished): the shortcut path and True, or ``path`` itself and False when the
    deadline came first (the compiled core looks at the clock between steps; the plain-Python
    specification, used without it, is not stopped).
    """
    points = np.ascontiguousarray(path, dtype=float).reshape(-1, 3)
    if not COMPILED:
        return np.array(spec.reference_shortcut(world, checker, points.tolist()), dtype=float).reshape(-1, 3), True
    time_left_s = math.inf if deadline is None else deadline - time.perf_counter()
    shortened = CORE.shortcut(
        checker.core,
        points,
        spec.MOVE_TOLERANCE * arena_radius(world.boundary),
        spec.RELAX_RESOLUTION,
        spec.MAX_SWEEPS,
        spec.PASS_SWEEPS,
        spec.MIN_SWEEP_GAIN,
        spec.CUT_HALVINGS,
        spec.CORNER_EXCESS,
        spec.PULL_WINDOW,
        spec.MAX_PASSES,
        spec.MIN_PASS_GAIN,
        time_left_s,
    )
    if shortened is None:
        return points, False
    return np.frombuffer(shortened, dtype=float).reshape(-1, 3), True
