"""``bench export WORLD [--results FILE] --out FILE``: a world (and its paths) for other tools.

The format comes from the extension of --out:

* ``.glb``, ``.gltf``, ``.obj``, ``.stl``, ``.ply``: the 3D scene (``spherebench.mesh``);
* ``.png``, ``.svg``, ``.pdf``: the world drawn in 3D (``spherebench.plot``);
* ``.log``: the OMPL benchmark log of this world's runs (needs --results).

With --results, the solved paths of this world's runs (matched by the world's
name) are drawn in; without, the world alone.
"""

from __future__ import annotations

import argparse
import warnings
from pathlib import Path

from spherebench.benchmarks.commands import arguments as options
from spherebench.benchmarks.results import ompl_log
from spherebench.benchmarks.results.load import load_results
from spherebench.errors import SpherebenchWarning, UsageError, did_you_mean
from spherebench.files import check_writable
from spherebench.world import load_world, resolve_world

MESH_FORMATS = (".glb", ".gltf", ".obj", ".stl", ".ply")
PICTURE_FORMATS = (".png", ".svg", ".pdf")
LOG_FORMATS = (".log",)


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "export",
        help="write a world and its paths as a mesh, a picture or an OMPL log",
        description="Write WORLD (and, with --results, the paths its runs found) in the format --out's "
        "extension names: "
        + ", ".join(MESH_FORMATS)
        + " (3D scene), "
        + ", ".join(PICTURE_FORMATS)
        + " (picture), .log (OMPL benchmark log, needs --results).",
    )
    parser.add_argument(
        "world", metavar="WORLD", help="world file (JSON, see docs/world-format.md) or a bundled world's name"
    )
    parser.add_argument("--results", metavar="FILE", help="results file from bench run --json: draw its paths")
    parser.add_argument("--out", metavar="FILE", required=True, help="file to write; its extension picks the format")
    parser.add_argument(
        "--size",
        metavar="WxH",
        default=None,
        help="pictures: size in pixels, e.g. 1200x1000 (the default, at 150 dpi)",
    )
    parser.add_argument(
        "--rim-shells",
        action="store_true",
        help="meshes: also show each obstacle grown by the safety rim (translucent)",
    )
    parser.add_argument(
        "--tube-radius",
        type=options.positive_float,
        default=None,
        metavar="LENGTH",
        help="meshes: radius of the path tubes (default 1%% of the arena radius: a box's is half its diagonal)",
    )
    parser.add_argument(
        "--source-mesh",
        metavar="FILE",
        default=None,
        help="pictures and meshes: also draw the mesh an imported world was made from (bench import), the "
        "picture's left panel; warns when its SHA-256 is not the one the world's source records",
    )
    parser.set_defaults(handler=main)


def source_mesh(path: str, world):
    """The triangles of the mesh in ``path`` (UsageError for a point cloud); a warning when it is not the file
    the world's ``source`` record names (by SHA-256)."""
    from spherebench.importing.sources import read_source

    source = read_source(path)
    if source.triangles is None:
        raise UsageError(f"--source-mesh {path}: a point cloud, not a mesh")
    recorded = (world.source or {}).get("sha256")
    if recorded is None:
        message = f"--source-mesh {path}: the world {world.name!r} records no source (it was not made by bench import)"
        warnings.warn(SpherebenchWarning(message), stacklevel=2)
    elif recorded != source.sha256:
        warnings.warn(
            SpherebenchWarning(
                f"--source-mesh {path}: not the file world {world.name!r} was imported from (its SHA-256 differs "
                f"from the one the world records, of {world.source['file']})"
            ),
            stacklevel=2,
        )
    return source.triangles


def main(args: argparse.Namespace) -> int:
    suffix = Path(args.out).suffix.lower()
    known = MESH_FORMATS + PICTURE_FORMATS + LOG_FORMATS
    if suffix not in known:
        raise UsageError(
            f"--out {args.out}: unknown format {suffix or '(no extension)'!r}{did_you_mean(suffix, known)}; "
            f"use one of {', '.join(known)}"
        )
    if suffix in LOG_FORMATS and not args.results:
        raise UsageError(f"--out {args.out}: an OMPL log is made of runs; give them with --results FILE")
    size = None
    if args.size is not None:
        if suffix not in PICTURE_FORMATS:
            raise UsageError(f"--size: only for a picture ({', '.join(PICTURE_FORMATS)}), not {suffix}")
        from spherebench.plot import parse_size

        size = parse_size(args.size)
    world = load_world(resolve_world(args.world))
    check_writable(args.out, "--out")
    records: list[dict] = []
    results = None
    if args.results:
        results = load_results(args.results)
        records = results.runs_of(world.name)
        if not records:
            names = sorted({r["world"] for r in results.runs})
            raise UsageError(
                f"{args.results}: no runs of world {world.name!r}{did_you_mean(world.name, names)} "
                f"(it has runs of: {', '.join(names) or 'none'})"
            )

    source = None
    if args.source_mesh is not None:
        if suffix in LOG_FORMATS:
            raise UsageError("--source-mesh: only for a picture or a mesh, not an OMPL log")
        source = source_mesh(args.source_mesh, world)
    if suffix in MESH_FORMATS:
        from spherebench.mesh import write_mesh

        write_mesh(
            args.out, world, records, rim_shells=args.rim_shells, tube_radius=args.tube_radius, source_triangles=source
        )
    elif suffix in PICTURE_FORMATS:
        from spherebench.plot import write_world_picture

        name = Path(args.source_mesh).name if args.source_mesh else "source mesh"
        write_world_picture(args.out, world, records, size=size, source_triangles=source, source_name=name)
    else:
        assert results is not None  # refused above: an OMPL log needs --results
        ompl_log.write_benchmark_log(args.out, results.document, world.name)
    return 0
