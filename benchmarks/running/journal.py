"""A crash-proof record of finished runs, so an interrupted benchmark loses nothing.

While ``bench run --json FILE`` works, every finished run is appended to
``FILE.journal`` as one JSON line and flushed to disk at once.  The first line
holds the benchmark's settings.  A crash (even ``kill -9`` of ``bench``) can
at worst cut the last line short, and a cut line is ignored when reading.  When
the benchmark ends, normally or by Ctrl-C, FILE is written atomically with every
finished run and the journal is removed.

``--resume`` reads FILE and/or its journal, checks that they were made with the
same settings, and skips the runs they hold (runs that ended in ``error`` are
tried again).
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from spherebench.errors import UsageError

JOURNAL_FORMAT = "spherebench-journal/1"
# settings that must match for finished runs to be reused
RESUME_KEYS = ("time_limit_s", "seed", "planners", "configs", "overrides", "objective", "simplify", "iterations")


def journal_path(results_path: str | Path) -> Path:
    return Path(f"{results_path}.journal")


def config_of(record: dict[str, Any]) -> str:
    """A record's configuration name (a record from before configurations existed: its planner's)."""
    return record.get("config") or record["planner"]


def run_key(record: dict[str, Any]) -> tuple[str, str, int]:
    """(world, configuration, run)."""
    return (record["world"], config_of(record), int(record["run"]))


class Journal:
    """Appends records to the journal file, one flushed JSON line each."""

    def __init__(
        self,
        path: str | Path,
        settings: dict[str, Any],
        worlds: list[dict[str, Any]],
        previous: Iterable[dict[str, Any]] = (),
    ):
        self.path = Path(path)
        self._file = open(self.path, "w", encoding="utf-8")
        self._write({"format": JOURNAL_FORMAT, "settings": settings, "worlds": worlds})
        for record in previous:
            self._write(record)

    def _write(self, entry: dict[str, Any]) -> None:
        self._file.write(json.dumps(entry, allow_nan=False) + "\n")
        self._file.flush()
        os.fsync(self._file.fileno())

    def append(self, record: dict[str, Any]) -> None:
        self._write(record)

    def close(self, *, remove: bool) -> None:
        self._file.close()
        if remove:
            self.path.unlink(missing_ok=True)


def read_journal(path: str | Path) -> tuple[dict[str, Any] | None, list[dict[str, Any]]]:
    """(settings, records) from a journal; a line cut short by a crash is skipped."""
    settings = None
    records = []
    with open(path, encoding="utf-8") as lines:
        for number, line in enumerate(lines):
            try:
                entry = json.loads(line)
            except ValueError:
                continue  # the last line of a crashed run may be partial
            if number == 0 and entry.get("format") == JOURNAL_FORMAT:
                settings = entry.get("settings")
            elif isinstance(entry, dict) and "planner" in entry:
                records.append(entry)
    return settings, records


def finished_runs(results_path: str | Path, settings: dict[str, Any]) -> list[dict[str, Any]]:
    """The reusable records of an earlier, interrupted benchmark writing ``results_path``.

    Raises UsageError if nothing is there to resume from or the settings differ.
    """
    results_path = Path(results_path)
    found: dict[tuple[str, str, int], dict[str, Any]] = {}
    sources = []
    if results_path.is_file():
        try:
            document = json.loads(results_path.read_text(encoding="utf-8"))
        except ValueError:
            raise UsageError(f"--resume: {results_path} is not a readable results file") from None
        _check_same(document.get("settings", {}), settings, results_path)
        sources.append(document.get("runs", []))
    journal = journal_path(results_path)
    if journal.is_file():
        journal_settings, records = read_journal(journal)
        if journal_settings is not None:
            _check_same(journal_settings, settings, journal)
            sources.append(records)
    if not sources:
        raise UsageError(f"--resume: neither {results_path} nor {journal} exists; nothing to resume")
    for records in sources:
        for record in records:
            if record.get("status") != "error":
                found[run_key(record)] = record
    return list(found.values())


# what a setting missing from an older file means
_MISSING: dict[str, Any] = {"configs": {}}


def _check_same(previous: dict[str, Any], current: dict[str, Any], source: Path) -> None:
    for key in RESUME_KEYS:
        if previous.get(key, _MISSING.get(key)) != current.get(key, _MISSING.get(key)):
            raise UsageError(
                f"--resume: {source} was made with {key} = {previous.get(key)!r}, "
                f"not {current.get(key)!r}; rerun without --resume or with the same settings"
            )
