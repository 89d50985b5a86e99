"""Sphere worlds: the data model, loading from JSON, and validation.

A world is a configuration space (the *boundary*: the paper's ball, or an
axis-aligned box) holding ball obstacles, a start, a goal, a goal tolerance and
a safety rim, as ``docs/world-format.md`` defines it.

Two ways in:

* ``load_world(path)`` reads and validates a file: every problem is a
  ``WorldError`` whose message names the file and the field.
* ``World(...)`` builds one in code.  Only the shape of the data is checked
  there, so that a planner handed an impossible start or goal can answer with a
  status (``invalid_start`` / ``invalid_goal``) instead of an exception.

>>> w = world_from_dict({"boundary": {"center": [0, 0, 0], "radius": 10},
...                      "obstacles": [], "start": [0, 0, 0], "goal": [1, 0, 0]})
>>> w.goal_tolerance, w.safety_rim
(0.02, 0.0)
"""

from __future__ import annotations

import json
import math
import unicodedata
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from fractions import Fraction
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from spherebench.errors import WorldError, WorldWarning, did_you_mean
from spherebench.files import read_json

DEFAULT_GOAL_TOLERANCE = 0.02
DEFAULT_SAFETY_RIM = 0.0
# Far more than any planner here can use; refusing sooner keeps a stray file
# (or a hostile one) from exhausting memory while it is validated.
MAX_OBSTACLES = 250_000

TOP_LEVEL_KEYS = (
    "name",
    "description",
    "boundary",
    "safety_rim",
    "start",
    "goal",
    "goal_tolerance",
    "obstacles",
    "planners",
    "generator",
    "reference",
    "source",
)
# a boundary is a ball (center, radius) or an axis-aligned box (min, max): exactly one of the two
BALL_KEYS = ("center", "radius")
BOX_KEYS = ("min", "max")
BOUNDARY_KEYS = BALL_KEYS + BOX_KEYS
OBSTACLE_KEYS = ("center", "radius", "name")
# what ``bench generate`` records about how a world was made (docs/families.md)
GENERATOR_KEYS = ("family", "params", "seed", "index", "solvable")
# optional in a generator record: how solvability was proven (files from before it was recorded lack it)
GENERATOR_OPTIONAL_KEYS = ("proof",)
# the shortest valid path ``bench reference`` found (docs/world-format.md): an upper bound on the true one
REFERENCE_KEYS = ("length", "planner", "time_limit_s", "date")
# where ``bench import`` made the world from (docs/import.md): the file, its digest, the cover's settings and results
SOURCE_KEYS = ("file", "sha256", "kind", "resolution", "noise", "bounds", "counts", "bound")
SOURCE_KINDS = ("mesh", "cloud")


@dataclass(frozen=True)
class Sphere:
    """A ball: ``center`` (3,) float and ``radius`` > 0, with an optional name."""

    center: tuple[float, float, float]
    radius: float
    name: str | None = None


@dataclass(frozen=True)
class Box:
    """An axis-aligned box arena: ``min`` and ``max`` corners (3,) float, min < max on every axis.

    It has no ``radius`` on purpose: code written for the ball fails loudly on a box
    instead of deciding validity by the wrong rule.
    """

    min: tuple[float, float, float]
    max: tuple[float, float, float]

    @property
    def center(self) -> tuple[float, float, float]:
        """The box's midpoint (for views and cameras; no rule uses it)."""
        return tuple((lo + hi) / 2 for lo, hi in zip(self.min, self.max))  # type: ignore[return-value]

    def corners(self) -> list[tuple[float, float, float]]:
        """The 8 corners, corner i taking max on axis a where bit a of i is set.

        >>> Box((0.0, 0.0, 0.0), (1.0, 2.0, 3.0)).corners()[5]
        (1.0, 0.0, 3.0)
        """
        return [
            tuple(self.max[a] if i >> a & 1 else self.min[a] for a in range(3))  # type: ignore[misc]
            for i in range(8)
        ]

    def edges(self) -> list[tuple[int, int]]:
        """The 12 edges as pairs of indices into ``corners()`` (corners differing on one axis)."""
        return [(i, i | 1 << a) for i in range(8) for a in range(3) if not i >> a & 1]


