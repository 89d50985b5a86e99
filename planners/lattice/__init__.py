"""The lattice planners: the modified A*, Lazy Theta*, D* Lite and exact shortcutting.

Thin adapters over the compiled core (``spherebench._core``); without it they run the plain-Python
specifications in ``spherebench.planners.spec``.
"""
