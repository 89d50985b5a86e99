"""Build the compiled core (spherebench._core); everything else is in pyproject.toml.

The C sources in csrc/ need only Python's headers and a C compiler.  No fused
multiply-add contraction: the checker must round exactly like toolkit/geometry.py.
The core is optional: without a working compiler the build warns and goes on,
and Spherebench runs its pure-Python fallback (docs/install.md says what is
identical and what is not).  ``SPHEREBENCH_PURE_PYTHON=1`` at install time
builds no core at all.

Either way the build never reuses an earlier one: a core left in ``build/``
(or beside the sources, from an in-place build) is removed first, so a
failed or skipped compilation cannot install a stale core silently.
"""

import os
import sys
from pathlib import Path

from setuptools import Extension, find_packages, setup
from setuptools.command.build_ext import build_ext

PURE_PYTHON = os.environ.get("SPHEREBENCH_PURE_PYTHON", "") not in ("", "0")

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


class build_core(build_ext):
    """build_ext that removes any earlier core first, and builds none under SPHEREBENCH_PURE_PYTHON=1."""

    def run(self):
        for extension in self.extensions:
            # an earlier build's core would otherwise count as up to date, whatever the compiler does now
            for old in self.earlier_cores(extension):
                print(f"removing the earlier build's {old}")
                old.unlink()
        if PURE_PYTHON:
            print("SPHEREBENCH_PURE_PYTHON is set: no compiled core is built (the pure-Python fallback runs)")
            return
        self.force = True
        super().run()

    def earlier_cores(self, extension):
        """Every compiled copy of ``extension`` where this build would put (or copy) it."""
        module = extension.name.rpartition(".")[2]
        folders = {Path(self.get_ext_fullpath(extension.name)).parent.resolve()}
        if self.inplace or getattr(self, "editable_mode", False):  # the copy beside the sources
            package = self.get_finalized_command("build_py").get_package_dir(extension.name.rpartition(".")[0])
            folders.add(Path(package or ".").resolve())  # resolved: the same folder may be named two ways
        return [old for folder in folders for old in folder.glob(f"{module}.*") if old.suffix in (".so", ".pyd")]


setup(
    ext_modules=[core],
    cmdclass={"build_ext": build_core},
    packages=[p for name, folder in ROOTS.items() for p in packages_under(name, folder)],
)
