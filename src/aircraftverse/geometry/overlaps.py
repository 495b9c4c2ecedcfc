"""Pairwise part overlaps from the placement alone: oriented boxes of each part's primitives, no solids.

A cheap geometric screen beside :mod:`.interference` (which intersects closed meshes): every primitive of a
part's shape description (:mod:`.partshape`) becomes an oriented bounding box in the CAD frame, the voids of
a :class:`~.partshape.Hollow` and of a cavity :class:`~.partshape.Cut` are kept as boxes of their own, and
each pair of parts that is not meant to touch (:func:`.interference.allowed_contacts`) gets a *penetration
depth*: the smallest overlap of their boxes over the 15 separating axes (negative: the gap along the best
separating axis), the deepest over the two parts' box pairs. A part inside another's void counts by how far
it reaches out of the void instead, and the fuselage's hollow capsule is tested on sample points of the other
part's boxes (how deep they sit in its wall). Boxes are loose around round parts (a disc's corners),
so a depth is a feature for a learned model, not a verdict; the learning features group them by part kinds
(:mod:`aircraftverse.learn.features`).
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from .. import _linalg as la
from . import partshape as ps
from .assembly import Assembly
from .interference import allowed_contacts
from .shapes import axis_rotation

NEAR_MM = 100.0
"""Box pairs whose bounding spheres lie further apart than this [mm] are not compared."""


@dataclass(frozen=True)
class Box3:
    """An oriented box: ``center`` (3,) [mm], ``axes`` (3, 3) rows = unit axes, ``half`` (3,) half edges [mm]."""

    center: np.ndarray
    axes: np.ndarray
    half: np.ndarray


@dataclass(frozen=True)
class PairOverlap:
    """The penetration depth [mm] of two parts' boxes (negative: separated by that much)."""

    part1: str
    part2: str
    kind1: str
    kind2: str
    depth_mm: float


def _leaf_box(s) -> tuple[np.ndarray, np.ndarray]:
    """(centre, half edges) of a primitive in its own axes [mm]."""
    if isinstance(s, ps.Cylinder):
        return np.array([0.0, 0.0, s.z0 + s.h / 2.0]), np.array([s.r, s.r, s.h / 2.0])
    if isinstance(s, ps.HollowCylinder):
        return np.array([0.0, 0.0, s.h / 2.0]), np.array([s.ro, s.ro, s.h / 2.0])
    if isinstance(s, ps.Box):
        return np.asarray(s.center, float), np.asarray(s.size, float) / 2.0
    if isinstance(s, ps.Capsule):
        top = min(s.z_cut, s.radius)
        return (np.array([0.0, 0.0, (top - s.radius) / 2.0]),
                np.array([s.length / 2.0 + s.radius, s.half_width, (top + s.radius) / 2.0]))
    if isinstance(s, ps.Loft):
        pts = np.vstack([s.root, s.tip])
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        return (lo + hi) / 2.0, (hi - lo) / 2.0
    raise TypeError(f"not a primitive: {s!r}")


def _boxes(s, rot: np.ndarray, offset: np.ndarray, solid: list, void: list) -> None:
    """Append the boxes of shape ``s`` (placed by ``rot``, ``offset`` in the part frame) to solid / void."""
    if isinstance(s, ps.Union):
        for p in s.parts:
            _boxes(p, rot, offset, solid, void)
    elif isinstance(s, ps.Cut):
        _boxes(s.base, rot, offset, solid, void)
        if not s.mesh_only and isinstance(s.tool, ps.Box):  # a cavity (the cargo case); bores are ignored
            _boxes(s.tool, rot, offset, void, [])
    elif isinstance(s, ps.Hollow):
        _boxes(s.outer, rot, offset, solid, void)
        _boxes(s.inner, rot, offset, void, [])
    elif isinstance(s, ps.Turned):
        _boxes(s.shape, la.matmul(rot, axis_rotation(s.axis)), offset, solid, void)
    elif isinstance(s, ps.Moved):
        _boxes(s.shape, rot, offset + la.matmul(rot, np.asarray(s.offset, float)), solid, void)
    else:
        c, h = _leaf_box(s)
        solid.append((offset + la.matmul(rot, c), rot, h))


@dataclass(frozen=True, eq=False)
class _Local:
    """A part's boxes in its own frame: solid (centres (k, 3), axes (k, 3, 3), halves (k, 3)), voids, and the
    hollow capsule if the shape is one."""

    solid: tuple
    void: tuple
    shell: tuple | None


