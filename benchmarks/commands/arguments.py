"""Option parsing shared by the ``bench`` subcommands: planner lists, parameters, worlds."""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from spherebench.benchmarks.running.specs import Config, WorldEntry, planner_params
from spherebench.errors import ParameterError, UsageError, WorldError, did_you_mean
from spherebench.planner import Problem, make_planner, planner_names
from spherebench.world import load_world, resolve_world


def positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (value > 0 and value < float("inf")):
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got {text!r}")
    return value


def non_negative_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (value >= 0 and math.isfinite(value)):
        raise argparse.ArgumentTypeError(f"must be a finite number >= 0, got {text!r}")
    return value


def positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {text!r}")
    return value


def parse_param_overrides(items: list[str] | None) -> dict[str, dict[str, Any]]:
    """``--param PLANNER.NAME=VALUE`` items into {planner: {name: value}}.

    VALUE is read as JSON when it parses (numbers, true/false), else as text.  The
    same parameter given twice with different values is a UsageError: one run
    cannot use both (a sweep or named configurations can).
    """
    overrides: dict[str, dict[str, Any]] = {}
    for item in items or []:
        head, sep, raw = item.partition("=")
        planner, dot, name = head.partition(".")
        if not sep or not dot or not planner or not name:
            raise UsageError(f"--param {item!r}: expected PLANNER.NAME=VALUE, e.g. astar.step=0.25")
        try:
            value = json.loads(raw)
        except ValueError:
            value = raw
        given = overrides.setdefault(planner, {})
        if name in given and given[name] != value:
            raise UsageError(
                f"--param {planner}.{name}: given twice ({given[name]!r} and {value!r}); to run both, "
                f"sweep it (--sweep {planner}.{name}=V1,V2) or name configurations (--config NAME={planner}:{name}=V)"
            )
        given[name] = value
    return overrides


def check_planner_params(
    worlds: list[WorldEntry], planners: Sequence[str | Config], overrides: dict[str, dict[str, Any]]
) -> None:
    """Refuse unknown planners or bad parameters (from files, options or configurations) before any run."""
    for name in overrides:
        if name not in planner_names():
            raise UsageError(
                f"--param: unknown planner {name!r}{did_you_mean(name, planner_names())}; "
                f"known planners: {', '.join(planner_names())}"
            )
        try:
            make_planner(name, **overrides[name]).get_params()  # checked even for a planner not run
        except ParameterError as error:
            raise UsageError(f"--param: {error}") from None
    for entry in worlds:
        for name in entry.world.planners:
            if name not in planner_names():
                raise UsageError(
                    f"{entry.file}: planners: unknown planner {name!r}{did_you_mean(name, planner_names())}; "
                    f"known planners: {', '.join(planner_names())}"
                )
        for item in planners:
            config = item if isinstance(item, Config) else Config(item, item)
            params = planner_params(entry.world, config, overrides)
            try:
                make_planner(config.planner, **params).check_problem(Problem(entry.world))
            except ParameterError as error:
                if config.params:
                    source = f"--config {config.name}"
                elif config.planner in overrides:
                    source = "--param"
                else:
                    source = (entry.file or entry.world.name) if config.planner in entry.world.planners else "--param"
                raise UsageError(f"{source}: {error}") from None


def world_arguments(arguments: list[str]) -> list[str]:
    """The arguments with each directory replaced by its world files (``*.json``, sorted by name)."""
    expanded = []
    for argument in arguments:
        folder = Path(argument)
        if folder.is_dir():
            files = sorted(str(path) for path in folder.glob("*.json") if path.is_file())
            if not files:
                raise WorldError(f"{argument}: a folder with no world files (*.json) in it")
            expanded.extend(files)
        else:
            expanded.append(argument)
    return expanded


def load_worlds(paths: list[str]) -> list[WorldEntry]:
    """Load every world file, folder of world files or bundled world (WorldError on the first bad one).

    Names must be unique: results are keyed by them.
    """
    entries = []
    for argument in world_arguments(paths):
        path = resolve_world(argument)
        entries.append(WorldEntry(load_world(path), argument if str(path) == argument else str(path)))
    return unique_names(entries)


def unique_names(entries: list[WorldEntry]) -> list[WorldEntry]:
    """``entries`` if no two worlds share a name (UsageError otherwise): results are keyed by them."""
    seen: dict[str, str | None] = {}
    for entry in entries:
        if entry.world.name in seen:
            raise UsageError(
                f"{entry.file or entry.world.name}: world name {entry.world.name!r} is also the name of "
                f"{seen[entry.world.name] or 'a generated world'}; "
                'results are keyed by name, so give one of them another "name"'
            )
        seen[entry.world.name] = entry.file
    return entries
