"""``bench generate``: valid, reproducible, solvable worlds that keep each family's geometric promise."""

from __future__ import annotations

import contextlib
import io
import json
import math
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from conftest import REPO, sphere_points

import spherebench.planners  # noqa: F401  (registers the planners)
from spherebench.benchmarks.cli import main
from spherebench.benchmarks.worlds.families import FAMILIES, resolve_params
from spherebench.benchmarks.worlds.families.build import generate
from spherebench.benchmarks.worlds.families.shapes import cap_lattice, hex_lattice
from spherebench.errors import WorldError
from spherebench.geometry import check_path, point_valid
from spherebench.planner import Budget, Problem, make_planner
from spherebench.world import load_world, world_from_dict

# small worlds, each family's defaults changed a little so --param is exercised too
CASES = {
    "random": ["spheres=40"],
    "clutter": ["fraction=0.15"],
    "narrow": ["clearance=0.3", "holes=2"],
    "trap": ["depth=4.5", "opening=3"],
    "shell": ["opening=1"],
}
SEED, COUNT = 5, 2


@dataclass
class Done:
    returncode: int
    stdout: str
    stderr: str
    folder: Path


# what runs through the real entry point, all at once (each interpreter's start-up costs a second)
PROCESSES = {
    "a": ["clutter", "--count", "2", "--seed", "7"],
    "b": ["clutter", "--count", "2", "--seed", "7"],
    "bad": ["narrow", "--param", "clearance=-0.1"],
}