Boundary = Sphere | Box
"""A world's arena: the paper's ball, or an axis-aligned box."""


def is_box(boundary: Boundary) -> bool:
    """Whether the arena is a box (else it is the paper's ball)."""
    return isinstance(boundary, Box)


def arena_bounds(boundary: Boundary) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """The arena's bounding box (lo, hi): the box itself, or the cube round the ball.

    >>> arena_bounds(Sphere((1.0, 0.0, 0.0), 2.0))
    ((-1.0, -2.0, -2.0), (3.0, 2.0, 2.0))
    >>> arena_bounds(Box((0.0, 0.0, 0.0), (4.0, 2.0, 1.0)))
    ((0.0, 0.0, 0.0), (4.0, 2.0, 1.0))
    """
    if isinstance(boundary, Box):
        return tuple(boundary.min), tuple(boundary.max)  # type: ignore[return-value]
    c, r = boundary.center, boundary.radius
    return (c[0] - r, c[1] - r, c[2] - r), (c[0] + r, c[1] + r, c[2] + r)


def arena_radius(boundary: Boundary) -> float:
    """The radius of the smallest ball holding the arena: R for a ball, half the diagonal for a box.

    The arena's length scale (tolerances, margins and drawing sizes are relative to it);
    for a ball it is exactly the radius, so nothing about a ball world changes.

    >>> arena_radius(Box((0.0, 0.0, 0.0), (6.0, 2.0, 3.0)))
    3.5
    """
    if isinstance(boundary, Box):
        d = [hi - lo for lo, hi in zip(boundary.min, boundary.max)]
        return math.sqrt((d[0] * d[0] + d[1] * d[1]) + d[2] * d[2]) / 2
    return boundary.radius


def shrunk_box_problem(box: Box, rim: float, point) -> str:
    """Why ``point`` lies outside ``box`` shrunk by ``rim`` (min + rim <= p <= max - rim, exactly), or "".

    Decided in exact rational arithmetic (every float is a rational), so a point exactly on a
    shrunk face is inside whatever the rounding of min + rim would be.
    """
    exact_rim = Fraction(rim)
    for axis, (v, lo, hi) in enumerate(zip(point, box.min, box.max)):
        x = Fraction(float(v)) if math.isfinite(float(v)) else None
        if x is None or x < Fraction(lo) + exact_rim:
            return (
                f"{list(point)} is outside the boundary box: {'xyz'[axis]} = {float(v):.6g} is less than "
                f"min[{axis}] {lo:g} + safety_rim {rim:g}"
            )
        if x > Fraction(hi) - exact_rim:
            return (
                f"{list(point)} is outside the boundary box: {'xyz'[axis]} = {float(v):.6g} is more than "
                f"max[{axis}] {hi:g} - safety_rim {rim:g}"
            )
    return ""


@dataclass(frozen=True, eq=False)
class World:
    """A sphere world, immutable.  Lengths are in the world's own units.

    ``boundary`` is a ``Sphere`` (the paper's ball) or a ``Box``.
    ``obstacles`` are the real spheres; the safety rim is added when validity
    is decided (see ``spherebench.geometry``), never stored in the radii.
    ``generator`` is how ``bench generate`` made the world (family, params,
    seed, index, solvable), or None for a world written by hand.
    ``reference`` is the shortest valid path length ``bench reference`` found
    (with the planner, its time limit and the date), or None.
    """

    boundary: Boundary
    obstacles: tuple[Sphere, ...]
    start: tuple[float, float, float]
    goal: tuple[float, float, float]
    safety_rim: float = DEFAULT_SAFETY_RIM
    goal_tolerance: float = DEFAULT_GOAL_TOLERANCE
    name: str = "world"
    description: str = ""
    planners: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    generator: Mapping[str, Any] | None = None
    reference: Mapping[str, Any] | None = None
    source: Mapping[str, Any] | None = None

    @cached_property
    def obstacle_centers(self) -> np.ndarray:
        """(k, 3) float array of obstacle centres."""
        return np.array([o.center for o in self.obstacles], dtype=float).reshape(-1, 3)

    @cached_property
    def obstacle_radii(self) -> np.ndarray:
        """(k,) float array of obstacle radii (rim not included)."""
        return np.array([o.radius for o in self.obstacles], dtype=float).reshape(-1)

    def to_dict(self) -> dict[str, Any]:
        """The world as a contract-shaped dictionary (what ``world_from_dict`` reads)."""
        obstacles = []
        for o in self.obstacles:
            entry: dict[str, Any] = {"center": list(o.center), "radius": o.radius}
            if o.name is not None:
                entry["name"] = o.name
            obstacles.append(entry)
        data: dict[str, Any] = {
            "name": self.name,
            "description": self.description,
            "boundary": _boundary_dict(self.boundary),
            "safety_rim": self.safety_rim,
            "start": list(self.start),
            "goal": list(self.goal),
            "goal_tolerance": self.goal_tolerance,
            "obstacles": obstacles,
        }
        if self.planners:
            data["planners"] = {k: dict(v) for k, v in self.planners.items()}
        if self.generator is not None:
            data["generator"] = {**self.generator, "params": dict(self.generator["params"])}
        if self.reference is not None:
            data["reference"] = dict(self.reference)
        if self.source is not None:
            data["source"] = json.loads(json.dumps(self.source))  # a deep copy of plain JSON data
        return data

    def __getstate__(self):
        # cached numpy arrays are rebuilt on demand; keep pickles small
        return {k: v for k, v in self.__dict__.items() if k not in ("obstacle_centers", "obstacle_radii")}

    def __setstate__(self, state):
        object.__setattr__(self, "__dict__", dict(state))


