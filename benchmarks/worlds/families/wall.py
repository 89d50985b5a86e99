"""``narrow``: a wall of spheres across the arena, pierced by holes of a given clearance.

The wall lies in the plane x = 0; the start is on the x < 0 side, the goal on
the other.  With A = sphere_radius + rim (a wall sphere grown by the rim) and
c the clearance:

* a triangular lattice of spheres, spacing 0.7 * sqrt(3) * A, puts every point
  of the plane within 0.7 A of a centre, so the grown spheres leave no gap;
* each hole is a ring of spheres at distance D = A + c / 2 from the hole's
  centre h, at most 0.75 A apart, so the grown ring spheres touch h's disc of
  radius c / 2 and cover a band round it; lattice spheres are left out where the
  ring covers the plane (within E of h, E >= D, see ``Wall``);
* every radius is then set to the largest multiple of 0.001 that keeps its
  grown surface at least c / 2 from every hole centre (at most sphere_radius),
  so the rounding of the files never narrows a hole.

A path from one side to the other crosses the plane, and the only points of
the plane outside every grown sphere are in the holes; the widest disc in a
hole, clear of the grown spheres, has diameter c (to +0.002, the rounding).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from spherebench.benchmarks.worlds.families.base import ARENA_RADIUS, Draw, Family
from spherebench.benchmarks.worlds.families.params import Param, above, rim_param
from spherebench.benchmarks.worlds.families.shapes import floor3, hex_lattice, in_unit_disc, plane_norms, ring, rounded
from spherebench.errors import UsageError
from spherebench.world import MAX_OBSTACLES

# every point of the wall's plane is within this share of A of a lattice centre
LATTICE_COVER = 0.7
# ring centres are at most this share of A apart (along the ring)
RING_SPACING = 0.75
# start and goal: at x = -/+ this, (y, z) drawn uniformly from a disc of radius ENDPOINT_SPREAD
ENDPOINT_X = 7.0
ENDPOINT_SPREAD = 5.0


@dataclass(frozen=True)
class Wall:
    """The sizes that follow from the parameters (all lengths in world units)."""

    grown: float  # A = sphere_radius + rim
    ring_radius: float  # D: hole centre to ring centres
    ring_count: int
    spacing: float  # of the lattice
    cleared: float  # E: lattice centres closer than this to a hole centre are left out
    reach: float  # H: hole centres lie within this of the wall's centre, so every ring is inside the arena
    separation: float  # least distance between two hole centres

    @classmethod
    def of(cls, p: dict[str, Any]) -> Wall:
        grown = p["sphere_radius"] + p["rim"]
        ring_radius = grown + p["clearance"] / 2
        ring_count = max(6, math.ceil(2 * math.pi * ring_radius / (RING_SPACING * grown)))
        chord = 2 * ring_radius * math.sin(math.pi / ring_count)
        spacing = LATTICE_COVER * math.sqrt(3) * grown
        # adjacent grown ring spheres cover the band from D cos(pi/n) - w to D cos(pi/n) + w round h; beyond
        # E + spacing / sqrt(3) the lattice's nearest centre to any point is kept, so the two covers meet
        band = math.sqrt(grown * grown - chord * chord / 4)
        cleared = ring_radius * math.cos(math.pi / ring_count) + band - spacing / math.sqrt(3)
        assert cleared >= ring_radius, "a kept lattice sphere would narrow the hole"
        reach = round(ARENA_RADIUS - p["rim"] - ring_radius - grown, 9)  # 0 must stay 0, not -1e-16
        return cls(grown, ring_radius, ring_count, spacing, cleared, reach, 2 * (ring_radius + grown))

    def circle_radius(self, holes: int) -> float:
        """The least radius of a circle on which ``holes`` hole centres are ``separation`` apart."""
        return 0.0 if holes == 1 else self.separation / (2 * math.sin(math.pi / holes))

    def max_holes(self) -> int:
        holes = 1
        while not above(self.circle_radius(holes + 1), self.reach):
            holes += 1
        return holes


def check_narrow(p: dict[str, Any]) -> None:
    wall = Wall.of(p)
    if wall.reach < 0:
        widest = 2 * (ARENA_RADIUS - p["rim"] - 2 * wall.grown)
        raise UsageError(
            f"narrow: clearance {p['clearance']:g} leaves no room for a hole in the wall; with sphere_radius "
            f"{p['sphere_radius']:g} and rim {p['rim']:g} it can be at most {floor3(widest + 1e-9):g}"
        )
    if p["holes"] > wall.max_holes():
        raise UsageError(
            f"narrow: {p['holes']} holes of clearance {p['clearance']:g} do not fit in the wall; at most "
            f"{wall.max_holes()} do"
        )
    count = len(lattice(wall, p)) + p["holes"] * wall.ring_count
    if count > MAX_OBSTACLES:
        raise UsageError(
            f"narrow: these parameters need about {count} spheres; a world holds at most {MAX_OBSTACLES} "
            "(a larger sphere_radius or rim needs fewer)"
        )


def lattice(wall: Wall, p: dict[str, Any]) -> np.ndarray:
    """(k, 2) lattice centres reaching past the wall shrunk by the rim, so it covers all of it."""
    return hex_lattice(wall.spacing, ARENA_RADIUS - p["rim"] + wall.spacing)


def hole_centres(rng: np.random.Generator, wall: Wall, holes: int) -> np.ndarray:
    """(holes, 2) centres in the wall's plane: one anywhere within reach, more evenly spaced on a circle."""
    if holes == 1:
        return rounded(wall.reach * np.array([in_unit_disc(rng)]))
    low = wall.circle_radius(holes)
    radius = low + (wall.reach - low) * float(rng.random())
    return rounded(ring(holes, radius, 2 * math.pi * float(rng.random())))


