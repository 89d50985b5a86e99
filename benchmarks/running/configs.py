"""Named configurations: ``--config NAME=PLANNER[:KEY=VALUE,...]``, ``--sweep PLANNER.KEY=V1,V2,...``.

A configuration is a name for a registered planner with parameters of its own
(``specs.Config``), so one planner can be benchmarked several times with
different parameters, as OMPL's Benchmark allows.  A plain planner name is its
own configuration.  A sweep expands into one configuration per value (per
combination of values, when one planner is swept over several keys), named
``PLANNER[KEY=VALUE]`` (``PLANNER[KEY=VALUE,KEY2=VALUE2]``).

The parsing here is shared by ``bench run`` and experiment files
(``spherebench.benchmarks.running.experiment``); every problem is a
``UsageError`` naming where it came from.

>>> parse_config("fine=astar:step=0.25")
Config(name='fine', planner='astar', params={'step': 0.25})
>>> [c.name for c in sweep_configs([("rrtstar", "range", [("0.5", 0.5), ("1", 1)])])]
['rrtstar[range=0.5]', 'rrtstar[range=1]']
>>> split_names("astar,rrtstar[range=0.5,goal_bias=0.1],fine")
['astar', 'rrtstar[range=0.5,goal_bias=0.1]', 'fine']
"""

from __future__ import annotations

import itertools
import json
import re
from collections.abc import Sequence
from typing import Any

from spherebench.benchmarks.running.specs import Config
from spherebench.errors import ParameterError, UsageError, did_you_mean
from spherebench.planner import make_planner, planner_names

# a --config name: no commas (--planners separates with them), no brackets (sweep names use them)
NAME_PATTERN = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.+-]*")


def parse_value(raw: str) -> Any:
    """A parameter's value: JSON when it parses (numbers, true/false), else the text."""
    try:
        return json.loads(raw)
    except ValueError:
        return raw


def parse_config(item: str, source: str = "--config") -> Config:
    """``NAME=PLANNER[:KEY=VALUE[,KEY=VALUE...]]`` into a ``Config`` (UsageError when malformed)."""
    name, sep, rest = item.partition("=")
    name = name.strip()
    planner, _, settings = rest.partition(":")
    planner = planner.strip()
    if not sep or not name or not planner:
        raise UsageError(f"{source} {item!r}: expected NAME=PLANNER[:KEY=VALUE,...], e.g. fine=astar:step=0.25")
    params: dict[str, Any] = {}
    for setting in (s for s in settings.split(",") if s.strip()) if settings else ():
        key, eq, raw = setting.partition("=")
        key = key.strip()
        if not eq or not key:
            raise UsageError(f"{source} {item!r}: {setting!r} is not KEY=VALUE")
        if key in params:
            raise UsageError(f"{source} {item!r}: {key} is set twice")
        params[key] = parse_value(raw.strip())
    return checked_config(Config(name, planner, params), source)


def checked_config(config: Config, source: str) -> Config:
    """``config`` if its name is usable and its planner takes its parameters; else UsageError."""
    if not NAME_PATTERN.fullmatch(config.name):
        raise UsageError(
            f"{source} {config.name!r}: a configuration's name is letters, digits and _ . + - "
            "(no commas, brackets or spaces)"
        )
    known = planner_names()
    if config.name in known:
        raise UsageError(f"{source} {config.name!r}: that is a planner's name; a configuration needs a name of its own")
    return Config(config.name, config.planner, check_params(config.planner, config.params, f"{source} {config.name}"))


def check_params(planner: str, params: dict[str, Any], source: str) -> dict[str, Any]:
    """``params`` if ``planner`` is registered and takes them; else UsageError naming ``source``."""
    known = planner_names()
    if planner not in known:
        hint = did_you_mean(planner, known)
        raise UsageError(f"{source}: unknown planner {planner!r}{hint}; known planners: {', '.join(known)}")
    try:
        make_planner(planner, **params).get_params()
    except ParameterError as error:
        raise UsageError(f"{source}: {error}") from None
    return params


def parse_sweep(item: str) -> tuple[str, str, list[tuple[str, Any]]]:
    """``PLANNER.KEY=V1,V2,...`` into (planner, key, [(text, value), ...])."""
    head, sep, raw = item.partition("=")
    planner, dot, key = head.strip().partition(".")
    texts = [t.strip() for t in raw.split(",")]
    if not sep or not dot or not planner or not key or not all(texts):
        raise UsageError(f"--sweep {item!r}: expected PLANNER.KEY=V1,V2,..., e.g. rrtstar.range=0.5,1,2")
    if len(set(texts)) != len(texts):
        raise UsageError(f"--sweep {item!r}: a value is given twice")
    return planner, key, [(text, parse_value(text)) for text in texts]


