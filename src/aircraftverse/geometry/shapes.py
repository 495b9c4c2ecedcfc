"""Closed triangle meshes of every part kind, built with manifold3d in the part's local frame.

Each builder returns a :class:`manifold3d.Manifold` in the part frame (mm); :func:`part_mesh` maps it to the
CAD frame. The shapes follow the Creo parts as far as the reference ``cadfile.stl`` files show them
(solid propeller disc, hollow capsule fuselage cut flat at z = 0, cargo case with a cavity, …); the
dimensions not visible there are documented approximations (docs/geometry.md).
"""

from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass

import manifold3d as mf
import numpy as np

from ..errors import GeometryBuildError
from . import constants as K
from .assembly import Assembly, Part

SEGMENTS = 24
"""Circular segments of round parts (tubes, hubs, motors, propeller discs)."""
WING_CHORD_POINTS = 24
"""Points per airfoil surface (upper and lower) of the wing sections."""
HUB_SLEEVE_LENGTH = 25.0
HUB_SLEEVE_OD = 14.6


@dataclass(eq=False)
class PartMesh:
    """A part's closed mesh in the CAD frame: ``vertices`` (n, 3) float [mm], ``faces`` (m, 3) int."""

    name: str
    vertices: np.ndarray
    faces: np.ndarray


def _cyl(h, r, z0=0.0, seg=SEGMENTS, r_top=None):
    c = mf.Manifold.cylinder(h, r, -1.0 if r_top is None else r_top, seg)
    return c.translate((0.0, 0.0, z0))


def _box(lx, ly, lz, cx=0.0, cy=0.0, cz=0.0):
    return mf.Manifold.cube((lx, ly, lz), True).translate((cx, cy, cz))


def _to_axis(m, axis):
    """Rotate a manifold built along +z so that +z goes to the unit vector ``axis``."""
    axis = np.asarray(axis, float)
    z = np.array([0.0, 0.0, 1.0])
    v = np.cross(z, axis)
    s, c = np.linalg.norm(v), float(np.dot(z, axis))
    if s < 1e-12:
        r = np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    else:
        k = v / s
        kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
        r = np.eye(3) + s * kx + (1 - c) * (kx @ kx)
    return m.transform(np.hstack([r, np.zeros((3, 1))]))


def tube(d):
    length = max(d["length"], 1e-3)
    outer = _cyl(length, d["od"] / 2.0)
    inner = _cyl(length + 2.0, d["id"] / 2.0, -1.0)
    return outer - inner


def hub_directions(part: Part) -> list[np.ndarray]:
    """Local unit directions of the side connectors of a hub (in its xz plane; axis = local y)."""
    n = int(part.dims["n"])
    a = part.info.get("anghorzconn", 360.0 / n if n > 2 else 180.0)
    from .placement import _connector_angle

    ref = _connector_angle(2, a) if n == 2 else 0.0
    out = []
    for j in range(1, n + 1):
        psi = math.radians(_connector_angle(j, a) - ref)
        out.append(np.array([math.sin(psi), 0.0, math.cos(psi)]))
    return out


def hub(part: Part):
    r = K.HUB_CONNECTOR_RADIUS
    core = _to_axis(_cyl(2 * r, r + 1.5, -r), (0.0, 1.0, 0.0))
    pieces = [core]
    for dvec in hub_directions(part) + ([np.array([0.0, 1.0, 0.0])] if part.info.get("has_top") else []):
        sleeve = _cyl(r + HUB_SLEEVE_LENGTH, HUB_SLEEVE_OD / 2.0)
        pieces.append(_to_axis(sleeve, dvec))
    body = mf.Manifold.batch_boolean(pieces, mf.OpType.Add)
    bores = [_to_axis(_cyl(HUB_SLEEVE_LENGTH + 1.0, K.TUBE_OD / 2.0, r), dvec) for dvec in hub_directions(part)]
    return body - mf.Manifold.batch_boolean(bores, mf.OpType.Add)


