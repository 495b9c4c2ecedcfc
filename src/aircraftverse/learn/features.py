"""Tabular design features for classical surrogates (gradient boosting): a fixed, documented vector.

:func:`features` turns a design (tree + netlist + catalog) into a float64 vector whose columns are
:data:`FEATURE_NAMES` (units in :data:`FEATURE_UNITS`; the list lives in :mod:`.feature_columns`). It places the
parts (:func:`aircraftverse.geometry.placement.place`), estimates the mass properties and body drag in closed
form (:func:`aircraftverse.geometry.massprops.estimate`, :func:`aircraftverse.geometry.drag.estimate_drag_areas`)
and runs the physics screen on the resulting flight model (:func:`aircraftverse.physics.screen.screen`): no
solids, meshes or trim sweep, a few milliseconds per design on one core. This module is the mapping from those
results and the design's structure to columns. All values are finite; SI units unless the name says otherwise.

What is estimated (documented so that nobody mistakes it for the pipeline's labels):

* ``catalog_mass_kg`` sums the catalog masses of the bought parts as placed; ``mass_estimate_kg`` is the
  closed-form estimate's (within ≈ 0.2 % of the geometry stage's), ``inertia_*`` that of its point masses.
* ``body_drag_area_*``: the primitives' free-stream Cd·A combined per part group with coefficients fitted to the
  stage's shielded areas; ``drag_centre_*`` the offset of their centre from the CG estimate.
* ``static_*``, ``hover_*``, ``ff_*``, ``trim_*``: the screen's static propulsion, level hover, hover LPs,
  momentum-theory forward flight and trim LPs (:mod:`aircraftverse.physics.screen` says how).
* Interference proxies: pairs of propeller discs that intersect (thin discs; parallel discs within
  half their hub thicknesses), discs whose bounding box meets the fuselage's or a wing's, and tube
  segments that pierce a propeller disc.
* ``overlap_*``: the pairwise part overlaps of :mod:`aircraftverse.geometry.overlaps` (oriented boxes of each
  part's primitives, the fuselage's hollow capsule sampled), grouped by part class: the deepest penetration and
  the number of overlapping pairs per group.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import _linalg as la
from ..design.nodes import HUB_TYPES, DesignTree, DualBatteryFuselageWithComponents, iter_segments
from ..geometry.drag import estimate_drag_areas
from ..geometry.massprops import PRINTED_KINDS, estimate
from ..geometry.overlaps import pair_overlaps
from ..physics.constants import DEFAULT_SETTINGS as FDM_SETTINGS
from ..physics.designs import battery_voltage_V, propeller_models, thrust_axis
from ..physics.screen import HOVER_PITCHES_DEG, NO_HOVER_FRACTION, SCREEN_SPEEDS, estimated_model, screen
from .feature_columns import (BASIC_FEATURES, FEATURE_NAMES, FEATURE_UNITS, FEATURES,  # noqa: F401 (re-exported)
                              OVERLAP_CLASSES, OVERLAP_FEATURES, OVERLAP_FLOOR_M, OVERLAP_GROUPS, PHYSICS_FEATURES,
                              TRIM_FDM_SPEEDS, TRIM_MARGIN_SPEEDS)

__all__ = [
    "FEATURES",
    "FEATURE_NAMES",
    "FEATURE_UNITS",
    "NO_HOVER_FRACTION",
    "NO_NEIGHBOUR_M",
    "DesignFeatures",
    "design_features",
    "feature_matrix",
    "features",
    "read_features",
]

#: ``min_prop_clearance_m`` of a design with fewer than two propellers [m].
NO_NEIGHBOUR_M = 10.0
_UP_COS = math.cos(math.radians(30.0))
_HUB_CODES = {name: i for i, name in enumerate(HUB_TYPES)}


@dataclass(frozen=True)
class DesignFeatures:
    """The features of one design: :attr:`values` in :data:`FEATURE_NAMES` order.

    Attributes
    ----------
    name
        The design name.
    values
        (F,) float64, read-only.
    """

    name: str
    values: np.ndarray

    def __getitem__(self, feature: str) -> float:
        """One feature by name."""
        return float(self.values[FEATURE_NAMES.index(feature)])

    def as_dict(self) -> dict:
        """``{feature name: value}`` in column order."""
        return dict(zip(FEATURE_NAMES, self.values.tolist()))


# --------------------------------------------------------------------------- geometry helpers


def _disc_box(centre, axis, radius) -> tuple[np.ndarray, np.ndarray]:
    """Axis-aligned bounding box (lo, hi) of a thin disc [same units as centre]."""
    half = radius * np.sqrt(np.clip(1.0 - axis**2, 0.0, 1.0))
    return centre - half, centre + half


def _boxes_meet(lo1, hi1, lo2, hi2) -> bool:
    """True when two axis-aligned boxes overlap."""
    return bool(np.all(lo1 <= hi2) and np.all(lo2 <= hi1))


def _discs_intersect(c1, n1, r1, c2, n2, r2, gap) -> bool:
    """Whether two thin discs meet (parallel ones when within ``gap`` of each other axially)."""
    d = c2 - c1
    u = np.cross(n1, n2)
    s = la.norm(u)
    if s < 1e-6:
        axial = abs(la.dot(n1, d))
        radial = la.norm(d - la.dot(n1, d) * n1)
        return axial <= gap and radial < r1 + r2
    u = u / s
    dot = la.dot(n1, n2)
    s1, s2 = la.dot(n1, c1), la.dot(n2, c2)
    p0 = ((s1 - s2 * dot) * n1 + (s2 - s1 * dot) * n2) / (1.0 - dot * dot)
    spans = []
    for c, r in ((c1, r1), (c2, r2)):
        t = la.dot(u, c - p0)
        dist = la.norm(c - p0 - t * u)
        if dist >= r:
            return False
        h = math.sqrt(r * r - dist * dist)
        spans.append((t - h, t + h))
    return spans[0][0] < spans[1][1] and spans[1][0] < spans[0][1]


def _tube_hits(centres, axes, radii, p0, p1) -> int:
    """Number of (disc, segment) pairs where the segment p0→p1 crosses the disc's plane inside it."""
    if len(centres) == 0 or len(p0) == 0:
        return 0
    s0 = np.einsum("dk,tdk->td", axes, p0[:, None, :] - centres[None, :, :])
    s1 = np.einsum("dk,tdk->td", axes, p1[:, None, :] - centres[None, :, :])
    cross = (s0 * s1 < 0)
    denom = np.where(cross, s0 - s1, 1.0)
    t = np.where(cross, s0 / denom, 0.0)
    q = p0[:, None, :] + t[..., None] * (p1 - p0)[:, None, :]
    inside = np.linalg.norm(q - centres[None, :, :], axis=2) < radii[None, :]
    return int(np.count_nonzero(cross & inside))


