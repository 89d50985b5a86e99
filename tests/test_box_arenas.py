"""Box arenas: ``boundary: {"min": [...], "max": [...]}`` in the loader, the checkers, the planners and the outputs.

The point rule min + rim <= p <= max - rim is decided exactly; the exact rational oracle
(tests/oracle.py) is the judge of both checkers, on faces whose shrunk position is and is not a
float (0.1 + 0.2 is not), at the face and one float either side of it.
"""

from __future__ import annotations

import json
import math

import numpy as np
import oracle
import pytest
from conftest import WORLDS, bench, box_world_with_a_wall, make_box_world, make_world

from spherebench.geometry import check_path
from spherebench.geometry import motion_valid as reference_motion_valid
from spherebench.geometry import point_valid as reference_point_valid
from spherebench.metrics import mean_state_clearance, path_clearance
from spherebench.planner import Budget, Problem, Status, make_planner
from spherebench.validity import COMPILED, ValidityChecker, shrunk_box
from spherebench.world import Box, arena_bounds, arena_radius, load_world, world_from_dict

BROAD_PHASES = ["grid", "fcl"] if COMPILED else ["fcl"]
needs_core = pytest.mark.skipif(not COMPILED, reason="needs the compiled core (spherebench._core)")

# faces whose shrunk position min + rim (max - rim) is not a float: 0.1 + 0.2 rounds up (inward already),
# 0.7 + 0.2 and 1.1 + 0.2 round down (outward: the rule must move them up a float), 1.3 - 0.2 rounds up
# (outward), 2.9 - 0.2 and 3.1 - 0.2 down
AWKWARD = {"low": (0.1, 0.7, 1.1), "high": (1.3, 2.9, 3.1), "rim": 0.2}


def awkward_world(obstacles=()):
    return make_box_world(
        obstacles,
        low=AWKWARD["low"],
        high=AWKWARD["high"],
        rim=AWKWARD["rim"],
        start=(0.5, 1.5, 2.0),
        goal=(0.9, 2.0, 2.5),
    )


def face_probes(world) -> list[tuple[float, float, float]]:
    """Points on, and one float either side of, every face of the shrunk box (the other axes mid-box)."""
    rim = world.safety_rim
    middle = [(lo + hi) / 2 for lo, hi in zip(world.boundary.min, world.boundary.max)]
    probes = []
    for axis in range(3):
        for face in (world.boundary.min[axis] + rim, world.boundary.max[axis] - rim):
            for x in (math.nextafter(face, -math.inf), face, math.nextafter(face, math.inf)):
                for y in (math.nextafter(x, -math.inf), x, math.nextafter(x, math.inf)):
                    p = list(middle)
                    p[axis] = y
                    probes.append(tuple(p))
    return probes


# --------------------------------------------------------------------------- the world file


def test_a_box_world_loads_and_round_trips():
    world = make_box_world(rim=0.5)
    assert world.boundary == Box((0.0, 0.0, 0.0), (20.0, 12.0, 6.0))
    assert world.to_dict()["boundary"] == {"min": [0.0, 0.0, 0.0], "max": [20.0, 12.0, 6.0]}
    assert world_from_dict(world.to_dict()).boundary == world.boundary
    assert arena_bounds(world.boundary) == ((0.0, 0.0, 0.0), (20.0, 12.0, 6.0))
    assert arena_radius(world.boundary) == math.sqrt(400 + 144 + 36) / 2


def test_a_ball_world_is_written_as_before():
    # the same keys, in the same order, the same values: no ball world's file or hash changes
    text = (WORLDS / "single.json").read_text()
    world = load_world(WORLDS / "single.json")
    assert world.to_dict()["boundary"] == json.loads(text)["boundary"] == {"center": [0, 0, 0], "radius": 10.0}
    assert list(world.to_dict()["boundary"]) == ["center", "radius"]


