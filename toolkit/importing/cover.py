"""Sphere covers of triangle meshes and point clouds, with a proven bound (docs/import.md).

The geometry ``G`` is a set of triangles (a mesh's surface) or of points, each inflated by the
sensor noise ``noise`` (a ball of that radius around each point).  ``cover_triangles`` and
``cover_points`` return spheres such that

* **conservative**: every point of ``G`` lies inside some sphere;
* **tight**: every point of every sphere is within ``Cover.bound`` of ``G``, and
  ``Cover.bound <= resolution`` (the bound is computed from the construction, not sampled);
* **few**: voxel balls are merged into larger balls while the bound holds.

How: space is cut into cubic voxels of side ``h = resolution / (FINE * sqrt(3))``.  A voxel's ball
(its circumscribed ball: centre ``c``, radius ``r = h sqrt(3) / 2``) contains the voxel, so it
contains every point of ``G`` in that voxel.  A voxel is kept when the distance from ``c`` to a
triangle (or a noise ball) is at most ``r``, which every voxel that meets ``G`` satisfies (a point of
``G`` in the voxel is within ``r`` of ``c``): so the kept balls cover ``G``.  Each kept voxel also
records ``q``, the point of ``G`` nearest ``c`` among those it was tested against.  For any ball
``B(C, R)`` and any point ``q`` of ``G``, every point ``x`` of the ball satisfies
``dist(x, G) <= |x - C| + |C - q| <= R + |C - q|`` (for a noise ball of radius s around q, minus s),
which is the bound each sphere carries.  Then, level by level of an octree over the voxel grid
(from cells of ``2**LEVELS`` voxels down to one), the balls of a cell are replaced by one ball
``B(C, R)`` with ``R = max_i (|C - c_i| + r_i)`` (so it contains them all) when its bound is at most
``resolution``; ``C`` is the mean of the members' centres or the member's ``q`` nearest it,
whichever gives the smaller bound.  Cells are tried at two offsets per level (aligned, and shifted by
half a cell), so a patch split by a cell wall can still merge.

Rounding: every radius is multiplied by ``1 + SLACK`` and the voxel test uses the same inflated
radius, so a point of ``G`` that floating-point arithmetic places a hair outside its voxel's ball is
still inside (the relative error of these computations is around 1e-15; the slack is 1e-9).

``verify`` re-checks a cover from its parts: every fine ball inside its sphere, every vertex (or
point) of the input inside the sphere that holds its voxel, and the bound recomputed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from spherebench.errors import UsageError

FINE = 4  # voxel balls of radius resolution / (2 FINE): their merges can reach about resolution - 2r
LEVELS = 3  # the largest merge cell is 2**LEVELS voxels on a side (about 1.5 resolution)
SLACK = 1e-9  # relative inflation of every radius, for rounding (see the module docstring)
MAX_SPHERES = 250_000  # as many obstacles as a world file may hold (spherebench.world.MAX_OBSTACLES)
MAX_COLUMNS = 30_000_000  # voxel columns one import may sweep (about 3 voxels each; a minute or two of work)
MAX_POINTS = 50_000_000
MAX_GRID = 2**21  # voxels along one axis (the packed voxel key has 21 bits per axis)
CHUNK = 250_000  # triangle pieces handled at once (memory)


@dataclass(frozen=True)
class Cover:
    """A sphere cover: ``centers`` (k, 3), ``radii`` (k,), and how it was made.

    ``bound``: every point of every sphere is at most this far from the geometry (an upper bound
    from the construction).  ``baseline``: how many spheres the one-ball-per-voxel cover with the same
    bound has (voxels of side ``resolution / sqrt(3)``).  ``fine``: how many voxel balls were merged.
    ``members``: for each fine ball, the sphere that holds it; ``fine_centers``, ``fine_radii``,
    ``fine_nearest``: the fine balls and their nearest geometry points (what ``verify`` re-checks).
    """

    centers: np.ndarray
    radii: np.ndarray
    bound: float
    resolution: float
    noise: float
    voxel: float
    origin: np.ndarray
    baseline: int
    fine_keys: np.ndarray
    fine_centers: np.ndarray
    fine_radii: np.ndarray
    fine_nearest: np.ndarray
    members: np.ndarray

    @property
    def count(self) -> int:
        return len(self.radii)

    @property
    def ratio(self) -> float:
        """Spheres over the one-per-voxel baseline (smaller is better)."""
        return self.count / max(self.baseline, 1)


# --------------------------------------------------------------------------- closest points


def closest_on_triangles(a: np.ndarray, b: np.ndarray, c: np.ndarray, p: np.ndarray) -> np.ndarray:
    """For each row, the point of triangle (a, b, c) nearest p (all (n, 3)); Ericson's regions.

    A degenerate triangle (a segment or a point) gets the nearest point of its three edges.
    """
    ab, ac, ap = b - a, c - a, p - a
    bp, cp = p - b, p - c
    d1, d2 = _dot(ab, ap), _dot(ac, ap)
    d3, d4 = _dot(ab, bp), _dot(ac, bp)
    d5, d6 = _dot(ab, cp), _dot(ac, cp)
    va, vb, vc = d3 * d6 - d5 * d4, d5 * d2 - d1 * d6, d1 * d4 - d3 * d2
    with np.errstate(divide="ignore", invalid="ignore"):
        t_ab = d1 / (d1 - d3)
        t_ac = d2 / (d2 - d6)
        t_bc = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        total = va + vb + vc
        v, w = vb / total, vc / total
    conditions = [
        (d1 <= 0) & (d2 <= 0),
        (d3 >= 0) & (d4 <= d3),
        (vc <= 0) & (d1 >= 0) & (d3 <= 0),
        (d6 >= 0) & (d5 <= d6),
        (vb <= 0) & (d2 >= 0) & (d6 <= 0),
        (va <= 0) & (d4 - d3 >= 0) & (d5 - d6 >= 0),
    ]
    choices = [a, b, a + t_ab[:, None] * ab, c, a + t_ac[:, None] * ac, b + t_bc[:, None] * (c - b)]
    region = np.select(conditions, np.arange(1, 7), default=0)
    out = a + v[:, None] * ab + w[:, None] * ac
    for k, choice in enumerate(choices, start=1):
        chosen = region == k
        out[chosen] = choice[chosen]
    broken = ~np.isfinite(out).all(axis=1)
    if broken.any():
        out[broken] = _closest_on_edges(a[broken], b[broken], c[broken], p[broken])
    return out


def _closest_on_edges(a, b, c, p) -> np.ndarray:
    best = closest_on_segments(a, b, p)
    best_d = _dot(best - p, best - p)
    for u, v in ((b, c), (c, a)):
        q = closest_on_segments(u, v, p)
        d = _dot(q - p, q - p)
        better = d < best_d
        best[better], best_d[better] = q[better], d[better]
    return best


def closest_on_segments(u: np.ndarray, v: np.ndarray, p: np.ndarray) -> np.ndarray:
    """For each row, the point of segment (u, v) nearest p."""
    uv = v - u
    length2 = _dot(uv, uv)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(length2 > 0, _dot(p - u, uv) / length2, 0.0)
    return u + np.clip(t, 0.0, 1.0)[:, None] * uv


def _dot(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return np.einsum("ij,ij->i", x, y)


def distance_to_triangles(triangles: np.ndarray, point, chunk: int = 1_000_000) -> float:
    """The exact distance from ``point`` to the nearest of ``triangles`` (n, 3, 3)."""
    p = np.asarray(point, dtype=float)
    best = math.inf
    for first in range(0, len(triangles), chunk):
        part = triangles[first : first + chunk]
        q = closest_on_triangles(part[:, 0], part[:, 1], part[:, 2], np.broadcast_to(p, (len(part), 3)))
        best = min(best, float(np.sqrt(np.min(np.sum((q - p) ** 2, axis=1)))))
    return best


def distance_to_points(points: np.ndarray, point, noise: float = 0.0, chunk: int = 5_000_000) -> float:
    """The distance from ``point`` to the nearest noise ball (radius ``noise``) of ``points`` (0 inside one)."""
    p = np.asarray(point, dtype=float)
    best = math.inf
    for first in range(0, len(points), chunk):
        part = points[first : first + chunk]
        best = min(best, float(np.sqrt(np.min(np.sum((part - p) ** 2, axis=1)))))
    return max(0.0, best - noise)


# --------------------------------------------------------------------------- the voxel balls


def voxel_side(resolution: float) -> float:
    """The fine voxel's side for a cover of ``resolution``."""
    return resolution / (FINE * math.sqrt(3.0))