def _tree_shape(tree: DesignTree) -> tuple[int, int]:
    """(distinct segments, deepest nesting) of a tree."""
    def depth(seg) -> int:
        kids = seg.children()
        return 1 + (max(depth(k) for k in kids) if kids else 0)

    segs = list(iter_segments(tree))
    roots = [getattr(tree.hub, f) for f in tree.hub.child_fields()]
    return len(segs), max((depth(s) for s in roots), default=0)


def features(tree: DesignTree, netlist=None, catalog=None, *, assembly=None) -> np.ndarray:
    """Tabular features of one design, in :data:`FEATURE_NAMES` order.

    Parameters
    ----------
    tree
        The design tree.
    netlist
        Its netlist (``design_low_level.json``); default ``compile_netlist(tree, catalog)``.
    catalog
        The :class:`aircraftverse.catalog.Catalog`; default ``Catalog.load()``.
    assembly
        The placed assembly if already at hand; default ``place(netlist, catalog)``.

    Returns
    -------
    (F,) float64 ndarray
        Finite values; F = ``len(FEATURE_NAMES)``; units in :data:`FEATURE_UNITS`.

    Raises
    ------
    CatalogError
        A component that the catalog does not know.
    GeometryBuildError
        A netlist that cannot be placed.
    """
    if catalog is None:
        from ..catalog import Catalog

        catalog = Catalog.load()
    if netlist is None:
        from ..design.compile import compile_netlist

        netlist = compile_netlist(tree, catalog)
    if assembly is None:
        from ..geometry.placement import place

        assembly = place(netlist, catalog)
    f = _compute(tree, netlist, catalog, assembly)
    return np.array([f[name] for name in FEATURE_NAMES], dtype=np.float64)


