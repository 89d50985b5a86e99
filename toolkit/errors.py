"""The toolkit's one exception family.

Outcomes of planning are values (see ``spherebench.planner.Status``); exceptions are
reserved for misuse, bad input and broken infrastructure, and all of them derive
from ``SpherebenchError`` so the command line can turn any of them into one line:
exit status 2 for bad input, 1 for ``InfrastructureError`` (the benchmark could not
run or go on).
"""


class SpherebenchError(Exception):
    """Base class of every error the toolkit raises on purpose."""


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


class WorkerStartError(InfrastructureError):
    """A worker process could not start or import what it needs: the benchmark cannot run (exit 1)."""