def _check_resolution(resolution: float) -> None:
    if not (resolution > 0 and math.isfinite(resolution)):
        raise UsageError(f"--resolution must be a finite number > 0, got {resolution!r}")


def _grid_origin(low: np.ndarray, side: float) -> np.ndarray:
    # one voxel of room below the geometry, so that every index is >= 0
    return low - side


def _check_grid(low: np.ndarray, high: np.ndarray, side: float, resolution: float) -> None:
    cells = float(np.max((high - low) / side)) + 3
    if cells >= MAX_GRID:
        raise UsageError(
            f"--resolution {resolution:g}: the geometry spans {cells:.0f} voxels of side {side:.3g} along one axis; "
            f"at most {MAX_GRID - 3} are supported (a coarser resolution, about "
            f"{resolution * cells / MAX_GRID:.3g}, fits)"
        )


def _pack(index: np.ndarray) -> np.ndarray:
    index = index.astype(np.int64)
    return (index[:, 0] << 42) | (index[:, 1] << 21) | index[:, 2]


def _unpack(keys: np.ndarray) -> np.ndarray:
    mask = (1 << 21) - 1
    return np.stack([(keys >> 42) & mask, (keys >> 21) & mask, keys & mask], axis=1)


def _keep_nearest(keys: np.ndarray, distances: np.ndarray, nearest: np.ndarray):
    """One row per key: the smallest distance and its nearest point."""
    # nearest first, then a stable sort by key (a radix sort, faster than lexsort): each key's first row is its nearest
    order = np.argsort(distances)
    order = order[np.argsort(keys[order], kind="stable")]
    keys, distances, nearest = keys[order], distances[order], nearest[order]
    first = np.ones(len(keys), dtype=bool)
    first[1:] = keys[1:] != keys[:-1]
    return keys[first], distances[first], nearest[first]


