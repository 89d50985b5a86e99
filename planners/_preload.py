"""Imported once by the fork server (toolkit.isolation) before it forks any run.

Making the two OMPL callback classes there means every child inherits them
instead of building them on its clock (about 0.15 ms of a fresh child's first
solution).  No OMPL object is made, so no random generator exists and each
child's ``RNG.setSeed`` still takes full effect.
"""

from ompl import base as _ob

from planners.ompl import _checker_classes

_checker_classes(_ob)