def wall_spheres(wall: Wall, holes: np.ndarray, p: dict[str, Any]) -> tuple[np.ndarray, np.ndarray]:
    """Centres (k, 3) and radii (k,) of the wall: the lattice outside the holes, then each hole's ring."""
    full = lattice(wall, p)
    to_holes = np.stack([plane_norms(full - h) for h in holes], axis=1)
    flat = [full[np.all(to_holes >= wall.cleared, axis=1)]]
    flat += [h + ring(wall.ring_count, wall.ring_radius, 0.0) for h in holes]
    plane = rounded(np.concatenate(flat))
    centers = np.column_stack([np.zeros(len(plane)), plane])
    nearest = np.min(np.stack([plane_norms(plane - h) for h in holes], axis=1), axis=1)
    limit = nearest - p["rim"] - p["clearance"] / 2
    radii = np.array([min(p["sphere_radius"], floor3(float(x))) for x in limit])
    return centers, radii


def draw_narrow(rng: np.random.Generator, p: dict[str, Any]) -> Draw:
    wall = Wall.of(p)
    holes = hole_centres(rng, wall, p["holes"])
    centers, radii = wall_spheres(wall, holes, p)
    start = rounded([-ENDPOINT_X, *(ENDPOINT_SPREAD * np.array(in_unit_disc(rng)))])
    goal = rounded([ENDPOINT_X, *(ENDPOINT_SPREAD * np.array(in_unit_disc(rng)))])
    # straight through the first hole, square to the wall, entering and leaving 2 A from it
    entry = 2 * wall.grown
    witness = np.array([start, [-entry, *holes[0]], [entry, *holes[0]], goal])
    count = p["holes"]
    description = (
        f"narrow: a wall of {len(radii)} spheres of radius {p['sphere_radius']:g} across the arena (x = 0) "
        f"with {count} hole{'s' if count > 1 else ''} of clearance {p['clearance']:g}"
    )
    return Draw(centers, radii, start, goal, ARENA_RADIUS, p["rim"], description, witness)


NARROW = Family(
    name="narrow",
    summary="a wall of spheres across the arena with holes of a given clearance (narrow passages)",
    params=(
        Param(
            "clearance",
            0.5,
            "free diameter of each hole: the widest disc in the wall clear of the spheres grown by the rim",
            low=0.0,
            low_inclusive=False,
            length=True,
        ),
        Param("holes", 1, "number of holes (two or more are evenly spaced on a circle)", kind=int, low=1),
        Param("sphere_radius", 0.6, "radius of the wall's spheres", low=0.05, high=2.0, length=True),
        rim_param(),
    ),
    check=check_narrow,
    draw=draw_narrow,
)
