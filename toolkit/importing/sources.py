"""Reading what ``bench import`` covers: a triangle mesh or a point cloud, checked.

Meshes (OBJ, STL, PLY, GLB/glTF, OFF) are read by trimesh (``spherebench.mesh.read_geometry``, the one
module that imports it); a PLY without faces is a point cloud.  Point clouds are also read from text
(``.xyz``, ``.txt``, ``.csv``: the first three numbers of each line, a header line allowed), NumPy
``.npy`` (an array of shape (n, 3) or more columns) and LAS/LAZ (laspy, the optional extra
``spherebench[las]``).  Every problem is a UsageError of one line naming the file.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from spherebench.errors import UsageError, did_you_mean

MESH_FORMATS = (".obj", ".stl", ".ply", ".glb", ".gltf", ".off")  # read by trimesh
TEXT_FORMATS = (".xyz", ".txt", ".csv")
LAS_FORMATS = (".las", ".laz")
CLOUD_FORMATS = TEXT_FORMATS + (".npy",) + LAS_FORMATS


@dataclass(frozen=True)
class Source:
    """What was read: ``triangles`` (m, 3, 3) for a mesh, else None and ``points`` (n, 3) for a cloud."""

    path: Path
    sha256: str
    points: np.ndarray  # a mesh's vertices, or the cloud's points
    triangles: np.ndarray | None

    @property
    def kind(self) -> str:
        return "cloud" if self.triangles is None else "mesh"

    @property
    def low(self) -> np.ndarray:
        return self.points.min(axis=0)

    @property
    def high(self) -> np.ndarray:
        return self.points.max(axis=0)


def formats() -> tuple[str, ...]:
    """Every extension ``bench import`` reads."""
    return MESH_FORMATS + CLOUD_FORMATS


def read_source(path: str | Path) -> Source:
    """Read and check the mesh or point cloud in ``path``."""
    path = Path(path)
    suffix = path.suffix.lower()
    known = formats()
    if suffix not in known:
        raise UsageError(
            f"{path}: unknown format {suffix or '(no extension)'!r}{did_you_mean(suffix, known)}; "
            f"bench import reads {', '.join(known)}"
        )
    if path.is_dir():
        raise UsageError(f"{path}: is a directory, not a mesh or point cloud")
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise UsageError(f"{path}: no such file") from None
    except OSError as error:
        raise UsageError(f"{path}: cannot read ({error.strerror or error})") from None
    if not data:
        raise UsageError(f"{path}: the file is empty")
    digest = hashlib.sha256(data).hexdigest()
    triangles = None
    if suffix in TEXT_FORMATS:
        points = _text_points(path, data)
    elif suffix == ".npy":
        points = _npy_points(path)
    elif suffix in LAS_FORMATS:
        points = _las_points(path)
    else:
        from spherebench.mesh import read_geometry  # trimesh, heavy: only for a mesh file

        points, faces = read_geometry(path)
        if faces is not None:
            if faces.size and (faces.min() < 0 or faces.max() >= len(points)):
                raise UsageError(f"{path}: a face names a vertex that does not exist")
            triangles = points[faces]
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    what = "mesh" if triangles is not None else "point cloud"
    if len(points) == 0:
        raise UsageError(f"{path}: the {what} has no {'vertices' if triangles is not None else 'points'}")
    bad = np.flatnonzero(~np.isfinite(points).all(axis=1))
    if bad.size:
        noun = "vertex" if triangles is not None else "point"
        raise UsageError(f"{path}: {noun} {int(bad[0])} is not finite: {points[int(bad[0])].tolist()}")
    if triangles is not None and len(triangles) == 0:
        raise UsageError(f"{path}: the mesh has no triangles")
    return Source(path, digest, points, triangles)


def _text_points(path: Path, data: bytes) -> np.ndarray:
    rows: list[list[float]] = []
    for number, line in enumerate(data.decode("utf-8", errors="replace").splitlines(), start=1):
        words = line.replace(",", " ").replace(";", " ").split()
        if not words or words[0].startswith("#") or words[0].startswith("//"):
            continue
        try:
            values = [float(w) for w in words[:3]]
        except ValueError:
            if not rows and number == 1:
                continue  # a header line (x,y,z)
            shown = line.strip()[:60]
            raise UsageError(f"{path}: line {number}: expected three numbers x y z, got {shown!r}") from None
        if len(values) < 3:
            raise UsageError(f"{path}: line {number}: expected three numbers x y z, got {len(values)}")
        rows.append(values)
    return np.array(rows, dtype=float).reshape(-1, 3)


def _npy_points(path: Path) -> np.ndarray:
    try:
        array = np.load(path, allow_pickle=False)
    except (ValueError, OSError, EOFError) as error:
        raise UsageError(f"{path}: not a NumPy array file ({str(error)[:120]})") from None
    if array.ndim != 2 or array.shape[1] < 3 or not np.issubdtype(array.dtype, np.number):
        raise UsageError(f"{path}: expected a numeric array of shape (n, 3), got {array.dtype} {array.shape}")
    return np.asarray(array[:, :3], dtype=float)


def _las_points(path: Path) -> np.ndarray:
    try:
        import laspy  # the optional extra spherebench[las]
    except ImportError:
        raise UsageError(f"{path}: LAS/LAZ files need laspy: pip install 'spherebench[las]'") from None
    try:
        cloud = laspy.read(str(path))
    except Exception as error:  # laspy raises its own errors and others for a broken or LAZ-without-backend file
        text = str(error).splitlines()[0][:160] if str(error) else type(error).__name__
        raise UsageError(f"{path}: cannot read as LAS/LAZ: {text}") from None
    return np.stack([np.asarray(cloud.x), np.asarray(cloud.y), np.asarray(cloud.z)], axis=1)
