"""The mutation check: break one result-deciding line at a time and see the tests fail.

``python -m spherebench.benchmarks.perf.mutants`` (from a checkout, after an editable install) applies
each mutant of ``MUTANTS`` below to a scratch copy of the package, one at a time, and runs the tests
that guard that line against it: a mutant is *killed* when they fail, and *survives* when they pass.
The copy is laid out as an installed package (toolkit/ as spherebench/, planners/ and benchmarks/
inside it) and put first on PYTHONPATH, so the tests and every worker process import the mutated
code; a mutant of the C core builds the core from the mutated sources first.

The mutants are chosen, not generated: each is a single-point change to a line that decides a result
(the closed-form geometry in Python and C, the lattice, the convergence phase, the heuristic and the
heap order, line of sight, the shortcut, D* Lite's keys, the metrics, the statistics), the kind of
slip a change could bring. General-purpose tools (mutmut, cosmic-ray) mutate Python only and import
the package from its source folder by its own name, which this layout (one import root over three
folders) and the C core rule out. A mutant that cannot change any result is marked ``equivalent``
with the reason, and counts as neither killed nor survived.

Exit status 0 when every mutant that is not equivalent is killed, 1 otherwise, 2 when a mutant no
longer matches the code (its ``old`` text is gone: update the list).
"""

from __future__ import annotations

import argparse
import ast
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
TIMEOUT_S = 900  # a mutant that makes a search run forever is killed by the tests' own limits, or by this


@dataclass(frozen=True)
class Mutant:
    name: str
    file: str  # a repository path
    old: str  # text that occurs exactly once in ``file``
    new: str
    tests: tuple[str, ...]  # pytest arguments: the tests that guard this line
    equivalent: str | None = None  # why no result can change, for a mutant no test can kill


GEOMETRY_TESTS = ("tests/test_validity.py", "tests/test_properties.py", "tests/test_compiled_checker.py")
CHECKER_TESTS = ("tests/test_compiled_checker.py", "tests/test_validity.py", "tests/test_properties.py")
METRIC_TESTS = ("tests/test_metrics.py",)
STATISTICS_TESTS = ("tests/test_aggregate.py",)
ASTAR_TESTS = ("tests/test_astar_core.py", "tests/test_astar.py", "tests/test_properties.py")
THETA_TESTS = ("tests/test_thetastar.py",)
SHORTCUT_TESTS = ("tests/test_shortcut.py",)
DSTAR_TESTS = ("tests/test_dstarlite.py",)
IMPORT_COVER_TESTS = (
    "tests/test_import.py::test_a_mesh_cover_holds_every_surface_point_and_stays_within_the_resolution",
    "tests/test_import.py::test_a_cloud_cover_holds_every_noise_ball_and_stays_within_the_resolution",
    "tests/test_import.py::test_the_cover_check_and_the_bound_answer_to_the_construction",
)
FAST_TESTS = ("tests/test_core_fast_paths.py", "tests/test_compiled_checker.py")