def _boundary_dict(boundary: Boundary) -> dict[str, Any]:
    if isinstance(boundary, Box):
        return {"min": list(boundary.min), "max": list(boundary.max)}
    return {"center": list(boundary.center), "radius": boundary.radius}


# --------------------------------------------------------------------------- loading


def bundled_worlds_dir() -> Path:
    """The folder of the worlds installed with the package (in a checkout, a link to ``worlds/``)."""
    return Path(__file__).resolve().parent / "worlds"


def bundled_worlds() -> dict[str, Path]:
    """Every bundled world file by name (its file's stem), sorted by name."""
    return {path.stem: path for path in sorted(bundled_worlds_dir().glob("*.json"))}


def resolve_world(argument: str | Path) -> Path:
    """The world file an argument names: an existing file, else a bundled world of that name.

    >>> resolve_world("crowded").name
    'crowded.json'
    """
    path = Path(argument)
    if path.exists():
        return path
    found = bundled_worlds().get(str(argument))
    if found is not None:
        return found
    hint = did_you_mean(Path(argument).stem, bundled_worlds())
    raise WorldError(
        f"{argument}: no such file, and no bundled world of that name{hint} (bundled: {', '.join(bundled_worlds())})"
    )


def load_world(path: str | Path) -> World:
    """Read, validate and return the world in the file ``path``, or the bundled world of that name.

    ``load_world("crowded")`` loads the bundled world when no file of that name exists
    (``bundled_worlds()`` lists them).  Raises ``WorldError`` naming the file and the field
    for anything that breaks the contract, including a start or goal that is not a valid point.
    A world whose start is within its goal tolerance of its goal loads with a
    ``WorldWarning``: every planner answers it with the one-point path.

    >>> load_world("crowded").name
    'crowded'
    """
    path = resolve_world(path)
    data = read_json(path, WorldError, "world file")
    world = world_from_dict(data, source=str(path), default_name=path.stem, check_points=True)
    distance = start_to_goal(world)
    if distance <= world.goal_tolerance:
        warnings.warn(
            WorldWarning(
                f"{path}: the start is {distance:.6g} from the goal, within goal_tolerance {world.goal_tolerance:g}: "
                "every planner answers with the one-point path [start], length 0, without planning"
            ),
            stacklevel=2,
        )
    return world


def start_to_goal(world: World) -> float:
    """The distance from the start to the goal (computed as ``check_path`` computes a path's miss)."""
    return float(np.linalg.norm(np.asarray(world.start, dtype=float) - np.asarray(world.goal, dtype=float)))