@dataclass(frozen=True)
class _Design:
    """What the feature sections read: the design, its placed parts, the rotors as placed, the closed-form mass
    properties and drag, and the physics screen of the flight model built from them."""

    tree: DesignTree
    netlist: object
    catalog: object
    asm: object
    mass: object             # geometry.massprops.MassProperties (the estimate)
    drag: object             # geometry.drag.DragAreas (the estimate)
    screen: object           # physics.screen.Screen
    centres: np.ndarray      # rotor centres (n, 3) [m]
    eff: np.ndarray          # unit thrust directions (n, 3)
    up: np.ndarray           # their upward components (n,)
    radii: np.ndarray        # propeller radii (n,) [m]


def _compute(tree, netlist, catalog, asm) -> dict:
    """The feature dict (name → float) of one design."""
    mass = estimate(asm, catalog)
    drag = estimate_drag_areas(asm, mass.cg_m)
    pus = asm.propulsors
    n_pu = len(pus)
    eff = np.array([thrust_axis(pu) for pu in pus], dtype=float).reshape(n_pu, 3)
    up = -eff[:, 2]
    up[np.abs(up) < 1e-9] = 0.0  # rounding noise of horizontal axes
    fus = asm.of_kind("fuselage")
    frontal = (math.pi * (fus[0].dims["horz_diameter"] * 5e-4) * (fus[0].dims["vert_diameter"] * 5e-4)) if fus else 0.0
    model = estimated_model(asm, netlist, catalog, mass=mass, drag=drag)
    d = _Design(tree, netlist, catalog, asm, mass, drag, screen(model, frontal_area_m2=frontal),
                np.array([pu.position_mm for pu in pus], dtype=float).reshape(n_pu, 3) * 1e-3, eff, up,
                np.array([pu.diameter_mm for pu in pus], dtype=float) * 5e-4)
    f: dict = {}
    for section in (_topology, _masses, _battery, _motors_and_propellers, _propulsion, _layout, _cg_inertia_drag,
                    _interference_proxies, _part_overlaps, _physics):
        section(f, d)
    return f


def _topology(f: dict, d: _Design) -> None:
    """Hub, tree shape and part counts."""
    tree, netlist = d.tree, d.netlist
    counts: dict = {}
    for comp in netlist.components:
        key = "Hub" if comp.type.startswith("Para_Hub_") else comp.type
        counts[key] = counts.get(key, 0) + 1
    f["hub_type_code"] = _HUB_CODES.get(tree.hub.node_type, -1)
    f["hub_arms"] = type(tree.hub).N
    f["n_segments"], f["tree_depth"] = _tree_shape(tree)
    f["is_dual_battery"] = float(isinstance(tree.fuselageWithComponents, DualBatteryFuselageWithComponents))
    f["n_components"] = len(netlist.components)
    f["n_connections"] = len({frozenset(((e.from_ci, e.from_conn), (e.to_ci, e.to_conn))) for e in netlist.connections})
    for name, typ in (("n_propellers", "Propeller"), ("n_motors", "Motor"), ("n_wings", "Wing"),
                      ("n_batteries", "Battery"), ("n_servos", "Servo"), ("n_tubes", "Tube"),
                      ("n_hubs", "Hub"), ("n_flanges", "Flange")):
        f[name] = counts.get(typ, 0)


