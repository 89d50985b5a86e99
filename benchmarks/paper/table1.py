"""Reproduce the paper's Table 1: the modified A* with F against F* on its six scenarios.

Pure logic (``bench paper`` in ``benchmarks/commands/paper.py`` is a thin
wrapper): which world models which figure, measuring ``astar-w1`` (the
original F = H + G) and ``astar`` (the paper's F* = H + 2G) on each, the rows
side by side with the paper's own numbers, the verdict on each of the paper's
claims, and the weight sweep behind its choice of 2.

The paper's numbers live in one place, ``benchmarks/paper/table1.json``
(package data, so an installed ``bench paper`` finds it).

A* is deterministic, so it runs in this process (no isolation child): the
path and the expansion count are the same on every repeat, and the repeats
only steady the median time.  Every path is re-proven with
``spherebench.geometry.check_path`` before it counts.
"""

from __future__ import annotations

import json
import statistics
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from spherebench.benchmarks.running.specs import WorldEntry, planner_params
from spherebench.errors import UsageError, did_you_mean
from spherebench.geometry import check_path
from spherebench.metrics import goal_distance, path_clearance, path_length
from spherebench.planner import Budget, Problem, Status, make_planner
from spherebench.world import bundled_worlds_dir, load_world

# Which world file (worlds/<name>.json) models which figure of the paper.
FIGURE_WORLDS = (
    ("1-a", "single"),
    ("1-b", "multi"),
    ("1-c", "crowded"),
    ("2-a", "cup"),
    ("2-b", "wall"),
    ("2-c", "pocket"),
)
# The paper's two evaluation functions and the registered planners that implement them.
EVALUATIONS = (("F", "astar-w1"), ("F*", "astar"))
DEFAULT_REPEATS = 25
DEFAULT_TIME_LIMIT_S = 60.0
SWEEP_WEIGHTS = (1.0, 1.5, 2.0, 3.0, 5.0)
# The paper's worst case (Fig. 1-b: 21.719 / 19.8407) is +9.5%: "a few percent" is judged against it.
PAPER_MAX_LENGTH_INCREASE = 0.095


@dataclass(frozen=True)
class PaperCase:
    """One figure of the paper and the loaded world that models it."""

    figure: str
    entry: WorldEntry

    @property
    def world_name(self) -> str:
        return self.entry.world.name


# --------------------------------------------------------------------------- inputs


def load_paper_table() -> dict[str, dict[str, Any]]:
    """The paper's Table 1, figure -> {"caption", "F": {time_s, path_length}, "F*": {...}}."""
    text = resources.files("spherebench.benchmarks.paper").joinpath("table1.json").read_text(encoding="utf-8")
    return {row["figure"]: row for row in json.loads(text)["rows"]}


def default_worlds_dir() -> Path:
    """The bundled worlds (installed with the package), which hold every figure's world."""
    return bundled_worlds_dir()


def select_figures(text: str | None) -> list[str]:
    """``1-a,2-b`` into figure names (all six when None); UsageError for unknown ones."""
    known = [figure for figure, _ in FIGURE_WORLDS]
    if text is None:
        return known
    chosen = [t.strip() for t in text.split(",") if t.strip()]
    for figure in chosen:
        if figure not in known:
            raise UsageError(
                f"--figures: unknown figure {figure!r}{did_you_mean(figure, known)}; "
                f"the paper's figures are {', '.join(known)}"
            )
    if not chosen:
        raise UsageError("--figures: no figure named")
    return [f for f in known if f in chosen]


def load_cases(worlds_dir: str | Path, figures: Sequence[str] | None = None) -> list[PaperCase]:
    """The world of each chosen figure, loaded from ``worlds_dir`` (WorldError for a bad file)."""
    folder = Path(worlds_dir)
    if not folder.is_dir():
        raise UsageError(f"--worlds {folder}: no such folder")
    wanted = set(figures) if figures is not None else None
    cases = []
    for figure, name in FIGURE_WORLDS:
        if wanted is None or figure in wanted:
            path = folder / f"{name}.json"
            cases.append(PaperCase(figure, WorldEntry(load_world(path), str(path))))
    return cases


# --------------------------------------------------------------------------- measuring


