"""``bench generate FAMILY --count N --seed K --out DIR``: world files of a family, reproducibly.

The same arguments give byte-identical files on every machine; each file is
written atomically as ``DIR/<family>-<seed>-<index>.json`` and records how it
was made in its ``generator`` key (docs/families.md).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import textwrap
from pathlib import Path

from spherebench.benchmarks.present.formats import columns, write_stdout
from spherebench.benchmarks.worlds.families import FAMILIES, family, resolve_params
from spherebench.benchmarks.worlds.families.build import GenerationError, generate
from spherebench.errors import UsageError
from spherebench.files import write_atomic


def whole_number(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {text!r}")
    return value


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "generate",
        help="write world files of a family (random, clutter, narrow, trap, shell), reproducibly",
        description=textwrap.fill(
            "Write --count world files of FAMILY into --out: the same arguments give the same bytes on every "
            "machine. By default a world is kept only when a path through it is proven (found and re-checked "
            "exactly); other draws are replaced by the next from the same seed.",
            width=100,
        ),
        epilog="families and their parameters (set with --param NAME=VALUE):\n\n" + families_text(),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("family", nargs="?", metavar="FAMILY", help=f"one of {', '.join(FAMILIES)}")
    parser.add_argument("--count", type=whole_number, default=1, metavar="N", help="worlds to write (default 1)")
    parser.add_argument("--seed", type=whole_number, default=1, metavar="K", help="seed, a whole number (default 1)")
    parser.add_argument("--out", metavar="DIR", help="folder to write into (made if missing)")
    parser.add_argument(
        "--param",
        action="append",
        metavar="NAME=VALUE",
        help="set a family parameter, e.g. clearance=0.25 (repeatable; see --list)",
    )
    parser.add_argument(
        "--allow-unsolvable",
        action="store_true",
        help='keep every draw, marked "solvable": false when no path was proven',
    )
    parser.add_argument("--list", action="store_true", help="list the families (or FAMILY) with their parameters")
    parser.set_defaults(handler=main)


def family_text(name: str) -> str:
    """One family: its summary, then a table of its parameters (name, type, default, range, meaning)."""
    chosen = FAMILIES[name]
    rows = [("parameter", "type", "default", "range", "meaning")]
    for p in chosen.params:
        rows.append((p.name, p.kind.__name__, json.dumps(p.default), p.describe_range(), p.doc))
    return f"{name}: {chosen.summary}\n" + columns(rows)


def families_text(names=None) -> str:
    return "\n\n".join(family_text(name) for name in names or FAMILIES)


def main(args: argparse.Namespace) -> int:
    if args.list:
        write_stdout(families_text([family(args.family).name] if args.family else None))
        return 0
    if args.family is None:
        raise UsageError(f"generate: name a family ({', '.join(FAMILIES)}), or see them with --list")
    chosen = family(args.family)
    params = resolve_params(chosen.name, args.param)
    if args.out is None:
        raise UsageError("generate: --out DIR is required: the folder to write the worlds into")
    out = output_folder(args.out)
    unproven = 0
    try:
        for index in range(args.count):
            world = generate(chosen, params, args.seed, index, allow_unsolvable=args.allow_unsolvable)
            path = out / f"{world.name}.json"
            write_atomic(path, world.text)
            unproven += world.path is None
            sys.stdout.write(f"{path}\n")
            sys.stdout.flush()
    except GenerationError as error:
        sys.stderr.write(f"{type(error).__name__}: {error}\n")
        return 1
    if unproven:
        sys.stderr.write(f'note: {unproven} of {args.count} worlds have no proven path ("solvable": false)\n')
    return 0


def output_folder(text: str) -> Path:
    """``text`` as a writable folder, made if missing (UsageError otherwise)."""
    folder = Path(text)
    if folder.exists() and not folder.is_dir():
        raise UsageError(f"--out {folder}: is not a folder")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise UsageError(f"--out {folder}: cannot make the folder ({error.strerror})") from None
    if not os.access(folder, os.W_OK):
        raise UsageError(f"--out {folder}: not writable")
    return folder
