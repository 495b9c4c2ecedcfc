"""Mass, centre of mass and inertia of an assembly from closed part meshes (SI out, mm/kg·mm² views).

Bought parts (motors, propellers, batteries, sensors, servos, cargo, cargo case) carry their catalog
mass, spread uniformly over their solid; parametric parts (tubes, hubs, flanges, fuselage shell, wings)
get density × mesh volume. The material constants are calibrated on the reference designs'
``output.json`` ``Mass`` (:func:`calibrate_materials`; values and method in docs/geometry.md).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from .._linalg import dot
from .assembly import Assembly
from .shapes import assembly_manifolds, manifold_arrays


@dataclass(frozen=True)
class Materials:
    """Material constants of the parametric parts [kg/mm³] and the lumped fixed mass [kg]."""

    tube_density: float = 1.55e-6
    """Carbon-fibre tube (fixed, typical CFRP 1.55 g/cm³; not fitted)."""
    printed_density: float = 1.289e-6
    """3-D printed hubs and flanges (fitted)."""
    fuselage_density: float = 0.928e-6
    """Capsule fuselage shell (fitted)."""
    wing_density: float = 3.38e-8
    """Wing solid, effective (foam-core + skin; fitted)."""
    fixed_mass_kg: float = 0.2269
    """Mass present in every design and not in any catalog figure (fitted; lumped on the battery
    controller, i.e. ESC/power distribution and wiring), at the hub top centre."""

    def density(self, kind: str) -> float | None:
        return {
            "tube": self.tube_density,
            "hub": self.printed_density,
            "side_flange": self.printed_density,
            "axial_flange": self.printed_density,
            "fuselage": self.fuselage_density,
            "wing": self.wing_density,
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
    f3 = (v0**3 + v1**3 + v2**3 + v0 * v0 * v1 + v0 * v0 * v2 + v1 * v1 * v0 + v1 * v1 * v2
          + v2 * v2 * v0 + v2 * v2 * v1 + v0 * v1 * v2)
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
        rho = materials.density(p.kind)
        if p.mass_kg is not None:
            mass = p.mass_kg
        elif rho is not None:
            mass = rho * vol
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

    The tube density stays at ``base.tube_density``. Returns the fitted :class:`Materials` and the
    relative mass errors of the fit [-].
    """
    from scipy.optimize import nnls

    rows, rhs = [], []
    zero = replace(base, printed_density=0.0, fuselage_density=0.0, wing_density=0.0, fixed_mass_kg=0.0)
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
    fitted = replace(base, printed_density=coef[0], fuselage_density=coef[1], wing_density=coef[2],
                     fixed_mass_kg=coef[3])
    pred = np.array([mass_properties(asm, fitted).mass_kg for asm in assemblies])
    return fitted, (pred - np.array(masses_kg)) / np.array(masses_kg)