def _longest_edges(triangles: np.ndarray) -> np.ndarray:
    edges = triangles[:, [1, 2, 0]] - triangles
    return np.sqrt(np.max(np.sum(edges**2, axis=2), axis=1))


def _pieces(triangles: np.ndarray, side: float):
    """The triangles cut into quarters (at the edge midpoints) until every edge is at most ``side``,
    in chunks of at most about CHUNK pieces.  The quarters of a triangle make up the triangle."""
    pending = [triangles]
    while pending:
        batch = pending.pop()
        if len(batch) > CHUNK:
            pending.extend(np.array_split(batch, math.ceil(len(batch) / CHUNK)))
            continue
        small = _longest_edges(batch) <= side
        if small.any():
            yield batch[small]
        big = batch[~small]
        if len(big):
            a, b, c = big[:, 0], big[:, 1], big[:, 2]
            ab, bc, ca = (a + b) / 2, (b + c) / 2, (c + a) / 2
            pending.append(
                np.concatenate(
                    [np.stack(t, axis=1) for t in ((a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca))], axis=0
                )
            )


def column_counts(triangles: np.ndarray, origin: np.ndarray, side: float) -> np.ndarray:
    """How many voxel columns (along each triangle's dominant normal axis) ``_triangle_voxels`` looks down."""
    _, _, low, high, _ = _columns_setup(triangles, origin, side)
    return np.prod(np.maximum(high - low + 1, 0), axis=1)


def _columns_setup(triangles, origin, side):
    normals = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    axis = np.argmax(np.abs(normals), axis=1)
    across = np.stack([(axis + 1) % 3, (axis + 2) % 3], axis=1)  # the two axes the columns are laid over
    rows = np.arange(len(triangles))[:, None]
    low_corner, high_corner = triangles.min(axis=1), triangles.max(axis=1)
    # the voxels that meet the triangle's bounding box (floor is monotonic, so every point of the triangle
    # falls in a voxel counted here, rounding included)
    low = np.floor((low_corner[rows, across] - origin[across]) / side).astype(np.int64)
    high = np.floor((high_corner[rows, across] - origin[across]) / side).astype(np.int64)
    return normals, axis, low, high, across


SLIVER = 1e-6  # a triangle whose area is below this times its longest edge squared is tested piece by piece
COLUMNS_PER_TRIANGLE = 250_000  # a bigger triangle is cut into quarters first (memory)


