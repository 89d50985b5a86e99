"""The versions and machine recorded with every results file."""

from __future__ import annotations

import platform
from importlib import metadata
from typing import Any

from spherebench.benchmarks.running.cluster.active import environment_entry
from spherebench.validity import COMPILED
from spherebench.version import __version__


def environment() -> dict[str, Any]:
    """Versions and machine, recorded with every results file.

    When the runs went to a Dask cluster (``bench run --scheduler``), ``cluster``
    holds its scheduler and its workers (address, host, nthreads).
    """

    def version(package: str) -> str:
        try:
            return metadata.version(package)
        except metadata.PackageNotFoundError:
            return "not installed"

    found: dict[str, Any] = {
        "python": platform.python_version(),
        "ompl": version("ompl"),
        "numpy": version("numpy"),
        "python-fcl": version("python-fcl"),
        "trimesh": version("trimesh"),
        "spherebench": __version__,
        "core": "compiled" if COMPILED else "pure Python",
        "platform": platform.platform(),
        "host": platform.node(),
        "cpu": _cpu_name(),
    }
    cluster = environment_entry()
    if cluster is not None:
        found["cluster"] = cluster
    return found


def _cpu_name() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as info:
            for line in info:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()