BAD_BOXES = [
    ({"min": [0, 0, 0], "max": [10, 0, 6]}, "x.json: boundary.min[1]: must be less than boundary.max[1] 0.0, got 0.0"),
    ({"min": [0, 5, 0], "max": [10, 4, 6]}, "x.json: boundary.min[1]: must be less than boundary.max[1] 4.0, got 5.0"),
    (
        {"min": [0, 0, 0], "max": [10, 10, 6], "radius": 3},
        "x.json: boundary: has radius (a ball) and min, max (a box): give center and radius, or min and max, not both",
    ),
    ({"min": [0, 0, 0]}, "x.json: boundary.max: is required but missing"),
    ({"max": [0, 0, 0]}, "x.json: boundary.min: is required but missing"),
    (
        {"mni": [0, 0, 0], "max": [1, 1, 1]},
        "x.json: boundary.mni: unknown key (did you mean 'min'?); allowed keys are center, radius, min, max",
    ),
    ({"min": [0, 0], "max": [1, 1, 1]}, "x.json: boundary.min: must be a list of 3 numbers [x, y, z], got a list of 2"),
    ({"min": [0, 0, "a"], "max": [1, 1, 1]}, "x.json: boundary.min[2]: must be a number, got string 'a'"),
    ({"min": [0, 0, 0], "max": [1, 1, 1e999]}, "x.json: boundary.max[2]: must be a finite number, got inf"),
]


@pytest.mark.parametrize("boundary, message", BAD_BOXES)
def test_a_bad_box_is_one_line_naming_the_field(boundary, message):
    data = {"boundary": boundary, "obstacles": [], "start": [0.5, 0.5, 0.5], "goal": [0.6, 0.5, 0.5]}
    with pytest.raises(Exception) as caught:
        world_from_dict(data, source="x.json")
    assert str(caught.value) == message


def world_file(tmp_path, **changes):
    data = {
        "boundary": {"min": [0, 0, 0], "max": [10, 6, 4]},
        "safety_rim": 0.5,
        "obstacles": [],
        "start": [1, 1, 1],
        "goal": [9, 5, 3],
        **changes,
    }
    path = tmp_path / "x.json"
    path.write_text(json.dumps(data))
    return path


@pytest.mark.parametrize(
    "changes, message",
    [
        (
            {"start": [0.4, 1, 1]},
            "start: [0.4, 1.0, 1.0] is outside the boundary box: x = 0.4 is less than min[0] 0 + ",
        ),
        ({"goal": [9, 5.6, 3]}, "goal: [9.0, 5.6, 3.0] is outside the boundary box: y = 5.6 is more than max[1] 6 - "),
        ({"safety_rim": 2.0}, "safety_rim: 2.0 leaves no free space inside the box: its z side is 4 long"),
        ({"boundary": {"min": [0, 0, 0], "max": [10, 6, -4]}}, "boundary.min[2]: must be less than boundary.max[2]"),
        ({"boundary": {"min": [0, 0, 0], "max": [10, 6, 4], "center": [0, 0, 0]}}, "boundary: has center (a ball)"),
    ],
)
def test_bench_run_refuses_a_bad_box_world_with_exit_2_and_one_line(tmp_path, changes, message):
    path = world_file(tmp_path, **changes)
    done = bench("run", str(path), "--planners", "astar", "--runs", "1", "--json", str(tmp_path / "r.json"))
    assert done.returncode == 2
    lines = done.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"WorldError: {path}: {message}"), done.stderr
    assert not (tmp_path / "r.json").exists()


def test_a_start_exactly_on_a_shrunk_face_is_valid_and_one_float_outside_is_not(tmp_path):
    assert world_from_dict(json.loads(world_file(tmp_path, start=[0.5, 1, 1]).read_text()))
    outside = [math.nextafter(0.5, 0.0), 1, 1]
    with pytest.raises(Exception, match="is outside the boundary box"):
        world_from_dict(json.loads(world_file(tmp_path, start=outside).read_text()))


# --------------------------------------------------------------------------- the checkers against the oracle


def test_the_shrunk_faces_are_rounded_inward_to_the_exact_rule():
    lo, hi = shrunk_box(Box(AWKWARD["low"], AWKWARD["high"]), AWKWARD["rim"])
    assert lo[0] == math.nextafter(0.1 + 0.2, math.inf) or lo[0] == 0.1 + 0.2  # the least float >= 0.1 + 0.2
    from fractions import Fraction

    for axis in range(3):
        exact_lo = Fraction(AWKWARD["low"][axis]) + Fraction(AWKWARD["rim"])
        exact_hi = Fraction(AWKWARD["high"][axis]) - Fraction(AWKWARD["rim"])
        assert Fraction(lo[axis]) >= exact_lo > Fraction(math.nextafter(lo[axis], -math.inf))
        assert Fraction(hi[axis]) <= exact_hi < Fraction(math.nextafter(hi[axis], math.inf))
    # some face of each side had to be moved a float inward from the rounded sum
    rim = AWKWARD["rim"]
    assert any(v != low + rim for v, low in zip(lo.tolist(), AWKWARD["low"]))
    assert any(v != high - rim for v, high in zip(hi.tolist(), AWKWARD["high"]))


