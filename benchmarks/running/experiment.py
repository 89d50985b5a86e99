"""Experiment files: ``bench run experiment.toml`` (docs/experiments.md).

An experiment file (TOML, read with Python's ``tomllib``) holds everything a
``bench run`` command line does: the worlds (files, folders, bundled names, or
a family to generate with a count and a seed), the configurations and sweeps,
runs, seed, time limit, iterations, objective, jobs or a scheduler, and the
outputs.  ``read_experiment`` checks every key the way a world file is checked
(one line naming the file and the key; an unknown key lists the allowed ones)
and turns the file into the options ``bench run`` works from
(``ExperimentOptions``).  Relative paths are relative to the file's folder.

Every results file records the experiment as run (``recorded``): the
settings, every configuration with its parameters (sweeps expanded), and the
worlds by name and file; the worlds themselves are embedded in the results
file.  ``bench run RESULTS.json`` runs that experiment again
(``from_results``), on the embedded worlds, so it reproduces it even when the
world files have changed or were generated.
"""

from __future__ import annotations

import json
import math
import tomllib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from spherebench.benchmarks.running.configs import check_params, checked_config, sweep_configs
from spherebench.benchmarks.running.specs import Config, WorldEntry
from spherebench.errors import SpherebenchError, UsageError
from spherebench.world import world_from_dict

EXPERIMENT_FORMAT = "spherebench-experiment/1"
# (family, count, seed, params) -> the generated worlds
WorldMaker = Callable[[str, int, int, dict[str, Any]], list[WorldEntry]]
# bench run's options an experiment sets (by argparse dest); the others (--quiet, --resume) stay on the command line
SETTINGS = (
    "runs",
    "seed",
    "time_limit",
    "iterations",
    "objective",
    "jobs",
    "scheduler",
    "simplify",
    "smooth",
    "sensing",
)
TOP_KEYS = ("worlds", "families", "planners", "configs", "sweep", "params", *SETTINGS, "outputs")
FAMILY_KEYS = ("family", "count", "seed", "params")
CONFIG_KEYS = ("planner", "params")
# output key -> bench run's option
OUTPUT_KEYS = {
    "json": "--json",
    "csv": "--csv",
    "report": "--report",
    "plot": "--plot",
    "mesh": "--mesh",
    "ompl_log": "--ompl-log",
}


@dataclass
class ExperimentOptions:
    """What an experiment gives ``bench run``: option values by argparse dest, and what options cannot say."""

    source: str
    values: dict[str, Any] = field(default_factory=dict)  # runs, seed, ..., json, csv, ... (argparse dests)
    worlds: list[str] = field(default_factory=list)  # files, folders and bundled names, resolved
    entries: list[WorldEntry] = field(default_factory=list)  # worlds generated or embedded
    planners: list[str] | None = None
    defined: list[Config] = field(default_factory=list)
    swept: list[Config] = field(default_factory=list)
    overrides: dict[str, dict[str, Any]] = field(default_factory=dict)


def is_experiment_argument(arguments: list[str]) -> bool:
    """Whether ``bench run``'s arguments name an experiment: one ``.toml`` file, or one results file."""
    return len(arguments) == 1 and (arguments[0].endswith(".toml") or _is_results_file(arguments[0]))


def _is_results_file(argument: str) -> bool:
    path = Path(argument)
    if path.suffix != ".json" or not path.is_file():
        return False
    try:
        head = path.read_text(encoding="utf-8")[:200]
    except (OSError, UnicodeDecodeError):
        return False
    return '"format": "spherebench-results/1"' in head


def load(argument: str, generate: WorldMaker | None = None) -> ExperimentOptions:
    """The experiment an argument names (``read_experiment`` or ``from_results``)."""
    return from_results(argument) if argument.endswith(".json") else read_experiment(argument, generate)


# --------------------------------------------------------------------------- reading an experiment file