def side_flange(d):
    axis_y = K.SIDE_FLANGE_ORIGIN_DROP
    top = axis_y + K.SIDE_FLANGE_MOTOR_BASE
    back = K.SIDE_FLANGE_BACK
    clamp = _box(16.0, top, 2 * back, 0.0, top / 2.0, 0.0)
    plate = _box(d["box"], 4.0, d["box"], 0.0, top - 2.0, 0.0)
    bore = _cyl(2 * back + 2.0, K.TUBE_OD / 2.0, -back - 1.0).translate((0.0, axis_y, 0.0))
    return (clamp + plate) - bore


def axial_flange(d):
    back = K.AXIAL_FLANGE_BACK
    top = back + K.AXIAL_FLANGE_MOTOR_BASE
    sleeve = _to_axis(_cyl(top - 3.0, 8.0), (0.0, 1.0, 0.0))
    plate = _box(d["box"], 3.0, d["box"], 0.0, top - 1.5, 0.0)
    bore = _to_axis(_cyl(back + 1.0, K.TUBE_OD / 2.0, -1.0), (0.0, 1.0, 0.0))
    return (sleeve + plate) - bore


def motor(part: Part):
    d = part.dims
    length = d["length"]
    can_r = d.get("can_diameter", 30.0) / 2.0
    can_len = min(max(d.get("can_length", 0.6 * length), 0.2 * length), length)
    pieces = [_cyl(can_len, can_r, -can_len)]
    if length - can_len > 1e-6:
        pieces.append(_cyl(length - can_len, 0.7 * can_r, -length))
    shaft = d.get("total_length", length) - length
    if shaft > 0.5 and d.get("shaft_diameter", 0) > 0:
        pieces.append(_cyl(shaft, d["shaft_diameter"] / 2.0, -0.01))
    m = mf.Manifold.batch_boolean(pieces, mf.OpType.Add)
    local_thrust = part.frame.matrix.T @ part.info["thrust_axis"]
    return _to_axis(m, local_thrust)


def propeller(d, blades: bool = False):
    r = d["diameter"] / 2.0
    t = d["hub_thickness"]
    if not blades:
        return _cyl(t, r, 0.0, max(SEGMENTS, 48))  # local z = −thrust: disc from the prop origin back to the motor
    hub_r = max(0.06 * r, 6.0)
    pieces = [_cyl(t, hub_r, 0.0)]
    chord = max(0.16 * r, 8.0)
    for sgn in (1.0, -1.0):
        blade = _box(r - 0.5 * hub_r, chord, 0.35 * t, sgn * (r + 0.5 * hub_r) / 2.0, 0.0, t / 2.0)
        pieces.append(blade)
    return mf.Manifold.batch_boolean(pieces, mf.OpType.Add)


def naca4(code: str, n: int = WING_CHORD_POINTS) -> np.ndarray:
    """Closed NACA 4-digit section, unit chord: (2n − 2, 2) points (x, y) counter-clockwise, y = thickness side."""
    m, p, t = int(code[0]) / 100.0, int(code[1]) / 10.0, int(code[2:]) / 100.0
    beta = np.linspace(0.0, np.pi, n)
    x = 0.5 * (1 - np.cos(beta))
    yt = 5 * t * (0.2969 * np.sqrt(x) - 0.1260 * x - 0.3516 * x**2 + 0.2843 * x**3 - 0.1036 * x**4)
    if m > 0 and 0 < p < 1:
        yc = np.where(x < p, m / p**2 * (2 * p * x - x**2), m / (1 - p) ** 2 * (1 - 2 * p + 2 * p * x - x**2))
        dyc = np.where(x < p, 2 * m / p**2 * (p - x), 2 * m / (1 - p) ** 2 * (p - x))
    else:
        yc = np.zeros_like(x)
        dyc = np.zeros_like(x)
    th = np.arctan(dyc)
    xu, yu = x - yt * np.sin(th), yc + yt * np.cos(th)
    xl, yl = x + yt * np.sin(th), yc - yt * np.cos(th)
    # trailing edge (x=1) → upper surface → leading edge → lower surface → back to trailing edge
    upper = np.column_stack([xu[::-1], yu[::-1]])
    lower = np.column_stack([xl[1:-1], yl[1:-1]])
    return np.vstack([upper, lower])


