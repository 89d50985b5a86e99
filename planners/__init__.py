"""The planners Spherebench ships; importing this package registers them.

* ``astar``: the paper's modified A* with F* = g + 2h (``spherebench.planners.lattice.astar``);
* ``astar-w1``: the same planner with the original F = g + h;
* ``astar-sc``: ``astar`` with exact shortcutting of its path (``spherebench.planners.lattice.shortcut``);
* ``thetastar``: Lazy Theta* on the same lattice, any-angle parents in exact line
  of sight (``spherebench.planners.lattice.thetastar``), and ``thetastar-sc``: with shortcutting;
* ``dstarlite``: D* Lite on the same lattice, which repairs its search as a sensing
  robot learns obstacles (``spherebench.planners.lattice.dstarlite``, ``bench run --sensing``);
* every geometric planner of OMPL 2.0.1's bindings, by lower-case class name
  (``spherebench.planners.ompl.adapter``): rrt, rrtconnect, rrtstar, informedrrtstar, sorrtstar,
  prm, prmstar, bitstar, fmt, bfmt, kpiece1, bkpiece1, lbkpiece1, aorrtc.

``bench planners`` lists them with their capabilities and parameters.
"""

from spherebench.isolation import preload
from spherebench.planner import register
from spherebench.planners.lattice.astar import ModifiedAStar, OriginalAStar
from spherebench.planners.lattice.dstarlite import DStarLite
from spherebench.planners.lattice.thetastar import LATTICE_VARIANTS

register(ModifiedAStar.name, ModifiedAStar)
register(OriginalAStar.name, OriginalAStar)
for _variant in LATTICE_VARIANTS:  # astar-sc, thetastar, thetastar-sc
    register(_variant.name, _variant)
register(DStarLite.name, DStarLite)

from spherebench.planners import ompl as _ompl  # noqa: E402,F401  (registers OMPL's planners)

# what each worker should hold before its first run: OMPL and these modules, and the OMPL
# callback classes (spherebench.planners.ompl.preload makes them once, in the fork server)
preload(
    "ompl.base",
    "ompl.geometric",
    "ompl.util",
    "spherebench.planners.lattice.astar",
    "spherebench.planners.lattice.shortcut",
    "spherebench.planners.spec.shortcut",
    "spherebench.planners.lattice.thetastar",
    "spherebench.planners.spec.thetastar",
    "spherebench.planners.lattice.dstarlite",
    "spherebench.planners.spec.dstarlite",
    "spherebench.planners.ompl.adapter",
    "spherebench.planners.ompl.preload",
)