def world_from_dict(
    data: Any, *, source: str = "<world>", default_name: str = "world", check_points: bool = True
) -> World:
    """Validate a contract-shaped dictionary and build a ``World``.

    ``check_points`` also refuses a start or goal outside the boundary or inside
    an inflated obstacle (what the command line wants); pass False to build such
    a world on purpose, e.g. to see a planner answer ``invalid_start``.
    """
    where = _Where(source)
    if not isinstance(data, dict):
        raise where.error("", f"the top level must be a JSON object, got {_kind(data)}")
    _refuse_unknown_keys(data, TOP_LEVEL_KEYS, where, "")

    boundary = _boundary(_required(data, "boundary", where), where)
    rim = _number(data.get("safety_rim", DEFAULT_SAFETY_RIM), where, "safety_rim")
    if rim < 0:
        raise where.error("safety_rim", f"must be >= 0, got {rim!r}")
    if isinstance(boundary, Box):
        for axis, (lo, hi) in enumerate(zip(boundary.min, boundary.max)):
            if not Fraction(lo) + Fraction(rim) < Fraction(hi) - Fraction(rim):
                raise where.error(
                    "safety_rim",
                    f"{rim!r} leaves no free space inside the box: its {'xyz'[axis]} side is {hi - lo:g} long "
                    "(the rim must be less than half of every side)",
                )
    elif rim >= boundary.radius:
        raise where.error("safety_rim", f"{rim!r} leaves no free space inside boundary.radius {boundary.radius!r}")
    tolerance = _number(data.get("goal_tolerance", DEFAULT_GOAL_TOLERANCE), where, "goal_tolerance")
    if tolerance <= 0:
        raise where.error("goal_tolerance", f"must be > 0, got {tolerance!r}")

    obstacles_data = _required(data, "obstacles", where)
    if not isinstance(obstacles_data, list):
        raise where.error("obstacles", f"must be a list (it may be empty), got {_kind(obstacles_data)}")
    if len(obstacles_data) > MAX_OBSTACLES:
        raise where.error("obstacles", f"has {len(obstacles_data)} entries; at most {MAX_OBSTACLES} are supported")
    obstacles = tuple(_obstacle(entry, i, where) for i, entry in enumerate(obstacles_data))
    _refuse_duplicates(obstacles, where)

    name = data.get("name", default_name)
    if not isinstance(name, str) or not name.strip():
        raise where.error("name", f"must be a non-empty string, got {_kind(name)}")
    _plain_text(name, where, "name")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise where.error("description", f"must be a string, got {_kind(description)}")
    _plain_text(description, where, "description")
    planners = data.get("planners", {})
    if not isinstance(planners, dict) or not all(isinstance(v, dict) for v in planners.values()):
        raise where.error("planners", "must be an object mapping planner names to parameter objects")
    generator = _generator(data["generator"], where) if "generator" in data else None
    reference = _reference(data["reference"], where) if "reference" in data else None
    source_record = _source(data["source"], where) if "source" in data else None

    world = World(
        boundary=boundary,
        obstacles=obstacles,
        start=_point(_required(data, "start", where), where, "start"),
        goal=_point(_required(data, "goal", where), where, "goal"),
        safety_rim=rim,
        goal_tolerance=tolerance,
        name=name,
        description=description,
        planners={k: dict(v) for k, v in planners.items()},
        generator=generator,
        reference=reference,
        source=source_record,
    )
    if check_points:
        for field_name in ("start", "goal"):
            problem = point_problem(world, getattr(world, field_name))
            if problem:
                raise where.error(field_name, problem)
    return world


def point_problem(world: World, point) -> str:
    """Why ``point`` is not a valid configuration of ``world``, or "" if it is.

    Uses the contract's rule (boundary shrunk by the rim, obstacles grown by it).
    """
    p = np.asarray(point, dtype=float)
    rim = world.safety_rim
    if isinstance(world.boundary, Box):
        problem = shrunk_box_problem(world.boundary, rim, p.tolist())
        if problem:
            return problem
    else:
        centre = np.asarray(world.boundary.center, dtype=float)
        reach = float(np.linalg.norm(p - centre))
        if not reach <= world.boundary.radius - rim:
            return (
                f"{list(point)} is outside the boundary: distance {reach:.6g} from its centre, "
                f"more than radius {world.boundary.radius:g} - safety_rim {rim:g}"
            )
    if world.obstacles:
        gaps = np.linalg.norm(world.obstacle_centers - p, axis=1) - (world.obstacle_radii + rim)
        inside = np.flatnonzero(~(gaps > 0))
        if inside.size:
            k = int(inside[0])
            return (
                f"{list(point)} is inside {obstacle_label(k, world.obstacles[k])} grown by the safety rim "
                f"(radius {world.obstacles[k].radius:g} + rim {rim:g})"
            )
    return ""


