"""``bench worlds``: the worlds installed with the package, usable by name in ``bench run``."""

from __future__ import annotations

import argparse

from spherebench.benchmarks.present.formats import columns, write_stdout
from spherebench.world import bundled_worlds, bundled_worlds_dir, load_world


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "worlds",
        help="list the bundled worlds (bench run NAME runs one)",
        description="List the worlds installed with Spherebench: bench run NAME uses one when no file NAME exists.",
    )
    parser.set_defaults(handler=main)


def world_table() -> str:
    """One row per bundled world (name, description, obstacles, safety rim), then their folder."""
    rows: list[tuple[str, str, int | str, str]] = [("name", "description", "obstacles", "rim")]
    for name, path in bundled_worlds().items():
        world = load_world(path)
        text = world.description if len(world.description) <= 72 else world.description[:71] + "…"
        rows.append((name, text, len(world.obstacles), f"{world.safety_rim:g}"))
    return columns(rows, left=2) + f"\n\nfiles in {bundled_worlds_dir()}"


def main(args: argparse.Namespace) -> int:
    write_stdout(world_table())
    return 0
