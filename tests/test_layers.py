"""The layers import one way (toolkit <- planners <- benchmarks), and each heavy library lives in one module.

Read from the source with ``ast``, so an import inside a function counts too.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest
from conftest import REPO

LAYERS = ("toolkit", "planners", "benchmarks")  # each may import only those before it
# the one module of the package that may import each heavy third-party library
HOMES = {
    "fcl": "toolkit/validity.py",
    "ompl": "planners/ompl.py",
    "trimesh": "toolkit/mesh.py",
    "matplotlib": "toolkit/plot.py",
}


def imported_modules(path: Path) -> set[str]:
    """Every module ``path`` imports, at any depth (relative imports resolved to their package)."""
    tree = ast.parse(path.read_text(), filename=str(path))
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:  # relative: from the file's own package
                names.add(path.relative_to(REPO).parts[0])
            elif node.module:
                names.add(node.module)
    return names


def sources(layer: str) -> list[Path]:
    return sorted(p for p in (REPO / layer).rglob("*.py") if "perf" not in p.relative_to(REPO).parts)


@pytest.mark.parametrize("layer", LAYERS)
def test_no_module_imports_a_layer_above_its_own(layer):
    above = LAYERS[LAYERS.index(layer) + 1 :]
    wrong = [
        f"{path.relative_to(REPO)} imports {name}"
        for path in sources(layer)
        for name in sorted(imported_modules(path))
        if name.split(".")[0] in above
    ]
    assert wrong == []


def test_each_heavy_library_is_imported_in_one_module():
    wrong = [
        f"{path.relative_to(REPO)} imports {name}"
        for layer in LAYERS
        for path in sources(layer)
        for name in sorted(imported_modules(path))
        if name.split(".")[0] in HOMES and str(path.relative_to(REPO)) != HOMES[name.split(".")[0]]
    ]
    assert wrong == []


def test_the_walker_sees_imports_inside_functions(tmp_path):
    probe = REPO / "toolkit" / "_layer_probe_test.py"
    probe.write_text("def f():\n    from benchmarks import runner\n    import planners.astar\n")
    try:
        assert {"benchmarks", "planners.astar"} <= imported_modules(probe)
    finally:
        probe.unlink()


def test_no_source_module_is_over_500_lines():
    long = [
        f"{path.relative_to(REPO)}: {n} lines"
        for layer in LAYERS
        for path in sorted((REPO / layer).rglob("*.py"))
        if (n := len(path.read_text().splitlines())) > 500
    ]
    assert long == []
