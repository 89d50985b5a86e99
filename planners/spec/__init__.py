"""The plain-Python specifications of the lattice searches and the shortcut.

Each is the search written plainly, for checking the compiled core against (and for running
without it). They import only the world and geometry modules, numpy, the standard library, each
other and the lattice's layout (``spherebench.planners.lattice.constants``): never the code they
specify. The run's checker is passed in (``queries.Checker``); the lattice, edge costs,
convergence radius and goal test each specification computes from the raw parameters itself.
"""
