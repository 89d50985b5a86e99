"""Build the compiled core (spherebench._core); everything else is in pyproject.toml.

The C sources in csrc/ need only Python's headers and a C compiler.  No fused
multiply-add contraction: the checker must round exactly like toolkit/geometry.py.
The core is optional: without a working compiler the build warns and goes on,
and Spherebench runs its pure-Python fallback (same answers, slower).
"""

import sys

from setuptools import Extension, find_packages, setup

# where each part of the one import root lives (as [tool.setuptools.package-dir] in pyproject.toml)
ROOTS = {"spherebench": "toolkit", "spherebench.planners": "planners", "spherebench.benchmarks": "benchmarks"}


def packages_under(name: str, folder: str) -> list[str]:
    """``name`` and its sub-packages found in ``folder``, without the speed suite and the other roots."""
    found = find_packages(folder, exclude=["perf", "perf.*"])
    return [name] + [f"{name}.{sub}" for sub in found]


unix_flags = ["-O3", "-std=c99", "-ffp-contract=off", "-fno-fast-math"]
core = Extension(
    "spherebench._core",
    # lattice_dstarlite.c includes lattice_thetastar.c, which includes lattice_astar.c (one translation
    # unit: the three searches share the node table, the heap and the convergence phase), and its own
    # lattice_dstarlite_update.c, so none of those is listed itself
    sources=["csrc/coremodule.c", "csrc/sphere_checker.c", "csrc/lattice_dstarlite.c", "csrc/shortcut.c"],
    depends=[
        "csrc/sphere_checker.h",
        "csrc/core_clock.h",
        "csrc/lattice_astar.h",
        "csrc/lattice_astar.c",
        "csrc/lattice_thetastar.h",
        "csrc/lattice_thetastar.c",
        "csrc/lattice_dstarlite.h",
        "csrc/lattice_dstarlite_update.c",
        "csrc/shortcut.h",
    ],
    extra_compile_args=[] if sys.platform == "win32" else unix_flags,
    optional=True,
)

setup(ext_modules=[core], packages=[p for name, folder in ROOTS.items() for p in packages_under(name, folder)])