def read_experiment(path: str | Path, generate: WorldMaker | None = None) -> ExperimentOptions:
    """Read and check the experiment file ``path`` (UsageError naming the file and the key otherwise).

    ``generate(family, count, seed, params)`` makes the worlds of a ``[[families]]`` table (``bench
    run`` passes the families of ``spherebench.benchmarks.worlds``, which this layer may not import).
    """
    source = str(path)
    try:
        text = Path(path).read_bytes().decode("utf-8")
    except FileNotFoundError:
        raise UsageError(f"{source}: no such experiment file") from None
    except (OSError, UnicodeDecodeError) as error:
        raise UsageError(f"{source}: cannot read the experiment file ({error})") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise UsageError(f"{source}: not valid TOML: {error}") from None
    base = Path(path).resolve().parent
    where = _Where(source)
    where.keys(data, TOP_KEYS, "")
    options = ExperimentOptions(source=source)
    values = options.values
    values["runs"] = where.whole(data, "runs", 10)
    values["seed"] = where.whole(data, "seed", 1)
    values["time_limit"] = where.number(data, "time_limit", 1.0)
    values["iterations"] = where.whole(data, "iterations", None)
    values["objective"] = where.choice(data, "objective", ("length", "clearance"))
    values["jobs"] = where.whole(data, "jobs", 1)
    values["scheduler"] = where.text(data, "scheduler")
    values["simplify"] = where.flag(data, "simplify")
    values["smooth"] = where.flag(data, "smooth")
    values["sensing"] = where.number(data, "sensing", None)
    outputs = where.table(data, "outputs")
    where.keys(outputs, tuple(OUTPUT_KEYS), "outputs.")
    for key in OUTPUT_KEYS:
        value = where.text(outputs, key, prefix="outputs.")
        values[key] = None if value is None else str(base / value)
    for item in where.texts(data, "worlds"):
        candidate = base / item
        options.worlds.append(str(candidate) if candidate.exists() else item)
    families = data.get("families", [])
    if not isinstance(families, list) or not all(isinstance(f, dict) for f in families):
        raise UsageError(f"{source}: families: must be a list of tables ([[families]])")
    for index, table in enumerate(families):
        options.entries += _generate(where, table, f"families[{index}].", generate)
    if not options.worlds and not options.entries:
        raise UsageError(f"{source}: worlds: no world named (give worlds = [...] or a [[families]] table)")
    planners = data.get("planners")
    if planners is not None:
        options.planners = where.texts(data, "planners")
    for name, table in where.table(data, "configs").items():
        if not isinstance(table, dict):
            raise UsageError(f"{source}: configs.{name}: must be a table with planner and params")
        where.keys(table, CONFIG_KEYS, f"configs.{name}.")
        planner = where.text(table, "planner", prefix=f"configs.{name}.")
        if planner is None:
            raise UsageError(f"{source}: configs.{name}.planner: missing (the registered planner to run)")
        params = where.table(table, "params", prefix=f"configs.{name}.")
        options.defined.append(checked_config(Config(name, planner, dict(params)), f"{source}: configs"))
    sweeps = []
    for planner, table in where.table(data, "sweep").items():
        if not isinstance(table, dict):
            raise UsageError(f"{source}: sweep.{planner}: must be a table of KEY = [values]")
        for key, listed in table.items():
            if not isinstance(listed, list) or not listed or any(isinstance(v, (list, dict)) for v in listed):
                raise UsageError(f"{source}: sweep.{planner}.{key}: must be a non-empty list of values")
            texts = [_text_of(v) for v in listed]
            if len(set(texts)) != len(texts):
                raise UsageError(f"{source}: sweep.{planner}.{key}: a value is given twice")
            sweeps.append((planner, key, list(zip(texts, listed))))
    options.swept = sweep_configs(sweeps, source=f"{source}: sweep")
    for planner, table in where.table(data, "params").items():
        if not isinstance(table, dict):
            raise UsageError(f"{source}: params.{planner}: must be a table of NAME = value")
        options.overrides[planner] = dict(check_params(planner, dict(table), f"{source}: params.{planner}"))
    return options


def _text_of(value: Any) -> str:
    """A value as a configuration's name shows it: text as written, numbers and booleans as in TOML."""
    if isinstance(value, str):
        return value
    return json.dumps(value)


class _Where:
    """Typed look-ups in one experiment file's tables, refusing with the file and the key."""

    def __init__(self, source: str):
        self.source = source

    def fail(self, key: str, message: str):
        raise UsageError(f"{self.source}: {key}: {message}")

    def keys(self, table: dict, allowed: tuple[str, ...], prefix: str) -> None:
        for key in table:
            if key not in allowed:
                self.fail(f"{prefix}{key}", f"unknown key; the keys allowed here are {', '.join(allowed)}")

    def table(self, data: dict, key: str, prefix: str = "") -> dict:
        value = data.get(key, {})
        if not isinstance(value, dict):
            self.fail(prefix + key, f"must be a table, got {value!r}")
        return value

    def whole(self, data: dict, key: str, default: int | None, prefix: str = "", low: int = 1) -> int | None:
        value = data.get(key, default)
        if value is None:
            return None
        if not isinstance(value, int) or isinstance(value, bool) or value < low:
            self.fail(prefix + key, f"must be a whole number >= {low}, got {value!r}")
        return value

    def number(self, data: dict, key: str, default: float | None) -> float | None:
        value = data.get(key, default)
        if value is None:
            return None
        if not isinstance(value, (int, float)) or isinstance(value, bool) or not (0 < value < math.inf):
            self.fail(key, f"must be a finite number > 0, got {value!r}")
        return float(value)

    def choice(self, data: dict, key: str, choices: tuple[str, ...]) -> str | None:
        value = data.get(key)
        if value is not None and value not in choices:
            self.fail(key, f"must be one of {', '.join(choices)}, got {value!r}")
        return value

    def text(self, data: dict, key: str, prefix: str = "") -> str | None:
        value = data.get(key)
        if value is not None and (not isinstance(value, str) or not value.strip()):
            self.fail(prefix + key, f"must be a non-empty string, got {value!r}")
        return value

    def flag(self, data: dict, key: str) -> bool:
        value = data.get(key, False)
        if not isinstance(value, bool):
            self.fail(key, f"must be true or false, got {value!r}")
        return value

    def texts(self, data: dict, key: str) -> list[str]:
        value = data.get(key, [])
        if not isinstance(value, list) or not all(isinstance(v, str) and v.strip() for v in value):
            self.fail(key, f"must be a list of non-empty strings, got {value!r}")
        return value


