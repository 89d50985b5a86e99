"""The toolkit's one exception family.

Outcomes of planning are values (see ``spherebench.planner.Status``); exceptions are
reserved for misuse, bad input and broken infrastructure, and all of them derive
from ``SpherebenchError`` so the command line can turn any of them into one line:
exit status 2 for bad input, 1 for ``InfrastructureError`` (the benchmark could not
run or go on).

``did_you_mean`` adds the closest valid names to every refusal of an unknown
name (a world key, a planner, a parameter, a family, a bundled world, a file
format), found with difflib; a name that differs only in case comes first:

>>> did_you_mean("RRTConnect", ["astar", "rrt", "rrtconnect", "rrtstar"])
" (did you mean 'rrtconnect'?)"
>>> did_you_mean("obstacle", ["name", "obstacles", "start"])
" (did you mean 'obstacles'?)"
>>> did_you_mean("zzz", ["astar", "rrt"])
''
"""

import difflib
from collections.abc import Iterable


class SpherebenchError(Exception):
    """Base class of every error the toolkit raises on purpose.

    ``str(error)`` is the one line that says what is wrong; ``detail`` holds
    lines that show it (e.g. the source line of a JSON mistake with a caret
    under it), which the command line prints below that line.
    """

    detail: tuple[str, ...] = ()

    def with_detail(self, *lines: str):
        """This error, with ``lines`` to print below its message."""
        self.detail = tuple(lines)
        return self


class WorldError(SpherebenchError):
    """A world file (or world dictionary) is unreadable or breaks the contract."""


class ParameterError(SpherebenchError):
    """A planner parameter is unknown or out of range."""


class UsageError(SpherebenchError):
    """A command-line option or API argument is wrong."""


class InfrastructureError(SpherebenchError):
    """What the runs need failed, not a planner: the benchmark stops (exit 1), its finished runs are kept.

    Runs that never ran for this reason are not results: they are not recorded, and
    ``bench run --resume`` runs them.
    """


class SpherebenchWarning(UserWarning):
    """Something the user should know that does not stop anything (``bench`` prints it as ``warning: ...``)."""


class WorldWarning(SpherebenchWarning):
    """A world that loads, but probably is not what its author meant (e.g. its start is at its goal)."""


class WorkerStartError(InfrastructureError):
    """A worker process could not start or import what it needs: the benchmark cannot run (exit 1)."""


# --------------------------------------------------------------------------- suggestions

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