MUTANTS: tuple[Mutant, ...] = (
    # ------------------------------------------------------------------ the closed form (Python)
    Mutant(
        "geometry: segment parameter clamped to [0, 2]",
        "toolkit/geometry.py",
        "r[:, 2] * d[2]) / dd, 0.0, 1.0)",
        "r[:, 2] * d[2]) / dd, 0.0, 2.0)",
        GEOMETRY_TESTS,
    ),
    Mutant(
        "geometry: segment parameter not clamped below",
        "toolkit/geometry.py",
        "r[:, 2] * d[2]) / dd, 0.0, 1.0)",
        "r[:, 2] * d[2]) / dd, -1.0, 1.0)",
        GEOMETRY_TESTS,
    ),
    Mutant(
        "geometry: obstacle point test not strict",
        "toolkit/geometry.py",
        "return bool(np.all(gaps > world.obstacle_radii + world.safety_rim))",
        "return bool(np.all(gaps >= world.obstacle_radii + world.safety_rim))",
        GEOMETRY_TESTS,
    ),
    Mutant(
        "geometry: wall test strict",
        "toolkit/geometry.py",
        "<= world.boundary.radius - world.safety_rim:",
        "< world.boundary.radius - world.safety_rim:",
        GEOMETRY_TESTS,
    ),
    Mutant(
        "geometry: the rim left out of the wall test",
        "toolkit/geometry.py",
        "<= world.boundary.radius - world.safety_rim:",
        "<= world.boundary.radius:",
        GEOMETRY_TESTS,
    ),
    Mutant(
        "geometry: segment test against the bare radius",
        "toolkit/geometry.py",
        "return bool(np.all(distances > world.obstacle_radii + world.safety_rim))",
        "return bool(np.all(distances > world.obstacle_radii))",
        GEOMETRY_TESTS,
    ),
    # ------------------------------------------------------------------ the lattice (shared constants)
    Mutant(
        "lattice: directions in another order (the convergence phase's tie order)",
        "planners/lattice/constants.py",
        "for dx in (-1, 0, 1)",
        "for dx in (1, 0, -1)",  # killed by the convergence tie across x
        ASTAR_TESTS,
    ),
    # ------------------------------------------------------------------ the A* adapter: what it hands the core
    Mutant(
        "A* adapter: convergence radius from the threshold only",
        "planners/lattice/astar.py",
        "self.convergence_radius = max(threshold, step) if accurate_convergence else tolerance",
        "self.convergence_radius = threshold if accurate_convergence else tolerance",
        ASTAR_TESTS,
    ),
    Mutant(
        "A* adapter: edge costs off by one part in 10^12",
        "planners/lattice/astar.py",
        "self.edge_costs = step * _DIRECTION_LENGTHS",
        "self.edge_costs = step * _DIRECTION_LENGTHS * (1 + 1e-12)",
        ASTAR_TESTS,
    ),
    # ------------------------------------------------------------------ the A* specification
    Mutant(
        "A* spec: edge costs of the diagonals as axis moves",
        "planners/spec/astar.py",
        "return [step * math.sqrt(dx * dx + dy * dy + dz * dz) for dx, dy, dz in DIRECTIONS.tolist()]",
        "return [step * math.sqrt(max(dx * dx, dy * dy, dz * dz)) for dx, dy, dz in DIRECTIONS.tolist()]",
        ASTAR_TESTS,
    ),
    Mutant(
        "A* spec: goal test strict",
        "planners/spec/astar.py",
        "            if h <= self.convergence_radius:",
        "            if h < self.convergence_radius:",
        ASTAR_TESTS,
    ),
    Mutant(
        "A* spec: the heuristic unweighted",
        "planners/spec/astar.py",
        "heapq.heappush(open_heap, (g_next + self.weight * hn, hn, counter, next_key))",
        "heapq.heappush(open_heap, (g_next + hn, hn, counter, next_key))",
        ASTAR_TESTS,
    ),
    Mutant(
        "A* spec: ties on f to the node farther from the goal",
        "planners/spec/astar.py",
        "heapq.heappush(open_heap, (g_next + self.weight * hn, hn, counter, next_key))",
        "heapq.heappush(open_heap, (g_next + self.weight * hn, -hn, counter, next_key))",
        ASTAR_TESTS,
    ),
    Mutant(
        "A* spec: convergence moves of a third of the distance",
        "planners/spec/astar.py",
        "(distance / 2.0) * DIRECTIONS",
        "(distance / 3.0) * DIRECTIONS",
        ASTAR_TESTS,
    ),
    # ------------------------------------------------------------------ Lazy Theta*'s line of sight
    Mutant(
        "Theta* spec: the parent taken without the line-of-sight check",
        "planners/spec/thetastar.py",
        "        if self.checker.motion_valid(self.point_of(unpack(via)), point):\n            return True",
        "        if True:\n            return True",
        THETA_TESTS,
    ),
    Mutant(
        "Theta* spec: path 1 takes the last of equals",
        "planners/spec/thetastar.py",
        "            if g < best_g:  # the first of equals: direction order",
        "            if g <= best_g:  # the first of equals: direction order",
        THETA_TESTS,
    ),
    # ------------------------------------------------------------------ the shortcut's acceptance test
    Mutant(
        "shortcut spec: a move kept when it is no shorter",
        "planners/spec/shortcut.py",
        "            if two_segments(a, there, b) < two_segments(a, points[i], b):",
        "            if two_segments(a, there, b) <= two_segments(a, points[i], b):",
        SHORTCUT_TESTS,
    ),
    Mutant(
        "shortcut spec: a merge accepted without checking its second segment",
        "planners/spec/shortcut.py",
        "if two_segments(a, top, b) < before and self.clear(a, top) and self.clear(top, b):",
        "if two_segments(a, top, b) < before and self.clear(a, top):",
        SHORTCUT_TESTS,
    ),
    # ------------------------------------------------------------------ D* Lite's keys
    Mutant(
        "D* Lite spec: km left out of the key",
        "planners/spec/dstarlite.py",
        "return ((m + self.heuristic(self.s_start, s)) + self.km, m)",
        "return ((m + self.heuristic(self.s_start, s)), m)",
        DSTAR_TESTS,
    ),
    Mutant(
        "D* Lite spec: km not grown when the robot moves",
        "planners/spec/dstarlite.py",
        "                self.km += self.heuristic(self.s_last, start)",
        "                self.km += 0.0",
        DSTAR_TESTS,
    ),
    # ------------------------------------------------------------------ the compiled core (C): the checker
    Mutant(
        "C checker: segment parameter clamped to [0, 2]",
        "csrc/sphere_checker.c",
        "t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);",
        "t = t < 0.0 ? 0.0 : (t > 2.0 ? 2.0 : t);",
        CHECKER_TESTS,
    ),
    Mutant(
        "C checker: obstacle point test not strict",
        "csrc/sphere_checker.c",
        "    return sqrt((ex * ex + ey * ey) + ez * ez) > g;\n}\n\n/* dist(segment",
        "    return sqrt((ex * ex + ey * ey) + ez * ez) >= g;\n}\n\n/* dist(segment",
        CHECKER_TESTS,
    ),
    Mutant(
        "C checker: wall test strict",
        "csrc/sphere_checker.c",
        "return sqrt((dx * dx + dy * dy) + dz * dz) <= w->wall;",
        "return sqrt((dx * dx + dy * dy) + dz * dz) < w->wall;",
        CHECKER_TESTS,
    ),
    Mutant(
        "C checker: the fast decision's band of width 0",
        "csrc/sphere_checker.c",
        "double sigma = w->margin + BAND_SCALE * size;",
        "double sigma = 0.0 * size;",
        FAST_TESTS,
    ),
    Mutant(
        "C checker: the wall's shortcut without slack",
        "csrc/sphere_checker.c",
        "return sc_wall_clearance(w, p) > reach + w->margin + BAND_SCALE * size;",
        "return sc_wall_clearance(w, p) > reach + 0.0 * size;",
        FAST_TESTS,
    ),
    Mutant(
        "C checker: the fast decision measures the ray, not the segment",
        "csrc/sphere_checker.c",
        "        lambda = pick(lambda < one, lambda, one);\n",
        "",
        FAST_TESTS,
    ),
    # ------------------------------------------------------------------ the compiled searches (C)
    Mutant(
        "C A*: a lowered key left in place in the open list",
        "csrc/lattice_astar.c",
        "        open_up(q, (size_t)where, e);",
        "        open_place(q, (size_t)where, e);",
        ASTAR_TESTS,
    ),
    Mutant(
        "C A*: the wrong slot of the neighbouring block",
        "csrc/lattice_astar.c",
        "                near = 4 * near + (v - 4 * shift);",
        "                near = 4 * near + (v - 4 * shift) % 3;",
        ASTAR_TESTS,
    ),
    Mutant(
        "C A*: the heuristic unweighted",
        "csrc/lattice_astar.c",
        "ENTRY(g_next + params->weight * h, h, counter, index * BLOCK_NODES + slot)",
        "ENTRY(g_next + h, h, counter, index * BLOCK_NODES + slot)",
        ASTAR_TESTS,
    ),
    Mutant(
        "C A*: ties on f to the node farther from the goal",
        "csrc/lattice_astar.c",
        "ENTRY(g_next + params->weight * h, h, counter, index * BLOCK_NODES + slot)",
        "ENTRY(g_next + params->weight * h, -h, counter, index * BLOCK_NODES + slot)",
        ASTAR_TESTS,
    ),
    Mutant(
        "C A*: goal test strict",
        "csrc/lattice_astar.c",
        "if (top.h <= params->convergence_radius) {",
        "if (top.h < params->convergence_radius) {",
        ASTAR_TESTS,
    ),
    Mutant(
        "C Theta*: path 1 takes the last of equals",
        "csrc/lattice_thetastar.c",
        "if (g < best_g) {  /* the first of equals: direction order */",
        "if (g <= best_g) {  /* the first of equals: direction order */",
        THETA_TESTS,
    ),
    Mutant(
        "C shortcut: string pulling stops at the nearest vertex in sight",
        "csrc/shortcut.c",
        "                reached = k;\n                break;",
        "                reached = k;",
        SHORTCUT_TESTS,
    ),
    Mutant(
        "C shortcut: the deepest ball's ties to the highest index",
        "csrc/shortcut.c",
        "(gap == best_gap && k < best)",
        "(gap == best_gap && k > best)",
        ("tests/test_core_fast_paths.py", *SHORTCUT_TESTS),
    ),
    Mutant(
        "C D* Lite: km left out of the key",
        "csrc/lattice_dstarlite.c",
        "s->start_index[2] - k)) + s->km;",
        "s->start_index[2] - k));",
        DSTAR_TESTS,
    ),
    Mutant(
        "C D* Lite: km not grown when the robot moves",
        "csrc/lattice_dstarlite.c",
        "s->km += heuristic(s, s->s_last, start);",
        "s->km += 0.0;",
        DSTAR_TESTS,
    ),
    Mutant(
        "C D* Lite: a queue entry replaced in place never moves up",
        "csrc/lattice_dstarlite.c",
        "if (i > 0 && before(&e, &s->open.items[(i - 1) / 4]))",
        "if (0)",
        DSTAR_TESTS,
    ),
    Mutant(
        "C D* Lite: a queue entry replaced in place never moves down",
        "csrc/lattice_dstarlite.c",
        "    else\n        queue_down(s, i, e);",
        "    else\n        queue_place(s, i, e);",
        DSTAR_TESTS,
    ),
    Mutant(
        "C D* Lite: the node's own id never found among its neighbours' blocks",
        "csrc/lattice_dstarlite.c",
        "return near[13] < 0 ? -1 : near[13] * BLOCK_NODES + slot;",
        "return -1;",
        DSTAR_TESTS,
    ),
    # ------------------------------------------------------------------ the metrics of a record
    Mutant(
        "metrics: length of all but the last segment",
        "toolkit/metrics.py",
        "return float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())",
        "return float(np.linalg.norm(np.diff(points, axis=0), axis=1)[:-1].sum())",
        METRIC_TESTS,
    ),
    Mutant(
        "metrics: clearance of the wall from the nearest point",
        "toolkit/metrics.py",
        "best = float(wall_distances(world, points).min())",
        "best = float(wall_distances(world, points).max())",
        METRIC_TESTS,
    ),
    Mutant(
        "metrics: obstacle clearance at the segment ends only",
        "toolkit/metrics.py",
        "best = min(best, float((segment_point_distances(p, q, centers) - radii).min()))",
        "best = min(best, float((np.linalg.norm(centers - p, axis=1) - radii).min()))",
        METRIC_TESTS,
    ),
    Mutant(
        "metrics: clearance with the rim subtracted",
        "toolkit/metrics.py",
        "best = min(best, float((segment_point_distances(p, q, centers) - radii).min()))",
        "best = min(best, float((segment_point_distances(p, q, centers) - radii - world.safety_rim).min()))",
        METRIC_TESTS,
    ),
    # ------------------------------------------------------------------ the statistics
    Mutant(
        "statistics: the Clopper-Pearson interval instead of Wilson's",
        "benchmarks/results/aggregate.py",
        'method="wilson"',
        'method="exact"',
        STATISTICS_TESTS,
    ),
    Mutant(
        "statistics: Bonferroni instead of Holm",
        "benchmarks/results/aggregate.py",
        'method="holm"',
        'method="bonferroni"',
        STATISTICS_TESTS,
    ),
    # ------------------------------------------------------------------ the speed suite's verdicts
    Mutant(
        "speed suite: as fast as VAMP counts as faster",
        "benchmarks/perf/sections/limits/vamp_headline.py",
        '"met": ratio < FASTEST_GOAL',
        '"met": ratio <= FASTEST_GOAL',
        ("tests/test_perf_vamp.py",),
    ),
    Mutant(
        "speed suite: a VAMP path failing the exact re-check is not counted",
        "benchmarks/perf/sections/limits/vamp_headline.py",
        "self.failed += 1",
        "pass",
        ("tests/test_perf_vamp.py",),
    ),
    Mutant(
        "speed suite: within 1% of the reference instead of 0.5%",
        "benchmarks/perf/sections/limits/vamp_headline.py",
        'r["length"] <= (1.0 + REFERENCE_SLACK) * reference',
        'r["length"] <= (1.0 + 2 * REFERENCE_SLACK) * reference',
        ("tests/test_perf_vamp.py",),
    ),
    Mutant(
        "speed suite: twice a logarithmic growth passes as logarithmic",
        "benchmarks/perf/sections/limits/checker_scaling.py",
        '"met": growth <= limit}',
        '"met": growth <= 2 * limit}',
        ("tests/test_perf_checker_scaling.py",),
    ),
    # ------------------------------------------------------------------ bench import's sphere cover
    Mutant(
        "import cover: voxels kept only within 0.9 of their ball's radius",
        "toolkit/importing/cover.py",
        "        near = distances <= radius\n        hits.append((_pack(cell[near])",
        "        near = distances <= radius * 0.9\n        hits.append((_pack(cell[near])",
        IMPORT_COVER_TESTS,
    ),
    Mutant(
        "import cover: a merged ball reaches its members' centres, not their surfaces",
        "toolkit/importing/cover.py",
        "    reach = np.sqrt(np.sum((centers - mean[group]) ** 2, axis=1)) + radii\n",
        "    reach = np.sqrt(np.sum((centers - mean[group]) ** 2, axis=1)) + 0 * radii\n",
        IMPORT_COVER_TESTS,
    ),
    Mutant(
        "import cover: merges accepted up to 1.5 times the resolution",
        "toolkit/importing/cover.py",
        "accept = (bounds <= resolution)",
        "accept = (bounds <= 1.5 * resolution)",
        IMPORT_COVER_TESTS,
    ),
    Mutant(
        "import cover: a cloud's voxel ball without the noise",
        "toolkit/importing/cover.py",
        "radii = (np.maximum.reduceat(distances, starts) + noise)",
        "radii = (np.maximum.reduceat(distances, starts) + 0 * noise)",
        IMPORT_COVER_TESTS,
    ),
    Mutant(
        "import: the world's spheres written smaller than the cover's",
        "toolkit/importing/assemble.py",
        '"radius": float(r)}',
        '"radius": float(r) * 0.9}',
        ("tests/test_import.py::test_paths_planned_in_an_imported_world_keep_the_rim_from_the_mesh_itself",),
    ),
)


