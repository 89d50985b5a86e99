"""Lazy Theta* on the A*'s lattice, and the shortcut variants of the lattice planners.

* ``thetastar``: Lazy Theta* (Nash, Koenig and Tovey, "Lazy Theta*: Any-Angle
  Path Planning and Path Length Analysis in 3D", AAAI 2010) on the lattice of
  ``planners/lattice/astar.py`` (nodes ``start + step * (i, j, k)``, the same packed
  keys, the same 26 directions in the same order) with the same checker: a
  node's parent may be any earlier node in exact line of sight (the checker's
  closed-form segment test, never sampled).  Successors are given their
  parent's parent without a check; the check comes when a node is expanded,
  and if it fails the node takes the best expanded neighbour in line of sight
  (Nash et al.'s SetVertex).  The goal is reached as the A* reaches it, by the
  accurate-convergence phase, whose points join the path by line of sight too
  (in free space the path is the straight segment).  Default weight 1:
  f = g + h, g the length of the any-angle path so far.
* ``thetastar-sc``: the same, then exact shortcutting (``planners/lattice/shortcut.py``).
* ``astar-sc``: the paper's modified A* (weight 2), then exact shortcutting.

Speed: the search runs in C (``csrc/lattice_thetastar.c``, one translation unit
with the A*'s core, whose node table, heap, convergence phase and path
reconstruction it uses), a port of the plain-Python specification
``planners/spec/thetastar.py``; without the compiled core the planner runs
that specification: the same paths and counts, slower.  The same holds for the
shortcutting (``csrc/shortcut.c`` and ``planners/spec/shortcut.py``).
"""

from __future__ import annotations

import time
from typing import ClassVar

import numpy as np

from spherebench.planner import ParamSpec, Planner, Status, invalid_endpoint
from spherebench.planners.lattice.astar import ModifiedAStar, _Search
from spherebench.planners.spec.thetastar import ReferenceThetaSearch, start_distance
from spherebench.validity import COMPILED, CORE


def _with_default(params: tuple[ParamSpec, ...], name: str, default, doc: str | None = None) -> tuple[ParamSpec, ...]:
    """``params`` with parameter ``name``'s default (and, if given, its doc) replaced."""
    return tuple(
        ParamSpec(
            spec.name,
            default,
            kind=spec.kind,
            low=spec.low,
            high=spec.high,
            low_inclusive=spec.low_inclusive,
            doc=spec.doc if doc is None else doc,
        )
        if spec.name == name
        else spec
        for spec in params
    )


class LazyThetaStar(ModifiedAStar):
    """Lazy Theta* on the A*'s 26-connected lattice anchored at the start.

    Parameters are the A*'s (``step``, ``threshold``, ``tolerance``,
    ``accurate_convergence``, ``shortcut``), with ``weight`` defaulting to 1:
    f = g + weight * h, g the length of the any-angle path so far.

    Examples
    --------
    >>> from spherebench.planner import Budget, Problem
    >>> from spherebench.world import world_from_dict
    >>> w = world_from_dict({"boundary": {"center": [0, 0, 0], "radius": 10},
    ...     "obstacles": [], "start": [0, 0, 0], "goal": [3.3, 0.2, 0]})
    >>> r = LazyThetaStar().plan(Problem(w), Budget(1.0))
    >>> r.status.value, len(r.path), bool(np.linalg.norm(r.path[-1] - w.goal) <= 0.02)
    ('exact', 2, True)
    """

    name = "thetastar"
    PARAMS: ClassVar[tuple[ParamSpec, ...]] = _with_default(
        ModifiedAStar.PARAMS, "weight", 1.0, "f = g + weight*h; 1 is Lazy Theta* itself"
    )

    def search_type(self) -> type[_Search]:
        """The compiled Lazy Theta*, or its plain-Python specification without the compiled core."""
        return _ThetaSearch if COMPILED else ReferenceThetaSearch


class ShortcutLazyThetaStar(LazyThetaStar):
    """Lazy Theta*, then exact shortcutting of its path."""

    name = "thetastar-sc"
    PARAMS = _with_default(LazyThetaStar.PARAMS, "shortcut", True)


class ShortcutAStar(ModifiedAStar):
    """The paper's modified A* (F* = g + 2h), then exact shortcutting of its path."""

    name = "astar-sc"
    PARAMS = _with_default(ModifiedAStar.PARAMS, "shortcut", True)


class _ThetaSearch(_Search):
    """One Lazy Theta* search, run by the compiled core (``csrc/lattice_thetastar.c``).

    The core is a port of ``spherebench.planners.spec.thetastar.ReferenceThetaSearch``;
    tests demand identical paths and counts from both.  It takes the A*'s
    arguments and answers as the A* does.
    """

    def run(self) -> tuple[Status, np.ndarray | None, str]:
        checker = self.checker
        invalid = invalid_endpoint(checker.point_valid, self.problem)
        if invalid is not None:
            return invalid[0], None, invalid[1]
        status, path, self.expanded, self.generated, self.convergence_steps, self.peak_bytes = CORE.lattice_thetastar(
            checker.core,
            self.start.tolist(),
            self.goal.tolist(),
            self.step,
            self.weight,
            self.convergence_radius,
            self.tolerance,
            self.convergence,
            start_distance(self.start, self.goal),
            self.edge_costs.tolist(),
            self.deadline - time.perf_counter(),
            self.params["memory_limit_mb"],
        )
        return self.outcome(status, path)


LATTICE_VARIANTS: tuple[type[Planner], ...] = (ShortcutAStar, LazyThetaStar, ShortcutLazyThetaStar)
"""The planners this module adds, in the order they are registered."""
