"""Closed triangle meshes of every part kind: the manifold3d interpreter of the :mod:`.partshape` descriptions.

:func:`to_manifold` builds a :class:`manifold3d.Manifold` in the part frame (mm) from a shape description;
:func:`local_manifold` does it for a part (cached by :func:`cached_local_manifold`) and :func:`part_manifold`
maps it to the CAD frame. What each kind looks like is in :mod:`.partshape`.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass

import manifold3d as mf
import numpy as np

from .._linalg import dot, matmul, norm
from ..errors import GeometryBuildError
from . import partshape as ps
from .assembly import Assembly, Part
from .partshape import PER_DESIGN_KINDS, fuselage_centroid_mm, shape_key

__all__ = [
    "PartMesh", "assembly_manifolds", "cached_local_manifold", "fuselage_centroid_mm", "local_manifold",
    "manifold_arrays", "part_manifold", "shape_key", "to_manifold", "to_meshes",
]


@dataclass(eq=False)
class PartMesh:
    """A part's closed mesh in the CAD frame: ``vertices`` (n, 3) float [mm], ``faces`` (m, 3) int."""

    name: str
    vertices: np.ndarray
    faces: np.ndarray


def _cyl(c: ps.Cylinder):
    return mf.Manifold.cylinder(c.h, c.r, -1.0, c.segments).translate((0.0, 0.0, c.z0))


def _box(b: ps.Box):
    return mf.Manifold.cube(b.size, True).translate(b.center)


def axis_rotation(axis) -> np.ndarray:
    """The (3, 3) rotation taking local +z to the unit vector ``axis`` (a half turn about x for −z)."""
    axis = np.asarray(axis, float)
    z = np.array([0.0, 0.0, 1.0])
    v = np.cross(z, axis)
    s, c = norm(v), dot(z, axis)
    if s < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    k = v / s
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + s * kx + (1 - c) * matmul(kx, kx)


def _to_axis(m, axis):
    """Rotate a manifold built along +z so that +z goes to the unit vector ``axis``."""
    return m.transform(np.hstack([axis_rotation(axis), np.zeros((3, 1))]))


def _capsule(c: ps.Capsule):
    """The capsule before its flat cut: a scaled unit cylinder along x plus two scaled unit spheres."""
    length, a_y, a_z, cap_x = c.length, c.half_width, c.radius, c.radius
    body = _to_axis(mf.Manifold.cylinder(length, 1.0, -1.0, c.segments).translate((0.0, 0.0, -length / 2.0)),
                    (1.0, 0.0, 0.0)).scale((1.0, a_y, a_z))
    caps = []
    for sx in (-1.0, 1.0):
        s = mf.Manifold.sphere(1.0, c.segments).scale((cap_x, a_y, a_z)).translate((sx * length / 2.0, 0.0, 0.0))
        caps.append(s)
    return mf.Manifold.batch_boolean([body, *caps], mf.OpType.Add)


def _loft_mesh(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Closed mesh of the ruled loft between two loops with the same point count (plus end caps)."""
    k = len(a)
    verts = np.vstack([a, b, a.mean(axis=0, keepdims=True), b.mean(axis=0, keepdims=True)])
    i = np.arange(k)
    j = (i + 1) % k
    side = np.vstack([np.column_stack([i, j, k + j]), np.column_stack([i, k + j, k + i])])
    ca, cb = 2 * k, 2 * k + 1
    cap_a = np.column_stack([np.full(k, ca), j, i])
    cap_b = np.column_stack([np.full(k, cb), k + i, k + j])
    faces = np.vstack([side, cap_a, cap_b])
    # orient outward: signed volume must be positive
    tri = verts[faces]
    vol = np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum() / 6.0
    if vol < 0:
        faces = faces[:, ::-1]
    return verts, faces


def _loft(lo: ps.Loft):
    v, f = _loft_mesh(lo.root, lo.tip)
    m = mf.Manifold(mf.Mesh(np.ascontiguousarray(v, dtype=np.float32), np.ascontiguousarray(f, dtype=np.uint32)))
    if m.is_empty():
        raise GeometryBuildError(f"wing loft is not a valid closed solid ({m.status()})")
    return m


def to_manifold(s: ps.Shape):
    """The manifold3d solid of a shape description (:mod:`.partshape`), in the part frame [mm].

    Booleans are exact; a :class:`~.partshape.HollowCylinder` is bored with a 1 mm overshoot at each end and
    every :class:`~.partshape.Cut` is made, ``mesh_only`` ones included.
    """
    if isinstance(s, ps.Cylinder):
        return _cyl(s)
    if isinstance(s, ps.Box):
        return _box(s)
    if isinstance(s, ps.HollowCylinder):
        return _cyl(ps.Cylinder(s.ro, s.h)) - _cyl(ps.Cylinder(s.ri, s.h + 2.0, -1.0))
    if isinstance(s, ps.Capsule):
        return _capsule(s).trim_by_plane((0.0, 0.0, -1.0), -s.z_cut)
    if isinstance(s, ps.Loft):
        return _loft(s)
    if isinstance(s, ps.Union):
        return mf.Manifold.batch_boolean([to_manifold(p) for p in s.parts], mf.OpType.Add)
    if isinstance(s, ps.Cut):
        return to_manifold(s.base) - to_manifold(s.tool)
    if isinstance(s, ps.Hollow):
        return to_manifold(s.outer) - to_manifold(s.inner)
    if isinstance(s, ps.Turned):
        return _to_axis(to_manifold(s.shape), s.axis)
    if isinstance(s, ps.Moved):
        return to_manifold(s.shape).translate(s.offset)
    raise TypeError(f"not a shape description: {s!r}")


def local_manifold(part: Part, prop_blades: bool = False):
    """The part's solid in its own frame, or None for parts without geometry (Orient, controller)."""
    shape = ps.describe(part, prop_blades)
    if shape is None:
        return None
    try:
        return to_manifold(shape)
    except GeometryBuildError as err:
        raise GeometryBuildError(f"{part.name}: {err}") from None


MESH_CACHE_SIZE = 512
"""Local part manifolds kept per process (LRU) by :func:`shape_key`: hubs, motors, flanges, fuselages
repeat within and across designs; a cached manifold is the one a fresh build gives (same inputs)."""
_MESH_CACHE: OrderedDict = OrderedDict()


def cached_local_manifold(part: Part, prop_blades: bool = False, local_cache: dict | None = None):
    """:func:`local_manifold`, evaluated, from the caches (None for parts without geometry).

    Parts of :data:`PER_DESIGN_KINDS` go to ``local_cache`` (one assembly's) when given, else are built.
    """
    key = shape_key(part, prop_blades)
    cache = _MESH_CACHE if part.kind not in PER_DESIGN_KINDS else local_cache
    if cache is not None and key in cache:
        if cache is _MESH_CACHE:
            _MESH_CACHE.move_to_end(key)
        return cache[key]
    m = local_manifold(part, prop_blades)
    if m is not None and m.is_empty():  # is_empty() also evaluates the lazy booleans, in the local frame
        raise GeometryBuildError(f"{part.name} ({part.kind}): empty solid for dims {part.dims}")
    if cache is not None:
        cache[key] = m
        while len(_MESH_CACHE) > MESH_CACHE_SIZE:
            _MESH_CACHE.popitem(last=False)
    return m


def part_manifold(part: Part, prop_blades: bool = False, local_cache: dict | None = None):
    """The part's solid in the CAD frame (mm), or None."""
    m = cached_local_manifold(part, prop_blades, local_cache)
    if m is None:
        return None
    mat = np.hstack([part.frame.matrix, part.frame.origin[:, None]])
    return m.transform(mat)


def manifold_arrays(m) -> tuple[np.ndarray, np.ndarray]:
    """(vertices (n, 3) float64, faces (m, 3) int64) of a manifold."""
    mesh = m.to_mesh64()  # manifold3d is pinned (pyproject.toml)
    return np.asarray(mesh.vert_properties[:, :3], dtype=float), np.asarray(mesh.tri_verts, dtype=np.int64)


def assembly_manifolds(asm: Assembly, prop_blades: bool = False) -> dict[str, object]:
    """``{part name: Manifold in the CAD frame}`` for every part with geometry."""
    out, local_cache = {}, {}
    for p in asm.parts:
        m = part_manifold(p, prop_blades, local_cache)
        if m is not None:
            out[p.name] = m
    return out


def to_meshes(asm: Assembly, prop_blades: bool = False) -> list[PartMesh]:
    """Closed per-part meshes in the CAD frame [mm], in assembly order."""
    return [PartMesh(n, *manifold_arrays(m)) for n, m in assembly_manifolds(asm, prop_blades).items()]
