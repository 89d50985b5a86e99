"""spherebench.mesh: tubes with known volumes, the scene's pieces, every format read back, glTF validity."""

from __future__ import annotations

import json
import os
import shutil
import struct
import subprocess
from pathlib import Path

import numpy as np
import pytest
import trimesh

from spherebench import mesh
from spherebench.errors import UsageError
from spherebench.geometry import check_path, segment_point_distances
from spherebench.palette import BOUNDARY_COLOR, planner_colors
from spherebench.world import world_from_dict

REPO = Path(__file__).resolve().parents[1]
SIDES = mesh.TUBE_SIDES


def polygon_area(radius: float, sides: int = SIDES) -> float:
    """Area of the regular polygon a tube's cross-section is."""
    return sides / 2 * np.sin(2 * np.pi / sides) * radius**2


def polyline_distance(path, points) -> np.ndarray:
    path = np.asarray(path, dtype=float)
    return np.min([segment_point_distances(p, q, points) for p, q in zip(path[:-1], path[1:])], axis=0)


@pytest.fixture(scope="module")
def world():
    return world_from_dict(
        {
            "name": "two balls",
            "boundary": {"center": [0, 0, 0], "radius": 10},
            "safety_rim": 0.3,
            "obstacles": [{"center": [0, 0, 0], "radius": 2}, {"center": [0, 5, 5], "radius": 1, "name": "small"}],
            "start": [-6, 0, 0],
            "goal": [6, 0, 0],
        }
    )


@pytest.fixture(scope="module")
def records(world):
    """Hand-made records: two astar runs, one rrtstar run, one unsolved run, one of another world."""
    over = [[-6, 0, 0], [-2, 3, 0], [2, 3, 0], [6, 0, 0]]
    under = [[-6, 0, 0], [0, -3, -1], [6, 0, 0]]
    for path in (over, under):
        assert check_path(world, path).valid
    return [
        {"world": world.name, "planner": "astar", "run": 0, "solved": True, "path": over},
        {"world": world.name, "planner": "astar", "run": 1, "solved": True, "path": over},
        {"world": world.name, "planner": "rrtstar", "run": 0, "solved": True, "path": under},
        {"world": world.name, "planner": "prm", "run": 0, "solved": False, "path": None},
        {"world": "elsewhere", "planner": "astar", "run": 7, "solved": True, "path": under},
    ]


# --------------------------------------------------------------------------- tubes


def test_straight_tube_is_a_closed_prism_of_the_right_volume():
    tube = mesh.path_tube([[0, 0, 0], [10, 0, 0]], 0.5)
    assert tube.is_watertight and tube.is_winding_consistent
    assert tube.volume == pytest.approx(polygon_area(0.5) * 10, rel=1e-12)
    ring = tube.vertices[:-2]  # the last two vertices are the cap centres
    assert np.allclose(np.hypot(ring[:, 1], ring[:, 2]), 0.5)


def test_mitred_tube_keeps_the_cross_section_along_every_segment():
    # turns of 90 and about 60 degrees: mitred, no cut; a mitred prism's volume is area x length exactly
    path = np.array([[0, 0, 0], [10, 0, 0], [10, 10, 0], [10, 10, 10], [13, 12, 20]], dtype=float)
    tube = mesh.path_tube(path, 0.5)
    length = np.linalg.norm(np.diff(path, axis=0), axis=1).sum()
    assert tube.is_watertight and tube.is_winding_consistent
    assert tube.volume == pytest.approx(polygon_area(0.5) * length, rel=1e-9)
    ring = tube.vertices[:-2]
    # no ring vertex is pulled inside the radius (a twisted or pinched tube would be)
    assert polyline_distance(path, ring).min() == pytest.approx(0.5, rel=1e-9)


def test_sharp_turns_are_cut_and_rounded_instead_of_spiking():
    path = [[0, 0, 0], [10, 0, 0], [0, 0.5, 0]]  # nearly reverses
    tube = mesh.path_tube(path, 0.5)
    assert tube.is_watertight
    assert np.isfinite(tube.vertices).all()
    # a mitre here would reach about 0.5 / cos(87 deg) = 10 away; the cut keeps every vertex at the radius
    assert polyline_distance(path, tube.vertices).max() <= 0.5 + 1e-9
    assert tube.volume >= polygon_area(0.5) * 20 * 0.99


