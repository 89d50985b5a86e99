"""Geometry the families are built from: random directions, lattices of sphere centres, rounding.

Determinism across machines: random values come from numpy's PCG64 stream
(``Generator.random``, bit-exact everywhere), and positions are made from them
with + - * / and square roots, which IEEE 754 rounds the same way on every
machine.  Matrix products are avoided (BLAS may sum in another order or fuse
multiply-adds).  The few sines and cosines come from Python's ``math`` (the
platform's C library); every coordinate is rounded to 0.001 before it is
written, so a last-bit difference there cannot show in a file.
"""

from __future__ import annotations

import math

import numpy as np

from spherebench.benchmarks.worlds.families.params import DECIMALS
from spherebench.geometry import norms

SCALE = 10**DECIMALS


def rounded(values) -> np.ndarray:
    """``values`` rounded to 0.001 (adding 0.0 turns -0.0 into 0.0): same shape, float."""
    return np.round(np.asarray(values, dtype=float), DECIMALS) + 0.0


def floor3(value: float) -> float:
    """The largest multiple of 0.001 not above ``value``."""
    return math.floor(value * SCALE) / SCALE


def plane_norms(vectors) -> np.ndarray:
    """Euclidean norm of each row of ``vectors`` (n, 2): (n,) float, summed in a fixed order."""
    v = np.asarray(vectors, dtype=float).reshape(-1, 2)
    return np.sqrt(v[:, 0] * v[:, 0] + v[:, 1] * v[:, 1])


def in_unit_ball(rng: np.random.Generator) -> np.ndarray:
    """A point drawn uniformly from the unit ball: (3,) float, by rejection from the cube."""
    while True:
        v = rng.random(3) * 2.0 - 1.0
        if (v[0] * v[0] + v[1] * v[1]) + v[2] * v[2] <= 1.0:
            return v


def in_unit_disc(rng: np.random.Generator) -> tuple[float, float]:
    """A point drawn uniformly from the unit disc, by rejection from the square."""
    while True:
        x, y = rng.random(2) * 2.0 - 1.0
        if x * x + y * y <= 1.0:
            return float(x), float(y)


def direction(rng: np.random.Generator) -> np.ndarray:
    """A uniformly random unit vector: (3,) float."""
    while True:
        v = in_unit_ball(rng)
        length = float(norms(v)[0])
        if length > 1e-3:  # far from the origin, so the division loses nothing
            return v / length


def frame(axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors (3,) that make a right-handed orthonormal frame with the unit vector ``axis``."""
    helper = np.zeros(3)
    helper[int(np.argmin(np.abs(axis)))] = 1.0  # the coordinate axis least parallel to ``axis``
    first = np.cross(axis, helper)
    first = first / norms(first)[0]
    return first, np.cross(axis, first)


def hex_lattice(spacing: float, reach: float) -> np.ndarray:
    """Points of a triangular lattice of ``spacing`` within ``reach`` of the origin: (k, 2) float.

    Every point of the plane is within ``spacing / sqrt(3)`` of a lattice point.
    """
    # rows j reach y = j * spacing * sqrt(3) / 2, and row j is offset by j / 2: indices to 2 reach / spacing suffice
    count = math.ceil(2 * reach / spacing) + 2
    i, j = np.meshgrid(np.arange(-count, count + 1), np.arange(-count, count + 1), indexing="ij")
    x = spacing * (i.ravel() + 0.5 * j.ravel())
    y = spacing * (math.sqrt(3.0) / 2.0) * j.ravel()
    keep = x * x + y * y <= reach * reach
    return np.stack([x[keep], y[keep]], axis=1)


def ring(count: int, radius: float, phase: float) -> np.ndarray:
    """``count`` points evenly spaced on a circle of ``radius`` round the origin: (count, 2) float."""
    angles = [phase + 2.0 * math.pi * k / count for k in range(count)]
    return radius * np.array([[math.cos(a), math.sin(a)] for a in angles]).reshape(-1, 2)


def cap_rings(radius: float, lip: float, spacing: float) -> list[tuple[float, int]]:
    """The rings of ``cap_lattice``: (polar angle, number of centres) each, the pole first."""
    steps = max(1, math.ceil(radius * lip / spacing))
    delta = lip / steps
    rings = [(0.0, 1)]
    for j in range(1, steps + 1):
        polar = j * delta
        low, high = polar - delta / 2, min(polar + delta / 2, lip)
        widest = 1.0 if low <= math.pi / 2 <= high else max(math.sin(low), math.sin(high))
        rings.append((polar, max(3, math.ceil(2.0 * math.pi * radius * widest / spacing))))
    return rings


def cap_lattice(radius: float, lip: float, spacing: float, phase: float) -> np.ndarray:
    """Sphere centres covering a spherical cap, in rings of latitude: (k, 3) float, the pole on +z.

    The cap is every point of the sphere of ``radius`` round the origin within
    polar angle ``lip`` of the +z pole; the last ring lies exactly at ``lip``.
    Rings are at most ``spacing`` apart along a meridian, and within a ring the
    centres are at most ``spacing`` apart along every latitude the ring serves,
    so every point of the cap is within ``spacing`` of a centre (a path along its
    latitude, then its meridian, reaches one within spacing / 2 + spacing / 2).
    """
    rows = []
    for j, (polar, count) in enumerate(cap_rings(radius, lip, spacing)):
        flat = ring(count, radius * math.sin(polar), phase + math.pi * j / count)
        rows.append(np.column_stack([flat, np.full(count, radius * math.cos(polar))]))
    return np.concatenate(rows)


def place(local: np.ndarray, origin: np.ndarray, axes: tuple[np.ndarray, np.ndarray, np.ndarray]) -> np.ndarray:
    """Local coordinates (k, 3) to world coordinates: origin + x * axes[0] + y * axes[1] + z * axes[2]."""
    x, y, z = local[:, :1], local[:, 1:2], local[:, 2:3]
    return ((origin + x * axes[0]) + y * axes[1]) + z * axes[2]
