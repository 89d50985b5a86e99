"""``python -m spherebench.benchmarks.perf.doclists [--check]``: the lists in docs/ that the code knows.

Each generated block sits between two markers in a page,

    <!-- generated: NAME (python -m spherebench.benchmarks.perf.doclists) -->
    ...
    <!-- end generated: NAME -->

and is rewritten from the code: every planner's parameters (docs/planners.md), the CSV
columns (docs/results-format.md), the exit statuses (docs/running.md). ``--check``
changes nothing and exits 1 naming every block that differs (tests/test_docs.py runs it);
without it the blocks are rewritten. Lists that stay hand-written (world keys, record
fields, options) are tested against the code in tests/test_docs.py instead.
Runs from a checkout (benchmarks/perf is not installed).
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from collections.abc import Callable
from pathlib import Path

from spherebench.files import write_atomic

REPO = Path(__file__).resolve().parents[2]
COMMAND = "python -m spherebench.benchmarks.perf.doclists"


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("*", "\\*")


def planner_parameters() -> str:
    """One table per planner: each parameter's type, default, range and meaning (what ``bench planners`` prints)."""
    from spherebench.benchmarks.commands.planners import describe
    from spherebench.planner import planner_names

    parts = []
    for name in planner_names():
        d = describe(name)
        parts.append(f"### `{name}`\n\n{_cell(d['summary'])}\n")
        if not d["params"]:
            parts.append("No parameters.\n")
            continue
        rows = ["| parameter | type | default | range | meaning |", "|---|---|---|---|---|"]
        for p in d["params"]:
            default = "auto" if p["default"] is None else json.dumps(p["default"])
            rows.append(f"| `{p['name']}` | {p['type']} | `{default}` | `{p['range']}` | {_cell(p['doc'])} |")
        parts.append("\n".join(rows) + "\n")
    return "\n".join(parts)


def csv_columns() -> str:
    """The header line of ``bench run --csv``."""
    from spherebench.benchmarks.results.write import CSV_FIELDS

    return "```\n" + ",".join(CSV_FIELDS) + "\n```\n"


def exit_statuses() -> str:
    """The table of ``bench``'s exit statuses."""
    from spherebench.benchmarks.cli import EXIT_STATUSES

    rows = ["| status | when |", "|---|---|"] + [f"| {code} | {when} |" for code, when in EXIT_STATUSES.items()]
    return "\n".join(rows) + "\n"


BLOCKS: dict[str, tuple[str, Callable[[], str]]] = {
    "planner-parameters": ("docs/planners.md", planner_parameters),
    "csv-columns": ("docs/results-format.md", csv_columns),
    "exit-statuses": ("docs/running.md", exit_statuses),
}


def _pattern(name: str) -> re.Pattern[str]:
    return re.compile(
        rf"(<!-- generated: {re.escape(name)} \([^)]*\) -->\n)(.*?)(<!-- end generated: {re.escape(name)} -->)", re.S
    )


def regenerate(root: Path = REPO) -> dict[Path, tuple[str, str]]:
    """Every page with generated blocks: (its text now, its text with every block rewritten)."""
    pages: dict[Path, tuple[str, str]] = {}
    for name, (page, make) in BLOCKS.items():
        path = root / page
        old, new = pages.get(path, (path.read_text(encoding="utf-8"),) * 2)
        pattern = _pattern(name)
        if not pattern.search(new):
            raise SystemExit(f"{page}: no block '{name}' (markers <!-- generated: {name} ({COMMAND}) -->)")
        body = make()
        new = pattern.sub(lambda m, body=body: m.group(1) + "\n" + body + "\n" + m.group(3), new)
        pages[path] = (old, new)
    return pages


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog=COMMAND, description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="change nothing; exit 1 if a block differs")
    args = parser.parse_args(argv)
    stale = []
    for path, (old, new) in regenerate().items():
        if old != new:
            stale.append(path.relative_to(REPO))
            if not args.check:
                write_atomic(path, new)
    if args.check and stale:
        sys.stderr.write(f"out of date (run {COMMAND}): {', '.join(map(str, stale))}\n")
        return 1
    for page in stale:
        print(f"wrote {page}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
