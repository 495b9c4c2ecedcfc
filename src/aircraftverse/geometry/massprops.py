"""Mass, centre of mass and inertia of an assembly: from closed part meshes (:func:`mass_properties`, the
stage) or in closed form from the part primitives (:func:`estimate`, a few ms; the screen and the surrogates'
features). SI out, mm/kg·mm² views.

Bought parts (motors, propellers, batteries, sensors, servos, cargo, cargo case) carry their catalog
mass, spread uniformly over their solid; parametric parts (tubes, hubs, flanges, fuselage shell, wings)
get density × mesh volume. The material constants are calibrated on the reference designs'
``output.json`` ``Mass`` (:func:`calibrate_materials`; values and method in docs/geometry.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from .. import _libm as libm
from .. import _linalg as la
from .._linalg import dot
from ..errors import GeometryBuildError
from .assembly import Assembly
from .constants import HUB_CONNECTOR_RADIUS
from .partshape import (HUB_SLEEVE_LENGTH, HUB_SLEEVE_OD, MOTOR_BODY_DIAMETER_SHARE, MOTOR_CAN_MIN_SHARE,
                        MOTOR_SHAFT_MIN_LENGTH, MOTOR_SHAFT_START, Box, Cylinder, capsule_below, fuselage_centroid_mm,
                        hub_directions, shape_key)
from .partshape import describe as describe_shape
from .partshape import fuselage as fuselage_shape
from .shapes import assembly_manifolds, local_manifold, manifold_arrays


@dataclass(frozen=True)
class Materials:
    """Material constants of the parametric parts [kg/m³] and the lumped fixed mass [kg] (the one description:
    the meshed stage and the closed-form :func:`estimate` both read it)."""

    tube_density_kg_m3: float = 1550.0
    """Carbon-fibre tube (fixed, typical CFRP 1.55 g/cm³; not fitted)."""
    printed_density_kg_m3: float = 1289.0
    """3-D printed hubs and flanges (fitted)."""
    fuselage_density_kg_m3: float = 928.0
    """Capsule fuselage shell (fitted)."""
    wing_density_kg_m3: float = 33.8
    """Wing solid, effective (foam-core + skin; fitted)."""
    fixed_mass_kg: float = 0.2269
    """Mass present in every design and not in any catalog figure (fitted; lumped on the battery
    controller, i.e. ESC/power distribution and wiring), at the hub top centre."""

    def density_kg_m3(self, kind: str) -> float | None:
        """The density of a part kind [kg/m³], None for a bought part (its catalog mass counts)."""
        return {
            "tube": self.tube_density_kg_m3,
            "hub": self.printed_density_kg_m3,
            "side_flange": self.printed_density_kg_m3,
            "axial_flange": self.printed_density_kg_m3,
            "fuselage": self.fuselage_density_kg_m3,
            "wing": self.wing_density_kg_m3,
        }.get(kind)


DEFAULT_MATERIALS = Materials()


@dataclass(frozen=True, eq=False)
class PartMass:
    """One part's contribution: mass [kg], centre [m], inertia about its own centre [kg·m²], volume [m³]."""

    name: str
    kind: str
    mass_kg: float
    center_m: np.ndarray
    inertia_kg_m2: np.ndarray
    volume_m3: float


@dataclass(frozen=True, eq=False)
class MassProperties:
    """Total mass [kg], centre of mass [m] and inertia tensor about the CG [kg·m²], CAD axes (z down).

    ``Ixx … Izz`` follow the FDM convention: ``inertia_kg_m2`` is the full tensor (products of inertia
    with the minus sign, ``I_xy = −∫xy dm``); ``cg_mm`` and ``inertia_kg_mm2`` are the mm / kg·mm² form of
    the original FDM input.
    """

    mass_kg: float
    cg_m: np.ndarray
    inertia_kg_m2: np.ndarray
    parts: list[PartMass] = field(default_factory=list)

    def mass_of(self, *kinds: str) -> float:
        """The summed mass of the parts of some kinds [kg]."""
        return float(sum(p.mass_kg for p in self.parts if p.kind in kinds))

    @property
    def cg_mm(self) -> np.ndarray:
        return self.cg_m * 1e3

    @property
    def inertia_kg_mm2(self) -> np.ndarray:
        return self.inertia_kg_m2 * 1e6

    def fdm_dict(self) -> dict[str, float]:
        """``mass, x_cm, y_cm, z_cm [mm], Ixx, Iyy, Izz, Ixy, Ixz, Iyz [kg·mm²]`` (SwRI FDM namelist names)."""
        i = self.inertia_kg_mm2
        c = self.cg_mm
        return {"mass": self.mass_kg, "x_cm": c[0], "y_cm": c[1], "z_cm": c[2],
                "Ixx": i[0, 0], "Iyy": i[1, 1], "Izz": i[2, 2], "Ixy": -i[0, 1], "Ixz": -i[0, 2], "Iyz": -i[1, 2]}


