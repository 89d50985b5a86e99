"""Statistics over results files: success with Wilson intervals, bootstrapped medians, tests.

``report_document`` turns one or more loaded results files into the
``spherebench-report/1`` document that ``bench report`` prints, writes as
JSON or Markdown, and draws in its HTML report.  ``prepare`` first gives each
run its world's identity (the SHA-256 of the world's canonical JSON, not its
name) and its configuration's settings (name, planner, parameters, time limit,
iterations, objective), so that unlike runs are never pooled: different
settings under one configuration name become separate groups, labelled by what
differs, and the same run given twice is refused (or, with ``dedupe``, kept
once).  Runs are then grouped by family (a generated world's
``generator.family``; any other world is a family of its own) and
configuration, and by world.  Every interval and test comes from scipy.stats
(Wilson score intervals, percentile bootstrap, Wilcoxon's signed-rank test
over the worlds of a family, Mann-Whitney's U over the runs of a single world)
and statsmodels (Holm's correction over every comparison of the report);
nothing statistical is written here by hand.  What each number means, and
what it does not, is in docs/statistics.md.
"""

from __future__ import annotations

import json
import math
import warnings
from collections import defaultdict
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from functools import cache
from typing import Any

import numpy as np
from scipy import stats
from statsmodels.stats.multitest import multipletests

from spherebench.benchmarks.results.load import Results
from spherebench.benchmarks.running.specs import world_sha256
from spherebench.errors import ParameterError, UsageError
from spherebench.planner import make_planner
from spherebench.world import World

REPORT_FORMAT = "spherebench-report/1"
CONFIDENCE = 0.95
BOOTSTRAP_RESAMPLES = 1000
# values resampled at once (resamples x values): bounds the bootstrap's memory to ~16 MB
BOOTSTRAP_VALUES_AT_ONCE = 2_000_000
# the bootstrap's own seed: the same results files always give the same intervals
BOOTSTRAP_SEED = 0
METRICS = ("time_s", "length_ratio")
# Below these sample sizes no p-value is given: a two-sided exact test could not reach p < 0.05
# whatever the data (Mann-Whitney's U with 3 runs against 3: p >= 0.1; Wilcoxon's signed-rank
# test with 5 worlds: p >= 2/2**5 = 0.0625), so a p-value would only look like evidence.
MIN_RUNS = 4  # per configuration, for the unpaired test on a single world
MIN_PAIRS = 6  # worlds, for the paired test over a family


@dataclass
class Prepared:
    """The runs of one or more results files, ready to group.

    ``records`` are shallow copies whose ``world`` is the world's label (its name,
    or ``name@hash`` when two different worlds share a name) and whose ``config``
    is the group's label (the configuration's name, with what differs in brackets
    when one name holds runs of different settings); ``config_name`` keeps the
    name as recorded and ``world_sha256`` the world's identity.  ``worlds`` maps
    each label to the world's data, ``built`` to its loaded ``World`` (when the
    files were loaded), ``notes`` says what the user should know (groups split,
    duplicates dropped).
    """

    records: list[dict[str, Any]] = field(default_factory=list)
    worlds: dict[str, dict[str, Any]] = field(default_factory=dict)
    built: dict[str, World] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)


def setting_key(record: dict[str, Any]) -> tuple:
    """What must be equal for two runs to be pooled: configuration, planner, parameters, budget, objective.

    The parameters as sorted (name, value) pairs (values are JSON scalars; anything else as its JSON).
    """
    params = record.get("params") or {}
    try:
        pairs = tuple(sorted(params.items()))
        hash(pairs)
    except TypeError:
        pairs = tuple(sorted((k, json.dumps(v, sort_keys=True)) for k, v in params.items()))
    return (
        record["config_name"],
        record["planner"],
        pairs,
        record.get("time_limit_s"),
        record.get("iterations"),
        record.get("objective"),
    )