def _generate(where: _Where, table: dict, prefix: str, generate: WorldMaker | None) -> list[WorldEntry]:
    """The worlds of one ``[[families]]`` table, made by ``generate`` (as ``bench generate`` would)."""
    where.keys(table, FAMILY_KEYS, prefix)
    name = where.text(table, "family", prefix)
    if name is None:
        where.fail(prefix + "family", "missing (one of bench generate's families)")
    count = where.whole(table, "count", 1, prefix)
    seed = where.whole(table, "seed", 1, prefix, low=0)
    params = where.table(table, "params", prefix)
    if generate is None:
        where.fail(prefix + "family", "no world generator given (generate=...)")
    assert generate is not None
    try:
        return generate(str(name), int(count or 0), int(seed or 0), dict(params))
    except UsageError as error:
        raise UsageError(f"{where.source}: {prefix}{error}") from None


# --------------------------------------------------------------------------- the experiment as run


def recorded(
    request_settings: dict[str, Any],
    configs: list[Config],
    overrides: dict[str, dict[str, Any]],
    worlds: list[WorldEntry],
    outputs: dict[str, str | None],
    *,
    objective: str | None,
    scheduler: str | None,
    source: str | None,
) -> dict[str, Any]:
    """The experiment as run, for the results file: ``from_results`` runs it again."""
    return {
        "format": EXPERIMENT_FORMAT,
        "source": source,
        "runs": request_settings["runs"],
        "seed": request_settings["seed"],
        "time_limit": request_settings["time_limit_s"],
        "iterations": request_settings["iterations"],
        "objective": objective,  # None: each planner's own (not "length": that would set it in their params)
        "jobs": request_settings["jobs"],
        "scheduler": scheduler,
        "simplify": request_settings["simplify"] is not None,
        "smooth": bool((request_settings["simplify"] or {}).get("smooth")),
        "sensing": request_settings["sensing_radius"],
        "planners": [c.name for c in configs],
        "configs": {c.name: {"planner": c.planner, "params": dict(c.params)} for c in configs},
        "params": {planner: dict(values) for planner, values in overrides.items()},
        "worlds": [{"name": e.world.name, "file": e.file} for e in worlds],
        "outputs": {key: value for key, value in outputs.items() if value is not None},
    }


def from_results(path: str) -> ExperimentOptions:
    """The experiment a results file records, on the worlds it embeds (its outputs are not reused:
    the file being read would be overwritten; name new ones on the command line)."""
    try:
        document = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, ValueError) as error:
        raise UsageError(f"{path}: not a readable results file ({error})") from None
    experiment = document.get("experiment")
    if not isinstance(experiment, dict) or experiment.get("format") != EXPERIMENT_FORMAT:
        raise UsageError(f"{path}: records no experiment (written before experiments were recorded); rerun it by hand")
    options = ExperimentOptions(source=path)
    try:
        options.values = {
            "runs": experiment["runs"],
            "seed": experiment["seed"],
            "time_limit": experiment["time_limit"],
            "iterations": experiment["iterations"],
            "objective": experiment["objective"],
            "jobs": experiment["jobs"],
            "scheduler": experiment["scheduler"],
            "simplify": experiment["simplify"],
            "smooth": experiment["smooth"],
            "sensing": experiment["sensing"],
        }
        for entry in document["worlds"]:
            world = world_from_dict(entry["data"], source=f"{path}: worlds", check_points=False)
            options.entries.append(WorldEntry(world, entry.get("file")))
        options.planners = list(experiment["planners"])
        configs = experiment["configs"]
        options.defined = [
            Config(name, configs[name]["planner"], dict(configs[name]["params"]))
            for name in options.planners
            if configs[name]["params"] or configs[name]["planner"] != name
        ]
        options.overrides = {p: dict(v) for p, v in experiment["params"].items()}
    except (KeyError, TypeError) as error:
        raise UsageError(f"{path}: experiment: malformed ({error!r} missing or wrong)") from None
    except SpherebenchError as error:
        raise UsageError(str(error)) from None
    return options