def mesh_mass_properties(vertices: np.ndarray, faces: np.ndarray):
    """Unit-density volume [mm³], centroid (3,) [mm] and inertia tensor about the centroid [mm⁵] of a closed mesh."""
    tri = vertices[faces]
    v0, v1, v2 = tri[:, 0], tri[:, 1], tri[:, 2]
    cross = np.cross(v1 - v0, v2 - v0)
    # polynomial integrals over the tetrahedra (origin, v0, v1, v2) via the divergence theorem
    f1 = v0 + v1 + v2
    f2 = v0 * v0 + v1 * v1 + v2 * v2 + v0 * v1 + v1 * v2 + v0 * v2  # per component
    # the cubes through the C library's pow: numpy's AVX-512 pow differs in the last bit (aircraftverse._libm)
    f3 = (libm.power(v0, 3) + libm.power(v1, 3) + libm.power(v2, 3) + v0 * v0 * v1 + v0 * v0 * v2 + v1 * v1 * v0
          + v1 * v1 * v2 + v2 * v2 * v0 + v2 * v2 * v1 + v0 * v1 * v2)
    g0 = f2 + v0 * (f1 + v0)
    g1 = f2 + v1 * (f1 + v1)
    g2 = f2 + v2 * (f1 + v2)
    d = cross
    vol = np.sum(d[:, 0] * f1[:, 0]) / 6.0
    if abs(vol) < 1e-12:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    cx2 = np.array([np.sum(d[:, k] * f2[:, k]) for k in range(3)]) / 24.0  # ∫x_k dV
    sq = np.array([np.sum(d[:, k] * f3[:, k]) for k in range(3)]) / 60.0  # ∫x_k² dV
    # products: ∫xy, ∫yz, ∫zx
    xy = np.sum(d[:, 0] * (v0[:, 1] * g0[:, 0] + v1[:, 1] * g1[:, 0] + v2[:, 1] * g2[:, 0])) / 120.0
    yz = np.sum(d[:, 1] * (v0[:, 2] * g0[:, 1] + v1[:, 2] * g1[:, 1] + v2[:, 2] * g2[:, 1])) / 120.0
    zx = np.sum(d[:, 2] * (v0[:, 0] * g0[:, 2] + v1[:, 0] * g1[:, 2] + v2[:, 0] * g2[:, 2])) / 120.0
    com = cx2 / vol
    ixx = sq[1] + sq[2]
    iyy = sq[0] + sq[2]
    izz = sq[0] + sq[1]
    inertia = np.array([[ixx, -xy, -zx], [-xy, iyy, -yz], [-zx, -yz, izz]])
    # shift to the centroid (parallel axis)
    inertia = inertia - vol * (dot(com, com) * np.eye(3) - np.outer(com, com))
    return vol, com, inertia


def _part_masses(asm: Assembly, manifolds, materials: Materials) -> list[PartMass]:
    out = []
    for p in asm.parts:
        m = manifolds.get(p.name)
        if p.kind == "battery_controller":
            mass = (p.mass_kg or 0.0) + materials.fixed_mass_kg
            out.append(PartMass(p.name, p.kind, mass, p.frame.origin * 1e-3, np.zeros((3, 3)), 0.0))
            continue
        if m is None:
            if p.mass_kg:
                out.append(PartMass(p.name, p.kind, p.mass_kg, p.frame.origin * 1e-3, np.zeros((3, 3)), 0.0))
            continue
        v, f = manifold_arrays(m)
        vol, com, inertia = mesh_mass_properties(v, f)
        rho = materials.density_kg_m3(p.kind)
        if p.mass_kg is not None:
            mass = p.mass_kg
        elif rho is not None:
            mass = rho / 1e9 * vol  # the meshes are in mm (x / 1e9 gives the kg/mm³ figures bit for bit)
        else:
            mass = 0.0
        scale = mass / vol if vol > 0 else 0.0
        out.append(PartMass(p.name, p.kind, mass, com * 1e-3, inertia * scale * 1e-6, vol * 1e-9))
    return out


