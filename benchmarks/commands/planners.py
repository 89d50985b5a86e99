"""``bench planners [NAME...]``: every registered planner, its capabilities and parameters."""

from __future__ import annotations

import argparse
import json
from typing import Any

from spherebench.benchmarks.present.formats import columns, write_stdout
from spherebench.errors import UsageError, did_you_mean
from spherebench.planner import make_planner, planner_names


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "planners",
        help="list the planners, their capabilities and parameters",
        description="List each registered planner: asymptotically optimal or not, anytime or not, whether the "
        "same seed gives the same path, and its parameters with defaults and ranges "
        '(set them with bench run --param PLANNER.NAME=VALUE or a world file\'s "planners" key).',
    )
    parser.add_argument("names", nargs="*", metavar="NAME", help="planners to describe (default: all)")
    parser.add_argument("--json", action="store_true", help="print the description as JSON")
    parser.set_defaults(handler=main)


def describe(name: str) -> dict[str, Any]:
    """What ``bench planners`` says about one planner, as plain data."""
    planner = make_planner(name)
    info = getattr(planner, "info", None)
    return {
        "name": name,
        "implementation": f"ompl.geometric.{info.class_name}" if info is not None else type(planner).__module__,
        "summary": info.summary if info is not None else (type(planner).__doc__ or "").strip().splitlines()[0],
        "asymptotically_optimal": bool(planner.asymptotically_optimal),
        "anytime": bool(planner.anytime),
        "reproducible": planner.reproducible,
        "params": [
            {
                "name": spec.name,
                "type": spec.kind.__name__,
                "default": spec.default,
                "range": spec.describe_range(),
                "doc": spec.doc,
            }
            for spec in planner.PARAMS
        ],
    }


def planner_table(descriptions: list[dict[str, Any]]) -> str:
    """The overview: one row per planner."""
    rows = [("planner", "implementation", "asympt. optimal", "anytime", "same seed, same path")]
    for d in descriptions:
        rows.append(
            (d["name"], d["implementation"], _yes(d["asymptotically_optimal"]), _yes(d["anytime"]), d["reproducible"])
        )
    return columns(rows)


def parameter_table(description: dict[str, Any]) -> str:
    """One planner's parameters: name, type, default, range, meaning."""
    rows = [("parameter", "type", "default", "range", "meaning")]
    for p in description["params"]:
        default = "auto" if p["default"] is None else json.dumps(p["default"])
        rows.append((p["name"], p["type"], default, p["range"], p["doc"]))
    return columns(rows)


def main(args: argparse.Namespace) -> int:
    known = planner_names()
    names = args.names or known
    for name in names:
        if name not in known:
            raise UsageError(f"unknown planner {name!r}{did_you_mean(name, known)}; known planners: {', '.join(known)}")
    descriptions = [describe(name) for name in names]
    if args.json:
        write_stdout(json.dumps(descriptions, indent=1))
        return 0
    parts = [planner_table(descriptions)]
    for d in descriptions:
        parts.append(f"{d['name']}: {d['summary']}\n" + (parameter_table(d) if d["params"] else "(no parameters)"))
    write_stdout("\n\n".join(parts))
    return 0


def _yes(flag: bool) -> str:
    return "yes" if flag else "no"