def prepare(results: Sequence[Results], *, dedupe: bool = False) -> Prepared:
    """Every run of ``results`` with its world identity and settings derived (``Prepared``).

    Fields a results file from before configurations lacks are derived: ``config``
    is the planner, ``world_sha256`` the hash of the embedded world data,
    ``time_limit_s`` and ``iterations`` the file's settings.  The same run (same
    world, configuration settings and seed) in two places is a UsageError naming
    both files, unless ``dedupe`` keeps the first copy (``notes`` says how many
    were dropped).
    """
    prepared = Prepared()
    names_of: dict[str, str] = {}  # world hash -> name
    data_of: dict[str, dict[str, Any]] = {}
    built_of: dict[str, World] = {}
    derived: list[dict[str, Any]] = []
    seen: dict[tuple, str] = {}
    dropped = 0
    for result in results:
        settings = result.document.get("settings") or {}
        by_name: dict[str, str] = {}
        for index, entry in enumerate(result.document["worlds"]):
            sha = world_sha256(entry["data"])
            by_name.setdefault(entry["name"], sha)
            names_of.setdefault(sha, entry["name"])
            data_of.setdefault(sha, entry["data"])
            if index < len(result.worlds):
                built_of.setdefault(sha, result.worlds[index])
        for index, record in enumerate(result.runs):
            if record["world"] not in by_name:
                raise UsageError(f"{result.source}: runs[{index}].world: no world {record['world']!r} in the file")
            run = dict(record)
            run["world_sha256"] = by_name[record["world"]]
            run["config_name"] = record.get("config") or record["planner"]
            run.setdefault("params", {})
            if run.get("time_limit_s") is None:
                run["time_limit_s"] = settings.get("time_limit_s")
            if "iterations" not in record:
                run["iterations"] = settings.get("iterations")
            run.setdefault("objective", None)
            seed = record.get("seed")
            run["_setting"] = setting_key(run)  # computed once: the grouping and the labels read it
            key = (
                run["world_sha256"],
                run["_setting"],
                ("seed", seed) if seed is not None else ("run", record["run"]),
            )
            if key in seen:
                if not dedupe:
                    limit = run["time_limit_s"]
                    raise UsageError(
                        f"{seen[key]} and {result.source}: both hold the run of {run['config_name']} on "
                        f"{record['world']} with seed {seed if seed is not None else '-'} and time limit "
                        f"{'-' if limit is None else f'{limit:g} s'}; a run counted twice narrows every interval: "
                        "give each file once, or --dedupe to keep one copy"
                    )
                dropped += 1
                continue
            seen[key] = result.source
            derived.append(run)
    if dropped:
        prepared.notes.append(
            f"--dedupe: dropped {dropped} duplicate run{'s' * (dropped != 1)} "
            "(same world, configuration, seed and time limit)"
        )
    # a world's label is its name, unless another world (another hash) has that name too
    sharing: dict[str, list[str]] = defaultdict(list)
    for sha, name in names_of.items():
        sharing[name].append(sha)
    labels = {sha: name if len(sharing[name]) == 1 else f"{name}@{sha[:8]}" for sha, name in names_of.items()}
    for sha, label in labels.items():
        prepared.worlds[label] = data_of[sha]
        if sha in built_of:
            prepared.built[label] = built_of[sha]
    groups = _group_labels(derived, prepared.notes)
    for run in derived:
        run["world"] = labels[run["world_sha256"]]
        run["config"] = groups[run.pop("_setting")]
        prepared.records.append(run)
    return prepared


def _group_labels(records: Sequence[dict[str, Any]], notes: list[str]) -> dict[tuple, str]:
    """Each setting key's label: its configuration's name, with what differs when the name holds several."""
    keys_of: dict[str, list[tuple]] = defaultdict(list)
    for record in records:
        key = record["_setting"]
        if key not in keys_of[key[0]]:
            keys_of[key[0]].append(key)
    labels: dict[tuple, str] = {}
    for name, keys in keys_of.items():
        if len(keys) == 1:
            labels[keys[0]] = name
            continue
        params = [dict(key[2]) for key in keys]
        varying = [
            k for k in dict.fromkeys(k for p in params for k in p) if len({json.dumps(p.get(k)) for p in params}) > 1
        ]
        parts_of = []
        for key, these in zip(keys, params):
            parts = []
            if len({k[1] for k in keys}) > 1:
                parts.append(key[1])
            parts += [f"{k}={json.dumps(these[k]) if k in these else 'unset'}" for k in varying]
            if len({k[3] for k in keys}) > 1:
                parts.append("time limit -" if key[3] is None else f"time limit {key[3]:g} s")
            if len({k[4] for k in keys}) > 1:
                parts.append("no iteration budget" if key[4] is None else f"iterations {key[4]}")
            if len({k[5] for k in keys}) > 1:
                parts.append(f"objective {key[5] or 'none'}")
            parts_of.append(", ".join(parts))
        for key, label in zip(keys, parts_of):
            labels[key] = f"{name} ({label})"
        notes.append(
            f"note: {name}: runs with different settings are reported as separate groups: " + " | ".join(parts_of)
        )
    return labels