def combine(parts: list[PartMass]) -> MassProperties:
    """Sum part contributions (parallel-axis theorem) into a :class:`MassProperties`."""
    mass = sum(p.mass_kg for p in parts)
    if mass <= 0:
        return MassProperties(0.0, np.zeros(3), np.zeros((3, 3)), parts)
    cg = sum(p.mass_kg * p.center_m for p in parts) / mass
    inertia = np.zeros((3, 3))
    for p in parts:
        r = p.center_m - cg
        inertia += p.inertia_kg_m2 + p.mass_kg * (dot(r, r) * np.eye(3) - np.outer(r, r))
    return MassProperties(float(mass), cg, inertia, parts)


def mass_properties(asm: Assembly, materials: Materials = DEFAULT_MATERIALS, manifolds=None) -> MassProperties:
    """Mass properties of a placed assembly.

    Parameters
    ----------
    asm
        The placed assembly.
    materials
        Densities of the parametric parts and the fixed lumped mass.
    manifolds
        Optional precomputed ``{name: Manifold}`` (CAD frame) to avoid rebuilding the solids.
    """
    if manifolds is None:
        manifolds = assembly_manifolds(asm)
    return combine(_part_masses(asm, manifolds, materials))


def calibrate_materials(assemblies: list[Assembly], masses_kg: list[float],
                        base: Materials = DEFAULT_MATERIALS) -> tuple[Materials, np.ndarray]:
    """Fit printed, fuselage and wing densities and the fixed mass to reference masses (non-negative LSQ).

    The tube density stays at ``base.tube_density_kg_m3``. Returns the fitted :class:`Materials` and the
    relative mass errors of the fit [-].
    """
    from scipy.optimize import nnls

    rows, rhs = [], []
    zero = replace(base, printed_density_kg_m3=0.0, fuselage_density_kg_m3=0.0, wing_density_kg_m3=0.0,
                   fixed_mass_kg=0.0)
    for asm, m_ref in zip(assemblies, masses_kg):
        ms = assembly_manifolds(asm)
        fixed = mass_properties(asm, zero, ms).mass_kg
        vols = {"printed": 0.0, "fuselage": 0.0, "wing": 0.0}
        for pm in _part_masses(asm, ms, base):
            key = {"hub": "printed", "side_flange": "printed", "axial_flange": "printed",
                   "fuselage": "fuselage", "wing": "wing"}.get(pm.kind)
            if key:
                vols[key] += pm.volume_m3 * 1e9
        rows.append([vols["printed"], vols["fuselage"], vols["wing"], 1.0])
        rhs.append(m_ref - fixed)
    a = np.array(rows)
    coef, _ = nnls(a, np.array(rhs))
    # the volumes are in mm³: the densities come out in kg/mm³
    fitted = replace(base, printed_density_kg_m3=coef[0] * 1e9, fuselage_density_kg_m3=coef[1] * 1e9,
                     wing_density_kg_m3=coef[2] * 1e9, fixed_mass_kg=coef[3])
    pred = np.array([mass_properties(asm, fitted).mass_kg for asm in assemblies])
    return fitted, (pred - np.array(masses_kg)) / np.array(masses_kg)


# --------------------------------------------------------------------------- the closed-form estimate

#: part kinds whose mass sits at the centroid of their shape (geometry.shapes), not at the part origin
_SHAPED_KINDS = frozenset({"motor", "propeller", "battery", "sensor", "servo", "cargo_case", "cargo", "side_flange",
                           "axial_flange", "hub"})
#: 3-D printed kinds: density x the volume of their shape, as the geometry stage weighs them
PRINTED_KINDS = frozenset({"hub", "side_flange", "axial_flange"})
#: the estimate's part kind of the lumped fixed mass
FIXED_MASS_KIND = "fixed_mass"
#: wing centroid behind the quarter-chord point of the mean section [share of the mean chord]
_WING_CENTROID_AFT = 0.17
#: volume of the geometry stage's faceted fuselage mesh / that of the smooth shape (1.4-2.3 % less; fitted) [-]
_FUSELAGE_MESH_FACTOR = 0.981
#: cross-section area of a NACA 4-digit section / (t·c²) [-]
_NACA_AREA = 0.685
_LOCAL_SHAPES: dict = {}


