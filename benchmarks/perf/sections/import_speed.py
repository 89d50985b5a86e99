"""How long ``bench import`` takes on data of a real size: a 200,000-triangle mesh, a 1,000,000-point cloud.

``python -m spherebench.benchmarks.perf.sections.import_speed`` (or ``bench perf --only import``) writes,
in a scratch folder, a terrain (a height field of 317 x 317 vertices, 199,712 triangles, 10 x 10 with
hills 0.5 high) as a binary STL and a cloud of 1,000,000 points (uniform in a slab 10 x 10 x 0.2) as
``.npy``, then runs ``bench import`` on each in a child process, at two resolutions each, and reports the
wall-clock time of the child (reading, covering, checking, writing), the sphere count, the baseline and
the bound.  The issue's target is under 30 s for each; it is reported, not asserted (the machine is shared).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

TARGET_S = 30.0
# (label, file, resolution, extra options)
CASES = (
    ("mesh 199,712 triangles", "terrain.stl", 0.1, []),
    ("mesh 199,712 triangles", "terrain.stl", 0.05, []),
    ("cloud 1,000,000 points", "cloud.npy", 0.1, ["--noise", "0.01"]),
    ("cloud 1,000,000 points", "cloud.npy", 0.05, ["--noise", "0.01"]),
)


def write_inputs(folder: Path) -> None:
    import trimesh  # heavy: only to write the STL

    n = 317
    x, y = np.meshgrid(np.linspace(0, 10, n), np.linspace(0, 10, n))
    z = 0.5 * np.sin(x) * np.cos(y)
    vertices = np.stack([x.ravel(), y.ravel(), z.ravel()], axis=1)
    i = np.arange(n * n).reshape(n, n)
    a, b, c, d = i[:-1, :-1].ravel(), i[:-1, 1:].ravel(), i[1:, :-1].ravel(), i[1:, 1:].ravel()
    faces = np.concatenate([np.stack([a, b, d], axis=1), np.stack([a, d, c], axis=1)])
    trimesh.Trimesh(vertices, faces, process=False).export(folder / "terrain.stl")
    points = np.random.default_rng(0).random((1_000_000, 3)) * [10.0, 10.0, 0.2]
    np.save(folder / "cloud.npy", points)


def section(settings=None) -> list[dict]:
    rows = []
    with tempfile.TemporaryDirectory(prefix="import-speed-") as scratch:
        folder = Path(scratch)
        write_inputs(folder)
        for label, name, resolution, extra in CASES:
            out = folder / "world.json"
            command = [
                sys.executable, "-m", "spherebench.benchmarks", "import", str(folder / name), "--out", str(out),
                "--start", "5,5,2", "--goal", "1,1,2", "--resolution", str(resolution), "--margin", "2", *extra,
            ]  # fmt: skip
            began = time.perf_counter()
            child = subprocess.run(command, capture_output=True, text=True)
            elapsed = time.perf_counter() - began
            row = {"case": label, "resolution": resolution, "wall_s": elapsed, "load": os.getloadavg()[0]}
            if child.returncode != 0:
                row["error"] = child.stderr.strip()
            else:
                source = json.loads(out.read_text())["source"]
                row |= {
                    "spheres": source["counts"]["spheres"],
                    "baseline": source["counts"]["baseline_spheres"],
                    "voxel_balls": source["counts"]["voxel_balls"],
                    "bound": source["bound"],
                }
            rows.append(row)
            sys.stderr.write(f"  {lines([row])[-1]}\n")
    return rows


def lines(rows: list[dict]) -> list[str]:
    out = [f"bench import (target: under {TARGET_S:g} s each)"]
    for r in rows:
        if "error" in r:
            out.append(f"{r['case']}, --resolution {r['resolution']:g}: failed: {r['error']}")
            continue
        verdict = "met" if r["wall_s"] < TARGET_S else "NOT met"
        out.append(
            f"{r['case']}, --resolution {r['resolution']:g}: {r['wall_s']:.1f} s ({verdict}; load {r['load']:.1f}), "
            f"{r['spheres']} spheres (baseline {r['baseline']}, ratio {r['spheres'] / r['baseline']:.3f}), "
            f"bound {r['bound']:.4g}"
        )
    return out


def main() -> int:
    rows = section()
    print("\n".join(lines(rows)))
    return 1 if any("error" in r for r in rows) else 0


if __name__ == "__main__":
    sys.exit(main())