def test_a_path_without_two_distinct_points_is_a_ball():
    tube = mesh.path_tube([[1, 2, 3], [1, 2, 3]], 0.25)
    assert np.allclose(np.linalg.norm(tube.vertices - [1, 2, 3], axis=1), 0.25)


# --------------------------------------------------------------------------- the scene


def test_scene_pieces_are_named_for_what_they_are(world, records):
    names = [p.name for p in mesh.scene_parts(world, records)]
    assert names == [
        "boundary",
        "obstacle 0",
        "obstacle 1 small",
        "start",
        "goal",
        "path astar run 0",
        "path astar run 1",
        "path rrtstar run 0",
    ]
    with_rims = [p.name for p in mesh.scene_parts(world, records, rim_shells=True)]
    assert "rim shell 0" in with_rims and "rim shell 1" in with_rims


def test_one_colour_per_planner(world, records):
    parts = {p.name: p for p in mesh.scene_parts(world, records)}
    assert parts["path astar run 0"].color == parts["path astar run 1"].color
    assert parts["path astar run 0"].color != parts["path rrtstar run 0"].color
    assert parts["path astar run 0"].color == planner_colors(["astar"])["astar"]
    assert parts["boundary"].color[3] < 1 and parts["boundary"].double_sided


def test_spheres_have_the_world_radii(world):
    parts = {p.name: p for p in mesh.scene_parts(world, rim_shells=True)}
    for name, centre, radius in (
        ("obstacle 0", [0, 0, 0], 2),
        ("rim shell 1", [0, 5, 5], 1.3),
        ("boundary", [0, 0, 0], 10),
    ):
        distances = np.linalg.norm(parts[name].mesh.vertices - centre, axis=1)
        assert np.allclose(distances, radius)


def test_tubes_thinner_than_the_rim_never_cut_into_an_obstacle(world, records):
    # valid paths keep rim 0.3 from every obstacle; a 0.1 tube (mitres reach at most 2 x 0.1) stays outside
    for part in mesh.scene_parts(world, records):
        if part.name.startswith("path "):
            gaps = np.linalg.norm(part.mesh.vertices[:, None] - world.obstacle_centers, axis=2) - world.obstacle_radii
            assert gaps.min() > 0.3 - 2 * 0.1


def test_bad_tube_radius_is_refused(world):
    for radius in (0.0, -1.0, float("inf"), float("nan")):
        with pytest.raises(UsageError, match="tube radius"):
            mesh.scene_parts(world, tube_radius=radius)


def test_a_run_listed_twice_is_refused(world, records):
    with pytest.raises(UsageError, match="path astar run 0"):
        mesh.scene_parts(world, records[:1] * 2)


# --------------------------------------------------------------------------- formats read back


def test_glb_loads_back_with_names_geometry_materials_and_y_up(world, records):
    data = mesh.scene_bytes(world, records, file_format=".glb", rim_shells=True)
    scene = mesh.load_scene(data, ".glb")
    parts = {p.name: p for p in mesh.scene_parts(world, records, rim_shells=True)}
    assert set(scene.geometry) == set(parts)
    for name, part in parts.items():
        loaded = scene.geometry[name]
        assert loaded.vertices.shape == part.mesh.vertices.shape
        assert np.allclose(loaded.vertices, part.mesh.vertices, atol=1e-5)  # float32 in the file
        assert np.array_equal(loaded.faces, part.mesh.faces)
    # planners grouped under "paths NAME", everything under the world's root node
    assert scene.graph.transforms.parents["path astar run 1"] == "paths astar"
    assert scene.graph.transforms.parents["paths astar"] == "world two balls"
    assert scene.graph.transforms.parents["world two balls"] == scene.graph.base_frame
    # the root turns +Z up into glTF's +Y up: the goal marker's centre lands at (x, z, -y)
    transform, _ = scene.graph["goal"]
    goal = trimesh.transform_points(scene.geometry["goal"].vertices, transform).mean(axis=0)
    assert np.allclose(goal, [6, 0, 0], atol=1e-6)
    transform, _ = scene.graph["obstacle 1 small"]
    centre = trimesh.transform_points(scene.geometry["obstacle 1 small"].vertices, transform).mean(axis=0)
    assert np.allclose(centre, [0, 5, -5], atol=1e-5)
    boundary = scene.geometry["boundary"].visual.material
    assert boundary.alphaMode == "BLEND" and boundary.doubleSided
    assert np.allclose(np.asarray(boundary.baseColorFactor) / 255, BOUNDARY_COLOR, atol=1 / 255)
    path_color = np.asarray(scene.geometry["path rrtstar run 0"].visual.material.baseColorFactor) / 255
    assert np.allclose(path_color, planner_colors(["astar", "rrtstar"])["rrtstar"], atol=1 / 255)