def obstacle_label(index: int, obstacle: Sphere | Mapping[str, Any] | None = None) -> str:
    """How messages name an obstacle: ``obstacles[3]``, with its own name when it has one.

    >>> obstacle_label(3, Sphere((0.0, 0.0, 0.0), 1.0, "pillar"))
    'obstacles[3] ("pillar")'
    >>> obstacle_label(3, {"center": [0, 0, 0], "radius": 1})
    'obstacles[3]'
    """
    name = obstacle.get("name") if isinstance(obstacle, Mapping) else getattr(obstacle, "name", None)
    # a name that is not plain text (refused later, or being refused) is not repeated in a message
    if isinstance(name, str) and name.strip() and not any(unicodedata.category(c).startswith("C") for c in name):
        return f"obstacles[{index}] ({json.dumps(name, ensure_ascii=False)})"
    return f"obstacles[{index}]"


# --------------------------------------------------------------------------- field helpers


class _Where:
    """Formats errors as ``file: field: problem``."""

    def __init__(self, source: str, renamed: tuple[str, str] | None = None):
        self.source = source
        self.renamed = renamed

    def naming(self, prefix: str, label: str) -> _Where:
        """The same, but fields under ``prefix`` are shown under ``label`` (``obstacles[3] ("pillar")``)."""
        return _Where(self.source, (prefix, label))

    def error(self, field_name: str, problem: str) -> WorldError:
        if self.renamed and field_name.startswith(self.renamed[0]):
            field_name = self.renamed[1] + field_name[len(self.renamed[0]) :]
        if field_name:
            return WorldError(f"{self.source}: {field_name}: {problem}")
        return WorldError(f"{self.source}: {problem}")