@dataclass
class Measurement:
    """One planner on one world: the median time of the repeats and the (deterministic) path.

    path : (n, 3) float or None (None when the run did not solve or the path
    failed the exact re-check; ``status`` then says which).
    """

    planner: str
    params: dict[str, Any]
    status: str
    times_s: list[float]
    expanded: int | None
    path: np.ndarray | None
    path_length: float | None
    final_goal_distance: float | None
    min_clearance: float | None
    collision_free: bool
    message: str = ""

    @property
    def time_s(self) -> float:
        return statistics.median(self.times_s)

    @property
    def solved(self) -> bool:
        return self.status == Status.EXACT.value and self.path is not None

    def to_json(self) -> dict[str, Any]:
        return {
            "time_s": self.time_s,
            "path_length": self.path_length,
            "expanded": self.expanded,
            "final_goal_distance": self.final_goal_distance,
            "path": None if self.path is None else self.path.tolist(),
            "planner": self.planner,
            "params": {k: (v.item() if hasattr(v, "item") else v) for k, v in self.params.items()},
            "status": self.status,
            "times_s": list(self.times_s),
            "min_clearance": self.min_clearance,
            "collision_free": self.collision_free,
            "message": self.message or None,
        }


def measure(
    entry: WorldEntry,
    planner: str,
    *,
    repeats: int = DEFAULT_REPEATS,
    time_limit_s: float = DEFAULT_TIME_LIMIT_S,
    **params: Any,
) -> Measurement:
    """Plan ``repeats`` times in this process; the path is re-proven with ``check_path``.

    ``params`` override the world file's ``planners`` entry for ``planner``.
    The runs must agree on the expansion count and the path (A* is
    deterministic); if they do not, the measurement is an ``error``.
    """
    world = entry.world
    settings = planner_params(world, planner, {planner: params})
    budget = Budget(time_limit_s)
    results = [make_planner(planner, **settings).plan(Problem(world), budget) for _ in range(max(1, repeats))]
    first = results[0]
    status, message, path = first.status.value, first.message, first.path if first.solved else None
    for other in results[1:]:
        same_path = (other.path is None) == (first.path is None) and (
            first.path is None or other.path is None or np.array_equal(other.path, first.path)
        )
        if other.status is not first.status or other.expanded != first.expanded or not same_path:
            status, message, path = Status.ERROR.value, "repeated runs disagree: the search is not deterministic", None
            break
    collision_free = False
    if path is not None:
        verdict = check_path(world, path)
        collision_free = verdict.valid
        if not verdict.valid:
            status, message, path = Status.ERROR.value, f"path failed the exact re-check: {verdict.reason}", None
    return Measurement(
        planner=planner,
        params=first.params,
        status=status,
        times_s=[r.time_s for r in results],
        expanded=first.expanded,
        path=path,
        path_length=path_length(path) if path is not None else None,
        final_goal_distance=goal_distance(world, path) if path is not None else None,
        min_clearance=path_clearance(world, path) if path is not None else None,
        collision_free=collision_free,
        message=message,
    )


def _ratio(numerator: float | None, denominator: float | None) -> float | None:
    if numerator is None or denominator is None or denominator == 0:
        return None
    return numerator / denominator


def paper_row(case: PaperCase, measurements: dict[str, Measurement], paper: dict[str, Any]) -> dict[str, Any]:
    """The JSON row of one figure: here (F, F*), the paper's numbers, and both ratios."""
    f, f_star = measurements["F"], measurements["F*"]
    return {
        "figure": case.figure,
        "world": case.world_name,
        "F": f.to_json(),
        "F*": f_star.to_json(),
        "paper": {"F": dict(paper["F"]), "F*": dict(paper["F*"])},
        "ratios": {
            "time_F_over_Fstar": {
                "here": _ratio(f.time_s, f_star.time_s),
                "paper": _ratio(paper["F"]["time_s"], paper["F*"]["time_s"]),
            },
            "length_Fstar_over_F": {
                "here": _ratio(f_star.path_length, f.path_length),
                "paper": _ratio(paper["F*"]["path_length"], paper["F"]["path_length"]),
            },
        },
        "goal_tolerance": case.entry.world.goal_tolerance,
    }


def paper_rows(
    cases: Sequence[PaperCase],
    *,
    repeats: int = DEFAULT_REPEATS,
    time_limit_s: float = DEFAULT_TIME_LIMIT_S,
    on_row: Callable[[dict[str, Any]], None] | None = None,
) -> list[dict[str, Any]]:
    """Measure F and F* on every case; one row per figure, in figure order."""
    table = load_paper_table()
    rows = []
    for case in cases:
        measurements = {
            label: measure(case.entry, planner, repeats=repeats, time_limit_s=time_limit_s)
            for label, planner in EVALUATIONS
        }
        row = paper_row(case, measurements, table[case.figure])
        rows.append(row)
        if on_row is not None:
            on_row(row)
    return rows


