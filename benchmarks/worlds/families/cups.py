"""``trap`` and ``shell``: spherical caps of spheres, a cup facing the start or a shell round the goal.

Both are caps of a sphere centred at the arena's centre, built by
``shapes.cap_lattice`` with centres at most 0.8 A apart (A = sphere_radius +
rim), so every point of the cap is within 0.8 A of a centre and no path
crosses it: the only way into the cap is through its opening.  The *opening*
is the diameter of the widest ball centred on the axis, in the plane of the
lip ring, that is clear of every sphere grown by the rim.  Every radius is set
to the largest multiple of 0.001 that keeps the grown surface at least
opening / 2 from that centre (at most sphere_radius), so the rounding of the
files never narrows the opening.

* ``trap``: a cup whose mouth faces the start and whose bottom faces the goal,
  all three on one line through the centre (the paper's Fig. 2(a)): the
  straight line leads into the cup.
* ``shell``: the goal inside a shell whose one opening faces away from the
  start (the paper's Fig. 2(c)): the way in is round the back.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from spherebench.benchmarks.worlds.families.base import ARENA_RADIUS, ENDPOINT_CLEARANCE, WAY_ROUND, Draw, Family
from spherebench.benchmarks.worlds.families.params import Param, above, rim_param
from spherebench.benchmarks.worlds.families.shapes import (
    cap_lattice,
    cap_rings,
    direction,
    floor3,
    frame,
    in_unit_ball,
    place,
    rounded,
)
from spherebench.errors import UsageError
from spherebench.geometry import norms
from spherebench.world import MAX_OBSTACLES

# centres of a cap are at most this share of A apart
CAP_SPACING = 0.8
# the witness path round a shell: a polygon of this many sides over the half turn, outside the grown shell
ARC_STEPS = 8


def _sphere_param(default: float) -> Param:
    return Param("sphere_radius", default, "radius of the spheres", low=0.05, high=2.0, length=True)


def _largest_cap(p: dict[str, Any]) -> float:
    """The largest cap radius that leaves WAY_ROUND of free room to the wall shrunk by the rim."""
    return ARENA_RADIUS - p["rim"] - p["sphere_radius"] - p["rim"] - WAY_ROUND


def _check_count(family: str, radius: float, lip: float, p: dict[str, Any]) -> None:
    count = sum(n for _, n in cap_rings(radius, lip, CAP_SPACING * (p["sphere_radius"] + p["rim"])))
    if count > MAX_OBSTACLES:
        raise UsageError(
            f"{family}: these parameters need {count} spheres; a world holds at most {MAX_OBSTACLES} "
            "(a larger sphere_radius or rim needs fewer)"
        )


def cap(radius: float, lip: float, pole: np.ndarray, rng: np.random.Generator, p: dict[str, Any]) -> np.ndarray:
    """Rounded centres (k, 3) of a cap of ``radius`` round the origin, within polar angle ``lip`` of ``pole``."""
    grown = p["sphere_radius"] + p["rim"]
    local = cap_lattice(radius, lip, CAP_SPACING * grown, 2 * math.pi * float(rng.random()))
    first, second = frame(pole)
    return rounded(place(local, np.zeros(3), (first, second, pole)))


def radii_for(centers: np.ndarray, mouth: np.ndarray, p: dict[str, Any]) -> np.ndarray:
    """(k,) radii: sphere_radius, or less where needed to keep opening / 2 free round ``mouth``."""
    limit = norms(centers - mouth) - p["rim"] - p["opening"] / 2
    return np.array([min(p["sphere_radius"], floor3(float(x))) for x in limit])


def on_axis(rng: np.random.Generator, axis: np.ndarray, low: float, high: float) -> np.ndarray:
    """A point (3,) on ``axis`` at a distance from the centre drawn uniformly from [low, high]."""
    return rounded((low + (high - low) * float(rng.random())) * axis)


# --------------------------------------------------------------------------- trap


def cup_shape(p: dict[str, Any]) -> tuple[float, float]:
    """The cup's sphere radius and lip angle (from the bottom) for its depth and opening.

    With b = opening / 2 + A (the lip ring's distance from the axis): the
    radius is (depth^2 + b^2) / (2 depth), and the lip lies depth below the bottom.
    """
    b = p["opening"] / 2 + p["sphere_radius"] + p["rim"]
    radius = (p["depth"] * p["depth"] + b * b) / (2 * p["depth"])
    return radius, math.acos(1 - p["depth"] / radius)


def check_trap(p: dict[str, Any]) -> None:
    least = p["opening"] / 2 + p["sphere_radius"] + p["rim"]
    if above(least, p["depth"]):
        raise UsageError(
            f"trap: depth {p['depth']:g} is less than opening / 2 + sphere_radius + rim = {least:g}; "
            "the cup must be at least a hemisphere deep"
        )
    radius, lip = cup_shape(p)
    if above(radius, _largest_cap(p)):
        raise UsageError(
            f"trap: depth {p['depth']:g} and opening {p['opening']:g} make a cup of radius {radius:.4g}; "
            f"at most {_largest_cap(p):.4g} leaves a way round it in the arena"
        )
    _check_count("trap", radius, lip, p)


def draw_trap(rng: np.random.Generator, p: dict[str, Any]) -> Draw:
    radius, lip = cup_shape(p)
    axis = direction(rng)  # from start to goal; the cup's bottom is on +axis, its mouth on -axis
    centers = cap(radius, lip, axis, rng, p)
    mouth = radius * math.cos(lip) * axis
    radii = radii_for(centers, mouth, p)
    low = radius + p["sphere_radius"] + p["rim"] + ENDPOINT_CLEARANCE
    high = ARENA_RADIUS - p["rim"] - ENDPOINT_CLEARANCE
    start, goal = on_axis(rng, -axis, low, high), on_axis(rng, axis, low, high)
    description = (
        f"trap: a cup of {len(radii)} spheres (depth {p['depth']:g}, opening {p['opening']:g}) whose mouth faces "
        "the start and whose bottom faces the goal"
    )
    return Draw(centers, radii, start, goal, ARENA_RADIUS, p["rim"], description)


TRAP = Family(
    name="trap",
    summary="a cup facing the start, its bottom toward the goal: a local minimum",
    params=(
        Param(
            "depth",
            4.0,
            "lip ring's plane to the bottom sphere's centre (at least opening/2 + sphere_radius + rim)",
            low=0.0,
            low_inclusive=False,
            length=True,
        ),
        Param(
            "opening",
            4.0,
            "free diameter of the mouth: the widest ball in it clear of the spheres grown by the rim",
            low=0.0,
            low_inclusive=False,
            length=True,
        ),
        _sphere_param(0.5),
        rim_param(),
    ),
    check=check_trap,
    draw=draw_trap,
)


# --------------------------------------------------------------------------- shell


def check_shell(p: dict[str, Any]) -> None:
    grown = p["sphere_radius"] + p["rim"]
    widest = 2 * (p["shell_radius"] - grown)
    if above(grown + ENDPOINT_CLEARANCE, p["shell_radius"]):
        raise UsageError(
            f"shell: shell_radius {p['shell_radius']:g} leaves no room for the goal inside; it must be at least "
            f"sphere_radius + rim + {ENDPOINT_CLEARANCE:g} = {grown + ENDPOINT_CLEARANCE:g}"
        )
    if above(p["opening"], widest):
        raise UsageError(
            f"shell: opening {p['opening']:g} is wider than the shell allows; at most 2 * (shell_radius - "
            f"sphere_radius - rim) = {widest:.4g}"
        )
    if above(p["shell_radius"], _largest_cap(p)):
        raise UsageError(
            f"shell: shell_radius {p['shell_radius']:g} is too large; at most {_largest_cap(p):.4g} leaves a way "
            "round it in the arena"
        )
    _check_count("shell", p["shell_radius"], shell_lip(p), p)


def shell_lip(p: dict[str, Any]) -> float:
    """The lip ring's angle from the closed pole: its distance from the axis is opening / 2 + A."""
    b = p["opening"] / 2 + p["sphere_radius"] + p["rim"]
    return math.pi - math.asin(min(1.0, b / p["shell_radius"]))


def draw_shell(rng: np.random.Generator, p: dict[str, Any]) -> Draw:
    radius, grown = p["shell_radius"], p["sphere_radius"] + p["rim"]
    lip = shell_lip(p)  # from the closed pole, which faces the start
    axis = direction(rng)  # from the start toward the opening
    centers = cap(radius, lip, -axis, rng, p)
    mouth = -radius * math.cos(lip) * axis
    radii = radii_for(centers, mouth, p)
    start = on_axis(rng, -axis, radius + grown + ENDPOINT_CLEARANCE, ARENA_RADIUS - p["rim"] - ENDPOINT_CLEARANCE)
    goal = rounded((radius - grown - ENDPOINT_CLEARANCE) * in_unit_ball(rng))
    description = (
        f"shell: the goal inside a shell of {len(radii)} spheres (radius {radius:g}) whose one opening, "
        f"{p['opening']:g} wide, faces away from the start"
    )
    return Draw(centers, radii, start, goal, ARENA_RADIUS, p["rim"], description, _round_the_back(start, goal, axis, p))


def _round_the_back(start: np.ndarray, goal: np.ndarray, axis: np.ndarray, p: dict[str, Any]) -> np.ndarray:
    """A path (n, 3): round the outside of the shell in a half turn, in along the axis through the opening."""
    side, _ = frame(axis)
    half_step = math.pi / (2 * ARC_STEPS)
    # the polygon's edges stay 0.25 outside the grown shell
    reach = (p["shell_radius"] + p["sphere_radius"] + p["rim"] + 0.25) / math.cos(half_step)
    arc = [
        reach * (-math.cos(2 * k * half_step) * axis + math.sin(2 * k * half_step) * side) for k in range(ARC_STEPS + 1)
    ]
    return np.array([start, *arc, np.zeros(3), goal])


SHELL = Family(
    name="shell",
    summary="the goal inside a shell of spheres with one opening, facing away from the start",
    params=(
        Param(
            "shell_radius",
            3.0,
            "radius of the shell (through the sphere centres)",
            low=0.0,
            low_inclusive=False,
            length=True,
        ),
        Param(
            "opening",
            1.5,
            "free width of the opening: the widest ball in it clear of the spheres grown by the rim",
            low=0.0,
            low_inclusive=False,
            length=True,
        ),
        _sphere_param(0.5),
        rim_param(),
    ),
    check=check_shell,
    draw=draw_shell,
)
