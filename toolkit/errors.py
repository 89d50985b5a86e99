"""The toolkit's one exception family.

Outcomes of planning are values (see ``spherebench.planner.Status``); exceptions are
reserved for misuse and bad input, and all of them derive from
``SpherebenchError`` so the command line can turn any of them into one line
and exit status 2.
"""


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


class SpherebenchWarning(UserWarning):
    """Something the user should know that does not stop anything (``bench`` prints it as ``warning: ...``)."""


class WorldWarning(SpherebenchWarning):
    """A world that loads, but probably is not what its author meant (e.g. its start is at its goal)."""


class WorkerStartError(SpherebenchError):
    """A worker process could not start or import what it needs: the benchmark cannot run (exit 1)."""