def _kind(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return f"boolean {str(value).lower()}"
    if isinstance(value, str):
        return f"string {value[:40]!r}"
    if isinstance(value, list):
        return f"a list of {len(value)}"
    if isinstance(value, dict):
        return "an object"
    return f"{type(value).__name__} {value!r}"


def _refuse_unknown_keys(data: dict, allowed: tuple[str, ...], where: _Where, prefix: str) -> None:
    for key in data:
        if key not in allowed:
            # an odd key (spaces, newlines, quotes) is shown quoted so the message stays one line
            shown = key if isinstance(key, str) and key.isidentifier() else json.dumps(str(key))
            hint = did_you_mean(key, allowed)
            raise where.error(f"{prefix}{shown}", f"unknown key{hint}; allowed keys are {', '.join(allowed)}")


def _required(data: dict, key: str, where: _Where, prefix: str = "") -> Any:
    if key not in data:
        raise where.error(f"{prefix}{key}", "is required but missing")
    return data[key]


def _number(value: Any, where: _Where, field_name: str) -> float:
    # bool is an int subclass in Python; true/false are never lengths
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise where.error(field_name, f"must be a number, got {_kind(value)}")
    number = float(value) if abs(value) < 1e308 else math.inf
    if not math.isfinite(number):
        raise where.error(field_name, f"must be a finite number, got {value!r}")
    return number


def _positive(value: Any, where: _Where, field_name: str) -> float:
    number = _number(value, where, field_name)
    if number <= 0:
        raise where.error(field_name, f"must be > 0, got {number!r}")
    return number


def _point(value: Any, where: _Where, field_name: str) -> tuple[float, float, float]:
    if not isinstance(value, list) or len(value) != 3:
        raise where.error(field_name, f"must be a list of 3 numbers [x, y, z], got {_kind(value)}")
    return tuple(_number(v, where, f"{field_name}[{i}]") for i, v in enumerate(value))  # type: ignore[return-value]


def _boundary(value: Any, where: _Where) -> Boundary:
    """The ``boundary``: a ball (center, radius) or an axis-aligned box (min, max), never both."""
    if not isinstance(value, dict):
        raise where.error(
            "boundary",
            f"must be an object with center, radius (a ball) or min, max (a box), got {_kind(value)}",
        )
    _refuse_unknown_keys(value, BOUNDARY_KEYS, where, "boundary.")
    ball = [k for k in BALL_KEYS if k in value]
    box = [k for k in BOX_KEYS if k in value]
    if ball and box:
        raise where.error(
            "boundary",
            f"has {', '.join(ball)} (a ball) and {', '.join(box)} (a box): give center and radius, "
            "or min and max, not both",
        )
    if box:
        low = _point(_required(value, "min", where, "boundary."), where, "boundary.min")
        high = _point(_required(value, "max", where, "boundary."), where, "boundary.max")
        for axis in range(3):
            if not low[axis] < high[axis]:
                raise where.error(
                    f"boundary.min[{axis}]",
                    f"must be less than boundary.max[{axis}] {high[axis]!r}, got {low[axis]!r}",
                )
        return Box(low, high)
    return Sphere(
        _point(_required(value, "center", where, "boundary."), where, "boundary.center"),
        _positive(_required(value, "radius", where, "boundary."), where, "boundary.radius"),
    )


def _whole(value: Any, where: _Where, field_name: str) -> int:
    # bool is an int subclass in Python; true/false are never counts
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise where.error(field_name, f"must be a whole number >= 0, got {_kind(value)}")
    return value


def _generator(value: Any, where: _Where) -> dict[str, Any]:
    """The ``generator`` record: which family, parameters, seed and index made the world, and if it is solvable."""
    if not isinstance(value, dict):
        raise where.error("generator", f"must be an object with {', '.join(GENERATOR_KEYS)}, got {_kind(value)}")
    _refuse_unknown_keys(value, GENERATOR_KEYS + GENERATOR_OPTIONAL_KEYS, where, "generator.")
    for key in GENERATOR_KEYS:
        _required(value, key, where, "generator.")
    family = value["family"]
    if not isinstance(family, str) or not family.strip():
        raise where.error("generator.family", f"must be a non-empty string, got {_kind(family)}")
    _plain_text(family, where, "generator.family")
    if not isinstance(value["params"], dict):
        raise where.error("generator.params", f"must be an object of parameter values, got {_kind(value['params'])}")
    if not isinstance(value["solvable"], bool):
        raise where.error("generator.solvable", f"must be true or false, got {_kind(value['solvable'])}")
    record = {
        "family": family,
        "params": dict(value["params"]),
        "seed": _whole(value["seed"], where, "generator.seed"),
        "index": _whole(value["index"], where, "generator.index"),
        "solvable": value["solvable"],
    }
    if "proof" in value:
        proof = value["proof"]
        if proof is not None and not (isinstance(proof, dict) and isinstance(proof.get("method"), str)):
            raise where.error("generator.proof", f"must be null or an object with a method, got {_kind(proof)}")
        if (proof is None) == value["solvable"]:
            raise where.error("generator.proof", "must be given exactly when solvable is true")
        record["proof"] = None if proof is None else dict(proof)
    return record


def _reference(value: Any, where: _Where) -> dict[str, Any]:
    """The ``reference`` record: the best length found, by which planner, with which time limit, when."""
    if not isinstance(value, dict):
        raise where.error("reference", f"must be an object with {', '.join(REFERENCE_KEYS)}, got {_kind(value)}")
    _refuse_unknown_keys(value, REFERENCE_KEYS, where, "reference.")
    for key in REFERENCE_KEYS:
        _required(value, key, where, "reference.")
    for key in ("planner", "date"):
        if not isinstance(value[key], str) or not value[key].strip():
            raise where.error(f"reference.{key}", f"must be a non-empty string, got {_kind(value[key])}")
        _plain_text(value[key], where, f"reference.{key}")
    return {
        "length": _positive(value["length"], where, "reference.length"),
        "planner": value["planner"],
        "time_limit_s": _positive(value["time_limit_s"], where, "reference.time_limit_s"),
        "date": value["date"],
    }


def _source(value: Any, where: _Where) -> dict[str, Any]:
    """The ``source`` record of an imported world: the file, its SHA-256, how it was covered and what came out."""
    if not isinstance(value, dict):
        raise where.error("source", f"must be an object with {', '.join(SOURCE_KEYS)}, got {_kind(value)}")
    _refuse_unknown_keys(value, SOURCE_KEYS, where, "source.")
    for key in SOURCE_KEYS:
        _required(value, key, where, "source.")
    if not isinstance(value["file"], str) or not value["file"].strip():
        raise where.error("source.file", f"must be a non-empty string, got {_kind(value['file'])}")
    _plain_text(value["file"], where, "source.file")
    digest = value["sha256"]
    if not (isinstance(digest, str) and len(digest) == 64 and all(c in "0123456789abcdef" for c in digest)):
        raise where.error("source.sha256", f"must be 64 lower-case hexadecimal digits, got {_kind(digest)}")
    if value["kind"] not in SOURCE_KINDS:
        raise where.error("source.kind", f"must be one of {', '.join(SOURCE_KINDS)}, got {_kind(value['kind'])}")
    noise = _number(value["noise"], where, "source.noise")
    if noise < 0:
        raise where.error("source.noise", f"must be >= 0, got {noise!r}")
    bounds = value["bounds"]
    if not isinstance(bounds, dict) or sorted(bounds) != ["max", "min"]:
        raise where.error("source.bounds", f"must be an object with min and max, got {_kind(bounds)}")
    low, high = _point(bounds["min"], where, "source.bounds.min"), _point(bounds["max"], where, "source.bounds.max")
    counts = value["counts"]
    if not isinstance(counts, dict) or not counts:
        raise where.error("source.counts", f"must be an object of whole numbers, got {_kind(counts)}")
    return {
        "file": value["file"],
        "sha256": digest,
        "kind": value["kind"],
        "resolution": _positive(value["resolution"], where, "source.resolution"),
        "noise": noise,
        "bounds": {"min": list(low), "max": list(high)},
        "counts": {str(k): _whole(v, where, f"source.counts.{k}") for k, v in counts.items()},
        "bound": _number(value["bound"], where, "source.bound"),
    }


def _refuse_duplicates(obstacles: tuple[Sphere, ...], where: _Where) -> None:
    # Overlapping spheres are fine (walls and shells are built from them); the very
    # same sphere twice is almost always a copy-paste slip, so it is refused.
    first_seen: dict[tuple, int] = {}
    for index, sphere in enumerate(obstacles):
        key = (sphere.center, sphere.radius)
        if key in first_seen:
            raise where.error(
                obstacle_label(index, sphere),
                f"duplicates {obstacle_label(first_seen[key], obstacles[first_seen[key]])} (same center and radius); "
                "remove one of them",
            )
        first_seen[key] = index


def _plain_text(text: str, where: _Where, field_name: str) -> None:
    """Refuse control and other invisible characters in a name or description.

    A name reaches terminals, logs, CSV files, meshes and HTML pages: a
    newline would break a table or a line-based log, an ANSI escape could
    rewrite the user's terminal, a bidirectional override could disguise it.
    Every Unicode "other" character (categories Cc, Cf, Cs, Co, Cn) is refused.
    """
    for position, character in enumerate(text):
        if unicodedata.category(character).startswith("C"):
            raise where.error(
                field_name,
                f"must not hold control or invisible characters, found U+{ord(character):04X} at position {position}",
            )


def _obstacle(entry: Any, index: int, where: _Where) -> Sphere:
    prefix = f"obstacles[{index}]"
    if not isinstance(entry, dict):
        raise where.error(prefix, f"must be an object with center and radius, got {_kind(entry)}")
    label = obstacle_label(index, entry)
    if label != prefix:  # a named obstacle: its name follows its index in every message about it
        where = where.naming(prefix, label)
    _refuse_unknown_keys(entry, OBSTACLE_KEYS, where, f"{prefix}.")
    name = entry.get("name")
    if name is not None and not isinstance(name, str):
        raise where.error(f"{prefix}.name", f"must be a string, got {_kind(name)}")
    if name is not None:
        _plain_text(name, where, f"{prefix}.name")
    return Sphere(
        _point(_required(entry, "center", where, f"{prefix}."), where, f"{prefix}.center"),
        _positive(_required(entry, "radius", where, f"{prefix}."), where, f"{prefix}.radius"),
        name,
    )
