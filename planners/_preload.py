"""Imported once by the fork server (toolkit.isolation) before it forks any run.

It imports OMPL and builds the two OMPL callback classes there
(``planners.ompl.preload_ompl``), so every child inherits them instead of
building them on its clock (about 0.15 ms of a fresh child's first solution).
No OMPL object is made, so no random generator exists and each child's
``RNG.setSeed`` still takes full effect.
"""

from planners.ompl import preload_ompl

preload_ompl()