def _masses(f: dict, d: _Design) -> None:
    """Masses of the bought, tube, shell, printed and wing parts; the mass estimate; arm and wing sizes."""
    asm, mass = d.asm, d.mass
    by_kind: dict = {}
    for p in asm.parts:
        if p.mass_kg:
            by_kind[p.kind] = by_kind.get(p.kind, 0.0) + float(p.mass_kg)
    f["motor_mass_kg"] = by_kind.get("motor", 0.0)
    f["propeller_mass_kg"] = by_kind.get("propeller", 0.0)
    f["battery_mass_kg"] = by_kind.get("battery", 0.0)
    f["servo_mass_kg"] = by_kind.get("servo", 0.0)
    f["sensor_mass_kg"] = by_kind.get("sensor", 0.0)
    f["payload_mass_kg"] = by_kind.get("cargo", 0.0) + by_kind.get("cargo_case", 0.0)
    f["catalog_mass_kg"] = sum(by_kind.values())
    # the parametric parts (never a catalog mass: those are the bought kinds above)
    f["tube_mass_kg"] = mass.mass_of("tube")
    f["fuselage_mass_kg"] = mass.mass_of("fuselage")
    f["printed_mass_kg"] = mass.mass_of(*PRINTED_KINDS)
    f["wing_mass_kg"] = mass.mass_of("wing")
    f["mass_estimate_kg"] = mass.mass_kg
    fus = asm.of_kind("fuselage")
    if fus:
        dims = fus[0].dims
        f["fuselage_length_m"] = dims["length"] * 1e-3 + 2.0 * dims["vert_diameter"] * 5e-4
        f["fuselage_frontal_area_m2"] = math.pi * (dims["horz_diameter"] * 5e-4) * (dims["vert_diameter"] * 5e-4)
    else:
        f["fuselage_length_m"] = f["fuselage_frontal_area_m2"] = 0.0
    tube_len = np.array([p.dims["length"] for p in asm.of_kind("tube")]) * 1e-3
    spans, chords, areas, loads, ars = [], [], [], [], []
    for wi in asm.wings:
        span, c1, c2 = wi.span_mm * 1e-3, wi.chord1_mm * 1e-3, wi.chord2_mm * 1e-3
        area = 0.5 * (c1 + c2) * span
        spans.append(span)
        chords.append(0.5 * (c1 + c2))
        areas.append(area)
        loads.append(float(wi.load))
        ars.append(span * span / area if area > 0 else 0.0)
    f["arm_length_sum_m"] = float(tube_len.sum())
    f["arm_length_max_m"] = float(tube_len.max()) if len(tube_len) else 0.0
    f["arm_length_mean_m"] = float(tube_len.mean()) if len(tube_len) else 0.0
    f["wing_span_sum_m"] = float(sum(spans))
    f["wing_chord_sum_m"] = float(sum(chords))
    f["wing_area_m2"] = float(sum(areas))
    f["wing_load_sum_N"] = float(sum(loads))
    f["wing_aspect_ratio_mean"] = float(np.mean(ars)) if ars else 0.0


def _battery(f: dict, d: _Design) -> None:
    """Battery capacity, voltage, energy and current limits."""
    packs = [d.catalog.batteries[comp.choice] for comp in d.netlist.components if comp.type == "Battery"]
    if packs:
        b0 = packs[0]
        volt = battery_voltage_V(d.netlist, d.catalog)
        f["battery_capacity_Ah"] = b0.capacity_mAh / 1000.0
        f["battery_voltage_V"] = volt
        f["battery_energy_Wh"] = volt * b0.capacity_mAh / 1000.0
        f["battery_energy_total_Wh"] = sum(b.voltage_V * b.capacity_mAh / 1000.0 for b in packs)
        f["battery_cont_current_A"] = b0.continuous_current_A
        f["battery_peak_current_A"] = b0.peak_discharge_rate_C * b0.capacity_mAh / 1000.0
        f["battery_cells_series"] = b0.cells_series
    else:
        volt = 0.0
        for k in ("battery_capacity_Ah", "battery_voltage_V", "battery_energy_Wh", "battery_energy_total_Wh",
                  "battery_cont_current_A", "battery_peak_current_A", "battery_cells_series"):
            f[k] = 0.0


def _motors_and_propellers(f: dict, d: _Design) -> None:
    """Motor ratings and propeller sizes, summed or averaged over the design."""
    catalog, comps = d.catalog, d.netlist.components
    motors = [catalog.motors[comp.choice] for comp in comps if comp.type == "Motor"]
    props = [catalog.propellers[comp.choice] for comp in comps if comp.type == "Propeller"]
    f["motor_max_power_W"] = sum(m.max_power_W for m in motors)
    f["motor_max_current_A"] = sum(m.max_current_A for m in motors)
    f["motor_kv_mean_rpm_per_V"] = float(np.mean([m.kv_rpm_per_V for m in motors])) if motors else 0.0
    f["motor_resistance_mean_ohm"] = float(np.mean([m.resistance_ohm for m in motors])) if motors else 0.0
    cells = f["battery_cells_series"]
    f["n_motor_cell_mismatch"] = sum(1 for m in motors if not m.min_cells <= cells <= m.max_cells)
    diam = np.array([p.diameter_m for p in props])
    f["prop_diameter_mean_m"] = float(diam.mean()) if props else 0.0
    f["prop_diameter_max_m"] = float(diam.max()) if props else 0.0
    f["prop_pitch_mean_m"] = float(np.mean([p.pitch_m for p in props])) if props else 0.0
    f["prop_disc_area_m2"] = float(np.sum(math.pi / 4.0 * diam**2))