def weight_sweep(
    cases: Sequence[PaperCase], weights: Sequence[float] = SWEEP_WEIGHTS, *, time_limit_s: float = DEFAULT_TIME_LIMIT_S
) -> list[dict[str, Any]]:
    """``astar`` at each weight on each case (one run each: counts and lengths are exact)."""
    rows = []
    for weight in weights:
        for case in cases:
            m = measure(case.entry, "astar", repeats=1, time_limit_s=time_limit_s, weight=weight)
            rows.append(
                {
                    "weight": weight,
                    "figure": case.figure,
                    "world": case.world_name,
                    "status": m.status,
                    "expanded": m.expanded,
                    "path_length": m.path_length,
                    "time_s": m.time_s,
                }
            )
    return rows


# --------------------------------------------------------------------------- the claims


@dataclass(frozen=True)
class Claim:
    """One of the paper's claims and whether this run supports it."""

    statement: str
    holds: bool
    detail: str


def _pct(ratio: float) -> str:
    return f"{(ratio - 1) * 100:+.1f}%"


def check_claims(rows: Sequence[dict[str, Any]]) -> list[Claim]:
    """The paper's claims, judged on ``rows`` (as ``paper_rows`` builds them)."""

    def both_solved(row: dict[str, Any]) -> bool:
        return row["F"]["status"] == "exact" and row["F*"]["status"] == "exact"

    solved = [r for r in rows if both_solved(r)]
    unsolved = [f"{r['figure']} {r['world']}" for r in rows if not both_solved(r)]
    missing = f"; not solved by both: {', '.join(unsolved)}" if unsolved else ""
    every = bool(rows) and not unsolved

    not_fewer = [r for r in solved if not r["F*"]["expanded"] < r["F"]["expanded"]]
    expansion_ratios = [r["F"]["expanded"] / r["F*"]["expanded"] for r in solved if r["F*"]["expanded"]]
    expansions = Claim(
        "F* expands fewer nodes than F on every world",
        every and not not_fewer,
        (
            f"F/F* expansions {min(expansion_ratios):.1f}x to {max(expansion_ratios):.1f}x"
            if expansion_ratios
            else "no data"
        )
        + "".join(
            f"; not fewer on {r['figure']} {r['world']} ({r['F*']['expanded']} vs {r['F']['expanded']})"
            for r in not_fewer
        )
        + missing,
    )

    speedups = [r["ratios"]["time_F_over_Fstar"]["here"] for r in solved]
    slower = [r for r in solved if not r["F*"]["time_s"] < r["F"]["time_s"]]
    faster = Claim(
        "F* runs faster than F on every world",
        every and not slower,
        (f"median time F/F* {min(speedups):.1f}x to {max(speedups):.1f}x" if speedups else "no data")
        + "".join(f"; not faster on {r['figure']} {r['world']}" for r in slower)
        + missing,
    )

    increases = [(r["ratios"]["length_Fstar_over_F"]["here"], r) for r in solved]
    worst = max(increases, key=lambda item: item[0]) if increases else None
    longer = Claim(
        f"F* paths are at most a few percent longer than F paths (paper: at most {PAPER_MAX_LENGTH_INCREASE:+.1%})",
        every and worst is not None and worst[0] <= 1 + PAPER_MAX_LENGTH_INCREASE,
        ", ".join(f"{r['figure']} {_pct(ratio)}" for ratio, r in increases)
        + (f"; worst {worst[1]['figure']} {worst[1]['world']} {_pct(worst[0])}" if worst else "")
        + missing,
    )

    misses = [(r[label]["final_goal_distance"], r["goal_tolerance"], r, label) for r in solved for label in ("F", "F*")]
    outside = [m for m in misses if not m[0] <= m[1]]
    converged = Claim(
        "the final point lands within the goal tolerance (0.02)",
        every and not outside,
        (f"largest final distance {max(m[0] for m in misses):.4f}" if misses else "no data")
        + "".join(f"; {r['figure']} {label} ends {d:.4f} from the goal" for d, _, r, label in outside)
        + missing,
    )

    checked = [(r, label) for r in rows for label in ("F", "F*")]
    unsafe = [(r, label) for r, label in checked if not r[label]["collision_free"]]
    clearances = [r[label]["min_clearance"] for r in solved for label in ("F", "F*")]
    safe = Claim(
        "every path is collision free with the safety rim",
        bool(rows) and not unsafe,
        (
            f"all {len(checked)} paths pass the exact re-check (check_path)"
            if not unsafe
            else f"{len(checked) - len(unsafe)} of {len(checked)} paths pass the exact re-check (check_path)"
        )
        + (f"; smallest clearance {min(clearances):.3f} (rim 0.3)" if clearances and not unsafe else "")
        + "".join(
            f"; {r['figure']} {r['world']} {label}: {r[label]['status']} {r[label]['message'] or ''}".rstrip()
            for r, label in unsafe
        ),
    )
    return [expansions, faster, longer, converged, safe]