def estimate(asm: Assembly, catalog, materials: Materials = DEFAULT_MATERIALS) -> MassProperties:
    """Mass properties of a placed assembly in closed form, without solids or meshes (a few ms).

    Bought parts carry their catalog mass at the centroid of their shape (closed form for boxes, discs, motors
    and hubs; the few other shapes, flanges and the cargo case, meshed once per distinct shape); printed parts
    weigh density x the volume of their shape; tubes (the catalog's wall area x length) sit at mid-length, the
    fuselage shell (cut flat, with its floor) at its centroid, wings (a NACA section's area x span) at 17 % of
    the mean chord behind the quarter chord, the fixed mass on the battery controller. Within about 0.2 % of
    :func:`mass_properties`' mass. The inertia is that of point masses (no part's own inertia).

    Parameters
    ----------
    asm
        The placed assembly.
    catalog
        The :class:`aircraftverse.catalog.Catalog` (the tube's wall area).
    materials
        The densities and the fixed mass.
    """
    parts: list[PartMass] = []
    by_kind: dict = {}

    def add(p, kind, mass, centre, volume_m3=0.0):
        parts.append(PartMass(p, kind, float(mass), centre, np.zeros((3, 3)), volume_m3))

    for p in asm.parts:
        if p.mass_kg:
            by_kind[p.kind] = by_kind.get(p.kind, 0.0) + float(p.mass_kg)
            add(p.name, p.kind, p.mass_kg, _centroid_m(p))
    printed = 0.0
    for p in asm.parts:
        if p.kind in PRINTED_KINDS:
            vol = _local_shape(p)[0] * 1e-9
            mass = vol * materials.printed_density_kg_m3
            printed += mass
            add(p.name, p.kind, mass, _centroid_m(p), vol)
    for p in asm.of_kind("battery_controller")[:1]:
        add(FIXED_MASS_KIND, FIXED_MASS_KIND, materials.fixed_mass_kg, p.frame.origin * 1e-3)
    tubes = asm.of_kind("tube")
    tube_len = np.array([p.dims["length"] for p in tubes]) * 1e-3
    wall = catalog.tube.wall_area_m2
    for p, length in zip(tubes, tube_len):
        centre = p.frame.origin * 1e-3 + 0.5 * length * p.frame.z
        add(p.name, p.kind, length * wall * materials.tube_density_kg_m3, centre, length * wall)
    fus_mass = 0.0
    for p in asm.of_kind("fuselage")[:1]:
        vol = _fuselage_volume_m3(p.dims)
        fus_mass = vol * materials.fuselage_density_kg_m3
        add(p.name, p.kind, fus_mass, _centroid_m(p), vol)
    wings = 0.0
    for wi in asm.wings:
        span, c1, c2 = wi.span_mm * 1e-3, wi.chord1_mm * 1e-3, wi.chord2_mm * 1e-3
        t = int(wi.naca[-2:]) / 100.0 if wi.naca[-2:].isdigit() else 0.12
        vol = _NACA_AREA * t * span * (c1 * c1 + c1 * c2 + c2 * c2) / 3.0
        mass = vol * materials.wing_density_kg_m3
        wings += mass
        chord = 0.5 * (wi.chord1_mm + wi.chord2_mm)
        add(wi.name, "wing", mass, (np.asarray(wi.position_mm) + _WING_CENTROID_AFT * chord * np.asarray(wi.chord_axis))
            * 1e-3, vol)
    # the total in the estimate's own order of terms (the features were fitted on it)
    total = (sum(by_kind.values()) + float(tube_len.sum()) * wall * materials.tube_density_kg_m3 + fus_mass + wings
             + printed + materials.fixed_mass_kg)
    masses = np.array([pm.mass_kg for pm in parts])
    points = np.array([pm.center_m for pm in parts])
    msum = float(np.sum(masses))
    cg = np.sum(masses[:, None] * points, axis=0) / msum if msum > 0 else np.zeros(3)
    rel = points - cg
    inertia = np.diag(la.matmul(masses, np.sum(rel**2, axis=1)[:, None] - rel**2))
    for i, j in ((0, 1), (0, 2), (1, 2)):
        inertia[i, j] = inertia[j, i] = -la.dot(masses, rel[:, i] * rel[:, j])
    return MassProperties(float(total), cg, inertia, parts)