def world_data(results: Sequence[Results]) -> dict[str, dict[str, Any]]:
    """Every world of the results files by label (``Prepared.worlds``)."""
    return prepare(results, dedupe=True).worlds


def family_of(data: dict[str, Any]) -> str:
    """A generated world's family; any other world is a family of its own (its name)."""
    generator = data.get("generator")
    return generator["family"] if isinstance(generator, dict) and "family" in generator else data["name"]


@cache
def deterministic(planner: str) -> bool:
    """Whether ``planner`` ignores its seed (the lattice searches): its runs on one world are one observation.

    A planner this installation does not know counts as random.
    """
    import spherebench.planners  # noqa: F401  (registers the shipped planners; heavy: OMPL)

    try:
        return not make_planner(planner).uses_seed
    except ParameterError:
        return False


def reference_lengths(records: Iterable[dict[str, Any]], worlds: dict[str, dict[str, Any]]) -> dict[str, float]:
    """Each world's yardstick: its stored ``reference`` length, else the best length any planner found."""
    best: dict[str, float] = {}
    for record in records:
        if record.get("solved") and record.get("path_length") is not None:
            best[record["world"]] = min(best.get(record["world"], math.inf), float(record["path_length"]))
    for name, data in worlds.items():
        reference = data.get("reference")
        if isinstance(reference, dict) and isinstance(reference.get("length"), (int, float)):
            best[name] = float(reference["length"])
    return best


def wilson_interval(successes: int, trials: int) -> list[float] | None:
    """The 95% Wilson score interval of a success rate, or None without trials."""
    if trials == 0:
        return None
    interval = stats.binomtest(successes, trials).proportion_ci(confidence_level=CONFIDENCE, method="wilson")
    return [float(interval.low), float(interval.high)]


