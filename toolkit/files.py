"""Writing output files so that a crash never leaves one half-written, and reading JSON files.

A JSON file that is not valid JSON is explained the way a person would fix it:
Python's json names the place where the parser gave up, which for the most
common slips is not where the slip is (a missing comma is reported at the start
of the *next* value, a trailing comma at the bracket after it); ``explain``
moves the place back to the mistake itself and names the cause:

>>> text = '{"a": 1\\n "b": 2}'
>>> m = explain(text, _error(text))
>>> (m.line, m.column, m.cause)
(1, 8, 'a comma is missing after this value')
>>> print("\\n".join(m.excerpt()))
    1 | {"a": 1
      |        ^
"""

from __future__ import annotations

import json
import os
import re
import tempfile
import unicodedata
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from spherebench.errors import SpherebenchError, UsageError, did_you_mean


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
    (``explain`` below).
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


# --------------------------------------------------------------------------- JSON mistakes


HINT = (
    "hint: the usual causes are a missing or trailing comma, a comment, single quotes, an unquoted key, NaN or Infinity"
)
# a source line longer than this is shown as a window around the mistake
EXCERPT_WIDTH = 100
# a string literal (skipped), or a bare NaN / Infinity outside strings
_CONSTANT = re.compile(r'"(?:[^"\\]|\\.)*"|(-?Infinity|NaN)')


@dataclass(frozen=True)
class JsonMistake:
    """Where the mistake is (1-based line and column, as editors count) and what it is."""

    text: str
    position: int
    cause: str

    @property
    def line(self) -> int:
        return self.text.count("\n", 0, self.position) + 1

    @property
    def column(self) -> int:
        return self.position - (self.text.rfind("\n", 0, self.position) + 1) + 1

    def excerpt(self) -> list[str]:
        """The source line, numbered, and a caret under the mistake (two lines)."""
        begin = self.text.rfind("\n", 0, self.position) + 1
        end = self.text.find("\n", self.position)
        source = self.text[begin : len(self.text) if end < 0 else end].rstrip("\r")
        column = self.column - 1
        if len(source) > EXCERPT_WIDTH:  # e.g. a whole world on one line: show the part around the mistake
            left = max(0, min(column - EXCERPT_WIDTH // 2, len(source) - EXCERPT_WIDTH))
            shown = source[left : left + EXCERPT_WIDTH]
            prefix, suffix = ("..." if left else ""), ("..." if left + EXCERPT_WIDTH < len(source) else "")
            source, column = prefix + shown + suffix, column - left + len(prefix)
        number = f"{self.line:>5}"
        return [f"{number} | {_printable(source)}", f"{' ' * len(number)} | {' ' * column}^"]


def explain(text: str, error: json.JSONDecodeError | None) -> JsonMistake:
    """The mistake behind ``error`` in ``text`` (None: a NaN or Infinity literal)."""
    if error is None:
        return _constant(text)
    position = min(error.pos, len(text))
    message = error.msg
    here = text[position:]
    before = _back_over_space(text, position)  # index of the last non-blank character before the error, or -1

    if not text.strip():
        return JsonMistake(text, 0, "the file is empty (a world is one JSON object, {...})")
    if message.startswith("Unexpected UTF-8 BOM"):
        return JsonMistake(text, 0, "the file starts with a byte order mark: save it as UTF-8 without BOM")
    if here.startswith(("//", "/*")) or (here.startswith("#") and message.startswith("Expecting")):
        return JsonMistake(text, position, 'a comment: JSON has none (put notes in the "description" field)')
    if not here.strip() and message.startswith("Expecting"):
        return JsonMistake(
            text, len(text.rstrip()), "the file ends too soon: a closing ] or } is missing, or the file is cut short"
        )
    if message == "Expecting ',' delimiter":
        if here.startswith("'"):
            return JsonMistake(text, position, "single quotes: JSON strings take double quotes")
        return JsonMistake(text, before + 1, "a comma is missing after this value")
    if message.startswith("Expecting property name") or message == "Expecting value":
        if before >= 0 and text[before] == "," and here[:1] in ("]", "}"):
            return JsonMistake(text, before, f"a trailing comma: JSON allows no comma before {here[0]}")
        if here.startswith("'"):
            return JsonMistake(text, position, "single quotes: JSON strings and keys take double quotes")
        word = re.match(r"[A-Za-z_][A-Za-z0-9_]*", here)
        if word and message.startswith("Expecting property name"):
            return JsonMistake(text, position, f'an unquoted key: write "{word.group()}" in double quotes')
        if word and word.group() in ("True", "False", "None"):
            fixed = {"True": "true", "False": "false", "None": "null"}[word.group()]
            return JsonMistake(text, position, f"{word.group()} is Python: JSON writes {fixed}")
        if word:
            return JsonMistake(text, position, f"{word.group()} is not a JSON value: a string takes double quotes")
        if message.startswith("Expecting property name"):
            return JsonMistake(text, position, "a key is expected here, in double quotes")
        expected = 'a value is expected here (a number, a "string", true, false, null, [...] or {...})'
        return JsonMistake(text, position, expected)
    if message == "Expecting ':' delimiter":
        return JsonMistake(text, before + 1, "a colon is missing after this key")
    if message == "Extra data":
        return JsonMistake(
            text, position, "text after the end of the JSON: an extra ] or }, or a second value where one belongs"
        )
    if message.startswith("Unterminated string"):
        return JsonMistake(
            text, position, "a string that never ends: its closing double quote is missing (or the file is cut short)"
        )
    if message.startswith("Invalid control character"):
        return JsonMistake(text, position, "a line break or tab inside a string: write \\n or \\t")
    if message.startswith("Invalid \\escape") or message.startswith("Invalid \\u"):
        return JsonMistake(text, position, "a backslash that JSON does not allow: write \\\\ for one (or / in paths)")
    return JsonMistake(text, position, message[:1].lower() + message[1:])


def _constant(text: str) -> JsonMistake:
    for match in _CONSTANT.finditer(text):
        if match.group(1):
            return JsonMistake(
                text, match.start(1), f"{match.group(1)} is not a number JSON allows: write a finite number"
            )
    return JsonMistake(text, 0, "NaN or Infinity is not a number JSON allows")


def _back_over_space(text: str, position: int) -> int:
    index = position - 1
    while index >= 0 and text[index] in " \t\r\n":
        index -= 1
    return index


def _printable(text: str) -> str:
    # the line goes to a terminal: a tab stays one column wide (the caret counts characters), and no
    # control or invisible character reaches it
    return "".join(" " if c == "\t" else ("?" if unicodedata.category(c).startswith("C") else c) for c in text)


def _error(text: str) -> json.JSONDecodeError:
    """The error json raises for ``text`` (for the doctests)."""
    try:
        json.loads(text)
    except json.JSONDecodeError as error:
        return error
    raise ValueError("valid JSON")