def _triangle_voxels(triangles: np.ndarray, origin: np.ndarray, side: float):
    """Keys, distances and nearest points of every voxel whose ball (inflated by SLACK) meets a triangle.

    Each triangle is swept column by column along the axis its normal leans on most (|n_a| >= 1/sqrt 3),
    over the columns that meet its bounding box: in a column, only voxels that meet the triangle's plane can
    meet the triangle (a box meets the plane n.x = n.p when its centre is within h/2 (|n_x| + |n_y| + |n_z|)
    of it), at most 3 of them.  Each is then kept when its centre is within the radius of the triangle
    (exact distance), which every voxel that meets the triangle is.
    """
    radius = side * math.sqrt(3.0) / 2 * (1 + SLACK)
    longest = _longest_edges(triangles)
    area2 = np.sqrt(np.sum(np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0]) ** 2, axis=1))
    sliver = ~(area2 > SLIVER * longest**2)
    found = [_piece_voxels(triangles[sliver], origin, side)] if sliver.any() else []
    triangles = triangles[~sliver]
    big = column_counts(triangles, origin, side) > COLUMNS_PER_TRIANGLE
    if big.any():  # quarters until each has few enough columns
        triangles = np.concatenate([triangles[~big], *_pieces(triangles[big], side * 400)])
    counts = column_counts(triangles, origin, side)
    budget = max(CHUNK * 4, int(counts.max(initial=1)))
    bounds = np.searchsorted(np.cumsum(counts), np.arange(budget, int(counts.sum()) + budget, budget), side="right")
    first = 0
    for last in np.unique(np.append(bounds, len(triangles))):
        if last > first:
            found.append(_column_voxels(triangles[first:last], origin, side, radius))
        first = last
    found = [f for f in found if len(f[0])]
    if not found:
        return np.zeros(0, dtype=np.int64), np.zeros(0), np.zeros((0, 3))
    return _keep_nearest(*(np.concatenate([f[k] for f in found]) for k in range(3)))


def _column_voxels(triangles, origin, side, radius):
    normals, axis, low, high, across = _columns_setup(triangles, origin, side)
    normals /= np.sqrt(np.sum(normals**2, axis=1))[:, None]
    width = np.maximum(high - low + 1, 0)
    counts = width[:, 0] * width[:, 1]
    owner = np.repeat(np.arange(len(triangles)), counts)
    local = np.arange(int(counts.sum())) - np.repeat(np.cumsum(counts) - counts, counts)
    index = np.zeros((len(owner), 3), dtype=np.int64)
    rows = np.arange(len(owner))
    index[rows, across[owner, 0]] = low[owner, 0] + local // width[owner, 1]
    index[rows, across[owner, 1]] = low[owner, 1] + local % width[owner, 1]
    # where the column's centre line meets the plane, and how far along it the radius reaches
    up = axis[owner]
    centers = origin + (index + 0.5) * side
    n = normals[owner]
    tilt = n[rows, up]
    offset = _dot(centers - triangles[owner, 0], n)  # with the up coordinate still 0.5 h above the origin
    height = centers[rows, up] - offset / tilt
    # the box-plane reach, widened by a millionth of a voxel for the rounding of the plane's arithmetic
    reach = side / 2 * np.sum(np.abs(n), axis=1) / np.abs(tilt) * (1 + 1e-6)
    lowest = np.ceil((height - reach - origin[up]) / side - 0.5).astype(np.int64)
    top = np.floor((height + reach - origin[up]) / side - 0.5).astype(np.int64)
    # and within the triangle's bounding box along the column
    corner = triangles[owner]
    lowest = np.maximum(lowest, np.floor((corner[rows, :, up].min(axis=1) - origin[up]) / side).astype(np.int64))
    top = np.minimum(top, np.floor((corner[rows, :, up].max(axis=1) - origin[up]) / side).astype(np.int64))
    hits = []
    for step in range(int(np.max(top - lowest, initial=-1)) + 1):
        level = lowest + step
        alive = np.flatnonzero(level <= top)
        if not alive.size:
            break
        cell = index[alive].copy()
        cell[np.arange(len(alive)), up[alive]] = level[alive]
        tri = triangles[owner[alive]]
        centers = origin + (cell + 0.5) * side
        nearest = closest_on_triangles(tri[:, 0], tri[:, 1], tri[:, 2], centers)
        distances = np.sqrt(np.sum((nearest - centers) ** 2, axis=1))
        near = distances <= radius
        hits.append((_pack(cell[near]), distances[near], nearest[near]))
    if not hits:
        return np.zeros(0, dtype=np.int64), np.zeros(0), np.zeros((0, 3))
    return _keep_nearest(*(np.concatenate([h[k] for h in hits]) for k in range(3)))


