"""Body drag areas from primitive parts (after the SwRI "analytic drag model", fdm-spec §4).

Each part becomes a primitive: tubes and motors are cylinders (motors 1.5 × LENGTH long, can diameter),
flanges, servos and the cargo case are boxes, the fuselage an elliptical capsule; hubs, propellers and
parts enclosed by another part (battery, sensors inside the fuselage, cargo inside its case) have no drag
of their own; wings are modelled by the FDM but shadow other parts. Free-stream coefficients follow
Hoerner (laminar cylinder cross-flow Cd 1.18·(1 − 0.5 d/L) with a sin³ law, end faces, Blasius skin
friction; boxes with the face aspect-ratio normal-force coefficient). Shielding: each part's drag is
multiplied by min over upstream parts of 1 − (1 − m)·IA (IA = overlap fraction of the projected
rectangles, m from the spacing ratio). Evaluated at V = 30 m/s; areas are Cd·A [m²] per body axis.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .assembly import Assembly, Part

RHO = 1.225
SPEED = 30.0
NU = 1.5e-5
CD_CYL_LAMINAR = 1.18
CD_CYL_TURBULENT = 0.3
RE_CRIT = 5.5e5
CD_END = 0.82
CD_CAPSULE_SIDE = 0.6
ENCLOSED = {"battery", "sensor", "cargo"}
NO_DRAG = {"hub", "propeller", "orient", "battery_controller", "wing"}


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


@dataclass
class _Prim:
    name: str
    kind: str  # "cyl", "box", "capsule"
    center: np.ndarray  # mm
    axes: np.ndarray  # (3, 3) rows = unit axes
    size: np.ndarray  # cyl: (d, d, L); box: (lx, ly, lz); capsule: (L_total, H, V)
    drag: bool = True


def _primitive(p: Part) -> _Prim | None:
    f, d = p.frame, p.dims
    if p.kind == "tube":
        c = f.origin + f.z * d["length"] / 2
        return _Prim(p.name, "cyl", c, np.array([f.x, f.y, f.z]), np.array([d["od"], d["od"], d["length"]]))
    if p.kind == "motor":
        axis = p.info["thrust_axis"]
        length = 1.5 * d["length"]
        c = f.origin - axis * d["length"] / 2
        ref = np.cross(axis, [1.0, 0, 0]) if abs(axis[0]) < 0.9 else np.cross(axis, [0, 1.0, 0])
        ref /= np.linalg.norm(ref)
        return _Prim(p.name, "cyl", c, np.array([ref, np.cross(axis, ref), axis]),
                     np.array([d.get("can_diameter", 30.0)] * 2 + [length]))
    if p.kind in ("side_flange", "axial_flange"):
        top = 43.8
        c = f.to_global([[0.0, top / 2, 0.0]])[0]
        return _Prim(p.name, "box", c, np.array([f.x, f.y, f.z]), np.array([d["box"], top, d["box"] if p.kind == "axial_flange" else 20.3]))
    if p.kind == "servo":
        return _Prim(p.name, "box", f.origin, np.array([f.x, f.y, f.z]), np.array([d["thickness"], d["length"], d["height"]]))
    if p.kind == "cargo_case":
        h = d["height"] + 30.0
        c = f.to_global([[0, 0, h / 2]])[0]
        return _Prim(p.name, "box", c, np.array([f.x, f.y, f.z]), np.array([d["length"], d["width"], h]))
    if p.kind == "fuselage":
        c = f.origin
        return _Prim(p.name, "capsule", c, np.eye(3), np.array([d["length"] + d["vert_diameter"], d["horz_diameter"], d["vert_diameter"]]))
    if p.kind == "wing":
        span, c1, c2 = d["span"], d["chord1"], d["chord2"]
        cm = 0.5 * (c1 + c2)
        c = f.to_global([[cm / 2, 0, span / 2]])[0]
        return _Prim(p.name, "box", c, np.array([f.x, f.y, f.z]), np.array([cm, 0.12 * cm, span]), drag=False)
    return None


def _projected_extent(pr: _Prim, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """(lo, hi) of the projection on the plane ⟂ w (2 coords), projected area estimate [mm²]."""
    u = np.cross(w, [0, 0, 1.0]) if abs(w[2]) < 0.9 else np.cross(w, [1.0, 0, 0])
    u /= np.linalg.norm(u)
    v = np.cross(w, u)
    half = []
    for e in (u, v):
        if pr.kind == "cyl":
            a = pr.axes[2]
            r = pr.size[0] / 2
            half.append(abs(np.dot(a, e)) * pr.size[2] / 2 + r * np.sqrt(max(0.0, 1 - np.dot(a, e) ** 2)))
        else:
            half.append(0.5 * np.sum(np.abs(pr.axes @ e) * pr.size))
    c2 = np.array([np.dot(pr.center, u), np.dot(pr.center, v)])
    h = np.array(half)
    return c2 - h, c2 + h, float(4 * h[0] * h[1])


def _free_drag_area(pr: _Prim, w: np.ndarray) -> float:
    """Free-stream Cd·A [mm²] of one primitive for wind along unit ``w``."""
    if pr.kind == "cyl":
        dia, length = pr.size[0], pr.size[2]
        cos_phi = abs(float(np.dot(pr.axes[2], w)))
        sin_phi = np.sqrt(max(0.0, 1 - cos_phi**2))
        re = SPEED * dia * 1e-3 / NU
        cd = CD_CYL_LAMINAR if re <= RE_CRIT else CD_CYL_TURBULENT
        cross = cd * (1 - 0.5 * min(dia / length, 1.0)) * dia * length * sin_phi**3
        end = CD_END * np.pi * dia**2 / 4 * cos_phi**3
        re_l = max(SPEED * length * 1e-3 / NU, 1.0)
        skin = 1.328 / np.sqrt(re_l) * np.pi * dia * length * cos_phi**2
        return cross + end + skin
    if pr.kind == "box":
        area = 0.0
        for k in range(3):
            c = abs(float(np.dot(pr.axes[k], w)))
            dims = [pr.size[j] for j in range(3) if j != k]
            face = dims[0] * dims[1]
            ar = max(dims) / max(min(dims), 1e-9)
            cd = 1.18 if ar < 5 else (1.3 if ar < 10 else 2 * (1 - 5 / ar))
            area += cd * face * c**3 if c > np.cos(np.radians(45)) else cd * face * c**3 * 0.8
        return area
    if pr.kind == "capsule":  # elliptical capsule along x: L_total, H (y), V (z)
        lt, hy, vz = pr.size
        fineness = lt / np.sqrt(hy * vz)
        cd_front = 0.44 / fineness + 0.016 * fineness + 0.016 / np.sqrt(fineness)
        ax = cd_front * np.pi / 4 * hy * vz
        cyl = lt - vz
        ay = CD_CAPSULE_SIDE * (cyl * vz + np.pi / 4 * vz * vz)
        az = 1.18 * 0.8 * (cyl * hy + np.pi / 4 * vz * hy)
        return float(abs(w[0]) ** 2 * ax + abs(w[1]) ** 2 * ay + abs(w[2]) ** 2 * az)
    return 0.0


def _shield_factor(pr: _Prim, others: list[_Prim], w: np.ndarray) -> float:
    lo, hi, area = _projected_extent(pr, w)
    best = 1.0
    for o in others:
        if o is pr:
            continue
        dist = float(np.dot(pr.center - o.center, w))  # > 0: o is upstream of pr
        if dist <= 0:
            continue
        olo, ohi, oarea = _projected_extent(o, w)
        ov = np.prod(np.clip(np.minimum(hi, ohi) - np.maximum(lo, olo), 0, None))
        if ov <= 0 or area <= 0:
            continue
        ia = min(ov / area, 1.0)
        xd = dist / max(np.sqrt(oarea), 1e-9)
        if o.kind == "cyl" and o.size[2] / o.size[0] > 5:
            m = 0.23 if xd > 2 else 0.01
        else:
            m = 0.01 if xd < 2 else min(1.0, 0.2 * xd - 0.4)
        best = min(best, 1 - (1 - m) * ia)
    return best


def drag_areas(asm: Assembly) -> DragAreas:
    """Body drag areas along the three CAD axes and the drag centre (forward case)."""
    prims = [pr for pr in (_primitive(p) for p in asm.parts if p.kind not in ENCLOSED and p.kind not in ("hub", "propeller"))
             if pr is not None]
    areas = []
    per_part = {}
    center = np.zeros(3)
    for axis in range(3):
        w = np.zeros(3)
        w[axis] = -1.0 if axis == 0 else 1.0  # forward flight is −x: relative wind along +x … direction sign only matters for shielding
        if axis == 0:
            w = np.array([1.0, 0.0, 0.0])
        total = 0.0
        weights = []
        for pr in prims:
            if not pr.drag:
                weights.append((pr, 0.0))
                continue
            a = _free_drag_area(pr, w) * _shield_factor(pr, prims, w)
            total += a
            weights.append((pr, a))
            per_part.setdefault(pr.name, [0.0, 0.0, 0.0])[axis] = a * 1e-6
        areas.append(total * 1e-6)
        if axis == 0:
            s = sum(a for _, a in weights)
            center = sum(a * pr.center for pr, a in weights) / s * 1e-3 if s > 0 else np.zeros(3)
    return DragAreas(areas[0], areas[1], areas[2], center, per_part)
