"""Writing output files so that a crash never leaves one half-written."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any

from spherebench.errors import SpherebenchError, UsageError
from spherebench.json_mistakes import HINT, explain
from spherebench.names import did_you_mean


def check_writable(path: str | Path, what: str) -> Path:
    """Fail now (UsageError) if ``path`` could not be written later.

    Called before any planning starts, so a typo in an output path costs
    nothing.  Checks that the folder exists and is writable and that the path
    is not a folder.
    """
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    if path.is_dir():
        raise UsageError(f"{what} {path}: is a directory")
    if not folder.is_dir():
        raise UsageError(f"{what} {path}: folder {folder} does not exist")
    if not os.access(folder, os.W_OK) or (path.exists() and not os.access(path, os.W_OK)):
        raise UsageError(f"{what} {path}: not writable")
    return path


def write_atomic(path: str | Path, data: str | bytes) -> None:
    """Write ``data`` to ``path`` via a temporary file in the same folder and a rename.

    Readers see either the old file or the whole new one, never a part.
    """
    path = Path(path)
    payload = data if isinstance(data, bytes) else data.encode("utf-8")  # text as UTF-8, newlines as given
    handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent or ".")
    try:
        # mkstemp makes the file private (0600); give it the mode a plain open() would
        os.chmod(temporary, 0o666 & ~_umask())
        with os.fdopen(handle, "wb") as out:
            out.write(payload)
            out.flush()
            os.fsync(out.fileno())
        os.replace(temporary, path)
    except BaseException:
        try:
            os.unlink(temporary)
        except FileNotFoundError:
            pass
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _reject_constant(name: str):
    raise ValueError(f"{name} is not a number JSON allows")


def read_json(path: str | Path, error: type[SpherebenchError], kind: str) -> Any:
    """Parse the JSON file ``path`` (a ``kind``, e.g. "world file"), or raise ``error`` in one line.

    Python's json accepts NaN and Infinity literals by default; the contract does not.
    A file that is not JSON gets ``file: line L, column C: not valid JSON: cause``, the line
    of the mistake itself (not where the parser stopped) and a caret, in ``detail``
    (``spherebench.json_mistakes``).
    """
    path = Path(path)
    source = str(path)
    if path.is_dir():
        raise error(f"{source}: is a directory, not a {kind}")
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise error(f"{source}: no such {'file' if kind == 'world file' else kind}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise error(f"{source}: cannot read ({exc.__class__.__name__}: {exc})") from None
    try:
        return json.loads(text, parse_constant=_reject_constant)
    except ValueError as exc:
        # a JSONDecodeError knows where the parser stopped; a NaN or Infinity refused by _reject_constant does not
        mistake = explain(text, exc if isinstance(exc, json.JSONDecodeError) else None)
        raise error(
            f"{source}: line {mistake.line}, column {mistake.column}: not valid JSON: {mistake.cause}"
        ).with_detail(*mistake.excerpt(), HINT) from None
    except RecursionError:
        raise error(f"{source}: not valid JSON (nested too deeply)") from None


def format_of(path: str | Path, formats, what: str, kind: str) -> str:
    """The lower-case extension of ``path`` if it is one of ``formats``, else UsageError naming them.

    ``what`` names the option or file ("--plot"), ``kind`` the sort of file ("picture").
    """
    suffix = Path(path).suffix.lower()
    if suffix not in formats:
        raise UsageError(
            f"{what} {path}: unknown {kind} format {suffix or '(no extension)'!r}{did_you_mean(suffix, formats)}; "
            f"use one of {', '.join(formats)}"
        )
    return suffix
