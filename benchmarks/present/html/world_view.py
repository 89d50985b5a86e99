"""The HTML report's 3D view: one world at a time with its paths, obstacles as coarse spheres.

The obstacles travel as centres and radii; the page builds their meshes from
one coarse unit sphere (an inscribed polyhedron: a drawn path never seems to
cut one), so a world of hundreds of obstacles adds kilobytes, not megabytes.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import plotly.graph_objects as go

from spherebench.benchmarks.present.html.common import hex_color, plotly_text
from spherebench.palette import BOUNDARY_COLOR, GOAL_COLOR, OBSTACLE_COLOR, START_COLOR
from spherebench.world import Box, World

# longitudes x latitude bands of a drawn sphere: coarse, so a crowded world stays small
OBSTACLE_MESH = (12, 7)
BOUNDARY_MESH = (24, 12)
VIEW_HEIGHT = 620


# --------------------------------------------------------------------------- the 3D view


def sphere_mesh(center: Sequence[float], radius: float, longitudes: int, bands: int) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (V x 3) and triangles (F x 3) of a polyhedron inscribed in a sphere: poles and latitude rings.

    >>> vertices, faces = sphere_mesh((0, 0, 0), 2.0, 4, 2)
    >>> vertices.shape, faces.shape, bool(np.allclose(np.linalg.norm(vertices, axis=1), 2.0))
    ((6, 3), (8, 3), True)
    """
    theta = np.linspace(0.0, np.pi, bands + 1)[1:-1]
    phi = np.linspace(0.0, 2.0 * np.pi, longitudes, endpoint=False)
    ring = np.stack(
        [
            np.outer(np.sin(theta), np.cos(phi)),
            np.outer(np.sin(theta), np.sin(phi)),
            np.outer(np.cos(theta), np.ones_like(phi)),
        ],
        axis=-1,
    )
    unit = np.vstack([[0.0, 0.0, 1.0], ring.reshape(-1, 3), [0.0, 0.0, -1.0]])
    vertices = np.asarray(center, dtype=float) + radius * unit
    south = len(unit) - 1
    faces = []
    for j in range(longitudes):
        k = (j + 1) % longitudes
        faces.append((0, 1 + j, 1 + k))
        for band in range(len(theta) - 1):
            a, b = 1 + band * longitudes + j, 1 + band * longitudes + k
            c, d = a + longitudes, b + longitudes
            faces += [(a, c, b), (b, c, d)]
        last = 1 + (len(theta) - 1) * longitudes
        faces.append((last + j, south, last + k))
    return vertices, np.asarray(faces)