def _piece_voxels(triangles: np.ndarray, origin: np.ndarray, side: float):
    """As ``_triangle_voxels``, by cutting the triangles into pieces of at most a voxel and testing the
    voxels of each piece's bounding box (for degenerate and sliver triangles, which have no reliable plane)."""
    radius = side * math.sqrt(3.0) / 2 * (1 + SLACK)
    found = []
    for piece in _pieces(triangles, side):
        low = np.floor((piece.min(axis=1) - origin) / side).astype(np.int64)
        high = np.floor((piece.max(axis=1) - origin) / side).astype(np.int64)
        span = int(np.max(high - low)) + 1  # pieces are at most one voxel across: 2 voxels per axis
        offsets = np.stack(np.meshgrid(*([np.arange(span)] * 3), indexing="ij"), axis=-1).reshape(-1, 3)
        hits = []
        normals = np.cross(piece[:, 1] - piece[:, 0], piece[:, 2] - piece[:, 0])
        lengths = np.sqrt(np.sum(normals**2, axis=1))
        flat = lengths > 0  # a degenerate piece has no plane to test against: it skips the plane test
        normals[flat] /= lengths[flat, None]
        for offset in offsets:
            index = low + offset
            inside = np.all(index <= high, axis=1)
            centers = origin + (index + 0.5) * side
            # a quick necessary condition first: the centre within the radius of the piece's plane
            # (with a margin of the plane's own rounding, far below the slack)
            plane = np.abs(_dot(centers - piece[:, 0], normals))
            inside &= ~flat | (plane <= radius * (1 + SLACK))
            if not inside.any():
                continue
            tri, index, centers = piece[inside], index[inside], centers[inside]
            nearest = closest_on_triangles(tri[:, 0], tri[:, 1], tri[:, 2], centers)
            distances = np.sqrt(np.sum((nearest - centers) ** 2, axis=1))
            near = distances <= radius
            hits.append((_pack(index[near]), distances[near], nearest[near]))
        found.append(_keep_nearest(*(np.concatenate([h[k] for h in hits]) for k in range(3))))
    if not found:
        return np.zeros(0, dtype=np.int64), np.zeros(0), np.zeros((0, 3))
    keys = np.concatenate([f[0] for f in found])
    distances = np.concatenate([f[1] for f in found])
    nearest = np.concatenate([f[2] for f in found])
    return _keep_nearest(keys, distances, nearest)


# --------------------------------------------------------------------------- covers


def cover_triangles(triangles, resolution: float) -> Cover:
    """The sphere cover of the surface made of ``triangles`` (n, 3, 3), its bound at most ``resolution``."""
    _check_resolution(resolution)
    triangles = np.asarray(triangles, dtype=float).reshape(-1, 3, 3)
    if len(triangles) == 0:
        raise UsageError("the mesh has no triangles")
    low, high = triangles.reshape(-1, 3).min(axis=0), triangles.reshape(-1, 3).max(axis=0)
    side = voxel_side(resolution)
    _check_grid(low, high, side, resolution)
    origin = _grid_origin(low, side)
    columns = int(column_counts(triangles, origin, side).sum())
    if columns > MAX_COLUMNS:
        raise UsageError(
            f"--resolution {resolution:g}: the surface spans {columns} columns of voxels of side {side:.3g}, more than "
            f"the cap of {MAX_COLUMNS}; a coarser resolution (about "
            f"{resolution * math.sqrt(columns / MAX_COLUMNS):.3g}) fits"
        )
    keys, _, nearest = _triangle_voxels(triangles, origin, side)
    baseline_side = side * FINE
    baseline = len(_triangle_voxels(triangles, _grid_origin(low, baseline_side), baseline_side)[0])
    return _merged(keys, nearest, origin, side, resolution, 0.0, baseline)