def test_gltf_is_one_file_with_the_same_scene(world, records):
    data = mesh.scene_bytes(world, records, file_format=".gltf")
    tree = json.loads(data)
    assert tree["asset"]["version"] == "2.0"
    assert tree["buffers"][0]["uri"].startswith("data:application/octet-stream;base64,")
    assert {n["name"] for n in tree["nodes"]} >= {"boundary", "path astar run 0", "paths rrtstar", "world two balls"}
    assert set(mesh.load_scene(data, ".gltf").geometry) == {p.name for p in mesh.scene_parts(world, records)}


def test_obj_has_one_named_object_per_piece(world, records):
    text = mesh.scene_bytes(world, records, file_format=".obj").decode()
    objects = [line[2:] for line in text.splitlines() if line.startswith("o ")]
    assert objects == [p.name for p in mesh.scene_parts(world, records)]
    loaded = trimesh.load(trimesh.util.wrap_as_stream(text.encode()), file_type="obj", force="mesh", process=False)
    parts = mesh.scene_parts(world, records)
    assert len(loaded.faces) == sum(len(p.mesh.faces) for p in parts)


def test_ply_holds_colours_with_alpha_and_stl_the_geometry(world, records):
    parts = mesh.scene_parts(world, records)
    ply = trimesh.load(
        trimesh.util.wrap_as_stream(mesh.scene_bytes(world, records, file_format=".ply")),
        file_type="ply",
        process=False,
    )
    assert len(ply.vertices) == sum(len(p.mesh.vertices) for p in parts)
    boundary_rgba = np.round(np.asarray(BOUNDARY_COLOR) * 255)
    assert np.array_equal(ply.visual.vertex_colors[0], boundary_rgba)  # the boundary comes first
    stl = trimesh.load(
        trimesh.util.wrap_as_stream(mesh.scene_bytes(world, records, file_format=".stl")),
        file_type="stl",
        process=False,
    )
    assert len(stl.faces) == sum(len(p.mesh.faces) for p in parts)
    assert np.allclose(stl.bounds, [[-10, -10, -10], [10, 10, 10]], atol=1e-3)


def test_write_mesh_picks_the_format_from_the_extension(tmp_path, world, records):
    for suffix, magic in ((".glb", b"glTF"), (".gltf", b"{"), (".ply", b"ply"), (".obj", b"#"), (".STL", None)):
        target = tmp_path / f"scene{suffix}"
        mesh.write_mesh(target, world, records)
        if magic is not None:
            assert target.read_bytes().startswith(magic)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        f"scene{s}" for s in (".glb", ".gltf", ".ply", ".obj", ".STL")
    )  # no temporary files left
    with pytest.raises(UsageError, match=r"\.fbx.*\.glb, \.gltf, \.obj, \.stl, \.ply"):
        mesh.write_mesh(tmp_path / "scene.fbx", world, records)


# --------------------------------------------------------------------------- the Khronos glTF validator

VALIDATE_JS = """
const fs = require('fs');
const validator = require(process.argv[1]);
const file = process.argv[2];
validator.validateBytes(new Uint8Array(fs.readFileSync(file)), {uri: file, maxIssues: 50})
  .then(report => console.log(JSON.stringify(report.issues)))
  .catch(error => { console.error(String(error)); process.exit(3); });
"""