_LOCAL_CACHE: OrderedDict = OrderedDict()
LOCAL_CACHE_SIZE = 512
"""Local box sets kept per process (LRU) by :func:`~.partshape.shape_key` (hubs, motors, flanges repeat)."""


def _local(part) -> _Local | None:
    """The part's boxes in its own frame (cached by shape key except for the per-design kinds), or None."""
    cached = part.kind not in ps.PER_DESIGN_KINDS
    key = ps.shape_key(part) if cached else None
    if cached and key in _LOCAL_CACHE:
        _LOCAL_CACHE.move_to_end(key)
        return _LOCAL_CACHE[key]
    shape = ps.describe(part)
    if shape is None:
        local = None
    else:
        solid, void = [], []
        _boxes(shape, np.eye(3), np.zeros(3), solid, void)
        shell = ((shape.outer, shape.inner) if isinstance(shape, ps.Hollow) and isinstance(shape.outer, ps.Capsule)
                 and isinstance(shape.inner, ps.Capsule) else None)
        local = _Local(_arrays(solid), _arrays(void), shell)
    if cached:
        _LOCAL_CACHE[key] = local
        while len(_LOCAL_CACHE) > LOCAL_CACHE_SIZE:
            _LOCAL_CACHE.popitem(last=False)
    return local


def _arrays(items) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(centres, axes as rows, halves) of (centre, rotation, half) items."""
    return (np.array([c for c, _r, _h in items], float).reshape(-1, 3),
            np.array([r.T for _c, r, _h in items], float).reshape(-1, 3, 3),
            np.array([h for _c, _r, h in items], float).reshape(-1, 3))


def _to_cad(frame, boxes) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Boxes of a part frame in the CAD frame (sums in index order: the same bits on every CPU)."""
    c, a, h = boxes
    m, o = frame.matrix, frame.origin
    centre = o + c[:, 0, None] * m[:, 0] + c[:, 1, None] * m[:, 1] + c[:, 2, None] * m[:, 2]
    axes = a[..., 0, None] * m[:, 0] + a[..., 1, None] * m[:, 1] + a[..., 2, None] * m[:, 2]
    return centre, axes, h


def part_boxes(part) -> tuple[list[Box3], list[Box3]]:
    """(solid boxes, void boxes) of a placed part in the CAD frame [mm]; both empty without geometry."""
    local = _local(part)
    if local is None:
        return [], []
    return tuple([Box3(*row) for row in zip(*_to_cad(part.frame, boxes))] for boxes in (local.solid, local.void))


def _dot(a, b) -> np.ndarray:
    """Σ a·b over the last axis, added in index order (the same bits on every CPU)."""
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1] + a[..., 2] * b[..., 2]


def _cross(a, b) -> np.ndarray:
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1], a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


def sat_depth(c1, a1, h1, c2, a2, h2) -> np.ndarray:
    """Penetration depth [mm] of box pairs (broadcast over leading axes): the smallest overlap of the two
    boxes' projections over the 15 separating axes (negative: the widest gap)."""
    axes = [a1[..., i, :] for i in range(3)] + [a2[..., j, :] for j in range(3)]
    for i in range(3):
        for j in range(3):
            axes.append(_cross(a1[..., i, :], a2[..., j, :]))
    d = c2 - c1
    depth = None
    for ax in axes:
        n = np.sqrt(_dot(ax, ax))
        ok = n > 1e-9
        u = ax / np.where(ok, n, 1.0)[..., None]
        r1 = sum(h1[..., i] * np.abs(_dot(a1[..., i, :], u)) for i in range(3))
        r2 = sum(h2[..., j] * np.abs(_dot(a2[..., j, :], u)) for j in range(3))
        overlap = np.where(ok, r1 + r2 - np.abs(_dot(d, u)), np.inf)
        depth = overlap if depth is None else np.minimum(depth, overlap)
    return depth


def _protrusion(c_void, a_void, h_void, corners) -> np.ndarray:
    """How far [mm] the farthest of ``corners`` (k, 8, 3) reaches out of each void box (negative: inside)."""
    local = np.stack([_dot(corners - c_void[:, None, :], a_void[:, None, i, :]) for i in range(3)], axis=-1)
    return (np.abs(local) - h_void[:, None, :]).max(axis=(1, 2))


_SIGNS = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)


def _corners(c, a, h) -> np.ndarray:
    """(k, 8, 3) corners of k boxes."""
    off = _SIGNS[None, :, :, None] * h[:, None, :, None] * a[:, None, :, :]
    return c[:, None, :] + off[:, :, 0] + off[:, :, 1] + off[:, :, 2]


