"""A world and its planned paths as one 3D scene, written as glTF, OBJ, STL or PLY.

This is the only module that imports ``trimesh``: it also reads the meshes ``bench import`` turns
into worlds (``read_geometry``).  The scene holds:

* the boundary, a sphere or a box arena's box, translucent and double-sided
  (you look through it);
* each obstacle, and optionally its rim shell (the obstacle grown by the
  safety rim, translucent): the surface a valid path may not cross;
* start and goal markers (green and vermillion balls);
* each solved run's path swept into a tube (STL and OBJ cannot hold a bare
  polyline), one colour per planner (``spherebench.palette``).

Node names say what each piece is: ``boundary``, ``obstacle 3``,
``rim shell 3``, ``start``, ``goal``, ``path astar run 0``; the paths of one
planner hang under a group node ``paths astar``, everything under a root node
``world NAME`` (the world's name).

What each format keeps (chosen by the file's extension, see ``EXPORTERS``):

* ``.glb`` / ``.gltf``: everything: nodes and names, one material per piece,
  translucency.  glTF's up axis is +Y, so the root node turns the world's +Z
  to +Y (Blender and other viewers turn it back); the meshes themselves keep
  world coordinates.  ``.gltf`` embeds its buffer, so it is one file too.
* ``.obj``: one named object per piece, with vertex colours (no translucency).
* ``.ply``: one mesh, vertex colours with alpha.
* ``.stl``: one mesh, geometry only.

>>> from spherebench.world import world_from_dict
>>> world = world_from_dict({"boundary": {"center": [0, 0, 0], "radius": 10},
...     "obstacles": [{"center": [0, 0, 0], "radius": 2}], "safety_rim": 0.3,
...     "start": [-5, 0, 0], "goal": [5, 0, 0]})
>>> record = {"world": "world", "planner": "astar", "run": 0, "path": [[-5, 0, 0], [0, 3, 0], [5, 0, 0]]}
>>> sorted(world_scene(world, [record]).geometry)
['boundary', 'goal', 'obstacle 0', 'path astar run 0', 'start']
"""

from __future__ import annotations

import base64
import io
import json
import struct
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, cast

import numpy as np
import trimesh

from spherebench.errors import UsageError, did_you_mean
from spherebench.files import format_of, write_atomic
from spherebench.palette import (
    BOUNDARY_COLOR,
    GOAL_COLOR,
    OBSTACLE_COLOR,
    RIM_COLOR,
    SOURCE_MESH_COLOR,
    START_COLOR,
    UNSENSED_OBSTACLE_COLOR,
    config_colors,
    never_sensed,
)
from spherebench.world import Box, Sphere, World, arena_radius

# Sizes relative to the arena radius R (a box's: half its diagonal), so every world looks alike.
TUBE_RADIUS_FRACTION = 0.01  # 0.1 in a world of radius 10: thinner than the usual 0.3 rim
MARKER_RADIUS_FRACTION = 0.03
TUBE_SIDES = 12
# A turn sharper than this (degrees) would make a mitred joint spike out, so
# the tube is cut there and the joint rounded with a ball instead.
MAX_MITRE_TURN_DEG = 120.0

# glTF is +Y up, the worlds are +Z up: turn +Z into +Y (a -90 degree turn about X).
Z_UP_TO_Y_UP = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, -1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]])


# --------------------------------------------------------------------------- geometry


def boundary_mesh(boundary: Sphere | Box) -> trimesh.Trimesh:
    """The arena's surface: an icosphere for the ball, the box itself (12 triangles) for a box."""
    if isinstance(boundary, Box):
        low, high = np.asarray(boundary.min, dtype=float), np.asarray(boundary.max, dtype=float)
        return trimesh.creation.box(bounds=np.stack([low, high]))
    return sphere_mesh(boundary.center, boundary.radius, 4)


def sphere_mesh(center, radius: float, subdivisions: int = 3) -> trimesh.Trimesh:
    """An icosphere of ``radius`` around ``center`` (3,)."""
    unit = trimesh.creation.icosphere(subdivisions=subdivisions, radius=1.0)
    # the exact normals of a ball (trimesh would need scipy to average them)
    return trimesh.Trimesh(
        vertices=unit.vertices * float(radius) + np.asarray(center, dtype=float),
        faces=unit.faces,
        vertex_normals=unit.vertices,
        process=False,
    )