def _apply(mutant: Mutant, root: Path) -> None:
    target = root / mutant.file
    text = target.read_text()
    if text.count(mutant.old) != 1:
        raise LookupError(f"{mutant.name}: {mutant.file} holds {text.count(mutant.old)} copies of {mutant.old!r}")
    target.write_text(text.replace(mutant.old, mutant.new))


def _lay_out(source: Path, site: Path, core: Path) -> None:
    """``source`` (a copy of the repository) as an installed package in ``site``, with the core ``core``."""
    ignore = shutil.ignore_patterns("__pycache__", "*.so")
    shutil.copytree(source / "toolkit", site / "spherebench", ignore=ignore)
    shutil.copytree(source / "planners", site / "spherebench" / "planners", ignore=ignore)
    shutil.copytree(source / "benchmarks", site / "spherebench" / "benchmarks", ignore=ignore)
    shutil.copy(core, site / "spherebench" / core.name)


def _setup_extension(setup_py: Path) -> tuple[list[str], list[str]]:
    """The compiled core's sources and compiler flags, as setup.py declares them (read, not run)."""
    tree = ast.parse(setup_py.read_text())
    flags: list[str] = []
    sources: list[str] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Assign) and any(isinstance(n, ast.Name) and n.id == "unix_flags" for n in node.targets):
            flags = ast.literal_eval(node.value)
        if isinstance(node, ast.keyword) and node.arg == "sources":
            sources = ast.literal_eval(node.value)
    if not flags or not sources:
        raise LookupError(f"{setup_py}: no unix_flags or sources= found for the compiled core")
    return sources, flags


