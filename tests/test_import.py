"""bench import: sphere covers of meshes and point clouds, checked against the geometry itself.

Every check here is made with code the cover does not use: trimesh's own sampling
(``trimesh.sample``) and closest points (``trimesh.triangles.closest_point``), scipy's k-d tree for
clouds, and plain numpy distances to the spheres.  The meshes are made in the test from
``trimesh.creation`` boxes, a torus and a height field (no booleans).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import trimesh
from conftest import bench
from scipy.spatial import cKDTree

from spherebench.benchmarks import cli
from spherebench.errors import WorldError
from spherebench.geometry import check_path
from spherebench.importing import cover as covering
from spherebench.planner import Budget, Problem, make_planner
from spherebench.world import load_world, world_from_dict

# --------------------------------------------------------------------------- meshes made here


def box(low, high) -> trimesh.Trimesh:
    low, high = np.asarray(low, float), np.asarray(high, float)
    place = trimesh.transformations.translation_matrix((low + high) / 2)
    return trimesh.creation.box(extents=high - low, transform=place)


def room() -> trimesh.Trimesh:
    """A room 6 x 4 x 2.5 of walls 0.2 thick, split at x = 3 by a wall with a doorway (y 1.5 to 2.5, z to 2)."""
    parts = [
        box([0, 0, -0.1], [6, 4, 0]),
        box([-0.2, 0, 0], [0, 4, 2.5]),
        box([6, 0, 0], [6.2, 4, 2.5]),
        box([0, -0.2, 0], [6, 0, 2.5]),
        box([0, 4, 0], [6, 4.2, 2.5]),
        box([2.9, 0, 0], [3.1, 1.5, 2.5]),
        box([2.9, 2.5, 0], [3.1, 4, 2.5]),
        box([2.9, 1.5, 2.0], [3.1, 2.5, 2.5]),
    ]
    return trimesh.util.concatenate(parts)


def holed_box() -> trimesh.Trimesh:
    """A hollow cube 4 x 4 x 4 (walls 0.2 thick) with a square hole 1.2 across in its +x and -x walls."""
    parts = [box([-2, -2, -2.2], [2, 2, -2]), box([-2, -2, 2], [2, 2, 2.2])]
    parts += [box([-2, -2.2, -2], [2, -2, 2]), box([-2, 2, -2], [2, 2.2, 2])]
    for x in (-2.2, 2.0):  # each x wall is four boxes around its hole
        parts += [
            box([x, -2, -2], [x + 0.2, -0.6, 2]),
            box([x, 0.6, -2], [x + 0.2, 2, 2]),
            box([x, -0.6, -2], [x + 0.2, 0.6, -0.6]),
            box([x, -0.6, 0.6], [x + 0.2, 0.6, 2]),
        ]
    return trimesh.util.concatenate(parts)


def torus() -> trimesh.Trimesh:
    return trimesh.creation.torus(major_radius=2.0, minor_radius=0.5, major_sections=32, minor_sections=16)


def terrain() -> trimesh.Trimesh:
    """A height field 8 x 8 of hills, 40 x 40 cells (an open surface)."""
    n = 41
    x, y = np.meshgrid(np.linspace(0, 8, n), np.linspace(0, 8, n))
    z = 0.8 * np.sin(x) * np.cos(0.7 * y)
    vertices = np.stack([x.ravel(), y.ravel(), z.ravel()], axis=1)
    i = np.arange(n * n).reshape(n, n)
    a, b, c, d = i[:-1, :-1].ravel(), i[:-1, 1:].ravel(), i[1:, :-1].ravel(), i[1:, 1:].ravel()
    faces = np.concatenate([np.stack([a, b, d], axis=1), np.stack([a, d, c], axis=1)])
    return trimesh.Trimesh(vertices, faces, process=False)


# name: (mesh, start, goal, resolution, rim)
SCENES = {
    "room": (room, [1, 1, 1], [5, 3, 1], 0.25, 0.1),
    "holed_box": (holed_box, [0, 0, 0], [2.9, 0, 0], 0.2, 0.05),
    "torus": (torus, [0, 0, 1.2], [0, 0, -1.2], 0.2, 0.1),
    "terrain": (terrain, [0.5, 0.5, 1.6], [7.5, 7.5, 1.6], 0.25, 0.1),
}


# --------------------------------------------------------------------------- independent measures


def distance_to_mesh(mesh: trimesh.Trimesh, points: np.ndarray, chunk: int = 200) -> np.ndarray:
    """Each point's distance to the mesh: trimesh's closest point on every triangle, the least of them."""
    triangles = mesh.triangles
    out = np.empty(len(points))
    for first in range(0, len(points), chunk):
        part = points[first : first + chunk]
        tiled = np.repeat(part, len(triangles), axis=0)
        closest = trimesh.triangles.closest_point(np.tile(triangles, (len(part), 1, 1)), tiled)
        out[first : first + chunk] = np.linalg.norm(closest - tiled, axis=1).reshape(len(part), -1).min(axis=1)
    return out


def inside_some_sphere(points: np.ndarray, centers: np.ndarray, radii: np.ndarray) -> np.ndarray:
    tree = cKDTree(centers)
    found = np.zeros(len(points), dtype=bool)
    # a sphere holding p has its centre within the largest radius of p
    for i, near in enumerate(tree.query_ball_point(points, radii.max())):
        if near:
            found[i] = bool(np.any(np.linalg.norm(centers[near] - points[i], axis=1) <= radii[near]))
    return found


def points_in_spheres(centers: np.ndarray, radii: np.ndarray, per_sphere: int, seed: int = 0) -> np.ndarray:
    """Points on each sphere's surface and inside it (random directions and depths)."""
    rng = np.random.default_rng(seed)
    k = len(radii)
    directions = rng.normal(size=(k, per_sphere, 3))
    directions /= np.linalg.norm(directions, axis=2, keepdims=True)
    depth = np.ones((k, per_sphere))
    depth[:, per_sphere // 2 :] = rng.random((k, per_sphere - per_sphere // 2)) ** (1 / 3)
    return (centers[:, None, :] + directions * (radii[:, None] * depth)[:, :, None]).reshape(-1, 3)


# --------------------------------------------------------------------------- the cover's three promises


@pytest.mark.parametrize("scene", sorted(SCENES))
def test_a_mesh_cover_holds_every_surface_point_and_stays_within_the_resolution(scene):
    make, _, _, resolution, _ = SCENES[scene]
    mesh = make()
    cover = covering.cover_triangles(mesh.triangles, resolution)
    # conservative: 20,000 points sampled on the surface (trimesh) and every vertex are inside a sphere
    samples, _ = trimesh.sample.sample_surface(mesh, 20_000, seed=1)
    samples = np.concatenate([samples, mesh.vertices])
    assert inside_some_sphere(samples, cover.centers, cover.radii).all()
    # and before merging: the voxel each sample falls in (voxel k spans origin + k h to origin + (k + 1) h) was kept
    voxel = np.floor((samples - cover.origin) / cover.voxel).astype(np.int64)
    kept = {tuple(k) for k in ((cover.fine_centers - cover.origin) / cover.voxel - 0.5).round().astype(np.int64)}
    assert {tuple(k) for k in voxel} <= kept
    # tight: points of the spheres, their surfaces and insides, are within the resolution of the mesh, and
    # within the bound the cover claims
    probe = points_in_spheres(cover.centers, cover.radii, 4)
    chosen = np.random.default_rng(2).choice(len(probe), size=min(3000, len(probe)), replace=False)
    farthest = distance_to_mesh(mesh, probe[chosen]).max()
    assert farthest <= cover.bound <= resolution
    # few: far fewer spheres than voxels of side resolution / sqrt(3) the surface samples fall in (that count
    # is at most the one-sphere-per-occupied-voxel baseline with the same bound)
    side = resolution / math.sqrt(3)
    hit = len(np.unique(np.floor(samples / side).astype(np.int64), axis=0))
    assert cover.count < 0.5 * hit
    assert cover.baseline >= hit * 0.9 and cover.ratio < 0.5


def test_the_cover_check_and_the_bound_answer_to_the_construction():
    mesh = torus()
    cover = covering.cover_triangles(mesh.triangles, 0.3)
    verdict = covering.verify(cover, covering.check_points_of(mesh.triangles))
    assert verdict.problem == "" and verdict.bound == cover.bound
    # a sphere shrunk a little no longer holds its voxel balls: the check says so
    radii = cover.radii.copy()
    radii[0] *= 0.99
    broken = covering.Cover(**{**cover.__dict__, "radii": radii})
    assert "not inside sphere 0" in covering.verify(broken, covering.check_points_of(mesh.triangles)).problem
    # a vertex far from every kept voxel is caught
    far = np.concatenate([covering.check_points_of(mesh.triangles), [[0.0, 0.0, 0.0]]])
    assert "lies in no kept voxel" in covering.verify(cover, far).problem


def test_closest_points_on_triangles_match_trimesh():
    rng = np.random.default_rng(3)
    triangles = rng.normal(size=(2000, 3, 3))
    triangles[:50, 2] = triangles[:50, 1]  # degenerate: segments
    triangles[50:60, 1] = triangles[50:60, 2] = triangles[50:60, 0]  # points
    points = rng.normal(size=(2000, 3)) * 2
    ours = covering.closest_on_triangles(triangles[:, 0], triangles[:, 1], triangles[:, 2], points)
    theirs = trimesh.triangles.closest_point(triangles[60:], points[60:])
    assert np.allclose(np.linalg.norm(ours[60:] - points[60:], axis=1), np.linalg.norm(theirs - points[60:], axis=1))
    # the degenerate ones: the nearest point of the edges, by brute force over points along them
    t = np.linspace(0, 1, 2001)
    for k in range(60):
        a, b, c = triangles[k]
        along = np.concatenate([a + t[:, None] * (b - a), b + t[:, None] * (c - b), c + t[:, None] * (a - c)])
        best = np.linalg.norm(along - points[k], axis=1).min()
        assert abs(np.linalg.norm(ours[k] - points[k]) - best) < 1e-2 * max(1.0, best)


def test_a_cloud_cover_holds_every_noise_ball_and_stays_within_the_resolution():
    rng = np.random.default_rng(4)
    directions = rng.normal(size=(5000, 3))
    cloud = 2.0 * directions / np.linalg.norm(directions, axis=1, keepdims=True)  # points on a sphere of radius 2
    noise, resolution = 0.05, 0.25
    cover = covering.cover_points(cloud, resolution, noise)
    # conservative: the points of every noise ball (its surface, in 8 directions) are inside a sphere
    offsets = rng.normal(size=(len(cloud), 8, 3))
    offsets *= noise / np.linalg.norm(offsets, axis=2, keepdims=True)
    assert inside_some_sphere((cloud[:, None] + offsets).reshape(-1, 3), cover.centers, cover.radii).all()
    # tight: within the resolution of the inflated cloud (the nearest point's distance less the noise)
    probe = points_in_spheres(cover.centers, cover.radii, 8)
    distance, _ = cKDTree(cloud).query(probe)
    assert (distance - noise).max() <= cover.bound <= resolution
    assert cover.ratio < 0.5


# --------------------------------------------------------------------------- bench import, planning, the mesh itself


def import_scene(tmp_path, scene: str, arena: str, suffix: str = ".obj"):
    make, start, goal, resolution, rim = SCENES[scene]
    mesh = make()
    source = tmp_path / f"{scene}{suffix}"
    mesh.export(source)
    out = tmp_path / f"{scene}-{arena}.json"
    done = bench(
        "import",
        str(source),
        "--out",
        str(out),
        "--start",
        ",".join(map(str, start)),
        "--goal",
        ",".join(map(str, goal)),
        "--resolution",
        str(resolution),
        "--safety-rim",
        str(rim),
        "--arena",
        arena,
        "--margin",
        "1",
    )
    assert done.returncode == 0, done.stderr
    return mesh, out, done.stdout


def path_clearance(mesh: trimesh.Trimesh, path: np.ndarray, spacing: float) -> float:
    """A lower bound on the least distance from the polyline to the mesh: the least distance of points spaced at
    most ``spacing`` along each segment, less spacing / 2 (distance to a set changes by at most the distance
    moved, and every point of a segment is within spacing / 2 of a sample)."""
    samples = []
    for a, b in zip(path[:-1], path[1:]):
        pieces = max(1, math.ceil(np.linalg.norm(b - a) / spacing))
        samples.append(a + np.linspace(0, 1, pieces + 1)[:, None] * (b - a))
    points = np.concatenate(samples) if samples else path
    return float(distance_to_mesh(mesh, points).min()) - spacing / 2


@pytest.mark.parametrize("arena", ["ball", "box"])
@pytest.mark.parametrize("scene", sorted(SCENES))
def test_paths_planned_in_an_imported_world_keep_the_rim_from_the_mesh_itself(tmp_path, scene, arena):
    mesh, out, stdout = import_scene(tmp_path, scene, arena)
    assert "conservative: checked" in stdout and "tight: every point of every sphere" in stdout
    world = load_world(out)
    source = json.loads(out.read_text())["source"]
    assert source["kind"] == "mesh" and source["counts"]["triangles"] == len(mesh.faces)
    assert source["counts"]["spheres"] == len(world.obstacles) and source["bound"] <= SCENES[scene][3]
    samples, _ = trimesh.sample.sample_surface(mesh, 20_000, seed=7)
    assert inside_some_sphere(samples, world.obstacle_centers, world.obstacle_radii).all()
    rim = SCENES[scene][4]
    assert world.safety_rim == rim
    spacing = rim / 20
    for planner, params in (("astar", {"step": 0.1}), ("rrtconnect", {})):
        result = make_planner(planner, **params).plan(Problem(world), Budget(20.0), seed=1)
        assert result.path is not None, (planner, result.status)
        path = np.asarray(result.path, dtype=float)
        assert check_path(world, path).valid
        # the path's clearance from the mesh, not from the spheres, is more than the rim
        assert path_clearance(mesh, path, spacing) > rim, planner


def test_the_path_check_against_the_mesh_can_fail():
    mesh = box([0, 0, 0], [1, 1, 1])
    through = np.array([[-1.0, 0.5, 0.5], [2.0, 0.5, 0.5]])
    assert path_clearance(mesh, through, 0.01) < 0
    beside = np.array([[-1.0, 1.3, 0.5], [2.0, 1.3, 0.5]])  # 0.3 from the box's side
    assert 0.29 < path_clearance(mesh, beside, 0.01) <= 0.3


@pytest.mark.parametrize("suffix", [".stl", ".ply", ".glb", ".off"])
def test_every_mesh_format_imports_to_the_same_cover(tmp_path, suffix):
    (tmp_path / "obj").mkdir()
    _, reference, _ = import_scene(tmp_path / "obj", "torus", "ball")
    _, out, _ = import_scene(tmp_path, "torus", "ball", suffix)
    ours, theirs = json.loads(out.read_text()), json.loads(reference.read_text())
    # STL keeps 32-bit floats: a merge decided at the edge of the bound can go the other way
    assert abs(len(ours["obstacles"]) - len(theirs["obstacles"])) <= 0.02 * len(theirs["obstacles"])
    assert ours["source"]["counts"]["triangles"] == theirs["source"]["counts"]["triangles"]
    assert ours["source"]["sha256"] != theirs["source"]["sha256"]


def cloud_on_sphere(count: int = 3000, seed: int = 5) -> np.ndarray:
    rng = np.random.default_rng(seed)
    directions = rng.normal(size=(count, 3))
    return 2.0 * directions / np.linalg.norm(directions, axis=1, keepdims=True)


def write_cloud(path, points):
    suffix = path.suffix
    if suffix == ".npy":
        np.save(path, points)
    elif suffix == ".csv":
        path.write_text("x,y,z\n" + "\n".join(",".join(map(repr, p)) for p in points.tolist()) + "\n")
    elif suffix == ".xyz":
        path.write_text("\n".join(" ".join(map(repr, p)) for p in points.tolist()) + "\n")
    elif suffix == ".ply":
        trimesh.PointCloud(points).export(path)
    else:  # .las, .laz
        laspy = pytest.importorskip("laspy", reason="LAS/LAZ need the optional extra spherebench[las]")
        if suffix == ".laz":
            pytest.importorskip("lazrs", reason="LAZ needs a LAZ backend (lazrs, in spherebench[las])")
        header = laspy.LasHeader(point_format=3, version="1.2")
        header.scales = [1e-6] * 3
        header.offsets = [0.0] * 3
        las = laspy.LasData(header)
        las.x, las.y, las.z = points[:, 0], points[:, 1], points[:, 2]
        las.write(str(path))


@pytest.mark.parametrize("suffix", [".xyz", ".csv", ".npy", ".ply", ".las", ".laz"])
def test_a_point_cloud_imports_and_every_noise_ball_is_covered(tmp_path, suffix):
    points = cloud_on_sphere()
    source = tmp_path / f"cloud{suffix}"
    write_cloud(source, points)
    out = tmp_path / "cloud.json"
    done = bench(
        "import", str(source), "--out", str(out), "--start", "0,0,0", "--goal", "3.5,0,0", "--resolution", "0.3",
        "--noise", "0.05", "--safety-rim", "0.05", "--arena", "ball", "--margin", "2",
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    world = load_world(out)
    assert world.source["kind"] == "cloud" and world.source["noise"] == 0.05
    centers, radii = world.obstacle_centers, world.obstacle_radii
    read = points if suffix not in (".las", ".laz") else np.round(points, 6)  # LAS stores micrometres
    offsets = np.random.default_rng(6).normal(size=(len(read), 4, 3))
    offsets *= 0.05 / np.linalg.norm(offsets, axis=2, keepdims=True)
    assert inside_some_sphere((read[:, None] + offsets).reshape(-1, 3), centers, radii).all()


# --------------------------------------------------------------------------- bad input: one line, exit 2


def one_line_refusal(done, *words):
    assert done.returncode == 2, (done.returncode, done.stderr)
    assert "Traceback" not in done.stderr and len(done.stderr.strip().splitlines()) == 1, done.stderr
    for word in words:
        assert word in done.stderr, (word, done.stderr)


def run_import(tmp_path, source, *extra, start="0,0,0", goal="1,1,1"):
    return bench("import", str(source), "--out", str(tmp_path / "w.json"), "--start", start, "--goal", goal, *extra)


def test_bad_files_are_refused_in_one_line(tmp_path):
    empty = tmp_path / "empty.obj"
    empty.write_text("")
    one_line_refusal(run_import(tmp_path, empty), "empty.obj", "empty")
    garbage = tmp_path / "garbage.glb"
    garbage.write_bytes(b"not a glb file at all")
    one_line_refusal(run_import(tmp_path, garbage), "garbage.glb", "cannot read")
    nothing = tmp_path / "nothing.obj"
    nothing.write_text("# a comment and nothing else\n")
    one_line_refusal(run_import(tmp_path, nothing), "nothing.obj")
    nan = tmp_path / "nan.obj"
    nan.write_text("v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n")
    one_line_refusal(run_import(tmp_path, nan), "nan.obj", "not finite")
    header_only = tmp_path / "none.csv"
    header_only.write_text("x,y,z\n")
    one_line_refusal(run_import(tmp_path, header_only), "none.csv", "no points")
    one_line_refusal(run_import(tmp_path, tmp_path / "missing.stl"), "missing.stl", "no such file")
    one_line_refusal(run_import(tmp_path, tmp_path / "mesh.dwg"), "unknown format")


def test_bad_options_and_points_are_refused_in_one_line(tmp_path):
    source = tmp_path / "torus.obj"
    torus().export(source)
    one_line_refusal(run_import(tmp_path, source, "--resolution", "0"), "--resolution")
    one_line_refusal(run_import(tmp_path, source, "--resolution", "-1"), "--resolution")
    one_line_refusal(run_import(tmp_path, source, "--resolution", "1e-6"), "--resolution", "fits")
    one_line_refusal(run_import(tmp_path, source, start="1,2"), "--start")
    one_line_refusal(run_import(tmp_path, source, "--noise", "0.1"), "--noise is for point clouds")
    # outside the arena (the bounding box plus 10% of 5)
    one_line_refusal(run_import(tmp_path, source, start="0,0,9"), "--start", "outside the arena box")
    one_line_refusal(run_import(tmp_path, source, "--arena", "ball", goal="9,0,0"), "--goal", "outside the arena ball")
    # inside the cover: on the torus's tube, 0 from the geometry; beside it, by the rim
    done = run_import(tmp_path, source, "--resolution", "0.2", start="2,0,0.5")
    one_line_refusal(done, "--start", "inside the sphere cover", "from the nearest geometry")
    done = run_import(tmp_path, source, "--resolution", "0.2", "--safety-rim", "0.5", "--margin", "2", start="2,0,0.9")
    one_line_refusal(done, "--start", "inside the sphere cover", "0.4 from the nearest geometry")
    assert not (tmp_path / "w.json").exists()


def test_a_cover_above_the_sphere_cap_is_refused_with_the_count_it_needs(tmp_path, monkeypatch, capsys):
    source = tmp_path / "torus.obj"
    torus().export(source)
    monkeypatch.setattr(covering, "MAX_SPHERES", 10)
    status = cli.main(["import", str(source), "--out", str(tmp_path / "w.json"), "--start", "0,0,0", "--goal", "0,0,1"])
    err = capsys.readouterr().err
    assert status == 2 and "needs" in err and "more than the cap of 10" in err and len(err.strip().splitlines()) == 1
    needed = int(err.split("needs ")[1].split()[0])
    assert needed == len(covering.cover_triangles(torus().triangles, 5.0 * 0.02).radii)


# --------------------------------------------------------------------------- the world's source record


def test_the_source_record_is_validated(tmp_path):
    _, out, _ = import_scene(tmp_path, "torus", "ball")
    data = json.loads(out.read_text())
    world = world_from_dict(data)
    assert world.to_dict()["source"] == data["source"]
    for change, message in (
        ({"sha256": "abc"}, "source.sha256: must be 64 lower-case hexadecimal digits"),
        ({"kind": "solid"}, "source.kind: must be one of mesh, cloud"),
        ({"resolution": 0}, "source.resolution: must be > 0"),
        ({"counts": {"spheres": -1}}, "source.counts.spheres: must be a whole number >= 0"),
        ({"sha": "x"}, "source.sha: unknown key (did you mean 'sha256'?)"),
    ):
        broken = {**data, "source": {**data["source"], **change}}
        with pytest.raises(WorldError, match=message.replace("(", r"\(").replace(")", r"\)").replace("?", r"\?")):
            world_from_dict(broken)
    missing = {**data, "source": {k: v for k, v in data["source"].items() if k != "file"}}
    with pytest.raises(WorldError, match="source.file: is required but missing"):
        world_from_dict(missing)


# --------------------------------------------------------------------------- docs/import.md's example


def test_the_worked_example_of_docs_import_md_runs_as_written(tmp_path):
    import re
    import shlex
    import subprocess
    import sys

    from conftest import REPO

    from spherebench.benchmarks.perf.pictures import IMPORT_EXAMPLE

    text = (REPO / "docs" / "import.md").read_text()
    block = re.search(r"<!-- tests/test_import.py runs the commands of this block.*?-->\n```bash\n(.*?)```", text, re.S)
    commands = [shlex.split(line) for line in block.group(1).strip().splitlines()]
    assert [c[0] for c in commands] == ["python", "bench", "bench", "bench"]
    # the picture script makes the page's picture with these same commands
    assert [c[1:] for c in commands[1:3]] == list(IMPORT_EXAMPLE[:2]) and commands[3][1:-2] == IMPORT_EXAMPLE[2]
    for command in commands:
        program = [sys.executable] if command[0] == "python" else [sys.executable, "-m", "spherebench.benchmarks"]
        done = subprocess.run(program + command[1:], cwd=tmp_path, capture_output=True, text=True, timeout=300)
        assert done.returncode == 0, (command, done.stderr)
        if command[1] == "import":
            shown = re.search(r"```\n(torus.obj: mesh.*?)```", text, re.S).group(1).splitlines()
            printed = done.stdout.splitlines()
            # the page shows what the command prints (the time on the last line but one differs)
            assert printed[:4] == shown[:4] and printed[-1] == shown[-1]
    assert (tmp_path / "torus.png").stat().st_size > 10_000
    world = load_world(tmp_path / "torus.json")
    results = json.loads((tmp_path / "torus-results.json").read_text())
    assert all(run["solved"] for run in results["runs"])
    for run in results["runs"]:
        assert path_clearance(torus_of_the_example(), np.asarray(run["path"]), world.safety_rim / 20) > world.safety_rim


def torus_of_the_example() -> trimesh.Trimesh:
    return trimesh.creation.torus(major_radius=2, minor_radius=0.5)