# --------------------------------------------------------------------------- tables


def _num(value: float | None, spec: str) -> str:
    return "-" if value is None else format(value, spec)


def _pair(here: float | None, paper: float | None, spec: str) -> str:
    return f"{_num(here, spec)} / {_num(paper, spec)}"


def markdown_table(rows: Sequence[dict[str, Any]]) -> str:
    """Table 1 side by side: each cell is ``here / paper`` where the paper has a number."""
    header = (
        "Fig.",
        "world",
        "F time s",
        "F length",
        "F expanded",
        "F* time s",
        "F* length",
        "F* expanded",
        "time F/F*",
        "length F*/F",
    )
    lines = [
        "| " + " | ".join(header) + " |",
        "|" + "|".join("---" if i < 2 else "---:" for i in range(len(header))) + "|",
    ]
    for r in rows:
        cells = [r["figure"], r["world"]]
        for label in ("F", "F*"):
            here, paper = r[label], r["paper"][label]
            time_cell = _pair(here["time_s"], paper["time_s"], ".4g")
            if here["status"] != "exact":
                time_cell += f" ({here['status']})"
            cells += [time_cell, _pair(here["path_length"], paper["path_length"], ".2f"), _num(here["expanded"], "d")]
        ratios = r["ratios"]
        cells += [
            _pair(ratios["time_F_over_Fstar"]["here"], ratios["time_F_over_Fstar"]["paper"], ".1f"),
            _pair(ratios["length_Fstar_over_F"]["here"], ratios["length_Fstar_over_F"]["paper"], ".3f"),
        ]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def claims_markdown(claims: Sequence[Claim]) -> str:
    return "".join(f"- **{'holds' if c.holds else 'fails'}**: {c.statement}. {c.detail}.\n" for c in claims)


def sweep_markdown(sweep: Sequence[dict[str, Any]]) -> str:
    """One row per weight: expansions and path length on each world, totals, and length against weight 1."""
    worlds = list(dict.fromkeys((r["figure"], r["world"]) for r in sweep))
    weights = list(dict.fromkeys(r["weight"] for r in sweep))
    cell = {(r["weight"], r["world"]): r for r in sweep}
    totals = {}
    for weight in weights:
        lengths = [cell[(weight, w)]["path_length"] for _, w in worlds]
        totals[weight] = sum(lengths) if all(x is not None for x in lengths) else None
    reference = min(weights) if weights else None
    header = (
        ["weight"]
        + [f"{figure} {world} expanded / length" for figure, world in worlds]
        + ["total expanded", "total length", f"length vs weight {reference:g}" if weights else "length"]
    )
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---:" for _ in header) + "|"]
    for weight in weights:
        row = [cell[(weight, w)] for _, w in worlds]
        cells = [f"{weight:g}"] + [f"{_num(r['expanded'], 'd')} / {_num(r['path_length'], '.2f')}" for r in row]
        relative = _ratio(totals[weight], totals[reference])
        cells += [
            str(sum(r["expanded"] or 0 for r in row)),
            _num(totals[weight], ".2f"),
            "-" if relative is None else _pct(relative),
        ]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def settings_line(rows: Sequence[dict[str, Any]], repeats: int, cpu: str) -> str:
    """What was run, in one sentence, for the top of the report."""
    params = rows[0]["F*"]["params"] if rows else {}
    described = ", ".join(
        f"{k} {v:g}"
        for k, v in params.items()
        if isinstance(v, (int, float)) and not isinstance(v, bool) and k != "weight"
    )
    return (
        f"F = `astar-w1` (weight 1), F* = `astar` (weight 2); {described or 'default parameters'}. "
        f"Time: median of {repeats} in-process runs on {cpu}; the paper: Matlab on an i7-3517U. "
        f"Each cell: here / paper."
    )


def report_markdown(
    rows: Sequence[dict[str, Any]],
    claims: Sequence[Claim],
    *,
    repeats: int,
    cpu: str,
    sweep: Sequence[dict[str, Any]] | None = None,
) -> str:
    """The whole report: settings, Table 1 side by side, the claims, and the sweep when run."""
    parts = [settings_line(rows, repeats, cpu) + "\n", markdown_table(rows), "Claims:\n", claims_markdown(claims)]
    if sweep:
        parts += ["Weight sweep (`astar`, f = g + weight * h; weight 1 is F, 2 is F*):\n", sweep_markdown(sweep)]
    return "\n".join(parts)