def box_mesh(box: Box) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (8 x 3, ``Box.corners`` order) and triangles (12 x 3) of a box arena's surface.

    >>> vertices, faces = box_mesh(Box((0.0, 0.0, 0.0), (3.0, 2.0, 1.0)))
    >>> vertices.shape, faces.shape, sorted(set(faces.ravel().tolist())) == list(range(8))
    ((8, 3), (12, 3), True)
    """
    vertices = np.asarray(box.corners(), dtype=float)
    faces = []
    for axis in range(3):
        u, v = [a for a in range(3) if a != axis]
        for side in (0, 1):
            # the four corners on this side, in order round the face
            a, b, c, d = (side << axis | i << u | j << v for i, j in ((0, 0), (1, 0), (1, 1), (0, 1)))
            faces += [(a, b, c), (a, c, d)]
    return vertices, np.asarray(faces)


def unit_meshes() -> dict[str, dict[str, list]]:
    """The unit spheres the page scales and moves into every boundary and obstacle: flat vertex and face lists."""
    meshes = {}
    for name, (longitudes, bands) in (("boundary", BOUNDARY_MESH), ("obstacle", OBSTACLE_MESH)):
        vertices, faces = sphere_mesh((0.0, 0.0, 0.0), 1.0, longitudes, bands)
        meshes[name] = {"vertices": np.round(vertices, 6).ravel().tolist(), "faces": faces.ravel().tolist()}
    return meshes


def _sphere_spec(trace: int, mesh: str, spheres: Sequence[tuple[Sequence[float], float]]) -> dict[str, Any]:
    return {
        "trace": trace,
        "mesh": mesh,
        "centers": [[float(v) for v in center] for center, _ in spheres],
        "radii": [float(radius) for _, radius in spheres],
    }


def side_view(start: Sequence[float], goal: Sequence[float]) -> dict[str, float]:
    """A camera position (plotly's ``eye``) looking across the start-goal line from a little above.

    >>> side_view((-1, 0, 0), (1, 0, 0))
    {'x': 0.0, 'y': -2.1, 'z': 0.75}
    """
    along = np.asarray(goal, dtype=float) - np.asarray(start, dtype=float)
    up = np.array([0.0, 0.0, 1.0])
    side = np.cross(along, up)
    if np.linalg.norm(side) < 1e-9 * max(float(np.linalg.norm(along)), 1.0):  # a vertical line: look along y
        side = np.array([0.0, -1.0, 0.0])
    side = side / np.linalg.norm(side)
    eye = 2.1 * side + 0.75 * up  # far enough that the whole box, tick labels included, fits the view
    return {axis: round(float(v), 3) + 0.0 for axis, v in zip("xyz", eye)}


# at most this many tick labels per axis of the 3D view, none at an end of its range: the three axes meet
# at the box's corners, where their end labels would sit on each other
MAX_TICKS = 4
TICK_FONT_SIZE = 12


def axis_ticks(low: float, high: float) -> list[float]:
    """Tick values for a 3D axis from ``low`` to ``high``: a round step (1, 2 or 5 x 10^k), at most
    ``MAX_TICKS`` of them, none within a tenth of a step of either end.

    >>> axis_ticks(-10.0, 10.0)
    [-5.0, 0.0, 5.0]
    >>> axis_ticks(0.0, 3.0)
    [1.0, 2.0]
    """
    span = high - low
    if not span > 0:
        return []
    for exponent in range(int(np.floor(np.log10(span))) - 2, int(np.ceil(np.log10(span))) + 2):
        for mantissa in (1.0, 2.0, 5.0):
            step = mantissa * 10.0**exponent
            first = np.ceil((low + 0.1 * step) / step) * step
            ticks = [float(v) for v in np.arange(first, high - 0.1 * step + step * 1e-9, step)]
            if 0 < len(ticks) <= MAX_TICKS:
                return [round(v, 12) + 0.0 for v in ticks]
    return [round((low + high) / 2, 12)]


def _axis(low: float, high: float, title: str) -> dict[str, Any]:
    ticks = axis_ticks(low, high)
    return {
        "range": [low, high],
        "title": {"text": title},
        "tickmode": "array",
        "tickvals": ticks,
        "tickfont": {"size": TICK_FONT_SIZE},
    }


def world_figure(
    world: World, family: str, records: Sequence[dict[str, Any]], colors: dict[str, tuple]
) -> tuple[go.Figure, list[dict[str, Any]]]:
    """The world, its start and goal, and every solved run's path in its configuration's colour.

    The boundary's and the obstacles' mesh traces come without vertices: the
    second value lists their spheres (``{"trace", "mesh", "centers", "radii"}``),
    from which the page's script builds each mesh out of a ``unit_meshes``
    sphere; a crowded world's file stays small that way.  A box arena's
    boundary trace holds its 8 corners and 12 triangles itself.
    """
    boundary = world.boundary
    figure = go.Figure()
    empty: dict[str, list[float]] = {axis: [] for axis in ("x", "y", "z", "i", "j", "k")}
    spheres = []
    if isinstance(boundary, Box):
        vertices, faces = box_mesh(boundary)
        mesh = {axis: vertices[:, n].tolist() for n, axis in enumerate("xyz")}
        mesh.update({axis: faces[:, n].tolist() for n, axis in enumerate("ijk")})
        figure.add_mesh3d(**mesh, color=hex_color(BOUNDARY_COLOR), opacity=0.12, name="boundary", hoverinfo="skip")
    else:
        figure.add_mesh3d(**empty, color=hex_color(BOUNDARY_COLOR), opacity=0.12, name="boundary", hoverinfo="skip")
        spheres.append(_sphere_spec(0, "boundary", [(boundary.center, boundary.radius)]))
    if world.obstacles:
        figure.add_mesh3d(
            **empty,
            color=hex_color(OBSTACLE_COLOR),
            opacity=1.0,
            name="obstacles",
            hoverinfo="skip",
            lighting={"ambient": 0.55, "diffuse": 0.7, "specular": 0.15},
        )
        spheres.append(_sphere_spec(1, "obstacle", [(o.center, o.radius) for o in world.obstacles]))
    legend: set[str] = set()
    for record in records:
        if not record.get("solved") or not record.get("path"):
            continue
        planner = record.get("config") or record["planner"]
        path = np.asarray(record["path"], dtype=float).reshape(-1, 3)
        length = record.get("path_length")
        figure.add_scatter3d(
            x=path[:, 0],
            y=path[:, 1],
            z=path[:, 2],
            mode="lines",
            line={"color": hex_color(colors[planner]), "width": 5},
            name=plotly_text(planner),
            legendgroup=plotly_text(planner),
            showlegend=planner not in legend,
            hovertemplate=f"run {record['run']}"
            + (f", length {length:.4g}" if isinstance(length, (int, float)) else "")
            + "<br>(%{x:.3g}, %{y:.3g}, %{z:.3g})",
        )
        legend.add(planner)
    for point, color, symbol, name in (
        (world.start, START_COLOR, "circle", "start"),
        (world.goal, GOAL_COLOR, "diamond", "goal"),
    ):
        figure.add_scatter3d(
            x=[point[0]],
            y=[point[1]],
            z=[point[2]],
            mode="markers",
            marker={"color": hex_color(color), "size": 7, "symbol": symbol, "line": {"color": "black", "width": 1}},
            name=name,
            hovertemplate=f"{name} (%{{x:.3g}}, %{{y:.3g}}, %{{z:.3g}})<extra></extra>",
        )
    if isinstance(boundary, Box):
        low, high = np.asarray(boundary.min, dtype=float), np.asarray(boundary.max, dtype=float)
    else:
        low, high = np.asarray(boundary.center) - boundary.radius, np.asarray(boundary.center) + boundary.radius
    title = plotly_text(world.name) + ("" if family == world.name else f" (family {plotly_text(family)})")
    figure.update_layout(
        title={"text": title, "x": 0.02},
        height=VIEW_HEIGHT,
        margin={"l": 0, "r": 0, "t": 50, "b": 0},
        legend={"title": {"text": "click to hide"}},
        scene={
            "aspectmode": "data" if isinstance(boundary, Box) else "cube",  # a box keeps its proportions
            "camera": {"eye": side_view(world.start, world.goal)},
            "xaxis": _axis(float(low[0]), float(high[0]), "x"),
            "yaxis": _axis(float(low[1]), float(high[1]), "y"),
            "zaxis": _axis(float(low[2]), float(high[2]), "z"),
        },
    )
    return figure, spheres


# --------------------------------------------------------------------------- the page