def _build_core(source: Path, scratch: Path) -> Path:
    """The compiled core built from ``source``'s csrc/ (the mutated C), with setup.py's sources and flags."""
    sources, flags = _setup_extension(source / "setup.py")
    out = scratch / ("_core" + sysconfig.get_config_var("EXT_SUFFIX"))
    include = sysconfig.get_paths()["include"]
    subprocess.run(
        ["gcc", "-shared", "-fPIC", *flags, f"-I{include}", *sources, "-lm", "-o", str(out)],
        cwd=source,
        check=True,
        capture_output=True,
    )
    return out


def _copy_repository(scratch: Path) -> Path:
    """The sources a mutant changes and builds from: the package's folders, csrc/, worlds/, the build files."""
    source = scratch / "repo"
    source.mkdir()

    def skip(folder: str, names: list[str]) -> set[str]:
        # compiled files and caches, and the speed suite's own output
        skipped = {n for n in names if n == "__pycache__" or n.endswith(".so")}
        return skipped | ({"results"} if Path(folder).name == "perf" else set())

    for name in ("toolkit", "planners", "benchmarks", "csrc", "worlds"):
        shutil.copytree(REPO / name, source / name, symlinks=True, ignore=skip)
    for name in ("setup.py", "pyproject.toml", "README.md", "LICENSE", "MANIFEST.in"):
        shutil.copy(REPO / name, source / name)
    return source