def _validator() -> str:
    """The gltf-validator package folder: $GLTF_VALIDATOR, else .ci/run's install (.ci/node)."""
    candidates = [os.environ.get("GLTF_VALIDATOR"), str(REPO / ".ci" / "node" / "node_modules" / "gltf-validator")]
    found = next((c for c in candidates if c and Path(c, "package.json").is_file()), None)
    node = shutil.which("node")
    if found and node:
        return found
    message = (
        "the Khronos glTF validator is needed: npm install --prefix .ci/node gltf-validator "
        "(or set GLTF_VALIDATOR to its folder), and node on PATH"
    )
    if os.environ.get("CI", "").lower() == "true":
        pytest.fail(message)  # CI installs it (.ci/run): missing there is a broken set-up, not a skip
    pytest.skip(message)


def validate(path: Path) -> dict:
    package = _validator()
    done = subprocess.run(["node", "-e", VALIDATE_JS, package, str(path)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


@pytest.mark.parametrize("suffix", [".glb", ".gltf"])
def test_khronos_validator_finds_no_errors(tmp_path, world, records, suffix):
    target = tmp_path / f"scene{suffix}"
    mesh.write_mesh(target, world, records, rim_shells=True)
    issues = validate(target)
    assert issues["numErrors"] == 0, issues["messages"]


def test_khronos_validator_catches_a_broken_file(tmp_path, world, records):
    # the check above could not fail if the harness ignored the validator: break a .glb on purpose
    data = bytearray(mesh.scene_bytes(world, records, file_format=".glb"))
    json_length = struct.unpack_from("<I", data, 12)[0]
    tree = json.loads(data[20 : 20 + json_length])
    tree["accessors"][0]["count"] += 1000  # more vertices than the buffer holds
    text = json.dumps(tree).encode()
    text += b" " * (-len(text) % 4)
    binary = data[20 + json_length :]
    broken = (
        b"glTF"
        + struct.pack("<II", 2, 12 + 8 + len(text) + len(binary))
        + struct.pack("<I", len(text))
        + b"JSON"
        + text
        + binary
    )
    target = tmp_path / "broken.glb"
    target.write_bytes(broken)
    assert validate(target)["numErrors"] > 0


# --------------------------------------------------------------------------- the same colours as the plot


def test_every_planner_has_its_plot_colour_in_the_glb(world, records):
    from spherebench import plot
    from spherebench.palette import PLANNER_PALETTE
    from spherebench.planner import planner_names

    over, under = records[0]["path"], records[2]["path"]
    names = planner_names()
    assert len(names) <= len(PLANNER_PALETTE), "more planners than colours: grow spherebench.palette"
    # planners from other packages take the palette's other colours (by a hash of their name): all of
    # them must survive the round trip, so take names that reach every one of them
    from spherebench.palette import planner_color

    spare = {}
    for k in range(1000):
        spare.setdefault(planner_color(f"future{k}"), f"future{k}")
    assert len(spare) == len(PLANNER_PALETTE) - len(names)
    names += list(spare.values())
    runs = [
        {
            "world": world.name,
            "planner": name,
            "run": run,
            "solved": True,
            "time_s": 0.01 * (k + 1),
            "path_length": 15.0,
            "min_clearance": 0.5,
            "path": over if (k + run) % 2 else under,
        }
        for k, name in enumerate(names)
        for run in range(2)
    ]
    view = plot.benchmark_figure([world], runs, dpi=30).axes[0]
    in_plot = {}
    assert len(view.lines) == len(runs)  # one line per solved run, in the records' order
    for line, run in zip(view.lines, runs):
        assert np.allclose(line.get_xdata(), np.asarray(run["path"])[:, 0])
        in_plot.setdefault(run["planner"], set()).add(tuple(line.get_color()[:3]))
    scene = mesh.load_scene(mesh.scene_bytes(world, runs, file_format=".glb"), ".glb")
    in_mesh = {}
    for name in names:
        for run in range(2):
            rgba = np.asarray(scene.geometry[f"path {name} run {run}"].visual.material.baseColorFactor) / 255
            in_mesh.setdefault(name, set()).add(tuple(np.round(rgba[:3], 6)))
    assert set(in_plot) == set(in_mesh) == set(names)
    for name in names:
        assert len(in_plot[name]) == len(in_mesh[name]) == 1  # one colour per planner in each
        assert np.allclose(next(iter(in_mesh[name])), next(iter(in_plot[name])), atol=0.5 / 255), name
    assert len({next(iter(c)) for c in in_mesh.values()}) == len(names)  # and no two planners share one
