"""Imported once by the fork server (spherebench.isolation) before it forks any run.

It imports OMPL and builds the two OMPL callback classes there
(``spherebench.planners.ompl.adapter.preload_ompl``), so every child inherits them instead of
building them on its clock (about 0.15 ms of a fresh child's first solution).
No OMPL object is made, so no random generator exists and each child's
``RNG.setSeed`` still takes full effect.
"""

from spherebench.planners.ompl.adapter import preload_ompl

preload_ompl()