def run_mutant(mutant: Mutant | None, core: Path) -> tuple[str, float]:
    """``killed``, ``survived`` or ``timeout`` for ``mutant`` (None: the unmutated code, which must pass)."""
    with tempfile.TemporaryDirectory(prefix="spherebench-mutant-") as folder:
        scratch = Path(folder)
        source = _copy_repository(scratch)
        if mutant is not None:
            _apply(mutant, source)
            if mutant.file.startswith("csrc/"):
                core = _build_core(source, scratch)
        _lay_out(source, scratch / "site", core)
        tests = mutant.tests if mutant is not None else tuple(sorted({t for m in MUTANTS for t in m.tests}))
        env = {**_environment(), "PYTHONPATH": str(scratch / "site")}
        if mutant is None:  # the copy, not the checkout, must be what the tests import
            where = subprocess.run(
                [sys.executable, "-c", "import spherebench.benchmarks.results.aggregate as m; print(m.__file__)"],
                env=env,
                capture_output=True,
                text=True,
                check=True,
            ).stdout.strip()
            if not where.startswith(str(scratch / "site")):
                raise RuntimeError(f"the tests would import {where}, not the mutated copy")
        started = time.monotonic()
        try:
            done = subprocess.run(
                [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *tests],
                cwd=REPO,
                env=env,
                capture_output=True,
                text=True,
                timeout=TIMEOUT_S,
            )
        except subprocess.TimeoutExpired:
            return "timeout", time.monotonic() - started
        if mutant is None and done.returncode != 0:
            sys.stderr.write(done.stdout[-4000:] + done.stderr[-2000:])  # why the unmutated code fails
        return ("killed" if done.returncode != 0 else "survived"), time.monotonic() - started