@needs_core
def test_the_compiled_core_rounds_the_faces_as_the_fallback_does():
    world = awkward_world()
    lo, hi = shrunk_box(world.boundary, world.safety_rim)
    assert ValidityChecker(world).core.shrunk_box == (tuple(lo.tolist()), tuple(hi.tolist()))


@pytest.mark.parametrize("broad_phase", BROAD_PHASES)
@pytest.mark.parametrize("make", [awkward_world, lambda: make_box_world(rim=0.5), lambda: make_box_world(rim=0.0)])
def test_points_on_and_beside_the_shrunk_faces_agree_with_the_oracle(broad_phase, make):
    world = make()
    checker = ValidityChecker(world, broad_phase=broad_phase)
    probes = face_probes(world)
    verdicts = [oracle.point_valid(world, p) for p in probes]
    assert True in verdicts and False in verdicts
    assert [checker.point_valid(p) for p in probes] == verdicts
    assert checker.points_valid(np.array(probes)).tolist() == verdicts
    assert [reference_point_valid(world, p) for p in probes] == verdicts
    # exactly on the face is valid, the next float outward is not
    rim = world.safety_rim
    for axis in range(3):
        middle = [(lo + hi) / 2 for lo, hi in zip(world.boundary.min, world.boundary.max)]
        on, out = list(middle), list(middle)
        on[axis] = world.boundary.max[axis] - rim
        out[axis] = math.nextafter(on[axis], math.inf)
        if oracle.point_valid(world, on):  # the face itself is a float here
            assert checker.point_valid(on) and not checker.point_valid(out)


@pytest.mark.parametrize("broad_phase", BROAD_PHASES)
def test_motions_in_a_box_agree_with_the_oracle(broad_phase):
    rng = np.random.default_rng(25)
    obstacles = [
        (tuple(rng.uniform([0, 0, 0], [20, 12, 6]).round(3)), round(float(rng.uniform(0.3, 1.5)), 3)) for _ in range(25)
    ]
    world = make_box_world(obstacles, rim=0.3, check_points=False)
    checker = ValidityChecker(world, broad_phase=broad_phase)
    low, high = np.array(world.boundary.min) - 0.5, np.array(world.boundary.max) + 0.5
    origins = rng.uniform(low, high, (40, 3))
    agreed = {True: 0, False: 0}
    for p in origins:
        targets = p + rng.uniform(-3, 3, (26, 3))
        expected = [oracle.motion_valid(world, p, q) for q in targets]
        assert [checker.motion_valid(p, q) for q in targets] == expected
        assert checker.motions_valid_from(p, targets).tolist() == expected
        assert [reference_motion_valid(world, p, q) for q in targets] == expected
        for verdict in expected:
            agreed[verdict] += 1
    assert agreed[True] > 50 and agreed[False] > 50  # both answers were tested often


@pytest.mark.parametrize("broad_phase", BROAD_PHASES)
def test_the_wall_clearance_is_the_least_distance_to_a_shrunk_face(broad_phase):
    world = make_box_world(rim=0.5)
    checker = ValidityChecker(world, broad_phase=broad_phase)
    assert checker.wall_clearance((3.0, 4.0, 2.0)) == 1.5  # z: 2 - (0 + 0.5)
    assert checker.wall_clearance((19.75, 6.0, 3.0)) == -0.25  # outside: x beyond 20 - 0.5
    assert checker.wall_clearance((10.0, 6.0, 5.5)) == 0.0  # on the top face
    ball = ValidityChecker(make_world(rim=0.5), broad_phase=broad_phase)
    assert ball.wall_clearance((3.0, 4.0, 0.0)) == 10.0 - 0.5 - 5.0


def test_clearance_to_the_wall_of_a_box_is_the_nearest_face_without_the_rim():
    world = make_box_world([((10.0, 6.0, 3.0), 1.0)], rim=0.3)
    path = np.array([world.start, (6.0, 2.0, 2.0), (6.0, 0.5, 2.0), world.goal])
    assert path_clearance(world, path) == 0.5 == oracle.path_clearance(world, path)
    assert mean_state_clearance(world, path) == pytest.approx(oracle.mean_state_clearance(world, path))
    assert ValidityChecker(world).clearance((6.0, 0.5, 2.0)) == 0.5
    assert oracle.path_violation(world, path) is None and check_path(world, path).valid
    below = np.array([world.start, (6.0, 0.25, 2.0), world.goal])  # inside the box, outside the shrunk box
    assert "outside the boundary" in oracle.path_violation(world, below)
    assert not check_path(world, below).valid


