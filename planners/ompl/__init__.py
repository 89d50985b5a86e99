"""OMPL's geometric planners over the shared checker; importing it registers them.

``adapter`` is the only module that imports ``ompl``; ``table`` is every planner's parameters and
flags as plain data, ``scene`` the space, callbacks and objectives, ``improve`` the anytime loop,
``preload`` what the fork server prepares.
"""

from spherebench.planners.ompl import adapter as _adapter  # noqa: F401  (registers OMPL's planners)