def sweep_configs(sweeps: Sequence[tuple[str, str, list[tuple[str, Any]]]], source: str = "--sweep") -> list[Config]:
    """The configurations of every sweep: per planner, one per combination of its keys' values."""
    by_planner: dict[str, dict[str, list[tuple[str, Any]]]] = {}
    for planner, key, values in sweeps:
        keys = by_planner.setdefault(planner, {})
        if key in keys:
            raise UsageError(f"{source} {planner}.{key}: swept twice; give every value in one list")
        keys[key] = values
    configs = []
    for planner, keys in by_planner.items():
        for combination in itertools.product(*keys.values()):
            label = ",".join(f"{key}={text}" for key, (text, _) in zip(keys, combination))
            params = {key: value for key, (_, value) in zip(keys, combination)}
            configs.append(Config(f"{planner}[{label}]", planner, check_params(planner, params, f"{source} {planner}")))
    return configs


def split_names(text: str) -> list[str]:
    """``a,b[k=1,j=2],c`` into names: commas inside brackets belong to a sweep configuration's name."""
    names, depth, current = [], 0, ""
    for char in text:
        depth += (char == "[") - (char == "]")
        if char == "," and depth <= 0:
            names.append(current.strip())
            current = ""
        else:
            current += char
    names.append(current.strip())
    return [name for name in names if name]


def resolve_configs(
    planners: str | Sequence[str] | None,
    defined: Sequence[Config],
    swept: Sequence[Config],
    default: Sequence[str],
    source: str = "--planners",
) -> list[Config]:
    """What a benchmark runs, in order: the configurations ``planners`` names.

    ``planners`` is ``--planners``' text (or a list of names, or None); each name
    is a registered planner (its own configuration), a ``defined`` configuration
    (``--config``), a sweep's configuration, or a swept planner (standing for all
    of its sweep's configurations, in their order).  ``all`` is every registered
    planner.  Without ``planners``: the defined and swept configurations, or
    ``default`` when there are none.  A configuration defined but not named, or
    one named twice, is a UsageError.
    """
    known = planner_names()
    seen: dict[str, Config] = {}
    for config in [*defined, *swept]:
        if config.name in seen:
            raise UsageError(f"--config {config.name}: defined twice")
        seen[config.name] = config
    if planners is None:
        chosen = [*defined, *swept] or [Config(name, name) for name in default]
        return chosen
    names = split_names(planners) if isinstance(planners, str) else list(planners)
    if names == ["all"]:
        names = known
    if not names:
        raise UsageError(f"{source}: no planner named")
    by_swept_planner: dict[str, list[Config]] = {}
    for config in swept:
        by_swept_planner.setdefault(config.planner, []).append(config)
    chosen = []
    for name in names:
        if name in seen:
            chosen.append(seen[name])
        elif name in by_swept_planner:
            chosen.extend(by_swept_planner[name])
        elif name in known:
            chosen.append(Config(name, name))
        else:
            also = f"; configurations: {', '.join(seen)}" if seen else ""
            hint = did_you_mean(name, [*seen, *known, "all"])
            raise UsageError(
                f"{source}: unknown planner {name!r}{hint}; known planners: {', '.join(known)}, or all{also}"
            )
    counts: dict[str, int] = {}
    for config in chosen:
        counts[config.name] = counts.get(config.name, 0) + 1
    twice = [name for name, n in counts.items() if n > 1]
    if twice:
        raise UsageError(
            f"{source}: {twice[0]!r} is listed twice; to run one planner with other parameters, name a "
            "configuration: --config NAME=PLANNER:KEY=VALUE (or --sweep PLANNER.KEY=V1,V2)"
        )
    unused = [c for c in [*defined, *swept] if c.name not in counts]
    if unused:
        first = unused[0]
        flag, listed = ("--config", first.name) if first in defined else ("--sweep", first.planner)
        raise UsageError(
            f"{flag} {first.name}: defined but not in {source}; add {listed} there, "
            f"or leave {source} out to run the configurations"
        )
    return chosen


def configs_setting(configs: Sequence[Config]) -> dict[str, dict[str, Any]]:
    """The configurations of a benchmark as its settings record them: name -> planner and own parameters.

    Plain planner names are left out (they are in ``planners``), so a benchmark
    without configurations records ``{}``.
    """
    return {
        c.name: {"planner": c.planner, "params": dict(c.params)} for c in configs if c.name != c.planner or c.params
    }