def _propulsion(f: dict, d: _Design) -> None:
    """Rotor orientations and the screen's static thrust, current and level hover."""
    up, weight, mass = d.up, d.mass.mass_kg * FDM_SETTINGS.gravity, d.mass.mass_kg
    static, hover = d.screen.static, d.screen.level_hover
    cont = f["battery_cont_current_A"]
    f["n_props_up"] = int(np.count_nonzero(up >= _UP_COS))
    f["n_props_horizontal"] = int(np.count_nonzero(np.abs(up) <= math.sin(math.radians(30.0))))
    f["static_thrust_N"] = static.thrust_N
    f["static_thrust_up_N"] = static.thrust_up_N
    f["static_thrust_horizontal_N"] = static.thrust_horizontal_N
    f["thrust_to_weight"] = static.thrust_up_N / weight if weight > 0 else 0.0
    f["static_battery_current_A"] = static.battery_current_A
    f["static_power_W"] = static.power_W
    f["static_current_ratio"] = static.battery_current_A / cont if cont > 0 else 0.0
    f["motor_current_ratio_max"] = static.motor_current_ratio_max
    f["power_to_weight_W_per_kg"] = f["motor_max_power_W"] / mass if mass > 0 else 0.0
    up_disc = float(np.sum(math.pi / 4.0 * np.array([pu.diameter_mm * 1e-3 for pu in d.asm.propulsors]) ** 2
                           * (up >= _UP_COS)))
    f["disc_loading_N_per_m2"] = weight / up_disc if up_disc > 0 else 0.0
    f["hover_thrust_fraction"] = hover.thrust_fraction
    f["hover_battery_current_A"] = hover.battery_current_A
    f["hover_power_W"] = hover.power_W
    f["hover_time_estimate_s"] = hover.time_s
    f["hover_current_ratio"] = hover.battery_current_A / cont if cont > 0 else 0.0
    f["energy_per_mass_Wh_per_kg"] = f["battery_energy_Wh"] / mass if mass > 0 else 0.0


def _layout(f: dict, d: _Design) -> None:
    """Extent of the parts and propeller discs, and the mean rotor distance from the axis."""
    origins = np.array([p.frame.origin for p in d.asm.parts], dtype=float) * 1e-3
    lo, hi = origins.min(axis=0), origins.max(axis=0)
    for cen, ax, r in zip(d.centres, d.eff, d.radii):
        dlo, dhi = _disc_box(cen, ax, r)
        lo, hi = np.minimum(lo, dlo), np.maximum(hi, dhi)
    f["extent_x_m"], f["extent_y_m"], f["extent_z_m"] = (float(v) for v in hi - lo)
    f["prop_radius_mean_m"] = float(np.mean(np.hypot(d.centres[:, 0], d.centres[:, 1]))) if len(d.radii) else 0.0


def _cg_inertia_drag(f: dict, d: _Design) -> None:
    """The estimate's point-mass inertia, body drag areas and centre, and the CG's offset from the thrust centre."""
    cg = d.mass.cg_m
    f["inertia_xx_kg_m2"], f["inertia_yy_kg_m2"], f["inertia_zz_kg_m2"] = (float(v) for v in
                                                                           np.diag(d.mass.inertia_kg_m2))
    f["body_drag_area_x_m2"], f["body_drag_area_y_m2"], f["body_drag_area_z_m2"] = (d.drag.X_fuseuu, d.drag.Y_fusevv,
                                                                                     d.drag.Z_fuseww)
    f["drag_centre_dx_m"], f["drag_centre_dz_m"] = float(d.drag.center_m[0] - cg[0]), float(d.drag.center_m[2] - cg[2])
    f["cg_thrust_offset_m"] = d.screen.static.cg_thrust_offset_m