def _smooth_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Area-weighted vertex normals (numpy only; trimesh's own need scipy)."""
    triangles = vertices[faces]
    face_normals = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    normals = np.zeros_like(vertices)
    for corner in range(3):
        np.add.at(normals, faces[:, corner], face_normals)
    return normals / np.maximum(np.linalg.norm(normals, axis=1), 1e-300)[:, None]


def path_tube(path, radius: float, *, sides: int = TUBE_SIDES) -> trimesh.Trimesh:
    """The polyline ``path`` (n, 3) swept into a closed tube of ``radius``.

    Joints are mitred (the cross-section stays a circle of ``radius`` along
    every segment) with frames carried from segment to segment by the
    rotation between their directions, so the tube does not twist.  At turns
    sharper than ``MAX_MITRE_TURN_DEG`` the tube is cut and the joint is a
    ball.  Each piece is closed by flat caps, so the mesh is watertight.  A
    path with fewer than two distinct points is a ball of ``radius``.
    """
    points = _distinct_points(path)
    if len(points) < 2:
        return sphere_mesh(points[0], radius, subdivisions=2)
    directions = np.diff(points, axis=0)
    directions /= np.linalg.norm(directions, axis=1)[:, None]
    turn_cos = np.einsum("ij,ij->i", directions[:-1], directions[1:])
    cuts = [i + 1 for i, c in enumerate(turn_cos) if c < np.cos(np.radians(MAX_MITRE_TURN_DEG))]
    pieces = []
    for first, last in zip([0] + cuts, cuts + [len(points) - 1]):
        pieces.append(_tube_piece(points[first : last + 1], radius, sides))
    pieces.extend(sphere_mesh(points[i], radius, subdivisions=2) for i in cuts)
    return cast(trimesh.Trimesh, trimesh.util.concatenate(pieces)) if len(pieces) > 1 else pieces[0]


def _distinct_points(path) -> np.ndarray:
    points = np.asarray(path, dtype=float).reshape(-1, 3)
    if len(points) == 0:
        raise UsageError("a path needs at least one point")
    keep = [0]
    for i in range(1, len(points)):
        if np.linalg.norm(points[i] - points[keep[-1]]) > 1e-9:
            keep.append(i)
    return points[keep]


def _perpendicular(direction: np.ndarray) -> np.ndarray:
    helper = np.zeros(3)
    helper[int(np.argmin(np.abs(direction)))] = 1.0
    normal = np.cross(direction, helper)
    return normal / np.linalg.norm(normal)


def _rotate(vector: np.ndarray, source: np.ndarray, target: np.ndarray) -> np.ndarray:
    """``vector`` turned by the rotation that takes unit ``source`` onto unit ``target`` (Rodrigues)."""
    axis = np.cross(source, target)
    sin = float(np.linalg.norm(axis))
    cos = float(source @ target)
    if sin < 1e-12:
        return vector
    axis /= sin
    return vector * cos + np.cross(axis, vector) * sin + axis * (axis @ vector) * (1.0 - cos)


def _tube_piece(points: np.ndarray, radius: float, sides: int) -> trimesh.Trimesh:
    """One mitred, capped tube along ``points`` (m >= 2, no turn sharper than the limit)."""
    directions = np.diff(points, axis=0)
    directions /= np.linalg.norm(directions, axis=1)[:, None]
    angles = np.linspace(0.0, 2.0 * np.pi, sides, endpoint=False)
    circle = np.stack([np.cos(angles), np.sin(angles)], axis=1) * radius  # (sides, 2)

    # one frame vector per segment, each carried from the last by the turn between them
    frames = [_perpendicular(directions[0])]
    for s in range(1, len(directions)):
        u = _rotate(frames[-1], directions[s - 1], directions[s])
        u -= (u @ directions[s]) * directions[s]  # keep rounding from tilting it off the segment
        frames.append(u / np.linalg.norm(u))
    rings = []
    for i, point in enumerate(points):
        segment = max(i - 1, 0)  # each ring is built in the frame of the segment arriving at it
        incoming, u = directions[segment], frames[segment]
        v = np.cross(incoming, u)
        offsets = circle[:, :1] * u + circle[:, 1:] * v  # ring perpendicular to incoming
        if 0 < i < len(points) - 1:
            # slide each ring point along the incoming direction onto the mitre plane
            mitre = incoming + directions[i]
            mitre /= np.linalg.norm(mitre)
            offsets = offsets - np.outer(offsets @ mitre / (incoming @ mitre), incoming)
        rings.append(point + offsets)
    vertices = np.vstack(rings + [points[:1], points[-1:]])
    count = len(points)
    start_center, end_center = count * sides, count * sides + 1
    faces = []
    for j in range(count - 1):
        for k in range(sides):
            a, b = j * sides + k, j * sides + (k + 1) % sides
            faces.append((a, b, b + sides))
            faces.append((a, b + sides, a + sides))
    last = (count - 1) * sides
    for k in range(sides):
        faces.append((start_center, (k + 1) % sides, k))
        faces.append((end_center, last + k, last + (k + 1) % sides))
    triangles = np.array(faces)
    return trimesh.Trimesh(
        vertices=vertices, faces=triangles, vertex_normals=_smooth_normals(vertices, triangles), process=False
    )


# --------------------------------------------------------------------------- the scene


@dataclass(frozen=True)
class ScenePart:
    """One named piece of the scene: its mesh, colour (RGBA floats) and group node."""

    name: str
    mesh: trimesh.Trimesh
    color: tuple[float, float, float, float]
    group: str
    double_sided: bool = False


def scene_parts(
    world: World,
    records: Iterable[dict[str, Any]] = (),
    *,
    rim_shells: bool = False,
    tube_radius: float | None = None,
    source_triangles: np.ndarray | None = None,
) -> list[ScenePart]:
    """Every piece of ``world``'s scene, paths from the solved ``records`` of this world.

    records : contract run records (``world``, ``planner``, ``run``, ``path``);
    those of other worlds and unsolved ones (``path`` null) are left out.
    source_triangles : (m, 3, 3), the mesh the world was imported from: a piece named ``source mesh``.
    """
    scale = arena_radius(world.boundary)
    radius = TUBE_RADIUS_FRACTION * scale if tube_radius is None else float(tube_radius)
    if not (radius > 0 and np.isfinite(radius)):
        raise UsageError(f"tube radius must be a finite number > 0, got {tube_radius!r}")
    root = root_node(world.name)
    parts = [ScenePart("boundary", boundary_mesh(world.boundary), BOUNDARY_COLOR, root, double_sided=True)]
    records = list(records)
    faint = never_sensed(world.name, len(world.obstacles), records)  # unknown to every sensing run
    for k, obstacle in enumerate(world.obstacles):
        label = f"obstacle {k}" + (f" {obstacle.name}" if obstacle.name else "")
        color = UNSENSED_OBSTACLE_COLOR if k in faint else OBSTACLE_COLOR
        parts.append(ScenePart(label, sphere_mesh(obstacle.center, obstacle.radius), color, root))
        if rim_shells and world.safety_rim > 0:
            parts.append(
                ScenePart(
                    f"rim shell {k}",
                    sphere_mesh(obstacle.center, obstacle.radius + world.safety_rim),
                    RIM_COLOR,
                    root,
                    double_sided=True,
                )
            )
    if source_triangles is not None:
        corners = np.asarray(source_triangles, dtype=float).reshape(-1, 3)
        faces = np.arange(len(corners)).reshape(-1, 3)
        mesh = trimesh.Trimesh(corners, faces, vertex_normals=_smooth_normals(corners, faces), process=False)
        parts.append(ScenePart("source mesh", mesh, SOURCE_MESH_COLOR, root, double_sided=True))
    marker = MARKER_RADIUS_FRACTION * scale
    parts.append(ScenePart("start", sphere_mesh(world.start, marker, 2), START_COLOR, root))
    parts.append(ScenePart("goal", sphere_mesh(world.goal, marker, 2), GOAL_COLOR, root))

    records = [r for r in records if r.get("world", world.name) == world.name]
    # colours from every run, solved or not, so a planner has the colour it has in the pictures
    colors = config_colors(records)  # per configuration: its planner's hue, a shade of its own
    solved = [r for r in records if r.get("path")]
    for record in solved:
        planner = record.get("config") or record["planner"]
        parts.append(
            ScenePart(
                f"path {planner} run {record['run']}",
                path_tube(record["path"], radius),
                colors[planner],
                f"paths {planner}",
            )
        )
    names = [p.name for p in parts]
    if len(set(names)) != len(names):
        duplicate = next(n for n in names if names.count(n) > 1)
        raise UsageError(f"two scene pieces would both be named {duplicate!r} (a planner's run listed twice?)")
    return parts


def root_node(world_name: str) -> str:
    """The name of the node everything hangs under (never one of the pieces' names)."""
    return f"world {world_name}"


def world_scene(
    world: World,
    records: Iterable[dict[str, Any]] = (),
    *,
    rim_shells: bool = False,
    tube_radius: float | None = None,
    y_up: bool = False,
) -> trimesh.Scene:
    """The scene as a ``trimesh.Scene`` with one node per piece, materials set for glTF.

    ``y_up`` gives the root node the +Z to +Y turn glTF expects.
    """
    return _gltf_scene(
        scene_parts(world, records, rim_shells=rim_shells, tube_radius=tube_radius), root_node(world.name), y_up=y_up
    )


def _gltf_scene(parts: list[ScenePart], root: str, *, y_up: bool) -> trimesh.Scene:
    scene = trimesh.Scene()
    scene.graph.update(frame_from=scene.graph.base_frame, frame_to=root, matrix=Z_UP_TO_Y_UP if y_up else np.eye(4))
    for group in dict.fromkeys(p.group for p in parts):
        if group != root:
            scene.graph.update(frame_from=root, frame_to=group, matrix=np.eye(4))
    for part in parts:
        translucent = part.color[3] < 1.0
        material = trimesh.visual.material.PBRMaterial(
            name=part.name,
            baseColorFactor=[float(c) for c in part.color],
            metallicFactor=0.0,
            roughnessFactor=0.8,
            alphaMode="BLEND" if translucent else "OPAQUE",
            doubleSided=part.double_sided,
        )
        # a new mesh rather than a copy: copy() drops the normals computed here
        mesh = trimesh.Trimesh(
            vertices=part.mesh.vertices,
            faces=part.mesh.faces,
            vertex_normals=part.mesh.vertex_normals,
            visual=trimesh.visual.TextureVisuals(material=material),
            process=False,
        )
        scene.add_geometry(mesh, node_name=part.name, geom_name=part.name, parent_node_name=part.group)
    return scene


def _colored(part: ScenePart) -> trimesh.Trimesh:
    rgba = np.round(np.asarray(part.color) * 255).astype(np.uint8)
    return trimesh.Trimesh(
        vertices=part.mesh.vertices,
        faces=part.mesh.faces,
        vertex_colors=np.tile(rgba, (len(part.mesh.vertices), 1)),
        process=False,
    )


# --------------------------------------------------------------------------- exporters


def _glb(parts: list[ScenePart], root: str) -> bytes:
    return trimesh.exchange.gltf.export_glb(
        _gltf_scene(parts, root, y_up=True), include_normals=True, tree_postprocessor=_set_buffer_view_targets
    )


def _gltf(parts: list[ScenePart], root: str) -> bytes:
    """The .glb's JSON with its binary chunk embedded as a data URI: one self-contained file."""
    glb = _glb(parts, root)
    header_length, chunk_header = 12, 8
    json_length = struct.unpack_from("<I", glb, header_length)[0]
    tree = json.loads(glb[header_length + chunk_header : header_length + chunk_header + json_length])
    binary_start = header_length + chunk_header + json_length
    binary_length = struct.unpack_from("<I", glb, binary_start)[0]
    binary = glb[binary_start + chunk_header : binary_start + chunk_header + binary_length]
    tree["buffers"] = [
        {
            "byteLength": len(binary),
            "uri": "data:application/octet-stream;base64," + base64.b64encode(binary).decode("ascii"),
        }
    ]
    return json.dumps(tree, separators=(",", ":")).encode("utf-8")


def _set_buffer_view_targets(tree: dict) -> None:
    """Mark vertex and index buffer views as such (glTF validators hint when this is missing)."""
    views = tree.get("bufferViews", [])
    for mesh in tree.get("meshes", []):
        for primitive in mesh.get("primitives", []):
            for accessor in primitive.get("attributes", {}).values():
                view = tree["accessors"][accessor].get("bufferView")
                if view is not None:
                    views[view]["target"] = 34962  # ARRAY_BUFFER
            if "indices" in primitive:
                view = tree["accessors"][primitive["indices"]].get("bufferView")
                if view is not None:
                    views[view]["target"] = 34963  # ELEMENT_ARRAY_BUFFER


def _obj(parts: list[ScenePart], root: str) -> bytes:
    scene = trimesh.Scene()
    for part in parts:
        scene.add_geometry(_colored(part), node_name=part.name, geom_name=part.name)
    text = trimesh.exchange.obj.export_obj(
        scene, include_normals=False, include_texture=False, header=f"spherebench {root}"
    )
    return text.encode("utf-8")


def _ply(parts: list[ScenePart], root: str) -> bytes:
    mesh = trimesh.util.concatenate([_colored(p) for p in parts])
    return trimesh.exchange.ply.export_ply(mesh, encoding="binary", include_attributes=False)


def _stl(parts: list[ScenePart], root: str) -> bytes:
    mesh = trimesh.util.concatenate([p.mesh for p in parts])
    return trimesh.exchange.stl.export_stl(mesh)


EXPORTERS: dict[str, Callable[[list[ScenePart], str], bytes]] = {
    ".glb": _glb,
    ".gltf": _gltf,
    ".obj": _obj,
    ".stl": _stl,
    ".ply": _ply,
}


def mesh_format(path: str | Path, what: str = "mesh file") -> str:
    """The exporter key for ``path``'s extension, or UsageError naming the ones there are."""
    return format_of(path, EXPORTERS, what, "mesh")


def scene_bytes(
    world: World,
    records: Iterable[dict[str, Any]] = (),
    *,
    file_format: str = ".glb",
    rim_shells: bool = False,
    tube_radius: float | None = None,
    source_triangles: np.ndarray | None = None,
) -> bytes:
    """The scene encoded in ``file_format`` (a key of ``EXPORTERS``)."""
    if file_format not in EXPORTERS:
        hint = did_you_mean(file_format, EXPORTERS)
        raise UsageError(f"unknown mesh format {file_format!r}{hint}; use one of {', '.join(EXPORTERS)}")
    parts = scene_parts(
        world, records, rim_shells=rim_shells, tube_radius=tube_radius, source_triangles=source_triangles
    )
    return EXPORTERS[file_format](parts, root_node(world.name))


def write_mesh(
    path: str | Path,
    world: World,
    records: Iterable[dict[str, Any]] = (),
    *,
    rim_shells: bool = False,
    tube_radius: float | None = None,
    source_triangles: np.ndarray | None = None,
) -> None:
    """Write the scene to ``path``, its format from the extension, atomically."""
    data = scene_bytes(
        world,
        records,
        file_format=mesh_format(path),
        rim_shells=rim_shells,
        tube_radius=tube_radius,
        source_triangles=source_triangles,
    )
    write_atomic(path, data)


def load_scene(data: bytes, file_format: str = ".glb") -> trimesh.Scene:
    """Read a written scene back (for checks): a ``trimesh.Scene`` with its node names."""
    return cast(trimesh.Scene, trimesh.load(io.BytesIO(data), file_type=file_format.lstrip("."), force="scene"))


# --------------------------------------------------------------------------- reading (bench import)


def read_geometry(path: str | Path) -> tuple[np.ndarray, np.ndarray | None]:
    """The vertices (n, 3) and triangles (m, 3) of the mesh in ``path``, or (points, None) for a PLY
    without faces; a scene's meshes are placed by their node transforms and joined.

    UsageError (one line, naming the file) for a file trimesh cannot read or one with nothing in it.
    Vertices are returned as read (``process=False``): nothing merged, nothing non-finite dropped.
    """
    path = Path(path)
    try:
        loaded = trimesh.load(str(path), file_type=path.suffix.lower().lstrip("."), process=False)
    except Exception as error:  # trimesh raises many kinds (ValueError, KeyError, struct.error...) for bad files
        text = str(error).splitlines()[0] if str(error) else type(error).__name__
        raise UsageError(f"{path}: cannot read as a mesh: {text[:200]}") from None
    if isinstance(loaded, trimesh.Scene):
        geometry = [g for g in loaded.dump() if isinstance(g, trimesh.Trimesh | trimesh.PointCloud)]
        meshes = [g for g in geometry if isinstance(g, trimesh.Trimesh) and len(g.faces)]
        if meshes:
            loaded = trimesh.util.concatenate(meshes) if len(meshes) > 1 else meshes[0]
        elif geometry:
            loaded = trimesh.PointCloud(np.concatenate([np.asarray(g.vertices) for g in geometry]))
        else:
            raise UsageError(f"{path}: the file holds no mesh and no points")
    if isinstance(loaded, trimesh.Trimesh) and len(loaded.faces):
        return np.asarray(loaded.vertices, dtype=float), np.asarray(loaded.faces, dtype=np.int64)
    vertices = np.asarray(getattr(loaded, "vertices", np.zeros((0, 3))), dtype=float).reshape(-1, 3)
    return vertices, None
