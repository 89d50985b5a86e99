"""The package's shape: layers import one way, no import cycles, specifications stand alone, folders stay small.

Everything is read from the source with ``ast``, so an import inside a function counts too;
imports under ``if TYPE_CHECKING:`` never run and do not count.
"""

from __future__ import annotations

import ast
import textwrap
from pathlib import Path

import pytest
from conftest import REPO

# each folder of the repository and the package it is (pyproject.toml's [tool.setuptools.package-dir])
ROOTS = {"toolkit": "spherebench", "planners": "spherebench.planners", "benchmarks": "spherebench.benchmarks"}
LAYERS = ("spherebench", "spherebench.planners", "spherebench.benchmarks")  # each may import only those before it
FRONT_DOOR = "spherebench"  # toolkit/__init__.py re-exports every layer's public names (lazily for the upper ones)
# the one module of the package that may import each heavy third-party library
HOMES = {
    "fcl": "spherebench.validity",
    "ompl": "spherebench.planners.ompl.adapter",
    "trimesh": "spherebench.mesh",
    "matplotlib": "spherebench.plot",
}
SPEC_PACKAGE = "spherebench.planners.spec"
# what a specification may import of the package: the problem's definition, never the code it specifies
SPEC_MAY_IMPORT = {
    "spherebench.world",
    "spherebench.geometry",
    "spherebench.errors",
    "spherebench.planners.lattice.constants",
}
SPEC_MAY_IMPORT_THIRD_PARTY = {"numpy"}
MAX_MODULES_PER_FOLDER = 12


def module_files(include_perf: bool = True) -> dict[str, Path]:
    """Every module of the package by its dotted name (the speed suite too unless asked not to)."""
    found = {}
    for folder, package in ROOTS.items():
        for path in sorted((REPO / folder).rglob("*.py")):
            parts = path.relative_to(REPO / folder).with_suffix("").parts
            if not include_perf and "perf" in parts:
                continue
            if parts[-1] == "__init__":
                parts = parts[:-1]
            found[".".join((package, *parts))] = path
    return found


def _type_checking_block(node: ast.AST) -> bool:
    return isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test)


def imports_of(path: Path, module: str, known: set[str]) -> dict[str, set[str]]:
    """``{"top": ..., "function": ..., "external": ...}``: what ``module`` imports where.

    A name imported from a package (``from a import b``) counts as the module ``a.b`` when
    that is a module, else as ``a``; relative imports are resolved against ``module``.
    """
    tree = ast.parse(path.read_text(), filename=str(path))
    is_package = path.name == "__init__.py"
    found: dict[str, set[str]] = {"top": set(), "function": set(), "external": set()}

    def add(name: str, where: str) -> None:
        if name.split(".")[0] == "spherebench":
            found[where].add(name)
        else:
            found["external"].add(name.split(".")[0])

    def visit(node: ast.AST, where: str) -> None:
        for child in ast.iter_child_nodes(node):
            if _type_checking_block(child):
                continue
            inner = "function" if isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda) else where
            if isinstance(child, ast.Import):
                for alias in child.names:
                    add(alias.name, where)
            elif isinstance(child, ast.ImportFrom):
                if child.level:
                    base = module.split(".") if is_package else module.split(".")[:-1]
                    base = base[: len(base) - (child.level - 1)]
                    source = ".".join(base + ([child.module] if child.module else []))
                else:
                    source = child.module or ""
                for alias in child.names:
                    submodule = f"{source}.{alias.name}"
                    add(submodule if submodule in known else source, where)
            visit(child, inner)

    visit(tree, "top")
    return found


def import_graph() -> dict[str, dict[str, set[str]]]:
    files = module_files()
    known = set(files) | {"spherebench._core"}  # the compiled core, built from csrc/
    graph = {}
    for module, path in files.items():
        found = imports_of(path, module, known)
        # an import of a.b.c names the deepest module of the package it reaches
        for where in ("top", "function"):
            resolved = set()
            for name in found[where]:
                while name not in known and "." in name:
                    name = name.rsplit(".", 1)[0]
                resolved.add(name)
            found[where] = resolved - {module}
        graph[module] = found
    return graph


def cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def connect(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for other in sorted(edges.get(node, ())):
            if other not in index:
                connect(other)
                low[node] = min(low[node], low[other])
            elif other in on_stack:
                low[node] = min(low[node], index[other])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for node in sorted(edges):
        if node not in index:
            connect(node)
    return found


def layer_of(module: str) -> str:
    return max((layer for layer in LAYERS if module == layer or module.startswith(layer + ".")), key=len)


GRAPH = import_graph()


def test_there_are_no_import_cycles_at_module_or_function_level():
    edges = {m: found["top"] | found["function"] for m, found in GRAPH.items()}
    assert cycles(edges) == []


@pytest.mark.parametrize("layer", LAYERS)
def test_no_module_imports_a_layer_above_its_own(layer):
    above = LAYERS[LAYERS.index(layer) + 1 :]
    wrong = [
        f"{module} imports {name}"
        for module, found in GRAPH.items()
        if layer_of(module) == layer and module != FRONT_DOOR
        for name in sorted(found["top"] | found["function"])
        if layer_of(name) in above
    ]
    assert wrong == []


# inside spherebench.benchmarks each folder may import only those before it (worlds and paper are peers)
BENCHMARK_FOLDERS = ("running", "results", "present", ("worlds", "paper"), "commands")


def _benchmark_rank(module: str) -> int | None:
    parts = module.split(".")
    if parts[:2] != ["spherebench", "benchmarks"] or len(parts) < 3:
        return None
    for rank, folders in enumerate(BENCHMARK_FOLDERS):
        if parts[2] in (folders if isinstance(folders, tuple) else (folders,)):
            return rank
    return None


def test_benchmark_folders_depend_in_one_order():
    wrong = []
    for module, found in GRAPH.items():
        rank = _benchmark_rank(module)
        for name in sorted(found["top"] | found["function"]):
            other = _benchmark_rank(name)
            if (
                rank is not None
                and other is not None
                and (other > rank or (other == rank and name.split(".")[2] != module.split(".")[2]))
            ):
                wrong.append(f"{module} imports {name}")
    assert wrong == []


def test_nothing_inside_the_package_imports_its_front_door():
    # the front door imports from every layer: a module importing it would close a cycle through it
    wrong = [m for m, found in GRAPH.items() if FRONT_DOOR in found["top"] | found["function"]]
    assert wrong == []


def test_each_heavy_library_is_imported_in_one_module():
    wrong = [
        f"{module} imports {name}"
        for module, found in GRAPH.items()
        if ".perf" not in module
        for name in sorted(found["external"])
        if name in HOMES and HOMES[name] != module
    ]
    assert wrong == []


def test_specifications_import_only_the_problem_definition():
    specs = {m: found for m, found in GRAPH.items() if m.startswith(SPEC_PACKAGE + ".")}
    assert len(specs) >= 4  # A*, Lazy Theta*, D* Lite, the shortcut
    wrong = [
        f"{module} imports {name}"
        for module, found in specs.items()
        for name in sorted(found["top"] | found["function"])
        if name not in SPEC_MAY_IMPORT and not name.startswith(SPEC_PACKAGE)
    ]
    wrong += [
        f"{module} imports {name}"
        for module, found in specs.items()
        for name in sorted(found["external"])
        if name not in SPEC_MAY_IMPORT_THIRD_PARTY and not _standard_library(name)
    ]
    assert wrong == []


def _standard_library(name: str) -> bool:
    import sys

    return name in sys.stdlib_module_names or name == "__future__"


def test_no_folder_holds_more_than_twelve_modules():
    crowded = []
    for folder in ROOTS:
        for directory in [REPO / folder, *(p for p in (REPO / folder).rglob("*") if p.is_dir())]:
            modules = [p for p in directory.glob("*.py") if p.name != "__init__.py"]
            if len(modules) > MAX_MODULES_PER_FOLDER:
                crowded.append(f"{directory.relative_to(REPO)}: {len(modules)} modules")
    assert crowded == []


def test_module_names_are_not_repeated_for_different_jobs():
    # a name recurs only where the folders say the job: lattice/X is the planner and spec/X its
    # specification; commands/X is the `bench X` command for the package or module X it drives
    by_name: dict[str, list[str]] = {}
    for module in module_files():
        *package, name = module.split(".")
        if package and name not in ("__init__", "__main__"):
            by_name.setdefault(name, []).append(package[-1])
    repeated = [
        f"{name}: in {', '.join(sorted(folders))}"
        for name, folders in by_name.items()
        if len(folders) > 1
        and sorted(folders) != ["lattice", "spec"]
        and not (len(folders) == 2 and "commands" in folders)
    ]
    assert repeated == []


# --------------------------------------------------------------------------- the checks can fail


def test_the_walker_sees_imports_inside_functions_and_resolves_relative_ones(tmp_path):
    probe = tmp_path / "probe.py"
    probe.write_text(
        textwrap.dedent(
            """
            from typing import TYPE_CHECKING
            if TYPE_CHECKING:
                from spherebench.benchmarks.running import runner
            def f():
                from spherebench.benchmarks.running import specs
                import spherebench.planners.lattice.astar
            from . import metrics
            """
        )
    )
    known = set(module_files())
    found = imports_of(probe, "spherebench.geometry", known)
    assert found["function"] == {"spherebench.benchmarks.running.specs", "spherebench.planners.lattice.astar"}
    assert found["top"] == {"spherebench.metrics"}  # the TYPE_CHECKING import does not count


def test_the_cycle_finder_finds_cycles_through_function_level_imports():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []
