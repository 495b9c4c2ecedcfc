"""``cadfile.stl`` and ``pointCloud.npy``: triangle soup of all part meshes and seeded surface samples."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from .._io import write_atomic
from .shapes import PartMesh

DEFAULT_POINTS = 10_000


def _triangles(meshes: list[PartMesh]) -> np.ndarray:
    if not meshes:
        return np.zeros((0, 3, 3))
    return np.concatenate([m.vertices[m.faces] for m in meshes])


def stl_bytes(meshes: list[PartMesh], ascii: bool = False, name: str = "UAV") -> bytes:
    """STL text (``solid UAV``) or binary of all meshes (mm, CAD frame), outward normals."""
    tri = _triangles(meshes)
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    norm = np.linalg.norm(n, axis=1, keepdims=True)
    n = np.divide(n, norm, out=np.zeros_like(n), where=norm > 0)
    if ascii:
        out = io.StringIO()
        out.write(f"solid {name}\n")
        for nn, t in zip(n, tri):
            out.write(f"  facet normal {nn[0]:.6e} {nn[1]:.6e} {nn[2]:.6e}\n    outer loop\n")
            for v in t:
                out.write(f"      vertex {v[0]:.6e} {v[1]:.6e} {v[2]:.6e}\n")
            out.write("    endloop\n  endfacet\n")
        out.write(f"endsolid {name}\n")
        return out.getvalue().encode("ascii")
    rec = np.zeros(len(tri), dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
    rec["n"] = n
    rec["v"] = tri
    header = f"binary STL {name} (aircraftverse, mm)".encode("ascii").ljust(80, b" ")
    return header + np.uint32(len(tri)).tobytes() + rec.tobytes()


def write_stl(meshes: list[PartMesh], path, ascii: bool = False) -> None:
    """Write ``cadfile.stl`` atomically (binary by default)."""
    write_atomic(Path(path), stl_bytes(meshes, ascii))


def sample_points(meshes: list[PartMesh], n: int = DEFAULT_POINTS, seed: int = 0) -> np.ndarray:
    """``n`` area-weighted uniform samples on the surfaces, float32 (n, 3) [mm]; same seed → same points."""
    tri = _triangles(meshes)
    if len(tri) == 0 or n <= 0:
        return np.zeros((max(n, 0), 3), dtype=np.float32)
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    rng = np.random.default_rng(seed)
    cdf = np.cumsum(area)
    idx = np.searchsorted(cdf, rng.random(n) * cdf[-1], side="right")
    idx = np.minimum(idx, len(tri) - 1)
    u, v = rng.random(n), rng.random(n)
    flip = u + v > 1.0
    u[flip], v[flip] = 1.0 - u[flip], 1.0 - v[flip]
    t = tri[idx]
    pts = t[:, 0] + u[:, None] * (t[:, 1] - t[:, 0]) + v[:, None] * (t[:, 2] - t[:, 0])
    return pts.astype(np.float32)

