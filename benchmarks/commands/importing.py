"""``bench import FILE --out WORLD --start X,Y,Z --goal X,Y,Z``: a mesh or point cloud made a sphere world.

The obstacles are a sphere cover of the geometry with a proven bound (``spherebench.importing``,
docs/import.md): every point of the geometry is inside a sphere, every point of a sphere is within the
resolution of the geometry.  Prints what it measured; writes the world atomically.
"""

from __future__ import annotations

import argparse
import json
import math

from spherebench.benchmarks.commands import arguments as options
from spherebench.files import check_writable, write_atomic
from spherebench.importing.assemble import ARENAS, import_world
from spherebench.importing.sources import formats


def point(text: str) -> list[float]:
    """``X,Y,Z`` into three finite numbers."""
    words = text.split(",")
    try:
        values = [float(w) for w in words]
    except ValueError:
        values = []
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"expected three finite numbers X,Y,Z, e.g. 1,0,2.5, got {text!r}")
    return values


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "import",
        help="make a sphere world from a triangle mesh or a point cloud",
        description="Cover the mesh or point cloud in FILE with spheres (every point of it inside a sphere, "
        "every point of a sphere within --resolution of it) and write the world to --out. Reads "
        + ", ".join(formats())
        + " (docs/import.md).",
    )
    parser.add_argument("file", metavar="FILE", help="the mesh or point cloud")
    parser.add_argument("--out", metavar="WORLD", required=True, help="the world file to write (JSON)")
    parser.add_argument("--start", type=point, required=True, metavar="X,Y,Z", help="the start point")
    parser.add_argument("--goal", type=point, required=True, metavar="X,Y,Z", help="the goal point")
    parser.add_argument(
        "--resolution",
        type=options.positive_float,
        default=None,
        metavar="E",
        help="no point of a sphere is farther than E from the geometry (default: 2%% of its largest side)",
    )
    parser.add_argument(
        "--safety-rim",
        type=options.non_negative_float,
        default=0.0,
        metavar="R",
        help="the world's safety rim (default 0)",
    )
    parser.add_argument(
        "--arena",
        choices=ARENAS,
        default="box",
        help="box: the geometry's bounding box plus --margin (the default); ball: its enclosing ball plus --margin",
    )
    parser.add_argument(
        "--margin",
        type=options.non_negative_float,
        default=None,
        metavar="M",
        help="room around the geometry in the arena (default: 10%% of its largest side)",
    )
    parser.add_argument(
        "--noise",
        type=options.non_negative_float,
        default=0.0,
        metavar="S",
        help="point clouds: each point stands for a ball of radius S (the sensor's noise; default 0)",
    )
    parser.add_argument("--name", default=None, help="the world's name (default: FILE's name without extension)")
    parser.set_defaults(handler=main)


def main(args: argparse.Namespace) -> int:
    check_writable(args.out, "--out")
    world, report = import_world(
        args.file,
        start=args.start,
        goal=args.goal,
        resolution=args.resolution,
        safety_rim=args.safety_rim,
        arena=args.arena,
        margin=args.margin,
        noise=args.noise,
        name=args.name,
    )
    write_atomic(args.out, json.dumps(world, indent=1) + "\n")
    for line in report.lines():
        print(line)
    print(f"wrote {args.out}")
    return 0