def wing_camber_sign(part: Part) -> float:
    """+1 if the cambered (upper) side of the section is local +y, −1 if it is local −y.

    The upper side is the one facing physical up (CAD −z) when the wing is roughly horizontal; for
    Wing_vert_hole the tube arrives from the lower side, so the upper side is local −y (spec §4.6).
    """
    yw = part.frame.y
    if part.choice == "Wing_vert_hole" or abs(yw[2]) < 0.5:
        return -1.0
    return 1.0 if yw[2] < 0 else -1.0


def wing_sections(part: Part, n: int = WING_CHORD_POINTS) -> tuple[np.ndarray, np.ndarray]:
    """Root and tip section loops (k, 3) in the wing frame [mm] (leading edge straight at x = 0)."""
    d = part.dims
    prof = naca4(part.info.get("naca", "0012"), n)
    sgn = wing_camber_sign(part)
    out = []
    for chord, z in ((d["chord1"], 0.0), (d["chord2"], d["span"])):
        out.append(np.column_stack([prof[:, 0] * chord, sgn * prof[:, 1] * chord, np.full(len(prof), z)]))
    return out[0], out[1]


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


def wing(part: Part):
    a, b = wing_sections(part)
    v, f = _loft_mesh(a, b)
    mesh = mf.Mesh(np.ascontiguousarray(v, dtype=np.float32), np.ascontiguousarray(f, dtype=np.uint32))
    m = mf.Manifold(mesh)
    if m.is_empty():
        raise GeometryBuildError(f"{part.name}: wing loft is not a valid closed solid ({m.status()})")
    return m


def _capsule(length, a_y, a_z, cap_x, seg=32):
    body = _to_axis(_cyl(length, 1.0, -length / 2.0, seg), (1.0, 0.0, 0.0)).scale((1.0, a_y, a_z))
    caps = []
    for sx in (-1.0, 1.0):
        s = mf.Manifold.sphere(1.0, seg).scale((cap_x, a_y, a_z)).translate((sx * length / 2.0, 0.0, 0.0))
        caps.append(s)
    return mf.Manifold.batch_boolean([body, *caps], mf.OpType.Add)


def fuselage(d):
    length, vert, horz = d["length"], d["vert_diameter"], d["horz_diameter"]
    w = d.get("wall", K.FUSELAGE_WALL)
    outer = _capsule(max(length, 1e-3), horz / 2.0, vert / 2.0, vert / 2.0)
    # flat bottom at the hub top face (CAD z = 0 → local z = vert/2 − 2)
    outer = outer.trim_by_plane((0.0, 0.0, -1.0), -(vert / 2.0 - K.FUSELAGE_BOTTOM_Z))
    inner = _capsule(max(length, 1e-3), horz / 2.0 - w, vert / 2.0 - w, vert / 2.0 - w)
    floor_local = vert / 2.0 - d["floor_height"]
    inner = inner.trim_by_plane((0.0, 0.0, -1.0), -floor_local)
    return outer - inner


def _capsule_below(length, a_y, b, cap_x, h) -> tuple[float, float]:
    """(volume, first moment in z) of the capsule of :func:`_capsule` where local z <= h (closed form)."""
    t = max(-1.0, min(1.0, h / b))
    section = a_y * b * (math.asin(t) + t * math.sqrt(1.0 - t * t) + math.pi / 2.0)
    section_z = -(2.0 * a_y * b * b / 3.0) * (1.0 - t * t) ** 1.5
    z = t * b
    caps = math.pi * cap_x * a_y * ((z + b) - (z**3 + b**3) / (3.0 * b * b))
    caps_z = math.pi * cap_x * a_y * ((z * z - b * b) / 2.0 - (z**4 - b**4) / (4.0 * b * b))
    return length * section + caps, length * section_z + caps_z