def pair_overlaps(asm: Assembly) -> list[PairOverlap]:
    """The penetration depth of every pair of parts with geometry that is not meant to touch and whose boxes
    come within :data:`NEAR_MM` of each other, in assembly order."""
    parts, locals_, blocks, owner = [], [], [], []
    for p in asm.parts:
        local = _local(p)
        if local is None or not len(local.solid[0]):
            continue
        owner.append(np.full(len(local.solid[0]), len(parts)))
        blocks.append(_to_cad(p.frame, local.solid))
        parts.append(p)
        locals_.append(local)
    n = len(parts)
    if n < 2:
        return []
    c, a, h = (np.concatenate([b[k] for b in blocks]) for k in range(3))
    owner = np.concatenate(owner)
    index = {p.name: k for k, p in enumerate(parts)}
    allowed = np.zeros((n, n), dtype=bool)
    for pair in allowed_contacts(asm):
        x, y = (index.get(name) for name in pair) if len(pair) == 2 else (None, None)
        if x is not None and y is not None:
            allowed[x, y] = allowed[y, x] = True
    radius = np.sqrt(_dot(h, h))
    i, j = np.triu_indices(len(c), 1)
    diff = c[i] - c[j]
    keep = (owner[i] != owner[j]) & ~allowed[owner[i], owner[j]]
    keep &= np.sqrt(_dot(diff, diff)) - radius[i] - radius[j] < NEAR_MM
    i, j = i[keep], j[keep]
    if not len(i):
        return []
    depth = sat_depth(c[i], a[i], h[i], c[j], a[j], h[j])
    key = np.minimum(owner[i], owner[j]) * n + np.maximum(owner[i], owner[j])
    pairs, first = np.unique(key, return_inverse=True)
    best = np.full(len(pairs), -np.inf)
    np.maximum.at(best, first, depth)
    out = []
    for k, d in zip(pairs.tolist(), best.tolist()):
        x, y = divmod(k, n)
        for hollow, inner in ((x, y), (y, x)):
            if d <= 0:
                break
            local = locals_[hollow]
            if local.shell is not None:
                d = min(d, _shell_depth(parts[hollow].frame, local.shell, blocks[inner]))
            elif len(local.void[0]):
                d = min(d, _reach_out(_to_cad(parts[hollow].frame, local.void), blocks[inner]))
        out.append(PairOverlap(parts[x].name, parts[y].name, parts[x].kind, parts[y].kind, d))
    return out


def _reach_out(void, inner) -> float:
    """How far [mm] a part's boxes reach out of the void box they sit in (negative: inside), the best void."""
    corners = _corners(*inner).reshape(1, -1, 3)
    return float(_protrusion(void[0], void[1], void[2], np.repeat(corners, len(void[0]), axis=0)).min())



_GRID = np.array([[u, v, w] for u in np.linspace(-1, 1, 5) for v in np.linspace(-1, 1, 5)
                  for w in np.linspace(-1, 1, 5)])


def _outside(c: ps.Capsule, p) -> np.ndarray:
    """Signed distance-like excess [mm] of local points (n, 3) outside capsule ``c`` (negative: inside)."""
    xs = np.maximum(np.abs(p[:, 0]) - c.length / 2.0, 0.0)
    e = np.sqrt((xs / c.radius) ** 2 + (p[:, 1] / c.half_width) ** 2 + (p[:, 2] / c.radius) ** 2)
    return np.maximum((e - 1.0) * min(c.radius, c.half_width), p[:, 2] - c.z_cut)


def _shell_depth(frame, shell: tuple, other) -> float:
    """How deep [mm] a part's boxes cut into the capsule's wall: the deepest sample point in the wall, or
    for a part that crosses the wall (points inside the void and outside the capsule) the lesser reach."""
    c, a, h = other
    pts = (c[:, None, :] + (_GRID[None, :, 0, None] * h[:, None, 0, None]) * a[:, None, 0, :]
           + (_GRID[None, :, 1, None] * h[:, None, 1, None]) * a[:, None, 1, :]
           + (_GRID[None, :, 2, None] * h[:, None, 2, None]) * a[:, None, 2, :]).reshape(-1, 3)
    rel = pts - frame.origin
    m = frame.matrix
    local = np.stack([_dot(rel, m[:, i]) for i in range(3)], axis=-1)
    outer, inner = shell
    out_outer = _outside(outer, local)
    out_void = _outside(inner, local)
    depth = float(np.max(np.minimum(-out_outer, out_void)))
    if out_void.min() < 0 and out_outer.max() > 0:
        depth = max(depth, min(float(-out_void.min()), float(out_outer.max())))
    return depth
