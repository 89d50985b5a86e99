"""Spherebench: the paper's modified A* against OMPL's sampling planners in 3D sphere worlds.

The public API, in a few names:

* worlds: ``load_world`` (a file), ``world_from_dict``, ``World``;
* planning: ``make_planner`` (by registered name, ``planner_names()``), ``Problem``,
  ``Budget``, ``PlanResult``, ``Status``, ``ValidityChecker``;
* checking a path exactly: ``check_path``;
* benchmarks: ``run_benchmark`` over ``WorldEntry`` values (loaded on first use, so that
  ``import spherebench`` does not import OMPL).

>>> import spherebench
>>> world = spherebench.world_from_dict({"boundary": {"center": [0, 0, 0], "radius": 10},
...     "obstacles": [], "start": [0, 0, 0], "goal": [3, 0, 0]})
>>> result = spherebench.make_planner("astar").plan(spherebench.Problem(world), spherebench.Budget(1.0))
>>> result.status.value, spherebench.check_path(world, result.path).valid
('exact', True)
"""

from __future__ import annotations

from typing import Any

from spherebench.geometry import check_path
from spherebench.planner import Budget, PlanResult, Problem, Status, make_planner, planner_names
from spherebench.validity import ValidityChecker
from spherebench.version import __version__
from spherebench.world import World, load_world, world_from_dict

__all__ = [
    "Budget",
    "PlanResult",
    "Problem",
    "Status",
    "ValidityChecker",
    "World",
    "WorldEntry",
    "__version__",
    "check_path",
    "load_world",
    "make_planner",
    "planner_names",
    "run_benchmark",
    "world_from_dict",
]


def __getattr__(name: str) -> Any:
    # the benchmark layer on first use: it imports the planners, and with them OMPL (heavy)
    if name == "run_benchmark":
        from spherebench.benchmarks.running.runner import run_benchmark

        return run_benchmark
    if name == "WorldEntry":
        from spherebench.benchmarks.running.specs import WorldEntry

        return WorldEntry
    raise AttributeError(f"module 'spherebench' has no attribute {name!r}")