def fuselage_centroid_mm(d) -> np.ndarray:
    """Centroid of :func:`fuselage` in its own frame [mm], in closed form (no solid is built)."""
    length, vert, horz = max(d["length"], 1e-3), d["vert_diameter"], d["horz_diameter"]
    w = d.get("wall", K.FUSELAGE_WALL)
    v_out, m_out = _capsule_below(length, horz / 2.0, vert / 2.0, vert / 2.0, vert / 2.0 - K.FUSELAGE_BOTTOM_Z)
    v_in, m_in = _capsule_below(length, horz / 2.0 - w, vert / 2.0 - w, vert / 2.0 - w, vert / 2.0 - d["floor_height"])
    vol = v_out - v_in
    return np.array([0.0, 0.0, (m_out - m_in) / vol if vol > 0 else 0.0])


def battery(d):
    return _box(d["thickness"], d["width"], d["length"], 0.0, d["width"] / 2.0, 0.0)


def sensor(d):
    return _box(d["length"], d["width"], d["height"], 0.0, 0.0, d["height"] / 2.0)


def servo(d):
    return _box(d["thickness"], d["length"], d["height"], 0.0, 0.0, 0.0)


def cargo_case(d):
    lx, ly = d["length"], d["width"]
    h = d["height"] + 30.0  # Creo case: 250 × 250 × 155 with a 244 × 244 × 119 cavity
    outer = _box(lx, ly, h, 0.0, 0.0, h / 2.0)
    cavity = _box(lx - 6.0, ly - 6.0, h - 36.0, 0.0, 0.0, 3.0 + (h - 36.0) / 2.0)
    return outer - cavity


def cargo(d):
    s = 0.9  # Creo cargo block is 225 × 225 × 112.5 for the corpus 250 × 250 × 125
    return _box(s * d["length"], s * d["width"], s * d["height"], 0.0, 0.0, s * d["height"] / 2.0)


def local_manifold(part: Part, prop_blades: bool = False):
    """The part's solid in its own frame, or None for parts without geometry (Orient, controller)."""
    k = part.kind
    d = part.dims
    if k == "tube":
        return tube(d)
    if k == "hub":
        return hub(part)
    if k == "side_flange":
        return side_flange(d)
    if k == "axial_flange":
        return axial_flange(d)
    if k == "motor":
        return motor(part)
    if k == "propeller":
        return propeller(d, prop_blades)
    if k == "wing":
        return wing(part)
    if k == "fuselage":
        return fuselage(d)
    if k == "battery":
        return battery(d)
    if k == "sensor":
        return sensor(d)
    if k == "servo":
        return servo(d)
    if k == "cargo_case":
        return cargo_case(d)
    if k == "cargo":
        return cargo(d)
    return None


def shape_key(part: Part, prop_blades: bool = False, ndigits: int | None = None) -> tuple:
    """Everything a part's local solid depends on: kind, dimensions and the few frame-dependent choices.

    Two parts with equal keys have the same solid in their own frames; the mesh cache (exact values)
    and the B-rep cache and ``Geom.stp`` products (``ndigits=9``, the precision B-rep solids are built
    from) share parts by it.
    """

    def num(v):
        return float(v) if ndigits is None else round(float(v), ndigits) + 0.0  # + 0.0: no -0.0

    k = part.kind
    dims = tuple(sorted((name, num(v)) for name, v in part.dims.items()))
    if k == "hub":
        extra = (part.info.get("anghorzconn"), bool(part.info.get("has_top", False)))
    elif k == "motor":
        extra = tuple(num(v) for v in part.frame.matrix.T @ part.info["thrust_axis"])
    elif k == "wing":
        extra = (part.info.get("naca", "0012"), wing_camber_sign(part))
    elif k == "propeller":
        extra = (bool(prop_blades),)
    else:
        extra = ()
    return (k, dims, extra)


MESH_CACHE_SIZE = 512
"""Local part manifolds kept per process (LRU) by :func:`shape_key`: hubs, motors, flanges, fuselages
repeat within and across designs; a cached manifold is the one a fresh build gives (same inputs)."""
PER_DESIGN_KINDS = frozenset({"tube", "wing", "propeller", "battery", "servo", "sensor", "cargo"})
"""Kinds cheap to build or nearly unique per design (tube lengths, wing sections): shared within one
assembly only, so that they never push the costly shapes out of the process caches."""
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
    mesh = m.to_mesh64() if hasattr(m, "to_mesh64") else m.to_mesh()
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