@pytest.fixture(scope="module")
def processes(tmp_path_factory) -> dict[str, Done]:
    """``python -m spherebench.benchmarks generate ARGS --out FOLDER`` for each of PROCESSES, side by side."""
    root = tmp_path_factory.mktemp("processes")
    started = {
        name: subprocess.Popen(
            [sys.executable, "-m", "spherebench.benchmarks", "generate", *args, "--out", str(root / name)],
            cwd=REPO,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for name, args in PROCESSES.items()
    }
    done = {}
    for name, proc in started.items():
        stdout, stderr = proc.communicate(timeout=300)
        done[name] = Done(proc.returncode, stdout, stderr, root / name)
    return done


def bench_here(*args) -> tuple[int, str, str]:
    """``bench generate ARGS`` in this process (the same code path, without an interpreter's start-up)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            status = main(["generate", *args])
        except SystemExit as exit_:  # argparse's own refusals
            status = exit_.code
    return status, out.getvalue(), err.getvalue()


def with_params(items: list[str]) -> list[str]:
    return [arg for item in items for arg in ("--param", item)]


@pytest.fixture(scope="module")
def generated(tmp_path_factory) -> dict[str, list]:
    """COUNT worlds of every family, seed SEED, loaded back from their files."""
    worlds = {}
    for family, items in CASES.items():
        folder = tmp_path_factory.mktemp(family) / "new" / "folder"  # made by bench generate
        status, out, err = bench_here(
            family, "--count", str(COUNT), "--seed", str(SEED), "--out", str(folder), *with_params(items)
        )
        assert status == 0, err
        paths = [folder / f"{family}-{SEED}-{i:03d}.json" for i in range(COUNT)]
        assert out.split() == [str(p) for p in paths]
        assert sorted(folder.iterdir()) == paths
        worlds[family] = [load_world(p) for p in paths]
    return worlds


def gaps(world, points) -> np.ndarray:
    """(n,) distance from each point (n, 3) to the nearest obstacle surface grown by the rim (< 0: inside)."""
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    centers, grown = world.obstacle_centers, world.obstacle_radii + world.safety_rim
    out = []
    for chunk in np.array_split(points, max(1, len(points) // 1000)):  # small blocks stay in the cache
        squared = (chunk**2).sum(axis=1)[:, None] + (centers**2).sum(axis=1)[None] - 2 * chunk @ centers.T
        out.append(np.min(np.sqrt(np.maximum(squared, 0)) - grown, axis=1))
    return np.concatenate(out)


def proven_path(world):
    """The world solved again as its recorded proof says (None for a world recorded unsolvable)."""
    proof = world.generator.get("proof")
    if proof is None:
        return None
    if proof["method"] == "astar-w1":
        result = make_planner("astar-w1", step=proof["step"]).plan(Problem(world), Budget(60.0))
    else:
        assert proof["method"] == "rrtconnect", proof
        result = make_planner("rrtconnect").plan(Problem(world), Budget(proof["time_limit_s"]), seed=proof["seed"])
    return result.path if result.solved else None


def unsolved_by_every_proof(world) -> bool:
    """No path from the proof's planners at their settings, as the generator ran them."""
    if make_planner("astar-w1", step=0.1).plan(Problem(world), Budget(60.0)).solved:
        return False
    return not any(make_planner("rrtconnect").plan(Problem(world), Budget(2.0), seed=s).solved for s in (1, 2, 3))


# --------------------------------------------------------------------------- every family


@pytest.mark.parametrize("family", CASES)
def test_every_family_writes_valid_worlds_that_record_how_they_were_made(generated, family):
    for index, world in enumerate(generated[family]):
        assert world.name == f"{family}-{SEED}-{index:03d}"
        assert world.boundary.center == (0.0, 0.0, 0.0) and world.boundary.radius == 10.0
        assert world.safety_rim == 0.3 and world.obstacles
        assert point_valid(world, world.start) and point_valid(world, world.goal)
        proof = world.generator["proof"]
        assert world.generator == {
            "family": family,
            "params": resolve_params(family, CASES[family]),
            "seed": SEED,
            "index": index,
            "solvable": True,
            "proof": proof,
        }
        # proven by the family's witness or by planners at settings no default uses
        assert proof in ({"method": "witness"}, {"method": "astar-w1", "step": 0.1}) or (
            proof["method"] == "rrtconnect" and proof["seed"] in (1, 2, 3)
        ), proof
        for value in [*world.start, *world.goal, *world.obstacle_centers.ravel(), *world.obstacle_radii]:
            assert round(value, 3) == value  # every number to 0.001


@pytest.mark.parametrize("family", CASES)
def test_same_seed_same_bytes_other_seed_other_world(family):
    params = resolve_params(family, CASES[family])
    first, again = (generate(FAMILIES[family], params, SEED, 0).text for _ in range(2))
    assert first == again
    assert generate(FAMILIES[family], params, SEED + 1, 0).text != first
    assert generate(FAMILIES[family], params, SEED, 1).text != first


def test_two_processes_write_the_same_bytes(processes):
    a, b = processes["a"], processes["b"]
    assert a.returncode == 0 and b.returncode == 0, a.stderr + b.stderr
    names = [f"clutter-7-{i:03d}.json" for i in range(2)]
    assert sorted(p.name for p in a.folder.iterdir()) == names
    for name in names:
        assert (a.folder / name).read_bytes() == (b.folder / name).read_bytes()
    assert (a.folder / names[0]).read_bytes() != (a.folder / names[1]).read_bytes()


@pytest.mark.parametrize("family", ["random", "clutter", "trap"])
def test_generated_worlds_are_solved_again(generated, family):
    for world in generated[family]:
        path = proven_path(world)
        assert path is not None and check_path(world, path).valid


def test_allow_unsolvable_keeps_every_draw_and_says_which_are_proven(tmp_path):
    items = with_params(["spheres=400", "radius_min=1", "radius_max=2"])
    status, out, err = bench_here("random", "--count", "5", "--out", str(tmp_path), "--allow-unsolvable", *items)
    assert status == 0
    worlds = [load_world(p) for p in out.split()]
    flags = [w.generator["solvable"] for w in worlds]
    assert True in flags and False in flags  # both kinds occur, or this proves little
    assert f"{flags.count(False)} of 5 worlds have no proven path" in err
    for world, solvable in zip(worlds, flags):
        if solvable:
            path = proven_path(world)
            assert path is not None and check_path(world, path).valid
        else:
            assert world.generator["proof"] is None and unsolved_by_every_proof(world)
    # without the flag every kept world is proven, and the unprovable draws are replaced
    status, out, _ = bench_here("random", "--count", "5", "--out", str(tmp_path / "kept"), *items)
    assert status == 0
    assert all(load_world(p).generator["solvable"] for p in out.split())


def test_no_provable_draw_fails_with_one_line_naming_family_and_parameters(tmp_path):
    items = ["spheres=1000", "radius_min=1.5", "radius_max=2.5"]
    status, out, err = bench_here("random", "--out", str(tmp_path), *with_params(items))
    assert status == 1 and out == ""
    assert err.count("\n") == 1 and "Traceback" not in err
    assert "random (spheres=1000, radius_min=1.5, radius_max=2.5, arena=10.0, rim=0.3)" in err
    assert "none of 20 draws" in err and "--allow-unsolvable" in err
    assert list(tmp_path.iterdir()) == []


# --------------------------------------------------------------------------- each family's promise


def test_random_places_the_asked_spheres_with_start_and_goal_far_apart(generated):
    for world in generated["random"]:
        assert len(world.obstacles) == 40
        assert np.all((world.obstacle_radii >= 0.5) & (world.obstacle_radii <= 1.5))
        assert np.all(np.linalg.norm(world.obstacle_centers, axis=1) <= 10.0 + 0.001)  # in the arena, to 0.001
        assert math.dist(world.start, world.goal) == pytest.approx(2 * 0.8 * 9.7, abs=0.003)


def test_clutter_fills_the_asked_fraction_without_overlaps(generated):
    for world in generated["clutter"]:
        centers, radii = world.obstacle_centers, world.obstacle_radii
        filled = float(np.sum(radii**3)) / 10.0**3  # the union is the sum: no two spheres overlap
        assert 0.15 - ((0.5 + 0.001) / 10) ** 3 < filled <= 0.15 + 1e-12
        apart = np.linalg.norm(centers[:, None] - centers[None], axis=2) - radii[:, None] - radii[None]
        np.fill_diagonal(apart, np.inf)
        assert apart.min() > 0
        assert np.all(np.linalg.norm(centers, axis=1) + radii <= 10.0)


def hole_centres(world, spacing=0.1):
    """Centres (3,) of the free regions of the wall's plane x = 0, and each one's widest free disc diameter."""
    reach = world.boundary.radius - world.safety_rim
    axis = np.arange(-reach, reach + 1e-9, spacing)
    y, z = (a.ravel() for a in np.meshgrid(axis, axis, indexing="ij"))
    inside = y * y + z * z <= reach * reach
    free = np.zeros(len(y), dtype=bool)
    free[inside] = gaps(world, np.column_stack([0 * y[inside], y[inside], z[inside]])) > 0
    grid = free.reshape(len(axis), len(axis))
    holes, seen = [], np.zeros_like(grid)
    for i, j in zip(*np.nonzero(grid)):
        if seen[i, j]:
            continue
        region, todo = [], [(i, j)]
        seen[i, j] = True
        while todo:  # the connected free cells of one hole
            a, b = todo.pop()
            region.append((a, b))
            for da, db in ((1, 0), (-1, 0), (0, 1), (0, -1)):
                n = (a + da, b + db)
                if 0 <= n[0] < len(axis) and 0 <= n[1] < len(axis) and grid[n] and not seen[n]:
                    seen[n] = True
                    todo.append(n)
        holes.append(widest_disc(world, np.array([[0.0, axis[a], axis[b]] for a, b in region])))
    return holes


def widest_disc(world, cells) -> tuple[np.ndarray, float]:
    """The point of ``cells`` (k, 3) farthest from the grown spheres, refined to 0.0002: (point, diameter)."""
    best = cells[np.argmax(gaps(world, cells))]
    for half_width, step in ((0.1, 0.002), (0.004, 0.0002)):
        offsets = np.arange(-half_width, half_width + 1e-12, step)
        dy, dz = (a.ravel() for a in np.meshgrid(offsets, offsets, indexing="ij"))
        fine = best + np.column_stack([0 * dy, dy, dz])
        values = gaps(world, fine)
        best = fine[np.argmax(values)]
    return best, 2 * float(values.max())


def test_narrow_wall_is_closed_but_for_holes_of_the_asked_clearance(generated):
    for world in generated["narrow"]:
        assert np.all(world.obstacle_centers[:, 0] == 0.0)  # the wall's plane
        assert world.start[0] < 0 < world.goal[0]
        holes = hole_centres(world)
        assert len(holes) == 2
        for centre, width in holes:
            assert 0.3 - 0.0005 <= width <= 0.3 + 0.0025  # never narrower than asked (0.002: the rounding)
            # and each hole is a real passage: straight through it, square to the wall
            entry = 2 * (0.6 + 0.3)
            path = [world.start, [-entry, *centre[1:]], [entry, *centre[1:]], world.goal]
            assert check_path(world, path).valid


def cap_frame(world):
    """A cap's axis (unit, centre to pole), radius, lip angle from the pole, and mouth (the lip ring's centre)."""
    centers = world.obstacle_centers
    radius = float(np.median(np.linalg.norm(centers, axis=1)))
    rough = centers.mean(axis=0)  # leans toward the pole
    along = centers @ rough
    mouth = centers[along < along.min() + 0.05 * np.linalg.norm(rough)].mean(axis=0)  # the lip ring's centre
    pole = -mouth / np.linalg.norm(mouth)
    return pole, radius, math.acos(-np.linalg.norm(mouth) / radius), mouth


def covered(world, radius, pole, lip) -> bool:
    """Every sampled point of the sphere of ``radius`` within ``lip`` of ``pole`` is inside a grown sphere."""
    directions = sphere_points(6000)
    cap = directions[directions @ pole >= math.cos(lip)]
    return bool(np.all(gaps(world, radius * cap) < 0))


def test_trap_is_a_cup_of_the_asked_depth_and_opening_facing_the_start(generated):
    for world in generated["trap"]:
        bottom, radius, lip, mouth = cap_frame(world)
        assert np.allclose(np.linalg.norm(world.obstacle_centers, axis=1), radius, atol=0.002)
        start, goal = np.asarray(world.start), np.asarray(world.goal)
        assert start @ bottom / np.linalg.norm(start) < -0.999  # the mouth faces the start
        assert goal @ bottom / np.linalg.norm(goal) > 0.999  # the bottom faces the goal
        assert radius * (1 - math.cos(lip)) == pytest.approx(4.5, abs=0.002)
        assert 3.0 - 0.001 <= 2 * gaps(world, mouth)[0] <= 3.0 + 0.003
        assert covered(world, radius, bottom, lip)
        # the straight line runs into the mouth and stops at the inside of the cup
        line = start + np.linspace(0, 1, 2001)[:, None] * (goal - start)
        first_blocked = line[np.argmax(gaps(world, line) <= 0)]
        assert np.linalg.norm(first_blocked) < radius


def test_shell_encloses_the_goal_but_for_one_opening_of_the_asked_width(generated):
    for world in generated["shell"]:
        closed, radius, lip, mouth = cap_frame(world)
        assert radius == pytest.approx(3.0, abs=0.002)
        start, goal = np.asarray(world.start), np.asarray(world.goal)
        assert np.linalg.norm(goal) < radius - (0.5 + 0.3)  # inside the grown shell
        assert start @ closed / np.linalg.norm(start) > 0.999  # the closed side faces the start
        assert covered(world, radius, closed, lip)
        assert 1.0 - 0.001 <= 2 * gaps(world, mouth)[0] <= 1.0 + 0.003
        # a path in through the opening: round the outside to the far side, then along the axis to the centre
        side = np.cross(closed, [1.0, 0.0, 0.0] if abs(closed[0]) < 0.9 else [0.0, 1.0, 0.0])
        side /= np.linalg.norm(side)
        reach = (radius + 0.8 + 0.3) / math.cos(math.pi / 16)
        arc = [reach * (math.cos(a) * closed + math.sin(a) * side) for a in np.linspace(0, math.pi, 9)]
        assert check_path(world, [start, *arc, [0.0, 0.0, 0.0], goal]).valid


def nearest(points, centres) -> np.ndarray:
    """(n,) distance from each of ``points`` (n, d) to the nearest of ``centres`` (k, d)."""
    out = []
    for chunk in np.array_split(points, max(1, len(points) * len(centres) // 1_000_000)):
        squared = (chunk**2).sum(axis=1)[:, None] + (centres**2).sum(axis=1)[None] - 2 * chunk @ centres.T
        out.append(np.sqrt(np.maximum(squared, 0)).min(axis=1))
    return np.concatenate(out)


@pytest.mark.parametrize("spacing, reach", [(0.1, 3.0), (0.36, 10.4), (1.1, 10.8), (3.6, 13.3)])
def test_the_wall_lattice_leaves_no_point_of_its_disc_far_from_a_centre(spacing, reach):
    centres = hex_lattice(spacing, reach)
    points = np.random.default_rng(0).uniform(-reach, reach, (5000, 2))
    points = points[np.linalg.norm(points, axis=1) <= reach - spacing]
    assert nearest(points, centres).max() <= spacing / math.sqrt(3) + 1e-9


@pytest.mark.parametrize("radius, lip, spacing", [(3.0, 2.0, 0.64), (2.0, 3.1, 0.3), (7.0, 1.6, 1.5), (5.0, 2.6, 0.5)])
def test_a_cap_lattice_leaves_no_point_of_its_cap_farther_than_the_spacing(radius, lip, spacing):
    centres = cap_lattice(radius, lip, spacing, phase=0.3)
    points = sphere_points(5000)
    points = radius * points[points[:, 2] >= math.cos(lip)]
    assert nearest(points, centres).max() <= spacing
    assert np.allclose(np.linalg.norm(centres, axis=1), radius)


# --------------------------------------------------------------------------- bad input


BAD = [
    (["nosuch", "--out", "{out}"], "unknown family 'nosuch'; the families are random, clutter, narrow, trap, shell"),
    (
        ["narrow", "--out", "{out}", "--param", "width=1"],
        "narrow: unknown parameter 'width'; its parameters are clearance",
    ),
    (["narrow", "--out", "{out}", "--param", "clearance"], "--param 'clearance': expected NAME=VALUE"),
    (["narrow", "--out", "{out}", "--param", "=1"], "expected NAME=VALUE"),
    (["narrow", "--out", "{out}", "--param", "clearance=wide"], "parameter clearance must be a number"),
    (["narrow", "--out", "{out}", "--param", "clearance=-0.1"], "narrow: parameter clearance must be > 0"),
    (["narrow", "--out", "{out}", "--param", "clearance=0"], "narrow: parameter clearance must be > 0"),
    (["narrow", "--out", "{out}", "--param", "clearance=nan"], "must be finite"),
    (["narrow", "--out", "{out}", "--param", "clearance=0.1234"], "has more than 3 decimals"),
    (["narrow", "--out", "{out}", "--param", "clearance=40"], "leaves no room for a hole"),
    (["narrow", "--out", "{out}", "--param", "holes=40"], "40 holes of clearance 0.5 do not fit"),
    (["narrow", "--out", "{out}", "--param", "holes=1.5"], "parameter holes must be a whole number"),
    (["narrow", "--out", "{out}", "--param", "holes=1", "--param", "holes=2"], "parameter holes is given twice"),
    (["random", "--out", "{out}", "--param", "spheres=-1"], "random: parameter spheres must be >= 0"),
    (["random", "--out", "{out}", "--param", "radius_min=2", "--param", "radius_max=1"], "radius_min 2 is larger"),
    (["random", "--out", "{out}", "--param", "radius_max=3"], "radius_max 3 is more than arena / 4"),
    (["random", "--out", "{out}", "--param", "rim=2"], "parameter rim must be <= 1"),
    (["clutter", "--out", "{out}", "--param", "fraction=0.3"], "parameter fraction must be <= 0.25"),
    (["clutter", "--out", "{out}", "--param", "radius_min=0.01", "--param", "radius_max=0.02"], "at most 250000"),
    (["trap", "--out", "{out}", "--param", "depth=2"], "the cup must be at least a hemisphere deep"),
    (["trap", "--out", "{out}", "--param", "depth=16"], "leaves a way round it"),
    (["shell", "--out", "{out}", "--param", "opening=5"], "opening 5 is wider than the shell allows; at most"),
    (["shell", "--out", "{out}", "--param", "shell_radius=1"], "leaves no room for the goal"),
    (["shell", "--out", "{out}", "--param", "shell_radius=8"], "leaves a way round it"),
    (
        ["random-box", "--out", "{out}", "--param", "radius_max=2.5"],
        "radius_max 2.5 is more than the shortest side / 4 = 2",
    ),
    (["random-box", "--out", "{out}", "--param", "height=3"], "random-box: parameter height must be >= 4"),
    (["clutter-box", "--out", "{out}", "--param", "radius_max=1.5"], "is more than the shortest side / 8 = 1"),
    (
        ["clutter-box", "--out", "{out}", "--param", "radius_min=0.01", "--param", "radius_max=0.02"],
        "clutter-box: fraction 0.1 with radii 0.01 to 0.02 needs about",
    ),
    (["random", "--count", "-1", "--out", "{out}"], "argument --count: must be >= 0"),
    (["random", "--seed", "one", "--out", "{out}"], "argument --seed: expected a whole number"),
    (["random"], "--out DIR is required"),
    ([], "name a family"),
    (["random", "--out", "{file}"], "is not a folder"),
]


@pytest.mark.parametrize("args, expected", BAD, ids=[" ".join(a) or "nothing" for a, _ in BAD])
def test_bad_input_one_line_exit_2_nothing_written(tmp_path, args, expected):
    out, file = tmp_path / "out", tmp_path / "file"
    file.write_text("")
    status, stdout, stderr = bench_here(*(a.format(out=out, file=file) for a in args))
    assert status == 2
    assert stderr.count("\n") == 1 and "Traceback" not in stderr
    assert expected in stderr
    assert stdout == "" and not out.exists()


def test_bad_input_through_the_real_entry_point(processes):
    done = processes["bad"]
    assert done.returncode == 2
    assert done.stderr == "UsageError: narrow: parameter clearance must be > 0, got -0.1\n"
    assert done.stdout == "" and not done.folder.exists()


def test_list_shows_every_family_and_parameter_with_its_default():
    status, out, _ = bench_here("--list")
    assert status == 0
    for name, family in FAMILIES.items():
        assert f"{name}: {family.summary}" in out
        for p in family.params:
            assert any(
                line.split()[:3] == [p.name, p.kind.__name__, json.dumps(p.default)] for line in out.splitlines()
            )
    status, out, _ = bench_here("shell", "--list")
    assert status == 0 and out.startswith("shell: ") and "narrow" not in out


# --------------------------------------------------------------------------- the generator key

GENERATOR = {"family": "narrow", "params": {"clearance": 0.5}, "seed": 3, "index": 1, "solvable": False}
WORLD = {"boundary": {"center": [0, 0, 0], "radius": 10}, "obstacles": [], "start": [0, 0, 0], "goal": [5, 0, 0]}


def test_generator_key_round_trips(generated):
    world = world_from_dict({**WORLD, "generator": GENERATOR})
    assert world.generator == GENERATOR
    assert world.to_dict()["generator"] == GENERATOR
    assert world_from_dict(world.to_dict()).to_dict() == world.to_dict()
    assert "generator" not in world_from_dict(WORLD).to_dict() and world_from_dict(WORLD).generator is None
    for written in (worlds[0] for worlds in generated.values()):
        again = world_from_dict(written.to_dict())
        assert again.generator == written.generator and again.to_dict() == written.to_dict()


@pytest.mark.parametrize(
    "generator, expected",
    [
        ([], "generator: must be an object with family, params, seed, index, solvable"),
        ({**GENERATOR, "extra": 1}, "generator.extra: unknown key; allowed keys are family, params, seed, index"),
        ({k: v for k, v in GENERATOR.items() if k != "seed"}, "generator.seed: is required but missing"),
        ({**GENERATOR, "family": ""}, "generator.family: must be a non-empty string"),
        ({**GENERATOR, "family": 3}, "generator.family: must be a non-empty string, got int 3"),
        ({**GENERATOR, "params": [1]}, "generator.params: must be an object"),
        ({**GENERATOR, "seed": -1}, "generator.seed: must be a whole number >= 0, got int -1"),
        ({**GENERATOR, "seed": 1.5}, "generator.seed: must be a whole number >= 0, got float 1.5"),
        ({**GENERATOR, "index": True}, "generator.index: must be a whole number >= 0, got boolean true"),
        ({**GENERATOR, "solvable": "yes"}, "generator.solvable: must be true or false, got string 'yes'"),
        ({**GENERATOR, "proof": "astar"}, "generator.proof: must be null or an object with a method, got string"),
        ({**GENERATOR, "proof": {"step": 0.1}}, "generator.proof: must be null or an object with a method"),
        ({**GENERATOR, "solvable": True, "proof": None}, "generator.proof: must be given exactly when solvable"),
        ({**GENERATOR, "proof": {"method": "witness"}}, "generator.proof: must be given exactly when solvable"),
    ],
)
def test_bad_generator_values_are_refused_naming_the_field(tmp_path, generator, expected):
    path = tmp_path / "x.json"
    path.write_text(json.dumps({**WORLD, "generator": generator}))
    with pytest.raises(WorldError) as error:
        load_world(path)
    assert str(error.value).startswith(f"{path}: {expected}")


# --------------------------------------------------------------------------- the box-arena families

BOX_CASES = {"random-box": ["spheres=30", "length=20"], "clutter-box": ["fraction=0.12", "height=6", "radius_max=0.75"]}


@pytest.fixture(scope="module")
def generated_boxes(tmp_path_factory) -> dict[str, list]:
    worlds = {}
    for family, items in BOX_CASES.items():
        folder = tmp_path_factory.mktemp(family)
        status, out, err = bench_here(
            family, "--count", str(COUNT), "--seed", str(SEED), "--out", str(folder), *with_params(items)
        )
        assert status == 0, err
        worlds[family] = [load_world(folder / f"{family}-{SEED}-{i:03d}.json") for i in range(COUNT)]
    return worlds


@pytest.mark.parametrize("family", BOX_CASES)
def test_the_box_families_write_box_arenas_centred_at_the_origin(generated_boxes, family):
    from spherebench.world import Box, arena_radius

    params = resolve_params(family, BOX_CASES[family])
    half = (params["length"] / 2, params["width"] / 2, params["height"] / 2)
    for index, world in enumerate(generated_boxes[family]):
        assert world.boundary == Box(tuple(-h for h in half), half)
        assert world.safety_rim == 0.3 and world.obstacles
        assert point_valid(world, world.start) and point_valid(world, world.goal)
        assert world.start[0] == -world.goal[0] == -round(0.8 * (half[0] - 0.3), 3)  # the two ends along x
        proof = world.generator["proof"]
        assert world.generator == {
            "family": family,
            "params": params,
            "seed": SEED,
            "index": index,
            "solvable": True,
            "proof": proof,
        }
        assert proof in ({"method": "astar-w1", "step": round(0.01 * arena_radius(world.boundary), 6)},) or (
            proof["method"] == "rrtconnect"
        ), proof
        for value in [*world.start, *world.goal, *world.obstacle_centers.ravel(), *world.obstacle_radii]:
            assert round(value, 3) == value
        path = proven_path(world)
        assert path is not None and check_path(world, path).valid


def test_random_box_places_its_spheres_in_the_box(generated_boxes):
    for world in generated_boxes["random-box"]:
        assert len(world.obstacles) == 30
        assert np.all((world.obstacle_radii >= 0.5) & (world.obstacle_radii <= 1.5))
        assert np.all(np.abs(world.obstacle_centers) <= np.array(world.boundary.max) + 0.0005)


def test_clutter_box_fills_the_asked_fraction_of_the_box_without_overlaps(generated_boxes):
    for world in generated_boxes["clutter-box"]:
        centers, radii = world.obstacle_centers, world.obstacle_radii
        volume = float(np.prod(np.array(world.boundary.max) - np.array(world.boundary.min)))
        filled = 4 / 3 * math.pi * float(np.sum(radii**3)) / volume
        assert 0.12 - 4 / 3 * math.pi * (0.5 + 0.001) ** 3 / volume < filled <= 0.12 + 1e-12
        apart = np.linalg.norm(centers[:, None] - centers[None], axis=2) - radii[:, None] - radii[None]
        np.fill_diagonal(apart, np.inf)
        assert apart.min() > 0
        assert np.all(np.abs(centers) + radii[:, None] <= np.array(world.boundary.max))  # wholly inside


@pytest.mark.parametrize("family", BOX_CASES)
def test_a_box_family_gives_the_same_bytes_for_the_same_seed(family):
    params = resolve_params(family, BOX_CASES[family])
    first, again = (generate(FAMILIES[family], params, SEED, 0).text for _ in range(2))
    assert first == again and generate(FAMILIES[family], params, SEED + 1, 0).text != first
    assert '"boundary": {"min": [' in first