def _interference_proxies(f: dict, d: _Design) -> None:
    """Propeller discs meeting each other, the fuselage, the wings and the arm tubes (box and disc tests)."""
    centres, eff, radii, n_pu, fus = d.centres, d.eff, d.radii, len(d.radii), d.asm.of_kind("fuselage")
    hubs = np.array([d.catalog.propellers[pu.propeller_choice].hub_thickness_m for pu in d.asm.propulsors],
                    dtype=float)
    overlaps, clearance = 0, NO_NEIGHBOUR_M
    for i in range(n_pu):
        for j in range(i + 1, n_pu):
            gap = la.norm(centres[j] - centres[i]) - radii[i] - radii[j]
            clearance = min(clearance, gap)
            if gap < 0 and _discs_intersect(centres[i], eff[i], radii[i], centres[j], eff[j], radii[j],
                                            0.5 * (hubs[i] + hubs[j])):
                overlaps += 1
    f["n_prop_overlaps"] = overlaps
    f["min_prop_clearance_m"] = float(clearance)
    boxes = [_disc_box(cen, ax, r) for cen, ax, r in zip(centres, eff, radii)]
    n_fus = 0
    if fus:
        dims = fus[0].dims
        o = fus[0].frame.origin * 1e-3
        half = np.array([dims["length"] / 2 + dims["vert_diameter"] / 2, dims["horz_diameter"] / 2,
                         dims["vert_diameter"] / 2]) * 1e-3
        n_fus = sum(_boxes_meet(blo, bhi, o - half, o + half) for blo, bhi in boxes)
    f["n_prop_fuselage_overlaps"] = n_fus
    n_wing = 0
    for wi in d.asm.wings:
        cmax = max(wi.chord1_mm, wi.chord2_mm) * 1e-3
        t = (int(wi.naca[-2:]) / 100.0 if wi.naca[-2:].isdigit() else 0.12) * cmax
        pos = np.asarray(wi.position_mm) * 1e-3
        corners = np.array([pos + s * 0.5 * wi.span_mm * 1e-3 * np.asarray(wi.span_axis)
                            + q * cmax * np.asarray(wi.chord_axis) + h * 0.5 * t * np.asarray(wi.normal)
                            for s in (-1, 1) for q in (-0.25, 0.75) for h in (-1, 1)])
        wlo, whi = corners.min(axis=0), corners.max(axis=0)
        n_wing += sum(_boxes_meet(blo, bhi, wlo, whi) for blo, bhi in boxes)
    f["n_prop_wing_overlaps"] = n_wing
    tubes = d.asm.of_kind("tube")
    if tubes and n_pu:
        p0 = np.array([p.frame.origin for p in tubes], dtype=float) * 1e-3
        tube_len = np.array([p.dims["length"] for p in tubes]) * 1e-3
        p1 = p0 + tube_len[:, None] * np.array([p.frame.z for p in tubes], dtype=float)
        f["n_prop_tube_hits"] = _tube_hits(centres, eff, radii, p0, p1)
    else:
        f["n_prop_tube_hits"] = 0


def _part_overlaps(f: dict, d: _Design) -> None:
    """The deepest penetration and the number of overlapping pairs per (class, class) group of parts not meant
    to touch (:func:`aircraftverse.geometry.overlaps.pair_overlaps`)."""
    depth = {g: -OVERLAP_FLOOR_M for g in OVERLAP_GROUPS}
    count = dict.fromkeys(OVERLAP_GROUPS, 0)
    order = {c: i for i, c in enumerate(dict.fromkeys(a for a, _b in OVERLAP_GROUPS))}
    for o in pair_overlaps(d.asm):
        g = tuple(sorted((OVERLAP_CLASSES[o.kind1], OVERLAP_CLASSES[o.kind2]), key=order.__getitem__))
        depth[g] = max(depth[g], o.depth_mm * 1e-3)
        count[g] += o.depth_mm > 0
    for a, b in OVERLAP_GROUPS:
        f[f"overlap_{a}_{b}_depth_m"] = depth[(a, b)]
        f[f"overlap_{a}_{b}_n"] = count[(a, b)]
    f["overlap_n"] = sum(count.values())
    f["overlap_depth_max_m"] = max(depth.values())


