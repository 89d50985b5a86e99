"""World families for ``bench generate``: random, clutter, narrow, trap, shell, and random-box and
clutter-box in a box arena (docs/families.md).

Each family draws worlds from a seeded random stream, with documented
parameters and defaults; ``build.generate`` keeps a draw only once a path
through it is proven (or marks it unsolvable when asked to keep every draw).

>>> from spherebench.benchmarks.worlds.families import FAMILIES, resolve_params
>>> list(FAMILIES)
['random', 'clutter', 'narrow', 'trap', 'shell', 'random-box', 'clutter-box']
>>> resolve_params("narrow", ["clearance=0.25"])
{'clearance': 0.25, 'holes': 1, 'sphere_radius': 0.6, 'rim': 0.3}
"""

from __future__ import annotations

from typing import Any

from spherebench.benchmarks.worlds.families.base import Family
from spherebench.benchmarks.worlds.families.cups import SHELL, TRAP
from spherebench.benchmarks.worlds.families.params import resolve
from spherebench.benchmarks.worlds.families.scatter import CLUTTER, CLUTTER_BOX, RANDOM, RANDOM_BOX
from spherebench.benchmarks.worlds.families.wall import NARROW
from spherebench.errors import UsageError, did_you_mean

FAMILIES: dict[str, Family] = {f.name: f for f in (RANDOM, CLUTTER, NARROW, TRAP, SHELL, RANDOM_BOX, CLUTTER_BOX)}


def family(name: str) -> Family:
    """The family called ``name`` (UsageError listing the families otherwise)."""
    if name not in FAMILIES:
        hint = did_you_mean(name, FAMILIES)
        raise UsageError(f"unknown family {name!r}{hint}; the families are {', '.join(FAMILIES)}")
    return FAMILIES[name]


def resolve_params(name: str, assignments: list[str] | None) -> dict[str, Any]:
    """Every parameter of family ``name`` from ``NAME=VALUE`` items, defaults filled in, all checked."""
    chosen = family(name)
    params = resolve(name, chosen.params, assignments)
    chosen.check(params)
    return params