@needs_core
def test_the_grid_covers_a_long_flat_box_and_finds_every_obstacle_that_matters():
    # 200 x 10 x 2: the grid's cells are cubes, so the short sides get few of them
    rng = np.random.default_rng(3)
    centres = rng.uniform([0, 0, 0], [200, 10, 2], (400, 3)).round(3)
    obstacles = [(tuple(c), 0.3) for c in centres]
    world = make_box_world(
        obstacles, high=(200.0, 10.0, 2.0), rim=0.1, start=(1, 1, 1), goal=(2, 2, 1), check_points=False
    )
    grid, fcl_checker = ValidityChecker(world), ValidityChecker(world, broad_phase="fcl")
    assert grid.core.cells_per_axis > 1
    points = rng.uniform([-1, -1, -1], [201, 11, 3], (3000, 3))
    assert np.array_equal(grid.points_valid(points), fcl_checker.points_valid(points))
    assert grid.points_valid(points).any() and not grid.points_valid(points).all()
    for p in points[:200]:
        targets = p + rng.uniform(-2, 2, (26, 3))
        assert np.array_equal(grid.motions_valid_from(p, targets), fcl_checker.motions_valid_from(p, targets))


@needs_core
def test_the_core_refuses_a_bad_box_before_building_anything():
    from spherebench.validity import CORE

    for box in [((0, 0, 0), (1, 0, 1)), ((0, 0, 0), (1, math.inf, 1)), ((0, 0, 0), (1, 1, math.nan))]:
        with pytest.raises(ValueError, match="box"):
            CORE.Checker([], 0.0, margin=1e-6, box=box)
    with pytest.raises(ValueError, match="no free space"):
        CORE.Checker([], 0.6, margin=1e-6, box=((0, 0, 0), (1, 1, 1)))
    with pytest.raises(TypeError):
        CORE.Checker([], 0.0, (0, 0, 0), 1.0, 1.0, 1e-6, box=((0, 0, 0), (1, 1, 1)))


# --------------------------------------------------------------------------- every planner


def test_every_lattice_range_is_the_same_in_python_and_in_the_core():
    from spherebench.errors import ParameterError

    world = make_box_world(high=(20.0, 12.0, 6.0), start=(1.0, 1.0, 1.0), goal=(2.0, 2.0, 2.0))
    diagonal = math.sqrt(400 + 144 + 36)
    # the step may be the arena's diagonal, not more (a ball's bound would be 2 R)
    for step, ok in ((diagonal, True), (math.nextafter(diagonal, math.inf), False)):
        planner = make_planner("astar", step=step, threshold=0.5)
        if ok:
            planner.check_problem(Problem(world))
        else:
            with pytest.raises(ParameterError, match="diameter"):
                planner.check_problem(Problem(world))
    # the farthest corner from the start decides the index span: (19, 11, 5) away, plus the convergence radius 1
    from spherebench.planners.lattice.astar import INDEX_SPAN

    far = math.sqrt(19**2 + 11**2 + 5**2) + 1.0
    make_planner("astar", step=far / (INDEX_SPAN - 100)).check_problem(Problem(world))
    with pytest.raises(ParameterError, match="too small for this arena"):
        make_planner("astar", step=far / (INDEX_SPAN + 100)).check_problem(Problem(world))


@needs_core
def test_the_core_enforces_the_box_ranges_itself():
    from spherebench.planners.lattice.constants import BIAS
    from spherebench.validity import CORE

    world = make_box_world(start=(1.0, 1.0, 1.0), goal=(2.0, 2.0, 2.0))
    checker = ValidityChecker(world)
    diagonal = math.sqrt(400 + 144 + 36)
    args = dict(weight=2.0, tolerance=0.02, convergence=True, h_start=1.7, edge_costs=[1.0] * 26, time_left_s=1.0)
    CORE.lattice_astar(checker.core, world.start, world.goal, diagonal, convergence_radius=diagonal, **args)
    with pytest.raises(ValueError, match="diameter"):
        step = math.nextafter(diagonal, math.inf)
        CORE.lattice_astar(checker.core, world.start, world.goal, step, convergence_radius=1.0, **args)
    far = math.sqrt(19**2 + 11**2 + 5**2)  # the farthest corner from the start
    with pytest.raises(ValueError, match="21-bit key range"):
        CORE.lattice_astar(checker.core, world.start, world.goal, far / (BIAS - 2), convergence_radius=1.0, **args)
    inside = far / (BIAS - 400)  # in range by the corner; a step on the ball's formula would not matter here
    CORE.lattice_astar(
        checker.core, world.start, world.goal, inside, convergence_radius=1.0, **{**args, "time_left_s": 0.01}
    )


