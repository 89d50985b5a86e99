"""``bench run``'s extra outputs: a mesh (--mesh), a picture (--plot), OMPL logs (--ompl-log).

All of them are checked (format known from the extension, folder writable)
before the first run, and written from the same records as the results file.

A mesh and an OMPL log describe one world each.  With several worlds, each
world gets its own file, named after it: ``--mesh out.glb`` on worlds
``single`` and ``crowded`` writes ``out-single.glb`` and ``out-crowded.glb``.
The picture holds every world (one row each) in one file.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path
from typing import Any

from spherebench.benchmarks.results import ompl_log
from spherebench.errors import UsageError
from spherebench.files import check_writable
from spherebench.world import World


@dataclass(frozen=True)
class OutputPlan:
    """Where each extra output goes: per world for meshes and logs, one file for the picture."""

    meshes: dict[str, Path] = field(default_factory=dict)
    picture: Path | None = None
    ompl_logs: dict[str, Path] = field(default_factory=dict)
    picture_size: tuple[int, int] | None = None  # --plot-size, in pixels (None: the default)

    def derived(self) -> list[Path]:
        """Files whose names were made from a world's name (worth telling the user)."""
        paths: list[Path] = []
        for per_world in (self.meshes, self.ompl_logs):
            if len(per_world) > 1:
                paths.extend(per_world.values())
        return paths


def add_arguments(parser) -> None:
    parser.add_argument(
        "--mesh",
        metavar="FILE",
        help="write the world with every solved path as a 3D scene: .glb, .gltf, .obj, .stl "
        "or .ply (several worlds: one file each, FILE-WORLD.EXT)",
    )
    parser.add_argument(
        "--plot", metavar="FILE", help="draw the worlds, paths and per-planner box plots: .png, .svg or .pdf"
    )
    parser.add_argument(
        "--plot-size",
        metavar="WxH",
        default=None,
        help="with --plot: its size in pixels, e.g. 1800x1000 (default: 1800x1000 per world at 150 dpi, "
        "wider for many planners)",
    )
    parser.add_argument(
        "--ompl-log",
        metavar="FILE",
        help="write an OMPL benchmark log (for ompl_benchmark_statistics and Planner Arena; "
        "several worlds: one file each, FILE-WORLD.EXT)",
    )


def file_safe(name: str) -> str:
    """A world name as part of a file name.

    >>> file_safe("my world/2")
    'my_world_2'
    """
    return re.sub(r"[^A-Za-z0-9._-]+", "_", name).strip("_") or "world"


def per_world_paths(path: str | Path, world_names: list[str]) -> dict[str, Path]:
    """``path`` itself for one world; ``STEM-WORLD.SUFFIX`` for each of several."""
    path = Path(path)
    if len(world_names) == 1:
        return {world_names[0]: path}
    return {name: path.with_name(f"{path.stem}-{file_safe(name)}{path.suffix}") for name in world_names}


def plan_outputs(
    *,
    mesh: str | None,
    picture: str | None,
    log: str | None,
    world_names: list[str],
    picture_size: str | None = None,
) -> OutputPlan:
    """Check every requested output now (UsageError) and say where each goes."""
    # imported here: trimesh and matplotlib cost a second to import, and most runs ask for neither
    meshes: dict[str, Path] = {}
    if mesh:
        from spherebench.mesh import mesh_format

        mesh_format(mesh, "--mesh")
        meshes = per_world_paths(mesh, world_names)
    size = None
    if picture_size is not None and not picture:
        raise UsageError("--plot-size: only with --plot FILE")
    if picture:
        from spherebench.plot import parse_size, plot_format

        plot_format(picture, "--plot")
        size = parse_size(picture_size, "--plot-size") if picture_size is not None else None
        check_writable(picture, "--plot")
    logs = per_world_paths(log, world_names) if log else {}
    for flag, paths in (("--mesh", meshes), ("--ompl-log", logs)):
        for target in paths.values():
            check_writable(target, flag)
    targets = list(meshes.values()) + ([Path(picture)] if picture else []) + list(logs.values())
    if len(set(map(str, targets))) != len(targets):
        raise UsageError("--mesh, --plot and --ompl-log must name different files")
    return OutputPlan(meshes=meshes, picture=Path(picture) if picture else None, ompl_logs=logs, picture_size=size)


def write_outputs(
    plan: OutputPlan,
    document: dict[str, Any],
    worlds: list[World],
    *,
    started: datetime | None = None,
    total_time_s: float | None = None,
) -> None:
    """Write every planned output from the results ``document`` (each file atomically)."""
    records = document["runs"]
    by_name = {w.name: w for w in worlds}
    if plan.meshes:
        from spherebench.mesh import write_mesh

        for name, target in plan.meshes.items():
            write_mesh(target, by_name[name], [r for r in records if r["world"] == name])
    if plan.picture is not None:
        from spherebench.benchmarks.results import aggregate  # heavy: scipy, for the plot's bands and intervals
        from spherebench.benchmarks.results.load import Results
        from spherebench.plot import write_benchmark_plot

        summaries = aggregate.plot_summaries(aggregate.prepare([Results(document, worlds, "this run")]))
        write_benchmark_plot(plan.picture, worlds, records, size=plan.picture_size, summaries=summaries)
    for name, target in plan.ompl_logs.items():
        ompl_log.write_benchmark_log(target, document, name, started=started, total_time_s=total_time_s)