def _local_shape(part) -> tuple[float, np.ndarray]:
    """(volume [mm^3], centroid in the part's own frame [mm]) of a part's shape, once per distinct shape
    (:func:`aircraftverse.geometry.partshape.shape_key`); (0, origin) for a shape that does not build. Single
    boxes and cylinders (batteries, sensors, servos, propeller discs, cargo) and hubs (:func:`_hub_shape`) in
    closed form; not for motors, whose shape turns with the thrust axis (:func:`_motor_centroid_m`)."""
    if part.kind == "hub":
        return _hub_shape(part)
    shape = describe_shape(part)
    if isinstance(shape, Box):
        return float(np.prod(shape.size)), np.asarray(shape.center, dtype=float)
    if isinstance(shape, Cylinder):
        return math.pi * shape.r**2 * shape.h, np.array([0.0, 0.0, shape.z0 + 0.5 * shape.h])
    key = shape_key(part)
    hit = _LOCAL_SHAPES.get(key)
    if hit is None:
        try:
            m = local_manifold(part)
            vol, com, _inertia = mesh_mass_properties(*manifold_arrays(m)) if m is not None else (0.0, None, None)
        except GeometryBuildError:
            vol, com = 0.0, None
        hit = (float(vol), np.asarray(com, dtype=float)) if vol and vol > 0 else (0.0, np.zeros(3))
        if len(_LOCAL_SHAPES) > 20000:
            _LOCAL_SHAPES.clear()
        _LOCAL_SHAPES[key] = hit
    return hit


def _centroid_m(part) -> np.ndarray:
    """A part's centre of mass in the CAD frame [m]: the centroid of its shape (:func:`_local_shape`; the
    fuselage shell in closed form), placed by the part's frame."""
    if part.kind == "fuselage":
        return (part.frame.origin + la.matmul(part.frame.matrix, fuselage_centroid_mm(part.dims))) * 1e-3
    if part.kind == "motor":
        return _motor_centroid_m(part)
    if part.kind not in _SHAPED_KINDS:
        return part.frame.origin * 1e-3
    return (part.frame.origin + la.matmul(part.frame.matrix, _local_shape(part)[1])) * 1e-3


def _hub_shape(part) -> tuple[float, np.ndarray]:
    """(volume [mm^3], local centroid [mm]) of a hub (geometry.partshape.hub: core cylinder, a sleeve per arm
    and the top, the arm sockets bored), closed form where the sleeves meet the core (1-2 % under the mesh)."""
    r = HUB_CONNECTOR_RADIUS
    sleeve = math.pi * (HUB_SLEEVE_OD / 2.0) ** 2
    arm = sleeve * (HUB_SLEEVE_LENGTH - 1.5) - math.pi * (part.dims["diameter"] / 2.0) ** 2 * HUB_SLEEVE_LENGTH
    dirs = hub_directions(part)
    top = sleeve * HUB_SLEEVE_LENGTH if part.info.get("has_top") else 0.0
    vol = math.pi * (r + 1.5) ** 2 * 2.0 * r + len(dirs) * arm + top
    moment = (arm * np.sum(dirs, axis=0) if dirs else np.zeros(3)) + top * np.array([0.0, 1.0, 0.0])
    return vol, moment * (r + 0.5 * HUB_SLEEVE_LENGTH) / vol


def _motor_centroid_m(part) -> np.ndarray:
    """Centroid of a motor's shape (geometry.partshape.motor: can, body, shaft on the thrust axis) [m], closed form."""
    d = part.dims
    length, can_r = d["length"], d["can_diameter"] / 2.0
    can_len = min(max(d["can_length"], MOTOR_CAN_MIN_SHARE * length), length)
    shaft = d["total_length"] - length
    pieces = [(can_r**2 * can_len, -0.5 * can_len),
              ((MOTOR_BODY_DIAMETER_SHARE * can_r) ** 2 * (length - can_len), -0.5 * (length + can_len))]
    if shaft > MOTOR_SHAFT_MIN_LENGTH and d["shaft_diameter"] > 0:
        pieces.append(((d["shaft_diameter"] / 2.0) ** 2 * shaft, 0.5 * shaft + MOTOR_SHAFT_START))
    vol = sum(v for v, _z in pieces)
    z = sum(v * z for v, z in pieces) / vol if vol > 0 else 0.0
    axis = np.asarray(part.info["thrust_axis"], dtype=float)
    axis = axis / max(la.norm(axis), 1e-12)
    return (part.frame.origin + z * axis) * 1e-3


def _fuselage_volume_m3(dims) -> float:
    """Volume of the fuselage as the geometry stage meshes it (hollow capsule cut flat, solid floor) [m^3]."""
    shell = fuselage_shape(dims)
    return max(capsule_below(shell.outer)[0] - capsule_below(shell.inner)[0], 0.0) * 1e-9 * _FUSELAGE_MESH_FACTOR