def deterministic(name: str) -> bool:
    return name.startswith(("astar", "thetastar", "dstarlite"))


@pytest.mark.parametrize("name", ["astar", "astar-w1", "astar-sc", "thetastar", "thetastar-sc", "dstarlite"])
def test_lattice_planners_find_the_opening_and_the_oracle_agrees(name):
    world = box_world_with_a_wall()
    result = make_planner(name).plan(Problem(world), Budget(30.0))
    assert result.status is Status.EXACT, result.message
    assert check_path(world, result.path).valid
    assert oracle.path_violation(world, result.path) is None
    # through the opening round (10, 8.5, 3): the only way from x < 10 to x > 10
    crossing = [i for i in range(len(result.path) - 1) if (result.path[i][0] - 10) * (result.path[i + 1][0] - 10) <= 0]
    assert crossing


@pytest.mark.parametrize("name", ["astar", "thetastar", "dstarlite"])
def test_a_box_arena_is_a_wall_the_lattice_does_not_cross(name):
    # a goal round a corner of the shrunk box: every node of the path stays inside it
    world = make_box_world(rim=0.5, start=(0.5, 0.5, 0.5), goal=(19.5, 11.5, 5.5))
    result = make_planner(name, step=0.7).plan(Problem(world), Budget(30.0))
    assert result.status is Status.EXACT
    lo, hi = shrunk_box(world.boundary, world.safety_rim)
    assert np.all(result.path >= lo) and np.all(result.path <= hi)
    assert oracle.path_violation(world, result.path) is None


@needs_core
@pytest.mark.parametrize("weight", [1.0, 2.0])
def test_the_lattice_specifications_and_the_core_agree_bit_for_bit_in_box_worlds(weight):
    from spherebench.planners.lattice.astar import reference_plan as astar_reference
    from spherebench.planners.lattice.thetastar import reference_plan as theta_reference

    for world in (box_world_with_a_wall(), load_world("warehouse")):
        for name, reference in (("astar", astar_reference), ("thetastar", theta_reference)):
            core = make_planner(name, weight=weight).plan(Problem(world), Budget(60.0))
            spec = reference(Problem(world), weight=weight, time_limit_s=120.0)
            assert core.status is spec.status is Status.EXACT
            assert np.array_equal(core.path, spec.path)
            assert (core.expanded, core.generated, core.collision_checks) == (
                spec.expanded,
                spec.generated,
                spec.collision_checks,
            )
            assert oracle.path_violation(world, core.path) is None


@needs_core
def test_the_shortcut_and_d_star_lite_specifications_agree_with_the_core_in_a_box():
    from test_dstarlite import assert_same_runs
    from test_shortcut import same_shortcut

    world = box_world_with_a_wall()
    for planner in ("astar", "thetastar"):
        path = make_planner(planner).plan(Problem(world), Budget(30.0)).path
        assert oracle.path_violation(world, same_shortcut(world, path)) is None
    for radius in (2.0, 5.0):
        assert assert_same_runs(world, {}, radius).status is Status.EXACT