def _environment() -> dict[str, str]:
    import os

    return {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "SPHEREBENCH_PURE_PYTHON")}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m spherebench.benchmarks.perf.mutants", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("--list", action="store_true", help="list the mutants and stop")
    parser.add_argument("--only", metavar="TEXT", help="run only the mutants whose name contains TEXT")
    args = parser.parse_args(argv)
    chosen = [m for m in MUTANTS if args.only is None or args.only in m.name]
    if args.list:
        for mutant in chosen:
            print(f"{mutant.name}  ({mutant.file}){'  equivalent: ' + mutant.equivalent if mutant.equivalent else ''}")
        return 0
    for mutant in chosen:  # every mutant must still match the code before any is run
        copies = (REPO / mutant.file).read_text().count(mutant.old)
        if copies != 1:
            print(f"mutants: {mutant.name}: {mutant.file} holds {copies} copies of {mutant.old!r}", file=sys.stderr)
            return 2
    core = next((REPO / "toolkit").glob("_core*.so"), None)
    if core is None:
        print("mutants: no compiled core in toolkit/ (python -m pip install -e . first)", file=sys.stderr)
        return 2
    verdict, seconds = run_mutant(None, core)
    if verdict != "survived":
        print(f"mutants: the tests fail on the unmutated code ({verdict}); fix that first", file=sys.stderr)
        return 2
    survivors, killed, equivalent = [], 0, 0
    for n, mutant in enumerate(chosen, start=1):
        if mutant.equivalent:
            equivalent += 1
            print(f"[{n}/{len(chosen)}] equivalent  {mutant.name}: {mutant.equivalent}", flush=True)
            continue
        verdict, seconds = run_mutant(mutant, core)
        killed += verdict != "survived"
        if verdict == "survived":
            survivors.append(mutant.name)
        print(f"[{n}/{len(chosen)}] {verdict:9s} {mutant.name} ({seconds:.0f} s)", flush=True)
    scored = len(chosen) - equivalent
    print(f"\n{killed} of {scored} mutants killed ({equivalent} equivalent)")
    for name in survivors:
        print(f"survived: {name}")
    return 0 if not survivors else 1


if __name__ == "__main__":
    sys.exit(main())
