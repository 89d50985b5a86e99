"""Suggestions for a mistyped name: "did you mean ...?".

Every refusal of an unknown name (a world key, a planner, a parameter, a
family, a bundled world, a file format) adds the closest valid names, found
with difflib; a name that differs only in case comes first.

>>> did_you_mean("RRTConnect", ["astar", "rrt", "rrtconnect", "rrtstar"])
" (did you mean 'rrtconnect'?)"
>>> did_you_mean("obstacle", ["name", "obstacles", "start"])
" (did you mean 'obstacles'?)"
>>> did_you_mean("zzz", ["astar", "rrt"])
''
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable

MAX_SUGGESTIONS = 3
# difflib's similarity ratio a suggestion needs (its own default, 0.6, misses e.g. "stp" for "step")
CUTOFF = 0.55


def closest(name: object, choices: Iterable[str], n: int = MAX_SUGGESTIONS) -> list[str]:
    """Up to ``n`` of ``choices`` closest to ``name``: case-insensitive equals first, then difflib's best."""
    choices = list(dict.fromkeys(str(c) for c in choices))
    text = str(name)
    folded = text.casefold()
    same = [c for c in choices if c.casefold() == folded and c != text]
    by_fold = {c.casefold(): c for c in reversed(choices)}
    near = difflib.get_close_matches(folded, list(by_fold), n=n, cutoff=CUTOFF)
    found = same + [by_fold[c] for c in near if by_fold[c] not in same and by_fold[c] != text]
    return found[:n]


def did_you_mean(name: object, choices: Iterable[str]) -> str:
    """`` (did you mean 'x'?)`` or `` (did you mean 'x' or 'y'?)``, or "" when nothing is close."""
    found = closest(name, choices)
    if not found:
        return ""
    quoted = [repr(c) for c in found]
    listed = quoted[0] if len(quoted) == 1 else ", ".join(quoted[:-1]) + " or " + quoted[-1]
    return f" (did you mean {listed}?)"