def cover_points(points, resolution: float, noise: float = 0.0) -> Cover:
    """The sphere cover of ``points`` (m, 3), each grown into a ball of radius ``noise``."""
    _check_resolution(resolution)
    if not (noise >= 0 and math.isfinite(noise)):
        raise UsageError(f"--noise must be a finite number >= 0, got {noise!r}")
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    if len(points) == 0:
        raise UsageError("the point cloud has no points")
    if len(points) > MAX_POINTS:
        raise UsageError(f"the point cloud has {len(points)} points; at most {MAX_POINTS} are supported")
    low, high = points.min(axis=0), points.max(axis=0)
    side = voxel_side(resolution)
    _check_grid(low, high, side, resolution)
    origin = _grid_origin(low, side)
    keys = _pack(np.floor((points - origin) / side))
    centers = origin + (_unpack(keys) + 0.5) * side
    distances = np.sqrt(np.sum((points - centers) ** 2, axis=1))
    order = np.lexsort((distances, keys))
    keys, distances, sorted_points = keys[order], distances[order], points[order]
    first = np.ones(len(keys), dtype=bool)
    first[1:] = keys[1:] != keys[:-1]
    starts = np.flatnonzero(first)
    # the ball around the voxel's centre that holds every noise ball of the voxel's points
    radii = (np.maximum.reduceat(distances, starts) + noise) * (1 + SLACK)
    baseline_side = side * FINE
    baseline = len(np.unique(_pack(np.floor((points - _grid_origin(low, baseline_side)) / baseline_side))))
    return _merged(keys[first], sorted_points[first], origin, side, resolution, noise, baseline, radii=radii)


def _merged(keys, nearest, origin, side, resolution, noise, baseline, *, radii=None) -> Cover:
    index = _unpack(keys)
    centers = origin + (index + 0.5) * side
    if radii is None:
        radii = np.full(len(keys), side * math.sqrt(3.0) / 2 * (1 + SLACK))
    members = np.full(len(keys), -1, dtype=np.int64)
    out_centers: list[np.ndarray] = []
    out_radii: list[np.ndarray] = []
    count = 0
    for level in range(LEVELS, 0, -1):
        for shift in (0, 1 << (level - 1)):
            free = np.flatnonzero(members < 0)
            if len(free) < 2:
                break
            cell = _pack((index[free] + shift) >> level)
            order = np.argsort(cell, kind="stable")
            free, cell = free[order], cell[order]
            first = np.ones(len(cell), dtype=bool)
            first[1:] = cell[1:] != cell[:-1]
            group = np.cumsum(first) - 1
            starts = np.flatnonzero(first)
            sizes = np.diff(np.append(starts, len(cell)))
            merge_centers, merge_radii, bounds = _best_balls(
                centers[free], radii[free], nearest[free], group, starts, sizes, noise
            )
            accept = (bounds <= resolution) & (sizes >= 2)
            if not accept.any():
                continue
            number = np.full(len(sizes), -1, dtype=np.int64)
            number[accept] = count + np.arange(int(accept.sum()))
            count += int(accept.sum())
            chosen = accept[group]
            members[free[chosen]] = number[group[chosen]]
            out_centers.append(merge_centers[accept])
            out_radii.append(merge_radii[accept])
    alone = np.flatnonzero(members < 0)
    members[alone] = count + np.arange(len(alone))
    out_centers.append(centers[alone])
    out_radii.append(radii[alone])
    all_centers = np.concatenate(out_centers) if out_centers else np.zeros((0, 3))
    all_radii = np.concatenate(out_radii) if out_radii else np.zeros(0)
    cover = Cover(
        centers=all_centers,
        radii=all_radii,
        bound=0.0,
        resolution=resolution,
        noise=noise,
        voxel=side,
        origin=origin,
        baseline=baseline,
        fine_keys=keys,
        fine_centers=centers,
        fine_radii=radii,
        fine_nearest=nearest,
        members=members,
    )
    return Cover(**{**cover.__dict__, "bound": sphere_bounds(cover).max(initial=0.0)})


