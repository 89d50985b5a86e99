"""The open cluster connection, if any: the results' environment lists its scheduler and workers."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from spherebench.benchmarks.running.cluster.client import ClusterSession

_active: ClusterSession | None = None


def active() -> ClusterSession | None:
    """The open cluster connection (the results' environment lists its workers), or None."""
    return _active


def set_active(session: ClusterSession | None) -> None:
    global _active
    _active = session


def environment_entry() -> dict[str, Any] | None:
    """The open cluster's scheduler and workers, for the results' environment (None: the runs ran here)."""
    session = active()
    return None if session is None else session.environment()