def _physics(f: dict, d: _Design) -> None:
    """The screen's hover LPs, forward-flight estimate and trim LPs (about the CG estimate)."""
    h, ff, t = d.screen.hover, d.screen.forward, d.screen.trim
    f["hover_margin"], f["hover_margin_exact"], f["hover_margin_free"] = h.margin, h.margin_exact, h.margin_free
    f["hover_moment_slack"] = h.moment_slack
    for deg, margin in zip(HOVER_PITCHES_DEG, h.margin_pitched):
        f[f"hover_margin_pitched_{int(deg)}"] = margin
    for name in ("power_W", "current_A", "time_s", "motor_ratio_max", "battery_ratio"):
        f[f"hover_alloc_{name}"] = getattr(h, f"alloc_{name}")
    for name in ("drag_area_m2", "max_speed_m_s", "max_distance_m", "speed_at_max_distance_m_s", "power_at_10_m_s_W"):
        f[f"ff_{name}"] = getattr(ff, name)
    for v in TRIM_MARGIN_SPEEDS:
        f[f"trim_margin_v{int(v)}"] = t.margin_by_speed[SCREEN_SPEEDS.index(v)]
    for v in TRIM_FDM_SPEEDS:
        f[f"trim_fdm_margin_v{int(v)}"] = t.fdm_margin_by_speed[SCREEN_SPEEDS.index(v)]
    for name in _TRIM_SCALARS:
        f[f"trim_{name}"] = getattr(t, name)


#: the :class:`~aircraftverse.physics.screen.TrimScreen` fields that are columns as they are (``trim_<field>``)
_TRIM_SCALARS = tuple(n[len("trim_"):] for n in FEATURE_NAMES if n.startswith("trim_")
                      and not n.startswith(("trim_margin_v", "trim_fdm_margin_v")))


def design_features(tree: DesignTree, netlist=None, catalog=None, *, assembly=None) -> DesignFeatures:
    """The features of one design as a :class:`DesignFeatures` record (see :func:`features`)."""
    values = features(tree, netlist, catalog, assembly=assembly)
    values.setflags(write=False)
    return DesignFeatures(tree.name, values)


def feature_matrix(designs: Iterable, catalog=None, progress=None) -> np.ndarray:
    """Stack the features of many designs.

    Parameters
    ----------
    designs
        ``(tree, netlist)`` pairs (a netlist may be None: compiled from the tree).
    catalog
        The catalog; default ``Catalog.load()``.
    progress
        Optional callable, called with 1 after each design.

    Returns
    -------
    (n, F) float64 ndarray
        Row i = :func:`features` of design i (the rotor tables of the whole batch are computed first, in a
        few batched calls: the same rows as one design at a time).
    """
    from ..design.compile import compile_netlist
    from ..geometry.placement import place

    if catalog is None:
        from ..catalog import Catalog

        catalog = Catalog.load()
    full = []
    for tree, netlist in designs:
        netlist = netlist if netlist is not None else compile_netlist(tree, catalog)
        full.append((tree, netlist, place(netlist, catalog)))
    prefetch_rotor_tables([(netlist, asm) for _tree, netlist, asm in full], catalog)
    rows = []
    for tree, netlist, asm in full:
        rows.append(features(tree, netlist, catalog, assembly=asm))
        if progress is not None:
            progress(1)
    return np.array(rows, dtype=np.float64).reshape(len(rows), len(FEATURE_NAMES))


def read_features(paths: Iterable, catalog=None) -> np.ndarray:
    """Features of design folders (or tree/sequence files), read with :mod:`aircraftverse.design.load`.

    A folder's ``design_low_level.json`` is used when present, else the netlist is compiled.

    Returns
    -------
    (n, F) float64 ndarray
        One row per path, in the given order.
    """
    from ..design.load import read_tree

    pairs = []
    for path in paths:
        path = Path(path)
        pairs.append((read_tree(path), stored_netlist(path)))
    return feature_matrix(pairs, catalog)


def prefetch_rotor_tables(designs, catalog) -> None:
    """Compute the rotor tables (:mod:`aircraftverse.physics.rotor_tables`) of many ``(netlist, assembly)``
    designs in a few batched calls before their features (the same tables as computed one design at a time)."""
    from ..physics.screen import prefetch_rotor_tables as prefetch

    wanted = []
    for netlist, asm in designs:
        volt = battery_voltage_V(netlist, catalog)
        wanted += [(rotor, volt) for rotor in propeller_models(asm, catalog)]
    prefetch(wanted)


def stored_netlist(path):
    """The ``design_low_level.json`` netlist of a design folder, or None (then the tree is compiled)."""
    from ..design.load import LOW_LEVEL, read_netlist

    path = Path(path)
    return read_netlist(path / LOW_LEVEL) if path.is_dir() and (path / LOW_LEVEL).is_file() else None