def median_block(values: Sequence[float | None], *, interval: bool = True) -> dict[str, Any]:
    """``{"median", "ci"}``: the median and its 95% percentile-bootstrap interval.

    The interval is None below two values, and when ``interval`` is False (the
    report gives clearance as a median only: its bootstrap would be a quarter
    of the report's time on a large sweep).
    """
    data = np.asarray([v for v in values if v is not None], dtype=float)
    if data.size == 0:
        return {"median": None, "ci": None}
    median = float(np.median(data))
    if not interval:
        return {"median": median, "ci": None}
    if data.size < 2 or np.all(data == data[0]):
        return {"median": median, "ci": [median, median] if data.size >= 2 else None}
    result = stats.bootstrap(
        (data,),
        np.median,
        confidence_level=CONFIDENCE,
        n_resamples=BOOTSTRAP_RESAMPLES,
        batch=max(1, BOOTSTRAP_VALUES_AT_ONCE // data.size),
        method="percentile",
        rng=np.random.default_rng(BOOTSTRAP_SEED),
    )
    return {"median": median, "ci": [float(result.confidence_interval.low), float(result.confidence_interval.high)]}


def _length_ratio(record: dict[str, Any], yardstick: dict[str, float]) -> float | None:
    if not record.get("solved") or record.get("path_length") is None or record["world"] not in yardstick:
        return None
    if yardstick[record["world"]] == 0:  # a world whose start is at its goal: every solved run has length 0
        return 1.0 if record["path_length"] == 0 else None
    return float(record["path_length"]) / yardstick[record["world"]]


def units(records: Sequence[dict[str, Any]], value, *, one_per_world: bool = False) -> list[float]:
    """The values a group's median and its bootstrap are taken over.

    With runs on two or more worlds the unit is the world: each world's median
    of ``value`` over its records, because the runs of one world are not
    independent draws from the family (the A*'s are identical).  On a single
    world the unit is the run, unless ``one_per_world`` (a deterministic
    configuration's lengths: its runs on one world are one observation).
    """
    by_world: dict[str, list[float]] = defaultdict(list)
    for record in records:
        number = value(record)
        if number is not None:
            by_world[record["world"]].append(float(number))
    if len(by_world) < 2 and not one_per_world:
        return [v for values in by_world.values() for v in values]
    return [float(np.median(values)) for values in by_world.values()]


DETERMINISTIC_NOTE = (
    "deterministic: its runs on one world are one observation, so its success and length carry no interval "
    "over runs (over worlds they do); its times vary and keep theirs"
)


def _settings(group: Sequence[dict[str, Any]]) -> dict[str, Any]:
    first = group[0]
    return {
        "config": first["config"],
        "config_name": first["config_name"],
        "planner": first["planner"],
        "params": first.get("params") or {},
        "time_limit_s": first.get("time_limit_s"),
        "iterations": first.get("iterations"),
        "objective": first.get("objective"),
        "deterministic": deterministic(first["planner"]),
    }


def _success(group: Sequence[dict[str, Any]], fixed: bool) -> tuple[float, list[float] | None, str]:
    """Success rate, its Wilson interval and its unit ("runs" or "worlds").

    A deterministic configuration's unit is the world (solved when at least half
    of its runs there were: only the clock can make them differ); on one world
    that is one observation, without an interval.
    """
    if not fixed:
        solved = sum(1 for r in group if r.get("solved"))
        return solved / len(group), wilson_interval(solved, len(group)), "runs"
    by_world: dict[str, list[bool]] = defaultdict(list)
    for record in group:
        by_world[record["world"]].append(bool(record.get("solved")))
    solved = sum(1 for outcomes in by_world.values() if 2 * sum(outcomes) >= len(outcomes))
    interval = wilson_interval(solved, len(by_world)) if len(by_world) >= 2 else None
    return solved / len(by_world), interval, "worlds"


def group_rows(records: Sequence[dict[str, Any]], worlds: dict[str, dict[str, Any]]) -> list[dict[str, Any]]:
    """One row per (family, configuration group), in the order they first appear."""
    yardstick = reference_lengths(records, worlds)
    groups: dict[tuple[str, str], list[dict[str, Any]]] = defaultdict(list)
    for record in records:
        groups[(family_of(worlds[record["world"]]), record["config"])].append(record)
    rows = []
    for (family, _), group in groups.items():
        solved = [r for r in group if r.get("solved")]
        settings = _settings(group)
        fixed = settings["deterministic"]
        rate, interval, unit = _success(group, fixed)
        rows.append(
            {
                "family": family,
                **settings,
                "worlds": len({r["world"] for r in group}),
                "runs": len(group),
                "success_rate": rate,
                "success_ci": interval,
                "success_unit": unit,
                "time_s": median_block(units(group, lambda r: r.get("time_s"))),
                "first_solution_s": median_block(units(solved, lambda r: r.get("first_solution_s"))),
                "length_ratio": median_block(units(solved, lambda r: _length_ratio(r, yardstick), one_per_world=fixed)),
                "clearance": median_block(units(solved, lambda r: r.get("min_clearance")), interval=False),
                "note": DETERMINISTIC_NOTE if fixed else None,
            }
        )
    return rows


def _median(values: Iterable[float | None]) -> float | None:
    present = [float(v) for v in values if v is not None]
    return float(np.median(present)) if present else None


def world_rows(records: Sequence[dict[str, Any]], worlds: dict[str, dict[str, Any]]) -> list[dict[str, Any]]:
    """One row per (world, configuration group): where each configuration failed, and how it did there.

    Medians over the world's runs (time: every run; first solution, length ratio
    and clearance: solved runs), and the success rate with its Wilson interval
    over the runs, which a deterministic configuration does not have (one observation).
    """
    yardstick = reference_lengths(records, worlds)
    groups: dict[tuple[str, str], list[dict[str, Any]]] = defaultdict(list)
    for record in records:
        groups[(record["world"], record["config"])].append(record)
    rows = []
    for (world, config), group in groups.items():
        solved = [r for r in group if r.get("solved")]
        fixed = deterministic(group[0]["planner"])
        statuses: dict[str, int] = defaultdict(int)
        for record in group:
            statuses[record.get("status") or ("exact" if record.get("solved") else "unsolved")] += 1
        rows.append(
            {
                "world": world,
                "family": family_of(worlds[world]),
                "config": config,
                "planner": group[0]["planner"],
                "runs": len(group),
                "solved": len(solved),
                "statuses": dict(statuses),
                "success_rate": len(solved) / len(group),
                "success_ci": None if fixed else wilson_interval(len(solved), len(group)),
                "time_s": _median(r.get("time_s") for r in group),
                "first_solution_s": _median(r.get("first_solution_s") for r in solved),
                "length_ratio": _median(_length_ratio(r, yardstick) for r in solved),
                "clearance": _median(r.get("min_clearance") for r in solved),
            }
        )
    return rows


def _per_world_medians(records: Sequence[dict[str, Any]], yardstick: dict[str, float]) -> dict[str, dict[str, float]]:
    """For one configuration: each world it solved -> median time and median length ratio over its solved runs."""
    by_world: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for record in records:
        if record.get("solved"):
            by_world[record["world"]].append(record)
    medians = {}
    for world, solved in by_world.items():
        ratios = [_length_ratio(r, yardstick) for r in solved]
        medians[world] = {
            "time_s": float(np.median([r["time_s"] for r in solved])),
            "length_ratio": float(np.median([x for x in ratios if x is not None])),
        }
    return medians


def paired_test(ours: Sequence[float], theirs: Sequence[float]) -> float | None:
    """Wilcoxon's signed-rank p-value (two-sided) for paired values, or None when it cannot say anything.

    None when there are fewer than two pairs or every pair is equal: the test
    has no differences to rank.
    """
    differences = np.asarray(ours, dtype=float) - np.asarray(theirs, dtype=float)
    if differences.size < 2 or np.all(differences == 0):
        return None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # scipy warns on ties with few pairs; the p-value stands
        return float(stats.wilcoxon(ours, theirs).pvalue)


def unpaired_test(ours: Sequence[float], theirs: Sequence[float]) -> float | None:
    """Mann-Whitney's U p-value (two-sided) for two independent samples; None when every value is equal."""
    values = np.concatenate([np.asarray(ours, dtype=float), np.asarray(theirs, dtype=float)])
    if len(ours) < 1 or len(theirs) < 1 or np.all(values == values[0]):
        return None
    return float(stats.mannwhitneyu(ours, theirs, alternative="two-sided").pvalue)


def _ratio_of_medians(a, b, axis=-1):
    return np.median(a, axis=axis) / np.median(b, axis=axis)


def ratio_interval(ours: Sequence[float], theirs: Sequence[float]) -> list[float] | None:
    """The 95% percentile-bootstrap interval of median(ours) / median(theirs), two independent samples.

    None unless both hold two values or more (one value has nothing to resample).
    """
    x, y = np.asarray(ours, dtype=float), np.asarray(theirs, dtype=float)
    if x.size < 2 or y.size < 2 or np.median(y) <= 0:
        return None
    if np.all(x == x[0]) and np.all(y == y[0]):
        ratio = float(x[0] / y[0])
        return [ratio, ratio]
    with np.errstate(divide="ignore", invalid="ignore"):
        result = stats.bootstrap(
            (x, y),
            _ratio_of_medians,
            paired=False,
            vectorized=True,
            confidence_level=CONFIDENCE,
            n_resamples=BOOTSTRAP_RESAMPLES,
            method="percentile",
            rng=np.random.default_rng(BOOTSTRAP_SEED),
        )
    low, high = float(result.confidence_interval.low), float(result.confidence_interval.high)
    return [low, high] if math.isfinite(low) and math.isfinite(high) else None


def _unpaired_values(group: Sequence[dict[str, Any]], metric: str, yardstick: dict[str, float]) -> list[float]:
    """A configuration's solved runs' values on one world; a deterministic one's length is one observation."""
    if metric == "time_s":
        return [float(r["time_s"]) for r in group if r.get("solved") and r.get("time_s") is not None]
    values = [v for v in (_length_ratio(r, yardstick) for r in group if r.get("solved")) if v is not None]
    if values and deterministic(group[0]["planner"]):
        return [float(np.median(values))]
    return values


def resolve_against(
    records: Sequence[dict[str, Any]], against: str, *, strict: bool = True, notes: list[str] | None = None
) -> str:
    """The group label ``against`` means: a label, or the name of exactly one group's configuration.

    A name that several groups share (runs of different settings) is a UsageError
    when ``strict`` (the user named it); otherwise it is noted and nothing is compared.
    """
    labels = list(dict.fromkeys(r["config"] for r in records))
    if against in labels:
        return against
    names = {r["config"]: r["config_name"] for r in records}
    matching = [label for label in labels if names[label] == against]
    if len(matching) > 1:
        message = (
            f"--against {against}: names {len(matching)} groups with different settings "
            f"({'; '.join(matching)}); give one of these labels"
        )
        if strict:
            raise UsageError(message)
        if notes is not None:
            notes.append(f"note: no comparisons: {message}")
        return against
    return matching[0] if matching else against


def comparison_rows(
    records: Sequence[dict[str, Any]], worlds: dict[str, dict[str, Any]], against: str
) -> list[dict[str, Any]]:
    """Every configuration against ``against``, per family and metric, with Holm's correction over all rows.

    A family of two or more worlds: Wilcoxon's signed-rank test on the per-world
    medians of the worlds both solved (``MIN_PAIRS`` of them at least).  A single
    world: Mann-Whitney's U over the solved runs (``MIN_RUNS`` each at least),
    with a bootstrap interval for the ratio of the medians.
    """
    yardstick = reference_lengths(records, worlds)
    by_group: dict[tuple[str, str], list[dict[str, Any]]] = defaultdict(list)
    family_worlds: dict[str, set[str]] = defaultdict(set)
    for record in records:
        family = family_of(worlds[record["world"]])
        by_group[(family, record["config"])].append(record)
        family_worlds[family].add(record["world"])
    rows = []
    for family in dict.fromkeys(f for f, _ in by_group):
        if (family, against) not in by_group:
            continue
        reference_group = by_group[(family, against)]
        reference = _per_world_medians(reference_group, yardstick)
        configs = [c for f, c in by_group if f == family and c != against]
        single = len(family_worlds[family]) == 1
        for metric in METRICS:
            for config in configs:
                group = by_group[(family, config)]
                row: dict[str, Any] = {
                    "family": family,
                    "config": config,
                    "planner": group[0]["planner"],
                    "against": against,
                    "metric": metric,
                }
                if single:
                    x = _unpaired_values(group, metric, yardstick)
                    y = _unpaired_values(reference_group, metric, yardstick)
                    n = min(len(x), len(y))
                    enough = n >= MIN_RUNS
                    p = unpaired_test(x, y) if enough else None
                    row.update(
                        test="mann-whitney",
                        unit="runs",
                        n=len(x),
                        n_against=len(y),
                        median_ratio=float(np.median(x) / np.median(y)) if x and y and np.median(y) > 0 else None,
                        ratio_ci=ratio_interval(x, y),
                        p_value=p,
                        note=None if enough else f"too few runs (n = {n}) for a test",
                    )
                else:
                    ours = _per_world_medians(group, yardstick)
                    shared = [w for w in ours if w in reference]
                    x = [ours[w][metric] for w in shared]
                    y = [reference[w][metric] for w in shared]
                    ratios = [a / b for a, b in zip(x, y) if b > 0]
                    enough = len(shared) >= MIN_PAIRS
                    row.update(
                        test="wilcoxon",
                        unit="worlds",
                        n=len(shared),
                        n_against=len(shared),
                        median_ratio=float(np.median(ratios)) if ratios else None,
                        ratio_ci=median_block(ratios)["ci"] if len(ratios) >= 2 else None,
                        p_value=paired_test(x, y) if enough else None,
                        note=None if enough else f"too few worlds (n = {len(shared)}) for a test",
                    )
                if row["note"] is None and row["p_value"] is None:
                    row["note"] = "no differences to test"
                row["p_holm"] = None
                rows.append(row)
    tested = [row for row in rows if row["p_value"] is not None]
    if tested:
        corrected = multipletests([row["p_value"] for row in tested], method="holm")[1]
        for row, p in zip(tested, corrected):
            row["p_holm"] = float(p)
    return rows


def report_document(
    results: Sequence[Results],
    *,
    against: str | None = None,
    dedupe: bool = False,
    prepared: Prepared | None = None,
) -> dict[str, Any]:
    """The ``spherebench-report/1`` document of one or more loaded results files.

    ``against`` None is ``astar``, and is not refused when it names several groups.
    ``prepared`` is ``prepare(results, dedupe=dedupe)`` when the caller has it already.
    """
    prepared = prepared or prepare(results, dedupe=dedupe)
    records, worlds = prepared.records, prepared.worlds
    notes = list(prepared.notes)
    target = resolve_against(records, against or "astar", strict=against is not None, notes=notes)
    return {
        "format": REPORT_FORMAT,
        "sources": [result.source for result in results],
        "against": target,
        "confidence": CONFIDENCE,
        "min_runs": MIN_RUNS,
        "min_pairs": MIN_PAIRS,
        "notes": notes,
        "groups": group_rows(records, worlds),
        "worlds": world_rows(records, worlds),
        "comparisons": comparison_rows(records, worlds, target),
    }


def success_over_time(records: Sequence[dict[str, Any]], points: int = 61) -> dict[str, dict[str, list[float]]]:
    """Per configuration: the share of its runs solved by time t, with the 95% Wilson band, on a log grid.

    A run counts from its first solution (``first_solution_s``); the grid runs
    from half the earliest first solution to the latest time limit (or run time),
    common to every configuration given, so their curves can be read together.
    The unit is the run: every run of every world counts once.
    """
    firsts = [float(r["first_solution_s"]) for r in records if r.get("solved") and (r.get("first_solution_s") or 0) > 0]
    if not firsts:
        return {}
    ends = [float(r.get("time_limit_s") or r.get("time_s") or 0.0) for r in records] + firsts
    low, high = min(firsts) / 2, max(ends)
    grid = np.geomspace(low, high if high > low else low * 10, points)
    by_config: dict[str, list[float]] = defaultdict(list)
    for record in records:
        first = record.get("first_solution_s") if record.get("solved") else None
        by_config[record["config"]].append(math.inf if first is None else float(first))
    curves = {}
    for config, times in by_config.items():
        ordered = np.sort(np.asarray(times))
        counts = np.searchsorted(ordered, grid, side="right")
        bands = [wilson_interval(int(k), len(times)) for k in counts]
        curves[config] = {
            "t": grid.tolist(),
            "rate": (counts / len(times)).tolist(),
            "low": [b[0] for b in bands],  # type: ignore[index]
            "high": [b[1] for b in bands],  # type: ignore[index]
            "runs": len(times),
        }
    return curves


def plot_summaries(prepared: Prepared) -> dict[str, dict[str, Any]]:
    """Per world (by name): what ``spherebench.plot.benchmark_figure`` draws beside the box plots.

    ``success``: ``success_over_time`` of the world's runs; ``tradeoff``: its
    ``group_rows`` (median time and length ratio with their intervals, per configuration).
    """
    summaries = {}
    for label, data in prepared.worlds.items():
        runs = [r for r in prepared.records if r["world"] == label]
        if runs:
            name = data.get("name", label)
            summaries[name] = {"success": success_over_time(runs), "tradeoff": group_rows(runs, {label: data})}
    return summaries


def report_json(document: dict[str, Any]) -> str:
    return json.dumps(document, indent=1, allow_nan=False) + "\n"
