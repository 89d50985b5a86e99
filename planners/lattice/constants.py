"""The lattice's fixed layout, shared by the lattice planners and their plain-Python specifications.

The one module both sides import (``planners/lattice/*.py`` and ``planners/spec/*.py``): the 26
directions in their fixed order, the bit layout of the packed node keys, and how often a search
reads the clock.  It says what the lattice *is*; nothing here says how a search uses it.  Edge
costs, the convergence radius and the goal test are computed on each side from the raw
parameters, so that a mistake in one of them shows as a difference between the two.

``csrc/lattice_astar.c`` defines the same ``BITS``, ``BIAS``, ``MASK`` and ``CLOCK_EVERY`` and builds
its ``DIR`` by the same loop; the bit-for-bit tests of the core against the specifications would
see any difference.

>>> len(DIRECTIONS), DIRECTIONS[0].tolist(), DIRECTIONS[-1].tolist()
(26, [-1, -1, -1], [1, 1, 1])
>>> unpack(pack(-3, 0, 7)), pack(1, 0, 0) - pack(0, 0, 0) == OFFSET_KEYS[21]
((-3, 0, 7), True)
"""

from __future__ import annotations

import numpy as np

BITS = 21
"""Bits of each of i, j, k in a packed key."""
BIAS = 1 << (BITS - 1)
"""Added to each of i, j, k before packing, so that every field is non-negative."""
MASK = (1 << BITS) - 1
"""One field of a packed key."""

DIRECTIONS = np.array(
    [(dx, dy, dz) for dx in (-1, 0, 1) for dy in (-1, 0, 1) for dz in (-1, 0, 1) if (dx, dy, dz) != (0, 0, 0)],
    dtype=np.int64,
)
"""The 26 lattice moves (26, 3) int64, x slowest: the order of the successors and of every tie between moves.

Direction ``n`` and ``25 - n`` are opposite (the list is symmetric about its middle)."""

OFFSET_KEYS: list[int] = [(int(dx) << (2 * BITS)) + (int(dy) << BITS) + int(dz) for dx, dy, dz in DIRECTIONS]
"""What each direction adds to a packed key: the neighbour of ``key`` along direction n is ``key + OFFSET_KEYS[n]``."""

CLOCK_EVERY = 64
"""How many expansions a search makes between two looks at the clock."""


def pack(i: int, j: int, k: int) -> int:
    """The integer key of lattice index (i, j, k)."""
    return ((i + BIAS) << (2 * BITS)) | ((j + BIAS) << BITS) | (k + BIAS)


def unpack(key: int) -> tuple[int, int, int]:
    """The lattice index (i, j, k) of ``key``."""
    return ((key >> (2 * BITS)) & MASK) - BIAS, ((key >> BITS) & MASK) - BIAS, (key & MASK) - BIAS
