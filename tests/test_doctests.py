"""The examples in the docstrings run, as the installed ``spherebench`` modules (one test per module).

Run through ``doctest`` on the imported modules rather than pytest's ``--doctest-modules``, which would
import the repository's folders (toolkit/, planners/, benchmarks/) under their folder names a second time.
A module that needs an optional extra (dask for the cluster client and worker) is skipped when the extra is
missing, except on CI (``CI=true``), where it must run.
"""

from __future__ import annotations

import doctest
import importlib
import os
import pkgutil

import pytest

import spherebench
import spherebench.benchmarks
import spherebench.planners

# modules that import an optional extra at their top, and the extra
OPTIONAL = {
    "spherebench.benchmarks.running.cluster.client": "dask",
    "spherebench.benchmarks.running.cluster.worker": "dask",
}


def package_modules() -> list[str]:
    names = ["spherebench"]
    for info in pkgutil.walk_packages(spherebench.__path__, "spherebench."):
        if ".perf" not in info.name and not info.name.endswith("__main__") and info.name != "spherebench._core":
            names.append(info.name)
    # the sub-roots live in other folders: walk them too
    for package in (spherebench.planners, spherebench.benchmarks):
        names.append(package.__name__)
        for info in pkgutil.walk_packages(package.__path__, package.__name__ + "."):
            if ".perf" not in info.name and not info.name.endswith("__main__"):
                names.append(info.name)
    return sorted(set(names))


MODULES = package_modules()


def test_every_module_of_the_package_is_found():
    # the walk must reach each sub-root and its folders, or doctests there would silently not run
    for expected in (
        "spherebench.world",
        "spherebench.planners.lattice.astar",
        "spherebench.planners.ompl.adapter",
        "spherebench.benchmarks.running.runner",
        "spherebench.benchmarks.present.html.page",
        "spherebench.benchmarks.worlds.families.build",
    ):
        assert expected in MODULES


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    try:
        module = importlib.import_module(name)
    except ImportError as missing:
        if name in OPTIONAL and os.environ.get("CI") != "true":
            pytest.skip(f"{name} needs the optional extra {OPTIONAL[name]!r} ({missing})")
        raise
    finder = doctest.DocTestFinder(exclude_empty=True)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    report: list[str] = []
    for test in finder.find(module, name):
        runner.run(test, out=report.append)
    assert runner.failures == 0, "".join(report)
