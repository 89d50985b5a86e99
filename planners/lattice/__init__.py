"""The lattice planners: the modified A*, Lazy Theta*, D* Lite and exact shortcutting.

Thin adapters over the compiled core (``spherebench._core``); without it they run the plain-Python
specifications in ``spherebench.planners.spec``. ``constants`` is the lattice's layout (directions,
packed keys, clock interval), the one module the adapters and the specifications share.
"""
