"""From a family, its parameters, a seed and an index to a world file: drawing, proving, writing.

* The stream: world ``index`` of ``seed`` draws from numpy's PCG64 generator
  seeded with ``SeedSequence(seed, spawn_key=(index,))`` (the index-th child of
  ``default_rng(seed)``'s seed sequence), so every world can be remade alone
  from the seed and index its file records.
* The proof: a world is solvable when some path passes the exact re-check
  ``spherebench.geometry.check_path``, found without any planner at the
  settings it is benchmarked with: the family's own witness path (narrow,
  shell) if it has one, else ``astar-w1`` at step 0.1 (in the arena of radius
  10: a fifth of every lattice planner's default step, scaled with the arena),
  else seeded RRT-Connect runs.  The generator key records which (``proof``).
  The searches are deterministic (RRT-Connect for its seed), so the same draws
  are kept on every machine.
* A draw without a proven path (or one that could not be completed) is
  replaced by the next draw from the same stream, at most ``MAX_DRAWS`` times.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any

import numpy as np

from spherebench.benchmarks.worlds.families.base import GOAL_TOLERANCE, Draw, DrawFailed, Family
from spherebench.errors import SpherebenchError, WorldError
from spherebench.geometry import check_path
from spherebench.world import World, arena_radius, world_from_dict

MAX_DRAWS = 20
# the proving A*'s step as a fraction of the arena radius (a box's: half its diagonal): 0.1 in the paper's arena
# of radius 10, five times finer than the default step of every lattice planner, so no benchmarked configuration
# proves its own worlds
PROOF_STEP = 0.01
PROOF_PLANNER = "astar-w1"
# then RRT-Connect, seeded: a sampling planner's proof for what a lattice that fine still misses
PROOF_SEEDS = (1, 2, 3)
PROOF_RRT_TIME_LIMIT_S = 2.0
# generous on purpose: a search cut short by the clock would make the kept set depend on the machine,
# so running out of time is an error, never "unsolvable" (a whole arena at step 0.25 takes 0.2 s compiled)
PROOF_TIME_LIMIT_S = 600.0


class GenerationError(SpherebenchError):
    """No world could be made (every draw failed, or a proof ran out of time): exit status 1."""


@dataclass(frozen=True)
class Generated:
    """One generated world: its file text, its data, and the proven path (None when unsolvable)."""

    name: str
    text: str
    data: dict[str, Any]
    path: np.ndarray | None


def world_name(family: str, seed: int, index: int) -> str:
    """The world's name and file stem, e.g. ``narrow-7-003``."""
    return f"{family}-{seed}-{index:03d}"


def stream(seed: int, index: int) -> np.random.Generator:
    """World ``index``'s random stream for ``seed``."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(index,)))


def generate(
    family: Family, params: dict[str, Any], seed: int, index: int, *, allow_unsolvable: bool = False
) -> Generated:
    """World ``index`` of ``family`` for ``seed`` (GenerationError when MAX_DRAWS draws give none to keep)."""
    rng = stream(seed, index)
    name = world_name(family.name, seed, index)
    why = ""
    for _ in range(MAX_DRAWS):
        try:
            draw = family.draw(rng, params)
        except DrawFailed as failure:
            why = str(failure)
            continue
        data = world_data(draw, name, family, params, seed, index)
        path, proof = prove(_checked(data, name, family), draw.witness, family)
        if path is not None or allow_unsolvable:
            data["generator"]["solvable"] = path is not None
            data["generator"]["proof"] = proof
            return Generated(name, world_json(data), data, path)
        why = "no path proven"
    settings = ", ".join(f"{k}={v}" for k, v in params.items())
    raise GenerationError(
        f"{family.name} ({settings}): world {index} of seed {seed}: none of {MAX_DRAWS} draws could be kept "
        f"(last: {why}); change the parameters, or keep unsolvable worlds with --allow-unsolvable"
    )


def world_data(draw: Draw, name: str, family: Family, params: dict[str, Any], seed: int, index: int) -> dict:
    """The world's dictionary, keys in file order; ``solvable`` is filled in once proven."""
    spheres = _unique(draw.centers, draw.radii)
    return {
        "name": name,
        "description": draw.description,
        "boundary": _boundary(draw),
        "safety_rim": draw.rim,
        "start": [float(v) for v in draw.start],
        "goal": [float(v) for v in draw.goal],
        "goal_tolerance": GOAL_TOLERANCE,
        "generator": {"family": family.name, "params": dict(params), "seed": seed, "index": index, "solvable": False},
        "obstacles": [{"center": [float(v) for v in c], "radius": float(r)} for c, r in spheres],
    }


def _boundary(draw: Draw) -> dict[str, Any]:
    if draw.box is None:
        return {"center": [0.0, 0.0, 0.0], "radius": draw.arena}
    half = [round(side / 2, 6) for side in draw.box]
    return {"min": [-h for h in half], "max": half}


def _unique(centers: np.ndarray, radii: np.ndarray) -> list[tuple[tuple, float]]:
    # a world refuses the very same sphere twice; after rounding a lattice and a ring may share one
    return list(dict.fromkeys((tuple(c), r) for c, r in zip(centers.tolist(), radii.tolist())))


def _checked(data: dict, name: str, family: Family) -> World:
    try:
        return world_from_dict(data, source=name)
    except WorldError as error:  # a family built something the world format refuses: a bug here, not bad input
        raise GenerationError(f"{family.name}: drew an invalid world ({error})") from None


def prove(world: World, witness: np.ndarray | None, family: Family) -> tuple[np.ndarray | None, dict | None]:
    """A path that passes the exact re-check and how it was found (the generator's ``proof``), or (None, None).

    The witness first, then ``astar-w1`` at a step finer than any default, then seeded RRT-Connect.
    """
    if witness is not None and check_path(world, witness).valid:
        return witness, {"method": "witness"}
    # the planners, imported here: a family's drawing needs none of them
    import spherebench.planners  # noqa: F401  (registers the planners)
    from spherebench.planner import Budget, Problem, Status, make_planner

    step = round(PROOF_STEP * arena_radius(world.boundary), 6)
    result = make_planner(PROOF_PLANNER, step=step).plan(Problem(world), Budget(PROOF_TIME_LIMIT_S))
    if result.status is Status.TIMEOUT:
        raise GenerationError(
            f"{family.name}: {world.name}: {PROOF_PLANNER} at step {step:g} did not finish in "
            f"{PROOF_TIME_LIMIT_S:g} s, so solvability cannot be decided the same way on every machine"
        )
    if result.solved and check_path(world, result.path).valid:
        return result.path, {"method": PROOF_PLANNER, "step": step}
    for seed in PROOF_SEEDS:
        result = make_planner("rrtconnect").plan(Problem(world), Budget(PROOF_RRT_TIME_LIMIT_S), seed=seed)
        if result.solved and check_path(world, result.path).valid:
            return result.path, {"method": "rrtconnect", "seed": seed, "time_limit_s": PROOF_RRT_TIME_LIMIT_S}
    return None, None


def world_json(data: dict) -> str:
    """The file text: one top-level key per line, one obstacle per line, numbers as Python writes them."""

    def dump(value: Any) -> str:
        return json.dumps(value, allow_nan=False, ensure_ascii=False)

    lines = [f"  {dump(key)}: {dump(value)}," for key, value in data.items() if key != "obstacles"]
    obstacles = ",\n".join(f"    {dump(o)}" for o in data["obstacles"])
    body = "\n".join(lines) + (f'\n  "obstacles": [\n{obstacles}\n  ]' if obstacles else '\n  "obstacles": []')
    return "{\n" + body + "\n}\n"