def test_the_sensing_mode_runs_in_a_box(tmp_path):
    out = tmp_path / "r.json"
    path = tmp_path / "box-wall.json"
    path.write_text(json.dumps(box_world_with_a_wall().to_dict()))
    done = bench(
        "run", str(path), "--planners", "astar,dstarlite,rrtconnect", "--runs", "1", "--sensing", "3",
        "--time-limit", "5", "--json", str(out), "--quiet",
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    world = box_world_with_a_wall()
    records = json.loads(out.read_text())["runs"]
    assert {r["planner"] for r in records} == {"astar", "dstarlite", "rrtconnect"}
    for record in records:
        assert record["status"] == "exact", record["message"]
        assert oracle.path_violation(world, record["path"]) is None


def test_ompl_searches_inside_the_box_bounds():
    from spherebench.planners.ompl.scene import build_scene

    ob = pytest.importorskip("ompl.base")
    world = make_box_world(low=(-3.0, 5.0, 100.0), high=(7.0, 9.0, 103.0), start=(-2, 6, 101), goal=(6, 8, 102))
    scene = build_scene(ob, Problem(world), ValidityChecker(world), "length")
    bounds = scene.si.getStateSpace().getBounds()
    assert [bounds.low[a] for a in range(3)] == [-3.0, 5.0, 100.0]
    assert [bounds.high[a] for a in range(3)] == [7.0, 9.0, 103.0]


# --------------------------------------------------------------------------- outputs


@pytest.fixture(scope="module")
def warehouse_results(tmp_path_factory):
    folder = tmp_path_factory.mktemp("warehouse")
    out = folder / "r.json"
    done = bench(
        "run", "warehouse", "--planners", "astar,rrtconnect", "--runs", "1", "--time-limit", "2",
        "--json", str(out), "--quiet",
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    return folder, out


def test_the_warehouse_runs_and_every_path_passes_the_oracle(warehouse_results):
    _, out = warehouse_results
    world = load_world("warehouse")
    for record in json.loads(out.read_text())["runs"]:
        assert record["status"] == "exact"
        assert oracle.path_violation(world, record["path"]) is None
        assert record["min_clearance"] == pytest.approx(oracle.path_clearance(world, record["path"]), abs=1e-9)


def test_the_mesh_draws_the_box_as_a_box(warehouse_results, tmp_path):
    import trimesh

    from spherebench.mesh import scene_parts

    world = load_world("warehouse")
    boundary = next(p for p in scene_parts(world) if p.name == "boundary")
    assert np.array_equal(boundary.mesh.bounds, [[0, 0, 0], [30, 20, 8]]) and len(boundary.mesh.faces) == 12
    _, results = warehouse_results
    done = bench("export", "warehouse", "--results", str(results), "--out", str(tmp_path / "w.glb"))
    assert done.returncode == 0, done.stderr
    scene = trimesh.load(tmp_path / "w.glb")
    assert len(scene.geometry["boundary"].faces) == 12


def test_the_picture_shows_the_box_with_its_proportions(warehouse_results, tmp_path):
    from matplotlib.figure import Figure

    from spherebench.plot import draw_world

    world = load_world("warehouse")
    axes = Figure().add_subplot(projection="3d")
    draw_world(axes, world)
    assert axes.get_xlim() == (0.0, 30.0) and axes.get_ylim() == (0.0, 20.0) and axes.get_zlim() == (0.0, 8.0)
    assert len(axes.lines) == 12  # the box's edges, no wire ball
    _, results = warehouse_results
    done = bench("export", "warehouse", "--results", str(results), "--out", str(tmp_path / "w.png"))
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "w.png").read_bytes()[:4] == b"\x89PNG"


def test_the_ompl_log_records_the_box(warehouse_results, tmp_path):
    _, results = warehouse_results
    done = bench("export", "warehouse", "--results", str(results), "--out", str(tmp_path / "w.log"))
    assert done.returncode == 0, done.stderr
    text = (tmp_path / "w.log").read_text()
    assert "boundary_min TEXT = [0.0, 0.0, 0.0]\n" in text and "boundary_max TEXT = [30.0, 20.0, 8.0]\n" in text
    assert "boundary_radius" not in text


def test_the_html_view_carries_the_box_mesh(warehouse_results):
    from spherebench.benchmarks.present.html.world_view import world_figure

    world = load_world("warehouse")
    figure, spheres = world_figure(world, "warehouse", [], {})
    boundary = figure.data[0]
    assert boundary.name == "boundary" and len(boundary.x) == 8 and len(boundary.i) == 12
    assert sorted(zip(boundary.x, boundary.y, boundary.z)) == sorted(world.boundary.corners())
    assert [s["mesh"] for s in spheres] == ["obstacle"]  # no boundary sphere for the page to build
    scene = figure.layout.scene
    assert scene.aspectmode == "data"
    assert list(scene.xaxis.range) == [0, 30] and list(scene.zaxis.range) == [0, 8]


def test_bench_reference_finds_a_length_for_a_box_world(tmp_path):
    path = tmp_path / "box-wall.json"
    path.write_text(json.dumps(box_world_with_a_wall().to_dict()))
    done = bench("reference", str(path), "--time-limit", "0.5")
    assert done.returncode == 0, done.stderr
    written = load_world(path)
    assert isinstance(written.boundary, Box) and written.reference["length"] > 16.0
    assert json.loads(path.read_text())["boundary"] == {"min": [0.0, 0.0, 0.0], "max": [20.0, 12.0, 6.0]}