def _best_balls(centers, radii, nearest, group, starts, sizes, noise):
    """For each group, a ball holding its members' balls, and the bound it has: from the mean centre
    or from the member's nearest geometry point closest to that mean, whichever is smaller."""
    groups = len(starts)
    mean = np.stack([np.bincount(group, weights=centers[:, k], minlength=groups) for k in range(3)], axis=1)
    mean /= sizes[:, None]
    reach = np.sqrt(np.sum((centers - mean[group]) ** 2, axis=1)) + radii
    radius_mean = np.maximum.reduceat(reach, starts) * (1 + SLACK)
    gap = np.sqrt(np.sum((nearest - mean[group]) ** 2, axis=1))
    bound_mean = radius_mean + np.minimum.reduceat(gap, starts) - noise
    # the member whose nearest point is closest to the mean (rows are grouped, so lexsort keeps groups)
    order = np.lexsort((gap, group))
    pick = order[starts]
    anchor = nearest[pick]
    reach = np.sqrt(np.sum((centers - anchor[group]) ** 2, axis=1)) + radii
    radius_anchor = np.maximum.reduceat(reach, starts) * (1 + SLACK)
    bound_anchor = radius_anchor - noise
    use_anchor = bound_anchor < bound_mean
    return (
        np.where(use_anchor[:, None], anchor, mean),
        np.where(use_anchor, radius_anchor, radius_mean),
        np.where(use_anchor, bound_anchor, bound_mean),
    )


def sphere_bounds(cover: Cover) -> np.ndarray:
    """For each sphere, how far its points can be from the geometry at most: its radius plus the
    distance from its centre to the nearest of its members' nearest geometry points, less the noise."""
    gap = np.sqrt(np.sum((cover.fine_nearest - cover.centers[cover.members]) ** 2, axis=1))
    nearest = np.full(cover.count, np.inf)
    np.minimum.at(nearest, cover.members, gap)
    return cover.radii + nearest - cover.noise


# --------------------------------------------------------------------------- the check


@dataclass(frozen=True)
class Verdict:
    """What ``verify`` found: counts checked, and the first problem (empty when none)."""

    fine_balls: int
    points_checked: int
    bound: float
    problem: str


def verify(cover: Cover, points: np.ndarray, noise: float = 0.0) -> Verdict:
    """Re-check ``cover``: each fine ball inside its sphere, each of ``points`` (the mesh's vertices and its
    triangles' centroids and edge midpoints, or the cloud's points) inside the sphere that holds its voxel
    (grown by ``noise``), and the bound at most the resolution."""
    gap = np.sqrt(np.sum((cover.fine_centers - cover.centers[cover.members]) ** 2, axis=1))
    outside = np.flatnonzero(gap + cover.fine_radii > cover.radii[cover.members])
    if outside.size:
        k = int(outside[0])
        return Verdict(len(gap), 0, math.nan, f"voxel ball {k} is not inside sphere {int(cover.members[k])}")
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    keys = _pack(np.floor((points - cover.origin) / cover.voxel))
    where = np.searchsorted(cover.fine_keys, keys)
    where = np.minimum(where, len(cover.fine_keys) - 1)
    missing = np.flatnonzero(cover.fine_keys[where] != keys)
    if missing.size:
        k = int(missing[0])
        return Verdict(len(gap), len(points), math.nan, f"point {points[k].tolist()} lies in no kept voxel")
    spheres = cover.members[where]
    reach = np.sqrt(np.sum((points - cover.centers[spheres]) ** 2, axis=1)) + noise
    uncovered = np.flatnonzero(reach > cover.radii[spheres])
    if uncovered.size:
        k = int(uncovered[0])
        return Verdict(len(gap), len(points), math.nan, f"point {points[k].tolist()} is outside its sphere")
    bound = float(sphere_bounds(cover).max(initial=0.0))
    if not bound <= cover.resolution:
        return Verdict(len(gap), len(points), bound, f"the bound {bound:.6g} exceeds the resolution")
    return Verdict(len(gap), len(points), bound, "")


def check_points_of(triangles: np.ndarray) -> np.ndarray:
    """The points ``verify`` checks for a mesh: every vertex, edge midpoint and centroid."""
    triangles = np.asarray(triangles, dtype=float).reshape(-1, 3, 3)
    midpoints = (triangles + triangles[:, [1, 2, 0]]) / 2
    return np.concatenate([triangles.reshape(-1, 3), midpoints.reshape(-1, 3), triangles.mean(axis=1)])
