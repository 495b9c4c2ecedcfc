"""Body drag areas from primitive parts, after the SwRI "analytic drag model" of F. Heim (fdm-spec §4).

The model (public Python version: ``CoffeeLessDragModel.py`` in symbench/athens-dragstudy, mid/late 2022)
replaces every part by a primitive, puts the aircraft in three "wind tunnels" and sums Cd·A:

* **primitives** (what is included): motors = cylinders (1.5 × ``LENGTH``, ``CAN_DIAMETER``, running from
  0.025 to 1.525 ``LENGTH`` behind the motor origin, away from the propeller); tubes = cylinders (OD, length);
  flanges = boxes BOX/2 × 1.1·BOX × BOX/2 standing on the flange origin; the fuselage = a *round* capsule of
  the mean diameter (HORZ + VERT)/2 around a cylinder of ``FUSE_CYL_LENGTH``; the cargo case = a box
  ``LENGTH × WIDTH × HEIGHT``; wings = trapezoid prisms (max-chord thickness) that shield others but whose
  own drag is left out (the FDM models them). **Excluded**: hubs, propellers, batteries, sensors, servos,
  the cargo block, the battery controller.
* **coefficients** (Hoerner, *Fluid-Dynamic Drag*): cylinder 1.18 laminar / 0.3 turbulent (Re_d 5.5·10⁵),
  × (1 − 0.5 d/L), sin³ cross-flow law, end face 0.8 (L/d > 1, else 1.2) × cos · πd²/4, Schoenherr friction
  (+ 0.0016 (L/d)/Re^0.4) on πd²/4; boxes: front face normal-force coefficient 1.18 / 1.3 / 2(1 − 5w/l) by
  aspect ratio (linear 1.8/45·α below 45°), the face seen at grazing incidence likewise, Schoenherr +
  0.03/Re^0.2 edge friction on two faces; the capsule: Hoerner's 3-D ellipsoid (laminar below Re_l = 10⁶,
  streamline-body formula above), −20 % for a blunt (t/c > 0.4) body, + friction, broadside when the
  capsule axis is yawed or pitched more than 60° to the wind (then chord and diameter swap).
* **angles as the SwRI code measures them**: a cylinder's angle to the wind is taken in the wind frame's
  x–z plane (yaw ignored: a horizontal tube at 45° in the forward case counts as axial), a box's front face
  is the facet whose normal points most upstream and its length/width/depth are read from the facet
  centres (``_box_dims``).
* **interference (shielding)**: parts are sorted by their most upstream face; every part q shields every
  part a behind it whose projected polygon it overlaps: IA = overlap / a's projected area, xd = distance from
  q's rear face to a's front face (with the lateral centroid offsets) over q's characteristic length (the
  short side of its projection when the aspect ratio > 3, else the equal-area disk diameter);
  m = 0.01 (xd < 2), 0.23 (2 ≤ xd ≤ 20), 1 beyond (slender q), or 0.01 / 0.2 xd − 0.4 / 1 (x ≤ 2 / ≤ 7 / >)
  otherwise. a's drag is × min over q of 1 − (1 − m)·IA.
* evaluated at V = 30 m/s, AoA 0, μ = 1.8·10⁻⁵, ρ = 1.225; the forward case has the wind along +x (upstream
  = larger x), the side case along +y, the vertical case from the top (upstream = −z). The drag centre is the
  drag-weighted mean of the primitive centroids in the forward case (wings included).

Reproduces the constant drag areas fitted to the reference ``trims.npy`` within ≈ 10 % (docs/geometry.md).
No calibration factor is applied.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _libm as libm
from .._linalg import matmul, norm
from .assembly import Assembly, Part

RHO = 1.225
SPEED = 30.0
MU = 18e-6
NU = MU / RHO
CYL_SECTIONS = 10
"""Polygon sections of the projected cylinders (as the SwRI trimesh primitives)."""
CAPSULE_SECTIONS = 16

# wind frames: rows map CAD coordinates to (streamwise, lateral 1, lateral 2); upstream = larger streamwise
_WIND = {
    0: np.eye(3),
    1: np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]),  # Rot_z(−90°)
    2: np.array([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]),  # Rot_y(−90°)
}
# facet order of a trimesh box, as local normals (−x, −y, −z, +z, +y, +x): decides ties in _box_dims
_BOX_FACETS = np.array([[-1, 0, 0], [0, -1, 0], [0, 0, -1], [0, 0, 1], [0, 1, 0], [1, 0, 0]], dtype=float)


@dataclass(frozen=True, eq=False)
class DragAreas:
    """``X_fuseuu``, ``Y_fusevv``, ``Z_fuseww`` [m²] and the drag centre [m] (CAD axes, forward case)."""

    X_fuseuu: float
    Y_fusevv: float
    Z_fuseww: float
    center_m: np.ndarray
    per_part_m2: dict

    def fdm_dict(self) -> dict[str, float]:
        """FDM namelist form: areas in mm², centre ``x_fuse, y_fuse, z_fuse`` in mm."""
        c = self.center_m * 1e3
        return {"X_fuseuu": self.X_fuseuu * 1e6, "Y_fusevv": self.Y_fusevv * 1e6, "Z_fuseww": self.Z_fuseww * 1e6,
                "x_fuse": c[0], "y_fuse": c[1], "z_fuse": c[2]}


@dataclass(eq=False)
class _Prim:
    name: str
    kind: str  # "cyl", "box", "capsule"
    center: np.ndarray  # CAD frame [mm]
    rot: np.ndarray  # (3, 3) columns = local axes in the CAD frame (cyl: column 2 = axis; capsule: column 0)
    size: np.ndarray  # cyl (d, L); box (lx, ly, lz); capsule (cylinder length, diameter)
    points: np.ndarray  # (k, 3) CAD points whose projections span the silhouette
    counts: bool = True  # False: shields only (wings)
    sphere_r: float = 0.0  # capsule: the points are sphere centres of this radius
    part_kind: str = ""  # the assembly part's kind (tube, motor, ...)


_NO_POINTS = np.zeros((0, 3))


def _cylinder_points(c0, axis, d, length):
    ref = np.array([1.0, 0, 0]) if abs(axis[0]) < 0.9 else np.array([0, 1.0, 0])
    u = np.cross(axis, ref)
    u /= norm(u)
    v = np.cross(axis, u)
    t = np.linspace(0.0, 2 * np.pi, CYL_SECTIONS, endpoint=False)
    ring = 0.5 * d * (np.cos(t)[:, None] * u + np.sin(t)[:, None] * v)
    return np.vstack([c0 + ring, c0 + length * axis + ring])


def _box_prim(name, frame, center_local, size, counts=True):
    rot = np.column_stack([frame.x, frame.y, frame.z])
    c = frame.origin + matmul(rot, center_local)
    corners = np.array([[sx, sy, sz] for sx in (-0.5, 0.5) for sy in (-0.5, 0.5) for sz in (-0.5, 0.5)])
    pts = c + matmul(corners * size, rot.T)
    return _Prim(name, "box", c, rot, np.asarray(size, float), pts, counts)


def _primitive(p: Part, silhouettes: bool = True) -> _Prim | None:
    f, d = p.frame, p.dims
    if p.kind == "tube":
        length = max(d["length"], 1e-3)
        return _Prim(p.name, "cyl", f.origin + f.z * length / 2, np.column_stack([f.x, f.y, f.z]),
                     np.array([d["od"], length]),
                     _cylinder_points(f.origin, f.z, d["od"], length) if silhouettes else _NO_POINTS)
    if p.kind == "motor":
        t = np.asarray(p.info["thrust_axis"], float)
        t = t / norm(t)
        length = 1.5 * d["length"]
        dia = d["can_diameter"]
        start = f.origin - 0.025 * d["length"] * t
        axis = -t
        return _Prim(p.name, "cyl", start + axis * length / 2, np.column_stack([f.x, f.y, axis]),
                     np.array([dia, length]), _cylinder_points(start, axis, dia, length) if silhouettes else _NO_POINTS)
    if p.kind in ("side_flange", "axial_flange"):
        box = d["box"]
        return _box_prim(p.name, f, (0.0, 0.55 * box, 0.0), (box / 2, 1.1 * box, box / 2))
    if p.kind == "cargo_case":
        size = (d["length"], d["width"], d["height"])
        return _box_prim(p.name, f, (0.0, 0.0, d["height"] / 2), size)
    if p.kind == "fuselage":
        dia = 0.5 * (d["horz_diameter"] + d["vert_diameter"])
        length = max(d["length"], 1e-3)
        ends = np.array([f.origin - f.x * length / 2, f.origin + f.x * length / 2])
        return _Prim(p.name, "capsule", f.origin.copy(), np.column_stack([f.x, f.y, f.z]),
                     np.array([length, dia]), ends, sphere_r=dia / 2)
    if p.kind == "wing":
        span, c1, c2 = d["span"], d["chord1"], d["chord2"]
        thick = max(c1, c2) * int(p.info.get("naca", "0012")[2:]) / 100.0
        rot = np.column_stack([f.x, f.y, f.z])
        loc = np.array([[0, -thick / 2, 0], [c1, -thick / 2, 0], [0, -thick / 2, span], [c2, -thick / 2, span]])
        loc = np.vstack([loc, loc + [0, thick, 0]])
        pts = f.origin + matmul(loc, rot.T)
        cm = 0.5 * (c1 + c2)
        c = f.origin + matmul(rot, [cm / 2, 0.0, span / 2])
        return _Prim(p.name, "box", c, rot, np.array([cm, thick, span]), pts, counts=False)
    return None


# ----------------------------------------------------------------------------------------------- coefficients
def _schoenherr(re: float) -> float:
    return (1.0 / (3.46 * math.log(re) - 5.6)) ** 2


def _cylinder_cda(d_mm: float, l_mm: float, axis_w: np.ndarray) -> float:
    """Cd·A [m²] of a cylinder whose unit axis in the wind frame is ``axis_w`` (wind along +x)."""
    d, length = d_mm * 1e-3, l_mm * 1e-3
    a = np.abs(axis_w)
    a[a < 1e-5] = 0.0
    pitch = abs(90.0 + math.degrees(math.atan2(-a[0], a[2])))  # angle in the x–z plane, as the SwRI code
    re = SPEED * d / NU
    cd = (1.18 if re <= 5.5e5 else 0.3) * (1.0 - 0.5 * min(d / length, 1.0))
    s, c = math.sin(math.radians(pitch)), math.cos(math.radians(pitch))
    end = (0.8 if length / d > 1 else 1.2) * c * math.pi * d * d / 4
    cf = _schoenherr(re) + 0.0016 * (length / d) / libm.power(re, 0.4)
    return cd * libm.power(s, 3) * length * d + end + math.pi * d * d / 4 * cf


def _normal_force(ratio: float, pitch: float) -> float:
    if pitch < 45.0:
        return 1.8 / 45.0 * pitch
    if ratio < 5:
        return 1.18
    if ratio <= 15:
        return 1.3
    return 2.0 * (1.0 - 5.0 / ratio)


def _box_dims(pr: _Prim, w: np.ndarray) -> tuple[np.ndarray, float, float, float]:
    """(front-face normal, length ⟂ (lateral 1), width (lateral 2), depth (streamwise)) of a box [mm].

    As the SwRI ``flow_face``: the extent along each wind axis is the distance between the centres of the
    facets whose normals point most along +/− that axis (first facet in trimesh order on ties); the front
    face is the facet whose normal points most along +x.
    """
    normals = np.round(matmul(_BOX_FACETS, matmul(w, pr.rot).T), 8)  # facet normals in the wind frame
    origins = matmul(pr.center + matmul(_BOX_FACETS * pr.size / 2, pr.rot.T), w.T)
    out = []
    for ax in (1, 2, 0):
        ext = origins[np.argmax(normals[:, ax]), ax] - origins[np.argmin(normals[:, ax]), ax]
        if ext < 1e-4:
            ext = origins[:, ax].max() - origins[:, ax].min()
        out.append(abs(ext))
    return normals[np.argmax(normals[:, 0])], out[0], out[1], out[2]


def _box_cda(pr: _Prim, w: np.ndarray) -> float:
    n, leng, wid, thi = _box_dims(pr, w)
    ln, wd, th = leng * 1e-3, max(wid * 1e-3, 1e-9), max(thi * 1e-3, 1e-9)
    pangle = math.degrees(math.atan2(-n[2], n[0]))
    pitch = pangle - 90.0
    if abs(pitch) > 90:
        pitch = abs(pitch + 180.0)
    pitch = abs(pitch)
    re = SPEED * wd / NU
    plate = _normal_force(ln / wd, pitch) * math.sin(math.radians(pitch))
    cf = _schoenherr(re) + 0.03 * (th / ln) / libm.power(re, 0.2) + 0.03 * (wd / ln) / libm.power(re, 0.2)
    if wd / th < 0.1:
        plate = 0.0
    p0 = pangle
    if abs(p0) > 90:
        p0 = abs(p0) - 180.0
    p0 = abs(p0)
    side = _normal_force(ln / th, p0) * math.sin(math.radians(p0))
    return plate * ln * wd + side * ln * th + 2 * ln * th * cf


def _capsule_cda(pr: _Prim, w: np.ndarray) -> float:
    length, dia = pr.size[0] * 1e-3, pr.size[1] * 1e-3
    chord = ell_len = length + dia
    a = matmul(w, pr.rot[:, 0])
    if a[0] < 0:
        a = -a
    a[np.abs(a) < 1e-5] = 0.0
    pangle = math.degrees(math.atan2(a[2], a[0]))
    yangle = math.degrees(math.atan2(-a[1], a[0]))
    re = SPEED * chord / NU
    pitch = pangle
    if abs(yangle) > abs(pangle) or abs(pangle) > 60:  # broadside: chord and diameter swap
        chord, dia, ell_len = dia, ell_len, dia
        if abs(pangle) > 60:
            pitch = 0.0
    cf = _schoenherr(re)
    if re >= 1e6:
        cd = 0.004 * (3 * chord / dia + 4.5 * libm.power(dia / chord, 0.5) + 21 * (dia / chord) ** 2)
    else:
        cd = 0.44 * dia / ell_len + 4 * cf * (ell_len / dia) + 4 * cf * libm.power(dia / ell_len, 0.5)
    cl = 0.5 * math.pi * math.sin(math.radians(pitch)) * 0.438
    if dia / chord > 0.4:
        cl, cd = 1.2 * cl, 0.8 * cd
    else:
        cd += 0.34 / libm.power(cd, 1 / 3) * libm.power((chord - ell_len) / chord, 4 / 3)
    cd = cd + cf + cl * cl / math.pi
    return cd * math.pi * (dia / 2) ** 2


def _free_cda(pr: _Prim, w: np.ndarray) -> float:
    """Free-stream Cd·A [m²] of one primitive in the wind frame ``w`` (rows: wind axes in CAD coordinates)."""
    if pr.kind == "cyl":
        return _cylinder_cda(pr.size[0], pr.size[1], matmul(w, pr.rot[:, 2]))
    if pr.kind == "box":
        return _box_cda(pr, w)
    return _capsule_cda(pr, w)


# ------------------------------------------------------------------------------------------------ polygons
def _hull(pts: np.ndarray) -> list:
    """Convex hull (counter-clockwise list of (x, y)) of 2-D points (monotone chain)."""
    pts = np.unique(np.round(pts, 9), axis=0)
    if len(pts) < 3:
        return [tuple(p) for p in pts.tolist()]

    def half(seq):
        out = []
        for p in seq:
            while len(out) >= 2:
                (ax, ay), (bx, by) = out[-2], out[-1]
                if (bx - ax) * (p[1] - ay) - (by - ay) * (p[0] - ax) <= 0:
                    out.pop()
                else:
                    break
            out.append((p[0], p[1]))
        return out

    seq = [tuple(p) for p in pts.tolist()]
    lower, upper = half(seq), half(seq[::-1])
    return lower[:-1] + upper[:-1]


def _area(poly) -> float:
    """Signed area of a polygon given as a list of (x, y) (positive counter-clockwise)."""
    n = len(poly)
    if n < 3:
        return 0.0
    s = 0.0
    for i in range(n):
        x0, y0 = poly[i]
        x1, y1 = poly[(i + 1) % n]
        s += x0 * y1 - x1 * y0
    return 0.5 * s


def _clip(subject, clip):
    """Intersection of two convex counter-clockwise polygons (Sutherland–Hodgman, lists of (x, y))."""
    out = subject
    n = len(clip)
    for i in range(n):
        if not out:
            break
        ax, ay = clip[i]
        bx, by = clip[(i + 1) % n]
        ex, ey = bx - ax, by - ay
        side = [ex * (py - ay) - ey * (px - ax) for px, py in out]  # ≥ 0: inside (left of a→b)
        res = []
        m = len(out)
        for j in range(m):
            sp, sq = side[j], side[(j + 1) % m]
            if sp >= 0:
                res.append(out[j])
            if (sp >= 0) != (sq >= 0):
                (px, py), (qx, qy) = out[j], out[(j + 1) % m]
                t = sp / (sp - sq)
                res.append((px + (qx - px) * t, py + (qy - py) * t))
        out = res
    return out


def _silhouette(pr: _Prim, w: np.ndarray) -> list:
    pts = matmul(pr.points, w.T)
    if pr.kind == "capsule":
        t = np.linspace(0.0, 2 * np.pi, CAPSULE_SECTIONS, endpoint=False)
        ring = pr.sphere_r * np.column_stack([np.cos(t), np.sin(t)])
        return _hull(np.vstack([pts[0, 1:] + ring, pts[1, 1:] + ring]))
    return _hull(pts[:, 1:])


def _streamwise_extent(pr: _Prim, w: np.ndarray) -> tuple[float, float]:
    s = matmul(pr.points, w[0])
    r = pr.sphere_r
    return float(s.min() - r), float(s.max() + r)


def _modfun(xd: float, slender: bool) -> float:
    if xd < 2:
        return 0.01
    if slender:
        return 0.23 if xd <= 20 else 1.0
    return 1.0 if xd > 7 else 0.2 * xd - 0.4


def _shield_factors(prims: list[_Prim], w: np.ndarray) -> np.ndarray:
    """min over upstream parts of 1 − (1 − m)·IA for every primitive (wind frame ``w``)."""
    n = len(prims)
    polys = [_silhouette(pr, w) for pr in prims]
    areas = [_area(p) for p in polys]
    box = [(min(x for x, _ in p), min(y for _, y in p), max(x for x, _ in p), max(y for _, y in p)) if p
           else (0.0, 0.0, 0.0, 0.0) for p in polys]
    ext = [_streamwise_extent(pr, w) for pr in prims]  # (rear, front)
    cen = matmul(np.array([pr.center for pr in prims]), w.T).tolist()
    order = sorted(range(n), key=lambda i: -ext[i][1])
    factor = np.ones(n)
    for k, qi in enumerate(order):
        qx0, qy0, qx1, qy1 = box[qi]
        sx, sy = qx1 - qx0, qy1 - qy0
        short, long_ = max(min(sx, sy), 1e-9), max(sx, sy)
        slender = long_ / short > 3
        length = short if slender else math.sqrt(sx * sy * 4 / math.pi)
        for ai in order[k + 1:]:
            ax0, ay0, ax1, ay1 = box[ai]
            if ax0 > qx1 or ay0 > qy1 or qx0 > ax1 or qy0 > ay1 or areas[ai] <= 0:
                continue
            inter = _area(_clip(polys[ai], polys[qi]))
            if inter <= 0:
                continue
            xd = math.sqrt((ext[ai][1] - ext[qi][0]) ** 2 + (cen[ai][1] - cen[qi][1]) ** 2
                           + (cen[ai][2] - cen[qi][2]) ** 2) / max(length, 1e-9)
            m = _modfun(xd, slender)
            if m < 1:
                factor[ai] = min(factor[ai], 1 - (1 - m) * min(inter / areas[ai], 1.0))
    return factor


def primitives(asm: Assembly, silhouettes: bool = True) -> list[_Prim]:
    """The drag primitives of an assembly (parts without drag or shielding are left out); without
    ``silhouettes`` the cylinders carry no outline points (enough for their free-stream Cd·A)."""
    out = []
    for p in asm.parts:
        pr = _primitive(p, silhouettes)
        if pr is not None:
            pr.part_kind = p.kind
            out.append(pr)
    return out


@dataclass(frozen=True, eq=False)
class FreeDrag:
    """The primitives' drag without the shielding: what :func:`drag_areas` computes before its costly part.

    ``cda_by_kind_m2`` maps a part kind to the free-stream Cd·A of its counted primitives in the three wind
    cases (x, y, z) [m²]; ``center_m`` is the forward case's centre weighted by the free Cd·A, wings included,
    as :func:`drag_areas` weighs the shielded ones [m].
    """

    cda_by_kind_m2: dict
    center_m: np.ndarray


def free_drag(asm: Assembly) -> FreeDrag:
    """The :class:`FreeDrag` of an assembly (no silhouettes: about a fifth of :func:`drag_areas`' time)."""
    prims = primitives(asm, silhouettes=False)
    by_kind: dict[str, np.ndarray] = {}
    center = np.zeros(3)
    for case, w in _WIND.items():
        free = np.array([_free_cda(pr, w) for pr in prims])
        for pr, a in zip(prims, free):
            if pr.counts:
                by_kind.setdefault(pr.part_kind, np.zeros(3))[case] += a
        if case == 0 and len(prims) and free.sum() > 0:
            center = (free[:, None] * np.array([pr.center for pr in prims])).sum(axis=0) / free.sum() * 1e-3
    return FreeDrag(by_kind, center)


def drag_areas(asm: Assembly) -> DragAreas:
    """Body drag areas along the three CAD axes and the drag centre (forward case)."""
    prims = primitives(asm)
    areas = [0.0, 0.0, 0.0]
    per_part: dict[str, list[float]] = {pr.name: [0.0, 0.0, 0.0] for pr in prims if pr.counts}
    center = np.zeros(3)
    for case, w in _WIND.items():
        if not prims:
            break
        free = np.array([_free_cda(pr, w) for pr in prims])
        cda = free * _shield_factors(prims, w)
        for pr, a in zip(prims, cda):
            if pr.counts:
                per_part[pr.name][case] = float(a)
                areas[case] += float(a)
        if case == 0 and cda.sum() > 0:  # drag centre: wings included, as the SwRI code
            center = (cda[:, None] * np.array([pr.center for pr in prims])).sum(axis=0) / cda.sum() * 1e-3
    return DragAreas(areas[0], areas[1], areas[2], center, per_part)


# --------------------------------------------------------------------------- the closed-form estimate

#: the part kinds whose free-stream Cd·A (:func:`free_drag`) are the drag-area estimate's terms
DRAG_AREA_GROUPS: dict = {"tube": ("tube",), "motor": ("motor",), "flange": ("side_flange", "axial_flange"),
                          "fuselage": ("fuselage",)}
#: body drag area [m^2] per unit free Cd·A of each group and the constant (cargo case and shielding), rows
#: x, y, z: least squares against :func:`drag_areas`' shielded areas (tools/fit_drag_areas.py, 2,400 training
#: designs of the 20,000-design dataset)
DRAG_AREA_COEF = np.array([[0.909, 0.5536, 0.698, 0.4247, 0.0369],
                           [0.723, 0.3829, 1.0902, 0.9155, 0.0331],
                           [0.8989, 0.791, 0.3388, 0.7321, 0.018]])


def drag_area_terms(free: FreeDrag) -> np.ndarray:
    """(3, groups + 1) terms of the drag-area estimate: each :data:`DRAG_AREA_GROUPS` group's free Cd·A per wind
    case and a constant 1."""
    out = np.ones((3, len(DRAG_AREA_GROUPS) + 1))
    for g, kinds in enumerate(DRAG_AREA_GROUPS.values()):
        out[:, g] = sum((free.cda_by_kind_m2.get(k, np.zeros(3)) for k in kinds), np.zeros(3))
    return out


def estimate_drag_areas(asm: Assembly, cg_m) -> DragAreas:
    """:func:`drag_areas` without its costly shielding: the areas combine the primitives' free-stream Cd·A per
    part group (:data:`DRAG_AREA_COEF`: the shielding and the constant parts are in the coefficients); the
    centre is the free Cd·A-weighted centre of the primitives, wings included, as :func:`drag_areas` weighs its
    shielded ones (median error about 5 mm), or ``cg_m`` [m] when nothing has drag. No per-part areas."""
    free = free_drag(asm)
    areas = np.maximum(np.einsum("cg,cg->c", DRAG_AREA_COEF, drag_area_terms(free)), 0.0)
    centre = free.center_m if np.any(free.center_m) else np.asarray(cg_m, dtype=float)
    return DragAreas(float(areas[0]), float(areas[1]), float(areas[2]), centre, {})
