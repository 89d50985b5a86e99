"""The planners Spherebench ships; importing this package registers them.

* ``astar``: the paper's modified A* with F* = g + 2h (``planners.astar``);
* ``astar-w1``: the same planner with the original F = g + h;
* OMPL's geometric planners by lower-case class name (``planners.ompl``).
"""

from planners.astar import ModifiedAStar, OriginalAStar
from toolkit.planner import register

register(ModifiedAStar.name, ModifiedAStar)
register(OriginalAStar.name, OriginalAStar)

from planners import ompl as _ompl  # noqa: E402,F401  (registers OMPL's planners)
