"""What a specification asks of the checker it is given, and the statuses it answers with.

A specification never builds a checker: the caller passes one in (the planners pass the run's
shared ``spherebench.validity.ValidityChecker``), so every query a specification makes is counted
where the compiled core's are.  ``Checker`` names the queries the specifications make; any object
that answers them will do.

The statuses are plain strings, the values of ``spherebench.planner.Status`` that a search can end
with; the planners turn them into that enum.  The start and the goal are checked by the planners
before a search starts (``spherebench.planner.invalid_endpoint``, as for every planner), so a
search never answers ``invalid_start`` or ``invalid_goal``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol

import numpy as np

EXACT = "exact"
"""A path from the start to within the goal tolerance."""
TIMEOUT = "timeout"
"""The deadline passed before the search ended."""
INFEASIBLE = "infeasible"
"""The search ran out of lattice nodes to expand: no lattice path at this step."""
SEARCH_STATUSES = (EXACT, TIMEOUT, INFEASIBLE)


class Checker(Protocol):
    """The validity queries of ``spherebench.validity.ValidityChecker`` that the specifications make."""

    motion_valid_xyz: Callable[[float, float, float, float, float, float], bool]
    """Is the straight motion (ax, ay, az) -> (bx, by, bz) valid?  One motion check."""

    def point_valid(self, p: Any) -> bool:
        """Is ``p`` (3,) a valid point?  One point check."""
        ...

    def motion_valid(self, p: Any, q: Any) -> bool:
        """Is the straight motion p -> q valid?  One motion check."""
        ...

    def motions_valid_from(self, p: Any, targets: Any, *, count_points: bool = True) -> np.ndarray:
        """Which motions p -> targets[i] are valid: (n,) bool.  n motion checks (and n point checks)."""
        ...
