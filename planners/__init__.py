"""The planners Spherebench ships; importing this package registers them.

* ``astar``: the paper's modified A* with F* = g + 2h (``planners.astar``);
* ``astar-w1``: the same planner with the original F = g + h;
* ``astar-sc``: ``astar`` with exact shortcutting of its path (``planners.shortcut``);
* ``thetastar``: Lazy Theta* on the same lattice, any-angle parents in exact line
  of sight (``planners.thetastar``), and ``thetastar-sc``: with shortcutting;
* ``dstarlite``: D* Lite on the same lattice, which repairs its search as a sensing
  robot learns obstacles (``planners.dstarlite``, ``bench run --sensing``);
* every geometric planner of OMPL 2.0.1's bindings, by lower-case class name
  (``planners.ompl``): rrt, rrtconnect, rrtstar, informedrrtstar, sorrtstar,
  prm, prmstar, bitstar, fmt, bfmt, kpiece1, bkpiece1, lbkpiece1, aorrtc.

``bench planners`` lists them with their capabilities and parameters.
"""

from planners.astar import ModifiedAStar, OriginalAStar
from planners.dstarlite import DStarLite
from planners.thetastar import LATTICE_VARIANTS
from toolkit.isolation import preload
from toolkit.planner import register

register(ModifiedAStar.name, ModifiedAStar)
register(OriginalAStar.name, OriginalAStar)
for _variant in LATTICE_VARIANTS:  # astar-sc, thetastar, thetastar-sc
    register(_variant.name, _variant)
register(DStarLite.name, DStarLite)

from planners import ompl as _ompl  # noqa: E402,F401  (registers OMPL's planners)

# what each worker should hold before its first run: OMPL and these modules, and the OMPL
# callback classes (planners._preload makes them once, in the fork server)
preload(
    "ompl.base",
    "ompl.geometric",
    "ompl.util",
    "planners.astar",
    "planners.shortcut",
    "planners.shortcut_reference",
    "planners.thetastar",
    "planners.thetastar_reference",
    "planners.dstarlite",
    "planners.dstarlite_reference",
    "planners.ompl",
    "planners._preload",
)
