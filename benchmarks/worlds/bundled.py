"""The worlds installed with the package (the repository's ``worlds/`` folder).

In a checkout ``benchmarks/worlds/files`` is a link to ``worlds/``; an installed
package holds copies of its files there.

``bench run crowded`` finds a bundled world by name when no file of that name
exists; ``bench worlds`` lists them; ``bench paper`` reads its six figures
from here unless told otherwise.
"""

from __future__ import annotations

from pathlib import Path

from spherebench.errors import WorldError, did_you_mean


def worlds_dir() -> Path:
    """The folder of the bundled world files."""
    return Path(__file__).resolve().parent / "files"


def bundled_worlds() -> dict[str, Path]:
    """Every bundled world file by name (its file's stem), sorted by name."""
    return {path.stem: path for path in sorted(worlds_dir().glob("*.json"))}


def resolve_world(argument: str) -> Path:
    """The world file an argument names: an existing file, else a bundled world of that name.

    >>> resolve_world("crowded").name
    'crowded.json'
    """
    path = Path(argument)
    if path.exists():
        return path
    found = bundled_worlds().get(argument)
    if found is not None:
        return found
    hint = did_you_mean(Path(argument).stem, bundled_worlds())
    raise WorldError(
        f"{argument}: no such file, and no bundled world of that name{hint} (bundled: {', '.join(bundled_worlds())})"
    )
