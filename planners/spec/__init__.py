"""The plain-Python specifications of the lattice searches and the shortcut.

Each is the search written plainly, for checking the compiled core against (and for running
without it). They import only the world and geometry modules, numpy, the standard library and
the lattice constants (``spherebench.planners.lattice.constants``): never the code they specify.
"""
