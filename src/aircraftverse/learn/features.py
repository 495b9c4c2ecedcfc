"""Tabular design features for classical surrogates (gradient boosting): a fixed, documented vector.

:func:`features` turns a design (tree + netlist + catalog) into a float64 vector whose columns are
:data:`FEATURE_NAMES` (units in :data:`FEATURE_UNITS`). It uses the part placement
(:func:`aircraftverse.geometry.placement.place`, a few ms) and closed-form estimates only — no
solids, meshes, mass-properties or flight-dynamics stage — so it costs a few milliseconds per
design on one core. All values are finite; SI units unless the name says otherwise.

Approximations (documented so that nobody mistakes them for the pipeline's labels):

* ``catalog_mass_kg`` sums the catalog masses of the bought parts as placed (motors, propellers,
  batteries, servos, sensors, cargo and cargo case). ``mass_estimate_kg`` adds closed-form tube,
  fuselage-shell (cut flat, with its floor) and wing masses, the printed hubs and flanges (density x
  the volume of their shapes) and the lumped fixed mass, with the geometry stage's material constants
  (:data:`MATERIALS`): within ≈ 0.2 % of the stage's mass. The CG puts every part at the centroid of
  its shape (closed form for boxes, discs, motors, hubs and the fuselage; the few flange and cargo-case
  shapes meshed once each), so a design's row never depends on the designs computed before it.
* Body drag: per-axis drag areas from the free-stream Cd·A of the primitives of
  :mod:`aircraftverse.geometry.drag` (its own formulas, without the costly shielding), combined per part
  group with coefficients fitted to the stage's shielded areas, acting at the free Cd·A-weighted centre of
  the primitives, wings included (as the stage weighs them).
* The motor limits are the FDM's warnings: current ≤ MAX_CURRENT and current × battery voltage ≤
  MAX_POWER.
* Static propulsion: each motor at full throttle (ESC output = battery voltage, the mean of the
  packs) on the propeller's J = 0 table row (APC PER3 tables with the FDM's Ct×0.9, Cp×1.1),
  steady speed from the torque balance ``Kt(I − I0) = Cp·ρ·D⁵·ω²/(2π)³`` with
  ``I = (V − ω/Kv)/R``, thrust ``Ct·ρ·n²·D⁴``. The "up" component of a thrust axis is
  ``−z`` of ``axis·Direction·Prop_type`` (CAD frame, z down), as the FDM model uses it.
* Hover: every upward propeller gives the same fraction λ of its static thrust, with
  ``λ = m·g / Σ T_max·up``; speed from ``Ct``, motor current ``Q/Kt + I0``, battery current
  ``Σ I/η_ESC`` and time ``0.8 · capacity / current`` as the FDM counts it (one pack's capacity).
  λ > 1 means no static hover (hover time 0).
* Interference proxies: pairs of propeller discs that intersect (thin discs; parallel discs within
  half their hub thicknesses), discs whose bounding box meets the fuselage's or a wing's, and tube
  segments that pierce a propeller disc.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np

from .. import _linalg as la

from ..catalog import FDM_CP_SCALE, FDM_CT_SCALE
from ..errors import GeometryBuildError
from ..geometry.massprops import DEFAULT_MATERIALS as _GEOMETRY_MATERIALS
from ..geometry.massprops import mesh_mass_properties
from ..geometry.constants import HUB_CONNECTOR_RADIUS
from ..geometry.drag import free_drag
from ..geometry.partshape import (HUB_SLEEVE_LENGTH, HUB_SLEEVE_OD, MOTOR_BODY_DIAMETER_SHARE, MOTOR_CAN_MIN_SHARE,
                                  MOTOR_SHAFT_MIN_LENGTH, MOTOR_SHAFT_START, Box, Cylinder, capsule_below,
                                  hub_directions, shape_key)
from ..geometry.partshape import describe as describe_shape
from ..geometry.partshape import fuselage as fuselage_shape
from ..geometry.partshape import fuselage_centroid_mm
from ..geometry.shapes import local_manifold, manifold_arrays
from ..physics.constants import DEFAULT_SETTINGS as FDM_SETTINGS
from ..physics.designs import battery_voltage_V
from ._atspeed import rotor_tables
from ._lp import margin_lp, margin_lps
from ._roots import MAX_ROOT_VARIABLES, trim_roots
from .feature_columns import (BASIC_FEATURES, FEATURE_NAMES, FEATURE_UNITS, FEATURES,  # noqa: F401 (re-exported)
                              PHYSICS_FEATURES)
from .feature_columns import TRIM_FDM_SPEEDS as _TRIM_FDM_SPEEDS
from .feature_columns import TRIM_MARGIN_SPEEDS as _TRIM_MARGIN_SPEEDS
from ..design.nodes import HUB_TYPES, DesignTree, DualBatteryFuselageWithComponents, iter_segments

__all__ = [
    "FEATURES",
    "FEATURE_NAMES",
    "FEATURE_UNITS",
    "MATERIALS",
    "NO_HOVER_FRACTION",
    "NO_NEIGHBOUR_M",
    "PROPULSION",
    "DesignFeatures",
    "design_features",
    "feature_matrix",
    "features",
    "read_features",
]


@dataclass(frozen=True)
class Materials:
    """Material constants of the closed-form mass estimate, in SI units.

    Taken from the geometry stage's :data:`aircraftverse.geometry.massprops.DEFAULT_MATERIALS`
    (kg/mm^3 there).

    Attributes
    ----------
    tube_density_kg_m3
        Carbon-fibre tube [kg/m^3].
    fuselage_density_kg_m3
        Capsule fuselage shell [kg/m^3].
    printed_density_kg_m3
        3-D printed hubs and flanges [kg/m^3].
    wing_density_kg_m3
        Effective wing solid [kg/m^3].
    fixed_mass_kg
        Mass in every design not in any catalog figure (ESC, wiring) [kg].
    """

    tube_density_kg_m3: float = _GEOMETRY_MATERIALS.tube_density * 1e9
    fuselage_density_kg_m3: float = _GEOMETRY_MATERIALS.fuselage_density * 1e9
    printed_density_kg_m3: float = _GEOMETRY_MATERIALS.printed_density * 1e9
    wing_density_kg_m3: float = _GEOMETRY_MATERIALS.wing_density * 1e9
    fixed_mass_kg: float = _GEOMETRY_MATERIALS.fixed_mass_kg


@dataclass(frozen=True)
class Propulsion:
    """Constants of the static propulsion estimate: the flight-dynamics model's
    (:data:`aircraftverse.physics.constants.DEFAULT_SETTINGS`) plus the estimate's own grid.

    Attributes
    ----------
    gravity
        g as the FDM uses it [m/s^2].
    air_density
        ρ [kg/m^3].
    esc_efficiency
        Battery current = motor current / efficiency [-].
    usable_capacity_fraction
        Fraction of the capacity counted for the hover time [-].
    ct_scale, cp_scale
        Factors on the propeller tables (:data:`aircraftverse.catalog.FDM_CT_SCALE`, ``FDM_CP_SCALE``) [-].
    n_speeds
        Shaft-speed grid points between 0 and the no-load speed [-].
    """

    gravity: float = FDM_SETTINGS.gravity
    air_density: float = FDM_SETTINGS.air_density
    esc_efficiency: float = FDM_SETTINGS.esc_efficiency
    usable_capacity_fraction: float = FDM_SETTINGS.usable_capacity_fraction
    ct_scale: float = FDM_CT_SCALE
    cp_scale: float = FDM_CP_SCALE
    n_speeds: int = 256


MATERIALS = Materials()
PROPULSION = Propulsion()
#: ``min_prop_clearance_m`` of a design with fewer than two propellers [m].
NO_NEIGHBOUR_M = 10.0
#: ``hover_thrust_fraction`` cap, and its value without upward thrust [-].
NO_HOVER_FRACTION = 1000.0
#: ``hover_moment_slack`` of a design whose rotors cannot hold its weight even with free moments
NO_BALANCE_SLACK = 1000.0
_UP_COS = math.cos(math.radians(30.0))
_NACA_AREA = 0.685  # cross-section area of a NACA 4-digit section / (t·c²) [-]

#: (name, unit, description) of every column, in column order.
#: the trim LP's grid: forward speeds [m/s] and body pitch angles [deg] (negative = nose down)
_TRIM_SPEEDS = (0.0, 2.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0, 50.0)
_TRIM_PITCHES_DEG = tuple(float(d) for d in range(-90, 91, 10))
#: each LP may move the pitch by up to half the grid step (gravity linearised in the pitch) [deg]
_TRIM_PITCH_HALF_STEP_DEG = 5.0
#: pitch offsets [deg] of the finer search around each speed's best grid pitch (designs with wings), and the
#: half-width of each of its LPs' pitch intervals [deg]
_TRIM_REFINE_OFFSETS_DEG = (-7.5, -5.0, -2.5, 0.0, 2.5, 5.0, 7.5)
_TRIM_REFINE_HALF_STEP_DEG = 1.25
#: the finer search is made at the speeds whose grid margin is at least this [-]
_TRIM_REFINE_FROM = 0.5
#: body rolls [deg] searched for the rotors' strongest lift direction (the turn's trim has its roll free within
#: ±90°), and the share of thrust it must add over level flight to get LPs of its own
_ROLL_SEARCH_DEG = tuple(float(d) for d in range(-90, 91, 10))
_ROLL_GAIN = 1.1
#: every forward-speed LP may move the body roll by this much either way about its centre (the coordinated
#: bank, or a rolled LP's roll kept within the FDM's ±90°): the turn passes trim with the roll free [deg]
_ROLL_HALF_STEP_DEG = 10.0
#: the rolled LPs' pitch grid [deg] and the pitch half-step of each [deg]
_ROLL_PITCHES_DEG = tuple(float(d) for d in range(-80, 81, 20))
_ROLL_PITCH_HALF_STEP_DEG = 10.0
#: the looser tolerance of the near-FDM trim features [multiple of the FDM's] [-]
_FDM_TOL_NEAR = 10.0
#: the turn whose trims the labels' Max_Distance / Max_Speed come from (fdm-spec: the last sweep wins; signed:
#: negative is a left turn) [m]
_TURN_RADIUS_M = FDM_SETTINGS.turn_radii_m[-1]
#: the loose trim margin from which a speed's best LP is also solved for a root with the tabulated torque
_ROOT_FROM_MARGIN = 0.5


_HUB_CODES = {name: i for i, name in enumerate(HUB_TYPES)}
#: the part kinds whose free-stream Cd·A (geometry.drag.free_drag) are the drag-area model's terms
DRAG_AREA_GROUPS: dict = {"tube": ("tube",), "motor": ("motor",), "flange": ("side_flange", "axial_flange"),
                          "fuselage": ("fuselage",)}
#: body drag area [m^2] per unit free Cd·A of each group and the constant (cargo case and shielding), rows
#: x, y, z: least squares against the geometry stage's shielded areas (tools/fit_drag_areas.py, 2,400 training
#: designs of the 20,000-design dataset)
_DRAG_AREA_COEF = np.array([[0.909, 0.5536, 0.698, 0.4247, 0.0369],
                            [0.723, 0.3829, 1.0902, 0.9155, 0.0331],
                            [0.8989, 0.791, 0.3388, 0.7321, 0.018]])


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


# --------------------------------------------------------------------------- propulsion


@dataclass(frozen=True)
class _Static:
    """One motor + propeller at one battery voltage: full-throttle point and the (ω, T, P) curve."""

    omega: np.ndarray      # (n,) shaft speeds 0…ω_max [rad/s]
    thrust: np.ndarray     # (n,) static thrust [N]
    power: np.ndarray      # (n,) shaft power [W]
    thrust_max_N: float
    current_max_A: float   # motor current at full throttle [A]


@lru_cache(maxsize=4096)
def _static(catalog, motor: str, prop: str, voltage_V: float) -> _Static:
    """Full-throttle static operating point and thrust curve of a (motor, propeller) pair."""
    c = PROPULSION
    m = catalog.motors[motor]
    p = catalog.propellers[prop]
    kv, kt, r, i0 = m.kv_rad_s_per_V, m.kt_Nm_per_A, max(m.resistance_ohm, 1e-9), m.idle_current_A
    d = p.diameter_m
    w_nl = max(kv * (voltage_V - r * i0), 1e-6)
    w = np.linspace(0.0, w_nl, c.n_speeds)
    cp = np.maximum(np.asarray(p.table.cp_at(0.0, w)) * c.cp_scale, 0.0)
    n = w / (2.0 * math.pi)
    load = cp * c.air_density * d**5 * n**2 / (2.0 * math.pi)     # Q = P/ω [N*m]
    drive = kt / r * (voltage_V - w / kv - r * i0)                 # Kt (I − I0) [N*m]
    f = drive - load
    k = int(np.argmax(f < 0)) if np.any(f < 0) else len(w) - 1
    if k == 0:
        w_max = 0.0
    else:
        w_max = float(w[k - 1] + (w[k] - w[k - 1]) * f[k - 1] / (f[k - 1] - f[k])) if f[k] < 0 else float(w[k])
    grid = np.linspace(0.0, w_max, c.n_speeds)
    ct_g = np.maximum(np.asarray(p.table.ct_at(0.0, grid)) * c.ct_scale, 0.0)
    cp_g = np.maximum(np.asarray(p.table.cp_at(0.0, grid)) * c.cp_scale, 0.0)
    ng = grid / (2.0 * math.pi)
    thrust = ct_g * c.air_density * ng**2 * d**4
    power = cp_g * c.air_density * ng**3 * d**5
    thrust = np.maximum.accumulate(thrust)  # monotone for the hover inversion
    current = max((voltage_V - w_max / kv) / r, i0)
    for a in (grid, thrust, power):
        a.setflags(write=False)
    return _Static(grid, thrust, power, float(thrust[-1]), float(current))


def _hover_point(s: _Static, thrust_N: float, motor) -> tuple[float, float]:
    """(motor current [A], electrical power [W]) of one propeller giving ``thrust_N`` statically."""
    if s.thrust_max_N <= 0.0:
        return motor.idle_current_A, 0.0
    w = float(np.interp(thrust_N, s.thrust, s.omega))
    power = float(np.interp(w, s.omega, s.power))
    torque = power / w if w > 0 else 0.0
    current = torque / motor.kt_Nm_per_A + motor.idle_current_A
    v_m = w / motor.kv_rad_s_per_V + current * motor.resistance_ohm
    return current, v_m * current


# --------------------------------------------------------------------------- geometry helpers

#: part kinds whose mass sits at the centroid of their shape (geometry.shapes), not at the part origin
_SHAPED_KINDS = frozenset({"motor", "propeller", "battery", "sensor", "servo", "cargo_case", "cargo", "side_flange",
                           "axial_flange", "hub"})
#: 3-D printed kinds: density x the volume of their shape, as the geometry stage weighs them
_PRINTED_KINDS = frozenset({"hub", "side_flange", "axial_flange"})
#: wing centroid behind the quarter-chord point of the mean section [share of the mean chord]
_WING_CENTROID_AFT = 0.17
_LOCAL_SHAPES: dict = {}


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


#: volume of the geometry stage's faceted fuselage mesh / that of the smooth shape (1.4-2.3 % less; fitted) [-]
_FUSELAGE_MESH_FACTOR = 0.981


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


def drag_area_terms(free) -> np.ndarray:
    """(3, groups + 1) terms of the drag-area model: each :data:`DRAG_AREA_GROUPS` group's free Cd·A per wind
    case and a constant 1 (``free``: a :class:`aircraftverse.geometry.drag.FreeDrag`)."""
    out = np.ones((3, len(DRAG_AREA_GROUPS) + 1))
    for g, kinds in enumerate(DRAG_AREA_GROUPS.values()):
        out[:, g] = sum((free.cda_by_kind_m2.get(k, np.zeros(3)) for k in kinds), np.zeros(3))
    return out


def _body_drag(asm, cg) -> tuple[np.ndarray, np.ndarray]:
    """(drag areas along x, y, z [m^2], drag centre [m]) after geometry.drag's model, without its shielding.

    The areas combine the primitives' free-stream Cd·A per part group (:data:`_DRAG_AREA_COEF`: the
    shielding and the constant parts are in the coefficients); the centre is the free Cd·A-weighted centre
    of the primitives, wings included, as the stage weighs its shielded ones (median error about 5 mm).
    """
    free = free_drag(asm)
    areas = np.maximum(np.einsum("cg,cg->c", _DRAG_AREA_COEF, drag_area_terms(free)), 0.0)
    centre = free.center_m if np.any(free.center_m) else np.asarray(cg, dtype=float)
    return areas, centre


def _fdm_tolerances(mass, inertia) -> np.ndarray:
    """The FDM's trim tolerance as LP residuals: every body acceleration within 0.01 → force [N], moment [N m]."""
    acc = FDM_SETTINGS.acceleration_tolerance
    return np.r_[acc * mass * np.ones(3), acc * np.maximum(np.asarray(inertia, dtype=float), 1e-4)]


# --------------------------------------------------------------------------- main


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


@dataclass
class _Design:
    """What the feature sections share: the design and its placed parts, then the figures each section hands on
    (in section order: masses, battery, static propulsion, layout, CG)."""

    tree: DesignTree
    netlist: object
    catalog: object
    asm: object
    # _masses
    tubes: list = field(default_factory=list)
    tube_len: np.ndarray = None          # [m]
    fus: list = field(default_factory=list)
    fus_mass: float = 0.0                # [kg]
    printed: list = field(default_factory=list)
    printed_masses: list = field(default_factory=list)  # [kg]
    wing_masses: list = field(default_factory=list)     # [kg]
    mass: float = 0.0                    # the mass estimate [kg]
    weight: float = 0.0                  # [N]
    # _battery
    volt: float = 0.0                    # [V]
    # _static_propulsion
    pus: list = field(default_factory=list)
    centres: np.ndarray = None           # rotor centres (n, 3) [m]
    eff: np.ndarray = None               # unit thrust directions (n, 3)
    up: np.ndarray = None                # their upward components (n,)
    statics: list = field(default_factory=list)
    t_max: np.ndarray = None             # static thrust (n,) [N]
    # _layout
    radii: np.ndarray = None             # propeller radii (n,) [m]
    # _cg_inertia_drag
    cg: np.ndarray = None                # [m]
    inertia: np.ndarray = None           # (Ixx, Iyy, Izz) of point masses [kg m^2]
    drag_areas: np.ndarray = None        # [m^2]
    drag_centre: np.ndarray = None       # [m]


def _compute(tree, netlist, catalog, asm) -> dict:
    """The feature dict (name → float) of one design."""
    d = _Design(tree, netlist, catalog, asm)
    f: dict = {}
    _topology(f, d)
    _masses(f, d)
    _battery(f, d)
    _motors_and_propellers(f, d)
    _static_propulsion(f, d)
    _layout(f, d)
    _cg_inertia_drag(f, d)
    _interference_proxies(f, d)
    _physics(f, d)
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
    asm, catalog, mat = d.asm, d.catalog, MATERIALS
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

    d.tubes = tubes = asm.of_kind("tube")
    d.tube_len = tube_len = np.array([p.dims["length"] for p in tubes]) * 1e-3
    f["tube_mass_kg"] = float(tube_len.sum()) * catalog.tube.wall_area_m2 * mat.tube_density_kg_m3
    d.fus = fus = asm.of_kind("fuselage")
    fus_mass = 0.0
    if fus:
        dims = fus[0].dims
        length, a, b = dims["length"] * 1e-3, dims["horz_diameter"] * 5e-4, dims["vert_diameter"] * 5e-4
        fus_mass = _fuselage_volume_m3(dims) * mat.fuselage_density_kg_m3
        f["fuselage_length_m"] = length + 2.0 * b
        f["fuselage_frontal_area_m2"] = math.pi * a * b
    else:
        f["fuselage_length_m"] = f["fuselage_frontal_area_m2"] = 0.0
    d.fus_mass = f["fuselage_mass_kg"] = fus_mass
    d.printed = [p for p in asm.parts if p.kind in _PRINTED_KINDS]
    d.printed_masses = [_local_shape(p)[0] * 1e-9 * mat.printed_density_kg_m3 for p in d.printed]
    f["printed_mass_kg"] = float(sum(d.printed_masses))
    d.wing_masses = wing_masses = []
    spans, chords, areas, loads, ars = [], [], [], [], []
    for wi in asm.wings:
        span, c1, c2 = wi.span_mm * 1e-3, wi.chord1_mm * 1e-3, wi.chord2_mm * 1e-3
        t = int(wi.naca[-2:]) / 100.0 if wi.naca[-2:].isdigit() else 0.12
        wing_masses.append(_NACA_AREA * t * span * (c1 * c1 + c1 * c2 + c2 * c2) / 3.0 * mat.wing_density_kg_m3)
        area = 0.5 * (c1 + c2) * span
        spans.append(span)
        chords.append(0.5 * (c1 + c2))
        areas.append(area)
        loads.append(float(wi.load))
        ars.append(span * span / area if area > 0 else 0.0)
    f["wing_mass_kg"] = float(sum(wing_masses))
    f["mass_estimate_kg"] = (f["catalog_mass_kg"] + f["tube_mass_kg"] + fus_mass + f["wing_mass_kg"]
                             + f["printed_mass_kg"] + mat.fixed_mass_kg)
    d.mass = f["mass_estimate_kg"]
    d.weight = d.mass * PROPULSION.gravity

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
    d.volt = volt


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


def _static_propulsion(f: dict, d: _Design) -> None:
    """Rotor axes, static thrust and current from the propeller tables, and the level-hover estimate."""
    catalog, c, volt, weight, mass = d.catalog, PROPULSION, d.volt, d.weight, d.mass
    cont = f["battery_cont_current_A"]
    d.pus = pus = d.asm.propulsors
    n_pu = len(pus)
    d.centres = np.array([pu.position_mm for pu in pus], dtype=float).reshape(n_pu, 3) * 1e-3
    raw_axes = np.array([pu.thrust_axis for pu in pus], dtype=float).reshape(n_pu, 3)
    sign = np.array([pu.direction * pu.prop_type for pu in pus], dtype=float)
    eff = raw_axes * sign[:, None]
    eff /= np.maximum(np.linalg.norm(eff, axis=1, keepdims=True), 1e-12)
    d.eff = eff
    d.up = up = -eff[:, 2]
    up[np.abs(up) < 1e-9] = 0.0  # rounding noise of horizontal axes
    horiz = np.sqrt(np.clip(1.0 - up**2, 0.0, 1.0))
    f["n_props_up"] = int(np.count_nonzero(up >= _UP_COS))
    f["n_props_horizontal"] = int(np.count_nonzero(np.abs(up) <= math.sin(math.radians(30.0))))
    d.statics = statics = [_static(catalog, pu.motor_choice, pu.propeller_choice, volt) if volt > 0 else None
                           for pu in pus]
    d.t_max = t_max = np.array([s.thrust_max_N if s else 0.0 for s in statics])
    i_max = np.array([s.current_max_A if s else 0.0 for s in statics])
    f["static_thrust_N"] = float(t_max.sum())
    thrust_up = float(np.sum(t_max * np.clip(up, 0.0, None)))
    f["static_thrust_up_N"] = thrust_up
    f["static_thrust_horizontal_N"] = float(np.sum(t_max * horiz))
    f["thrust_to_weight"] = thrust_up / weight if weight > 0 else 0.0
    i_batt = float(i_max.sum()) / c.esc_efficiency
    f["static_battery_current_A"] = i_batt
    f["static_power_W"] = volt * i_batt
    f["static_current_ratio"] = i_batt / cont if cont > 0 else 0.0
    ratios = [i / catalog.motors[pu.motor_choice].max_current_A for i, pu in zip(i_max, pus)
              if catalog.motors[pu.motor_choice].max_current_A > 0]
    f["motor_current_ratio_max"] = float(max(ratios, default=0.0))
    f["power_to_weight_W_per_kg"] = f["motor_max_power_W"] / mass if mass > 0 else 0.0
    up_disc = float(np.sum(math.pi / 4.0 * np.array([pu.diameter_mm * 1e-3 for pu in pus]) ** 2 * (up >= _UP_COS)))
    f["disc_loading_N_per_m2"] = weight / up_disc if up_disc > 0 else 0.0

    lam = weight / thrust_up if thrust_up > 0 else 0.0
    f["hover_thrust_fraction"] = min(lam, NO_HOVER_FRACTION) if thrust_up > 0 else NO_HOVER_FRACTION
    if thrust_up > 0 and lam <= 1.0:
        cur = pw = 0.0
        for s, pu, u in zip(statics, pus, up):
            if u > 0 and s is not None:
                i_m, p_m = _hover_point(s, lam * s.thrust_max_N, catalog.motors[pu.motor_choice])
                cur += i_m
                pw += p_m
        hover_i = cur / c.esc_efficiency
        f["hover_battery_current_A"] = hover_i
        f["hover_power_W"] = pw / c.esc_efficiency
        f["hover_time_estimate_s"] = (c.usable_capacity_fraction * f["battery_capacity_Ah"] * 3600.0 / hover_i
                                      if hover_i > 0 else 0.0)
    else:
        f["hover_battery_current_A"] = i_batt
        f["hover_power_W"] = f["static_power_W"]
        f["hover_time_estimate_s"] = 0.0
    f["hover_current_ratio"] = f["hover_battery_current_A"] / cont if cont > 0 else 0.0
    f["energy_per_mass_Wh_per_kg"] = f["battery_energy_Wh"] / mass if mass > 0 else 0.0


def _layout(f: dict, d: _Design) -> None:
    """Extent of the parts and propeller discs, and the mean rotor distance from the axis."""
    d.radii = np.array([pu.diameter_mm for pu in d.pus], dtype=float) * 5e-4
    origins = np.array([p.frame.origin for p in d.asm.parts], dtype=float) * 1e-3
    lo, hi = origins.min(axis=0), origins.max(axis=0)
    for cen, ax, r in zip(d.centres, d.eff, d.radii):
        dlo, dhi = _disc_box(cen, ax, r)
        lo, hi = np.minimum(lo, dlo), np.maximum(hi, dhi)
    f["extent_x_m"], f["extent_y_m"], f["extent_z_m"] = (float(v) for v in hi - lo)
    f["prop_radius_mean_m"] = float(np.mean(np.hypot(d.centres[:, 0], d.centres[:, 1]))) if len(d.pus) else 0.0


def _cg_inertia_drag(f: dict, d: _Design) -> None:
    """CG estimate, point-mass inertia, body drag areas and centre, and the CG's offset from the thrust centre.

    Bought and printed parts sit at the centroids of their shapes, tubes at mid-length, the shell at its
    centroid, wings at 42 % of the mean chord, the fixed mass on the battery controller (as the geometry stage
    lumps it).
    """
    asm, catalog, mat = d.asm, d.catalog, MATERIALS
    masses, points = [], []
    for p in asm.parts:
        if p.mass_kg:
            masses.append(float(p.mass_kg))
            points.append(_centroid_m(p))
    for p, m in zip(d.printed, d.printed_masses):
        masses.append(m)
        points.append(_centroid_m(p))
    for p in asm.of_kind("battery_controller")[:1]:
        masses.append(mat.fixed_mass_kg)
        points.append(p.frame.origin * 1e-3)
    for p, length in zip(d.tubes, d.tube_len):
        masses.append(length * catalog.tube.wall_area_m2 * mat.tube_density_kg_m3)
        points.append(p.frame.origin * 1e-3 + 0.5 * length * p.frame.z)
    if d.fus:
        masses.append(d.fus_mass)
        points.append(_centroid_m(d.fus[0]))
    for wi, m in zip(asm.wings, d.wing_masses):
        masses.append(m)
        chord = 0.5 * (wi.chord1_mm + wi.chord2_mm)
        points.append((np.asarray(wi.position_mm) + _WING_CENTROID_AFT * chord * np.asarray(wi.chord_axis)) * 1e-3)
    msum = float(np.sum(masses))
    d.cg = cg = np.sum(np.array(masses)[:, None] * np.array(points), axis=0) / msum if msum > 0 else np.zeros(3)
    rel = np.array(points) - cg
    d.inertia = la.matmul(np.array(masses), np.sum(rel**2, axis=1)[:, None] - rel**2)  # (Ixx, Iyy, Izz) of point masses
    f["inertia_xx_kg_m2"], f["inertia_yy_kg_m2"], f["inertia_zz_kg_m2"] = (float(v) for v in d.inertia)
    d.drag_areas, d.drag_centre = _body_drag(asm, cg)
    f["body_drag_area_x_m2"], f["body_drag_area_y_m2"], f["body_drag_area_z_m2"] = (float(v) for v in d.drag_areas)
    f["drag_centre_dx_m"], f["drag_centre_dz_m"] = float(d.drag_centre[0] - cg[0]), float(d.drag_centre[2] - cg[2])
    wt = d.t_max * np.clip(d.up, 0.0, None)
    if wt.sum() > 0:
        tc = np.sum(wt[:, None] * d.centres, axis=0) / wt.sum()
        f["cg_thrust_offset_m"] = float(np.hypot(*(cg - tc)[:2]))
    else:
        f["cg_thrust_offset_m"] = 0.0


def _interference_proxies(f: dict, d: _Design) -> None:
    """Propeller discs meeting each other, the fuselage, the wings and the arm tubes (box and disc tests)."""
    centres, eff, radii, n_pu, fus = d.centres, d.eff, d.radii, len(d.pus), d.fus
    hubs = np.array([d.catalog.propellers[pu.propeller_choice].hub_thickness_m for pu in d.pus], dtype=float)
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
    if d.tubes and n_pu:
        p0 = np.array([p.frame.origin for p in d.tubes], dtype=float) * 1e-3
        p1 = p0 + d.tube_len[:, None] * np.array([p.frame.z for p in d.tubes], dtype=float)
        f["n_prop_tube_hits"] = _tube_hits(centres, eff, radii, p0, p1)
    else:
        f["n_prop_tube_hits"] = 0


def _physics(f: dict, d: _Design) -> None:
    """The LP features: hover allocation, forward-flight estimate and trim margins (about the CG estimate)."""
    catalog, pus, statics, volt = d.catalog, d.pus, d.statics, d.volt
    caps = [_capped_thrust(s, catalog.motors[pu.motor_choice], volt) if s is not None else (0.0, 0.0)
            for s, pu in zip(statics, pus)]
    t_cap = np.array([c_[0] for c_ in caps])
    q_per_t = np.array([c_[1] for c_ in caps])
    spin = np.array([pu.direction for pu in pus], dtype=float)
    arms = d.centres - d.cg
    f.update(_hover_allocation(arms, d.eff, spin, t_cap, q_per_t, d.weight, statics, pus, catalog, f))
    f.update(_forward_flight(f, d.weight, t_cap, d.asm, catalog))
    tables = rotor_tables(catalog, [(pu.motor_choice, pu.propeller_choice) for pu in pus], volt) if volt > 0 else []
    f.update(_trim_margins(f, d.weight, arms, d.eff, spin, t_cap, q_per_t, statics, tables, d.asm, catalog, d.cg,
                           d.drag_areas, d.drag_centre - d.cg, _fdm_tolerances(d.mass, d.inertia)))


#: body pitch of the tilted hover margins [deg] (the FDM's trims pitch the body; tilted rotors need it)
_HOVER_PITCHES_DEG = {"hover_margin_pitched_15": 15.0, "hover_margin_pitched_30": 30.0,
                      "hover_margin_pitched_45": 45.0}
#: tolerances of the hover LPs: sideways force [share of the weight], moments [share of weight x largest arm]
_FORCE_TOL, _MOMENT_TOL = 0.01, 0.01
#: forward-flight estimate: figure of merit of the rotors, propulsive efficiency, usable wing C_L share
_FIGURE_OF_MERIT, _PROPULSIVE_EFF, _WING_CL_SHARE = 0.6, 0.7, 0.7
#: fixed drag areas of the estimate: the cargo case (every design carries one) and each propulsor [m^2]
_CARGO_CASE_DRAG_M2, _PROPULSOR_DRAG_M2 = 0.036, 0.003


def _capped_thrust(s: "_Static", motor, voltage_V: float) -> tuple[float, float]:
    """(largest static thrust within the motor's current and power limits [N], torque per thrust near hover [m]).

    The limits are the FDM's warnings: motor current ≤ MAX_CURRENT and current × battery voltage ≤ MAX_POWER
    (the battery's voltage, not the motor's: fdm-spec §1.8).
    """
    if s.thrust_max_N <= 0.0:
        return 0.0, 0.0
    w = np.maximum(s.omega, 1e-9)
    torque = s.power / w
    current = torque / motor.kt_Nm_per_A + motor.idle_current_A
    ok = (current <= motor.max_current_A) & (current * voltage_V <= motor.max_power_W
                                              if motor.max_power_W > 0 else True)
    last = int(np.flatnonzero(ok)[-1]) if ok.any() else 0
    t_cap = float(s.thrust[last])
    half = int(np.searchsorted(s.thrust, 0.5 * max(t_cap, 1e-9)))
    half = min(max(half, 1), len(s.thrust) - 1)
    q_t = float(torque[half] / s.thrust[half]) if s.thrust[half] > 0 else 0.0
    return t_cap, q_t


def _hover_allocation(arms, axes, spin, t_cap, q_per_t, weight, statics, pus, catalog, f) -> dict:
    """Hover margin (LP) and the least-power balanced allocation of rotor thrusts (level hover, CAD z down)."""
    out = dict.fromkeys(("hover_margin", "hover_margin_exact", "hover_margin_free", "hover_moment_slack",
                         *_HOVER_PITCHES_DEG, "hover_alloc_power_W", "hover_alloc_current_A", "hover_alloc_time_s",
                         "hover_alloc_motor_ratio_max", "hover_alloc_battery_ratio"), 0.0)
    n = len(t_cap)
    if n == 0 or weight <= 0 or not np.any(t_cap > 0):
        out["hover_moment_slack"] = NO_BALANCE_SLACK
        return out
    a_full = _rotor_columns(arms, axes, spin, q_per_t)
    target = np.array([0.0, 0.0, -weight, 0.0, 0.0, 0.0])        # thrust balances the weight (z down)
    # the force components and the moments within a small tolerance (the CG is an estimate, and the
    # FDM's trim accepts small residual accelerations)
    tol = _tolerances(weight, arms)
    free = a_full.copy()
    free[3:] = 0.0

    def margin(a, r, tol_):
        alpha, _x = margin_lp(a, r, tol_, t_cap, 10.0)
        return alpha if np.isfinite(alpha) else 0.0

    out["hover_margin_exact"] = margin(a_full, target, np.zeros(6))
    out["hover_margin"] = margin(a_full, target, tol)
    out["hover_margin_free"] = margin(free, target, tol)
    for key, deg in _HOVER_PITCHES_DEG.items():
        tilt = math.radians(deg)
        out[key] = max(margin(a_full, np.r_[weight * np.array([sg * math.sin(tilt), 0.0, -math.cos(tilt)]), 0, 0, 0],
                              tol)
                       for sg in (-1.0, 1.0))
    if out["hover_margin_free"] >= 1.0:
        # the smallest moment tolerance (a multiple of the one above) at which the rotors still hold the weight
        lo, hi = -2.0, 2.0                                          # log10 of the multiple
        if margin(a_full, target, np.r_[tol[:3], tol[3:] * 10.0**hi]) >= 1.0:
            for _ in range(8):
                mid = 0.5 * (lo + hi)
                lo, hi = (lo, mid) if margin(a_full, target, np.r_[tol[:3], tol[3:] * 10.0**mid]) >= 1.0 else (mid, hi)
            out["hover_moment_slack"] = 10.0**hi
        else:
            out["hover_moment_slack"] = NO_BALANCE_SLACK
    else:
        out["hover_moment_slack"] = NO_BALANCE_SLACK
    if out["hover_margin"] < 1.0:
        return out
    thrusts = _least_power(a_full, target, np.r_[tol[:2], 0.0, tol[3:]], t_cap, statics)
    if thrusts is None:
        return out
    cur, pw, ratio = _electric(thrusts, statics, pus, catalog)
    c = PROPULSION
    i_batt = cur / c.esc_efficiency
    out["hover_alloc_power_W"] = pw / c.esc_efficiency
    out["hover_alloc_current_A"] = i_batt
    out["hover_alloc_time_s"] = (c.usable_capacity_fraction * f["battery_capacity_Ah"] * 3600.0 / i_batt
                                 if i_batt else 0.0)
    out["hover_alloc_motor_ratio_max"] = ratio
    cont = f["battery_cont_current_A"]
    out["hover_alloc_battery_ratio"] = i_batt / cont if cont > 0 else 0.0
    return out


def _rotor_columns(arms, axes, spin, q_per_t) -> np.ndarray:
    """(6, n) force and moment about the CG per newton of each rotor's thrust (with its reaction torque)."""
    return np.vstack([axes.T, np.cross(arms, axes).T - (spin * q_per_t)[None, :] * axes.T])


def _tolerances(weight, arms) -> np.ndarray:
    """Accepted residual force [N] and moment [N m] of the balance LPs."""
    arm = max(float(np.abs(arms).max()) if len(arms) else 0.0, 0.05)
    return np.r_[_FORCE_TOL * weight * np.ones(3), _MOMENT_TOL * weight * arm * np.ones(3)]


def _least_power(a, r, tol, cap, statics):
    """Rotor thrusts [N] of the cheapest allocation meeting ``a x = r`` within ``tol`` (None if none).

    ``cap`` bounds every column of ``a``: the rotors first (one per entry of ``statics``), then any
    free variables (pitch, wing controls), which cost nothing. The cost per newton is taken near half
    thrust (power grows faster than thrust: spread the load); it enters the LP scaled so far down
    that meeting the balance (α = 1) always comes first.
    """
    n = len(statics)
    cost = np.zeros(a.shape[1])
    for i, (s, t) in enumerate(zip(statics, cap[:n])):
        cost[i] = (float(np.interp(0.5 * t, s.thrust, s.power)) / max(0.5 * t, 1e-9)
                   if s is not None and t > 0 else 1e6)
    norm = float(np.sum(cost[:n] * cap[:n])) or 1.0
    alpha, x = margin_lp(a, r, tol, cap, 1.0, cost * (1e-6 / norm))
    if not np.isfinite(alpha) or alpha < 1.0 - 1e-6:
        return None
    return x[:n]


def _electric(thrusts, statics, pus, catalog) -> tuple[float, float, float]:
    """(motor current sum [A], electrical power [W], largest motor current / MAX_CURRENT) of static thrusts."""
    cur = pw = ratio = 0.0
    for s, pu, t in zip(statics, pus, thrusts):
        motor = catalog.motors[pu.motor_choice]
        i_m, p_m = _hover_point(s, float(t), motor) if s is not None and t > 1e-9 else (motor.idle_current_A, 0.0)
        cur, pw = cur + i_m, pw + p_m
        ratio = max(ratio, i_m / motor.max_current_A if motor.max_current_A > 0 else 0.0)
    return cur, pw, ratio


def _trim_margins(f, weight, arms, axes, spin, t_cap, q_per_t, statics, tables, asm, catalog, cg, drag_areas,
                  drag_arm, fdm_tol) -> dict:
    """Forward-flight trim LPs: over a (speed, pitch) grid, can the rotors and the wings' controls balance
    weight (with the turn's centripetal load), body drag and wing forces, moments included?

    Body drag: the primitives' drag areas acting at their drag centre (``drag_arm`` from the CG). Rotor thrust
    caps and the current of a trim's thrusts come from each rotor's table at its axial inflow
    (:mod:`aircraftverse.learn._atspeed`: the FDM's motor model). The grid's LPs use the loose tolerances of the
    hover LPs; at each speed's best pitch the LP is solved again as the FDM judges a trim (``fdm_tol``: every
    acceleration within 0.01) and at 10 x that tolerance.
    """
    keys = [f"trim_margin_v{int(v)}" for v in _TRIM_MARGIN_SPEEDS] + [
        "trim_margin_max", "trim_n_speeds", "trim_min_speed_m_s", "trim_max_speed_m_s", "trim_max_distance_m",
        "trim_speed_at_max_distance_m_s", "trim_pitch_at_max_distance_deg", "trim_power_at_max_distance_W",
        "trim_time_at_max_distance_s", *(f"trim_fdm_margin_v{int(v)}" for v in _TRIM_FDM_SPEEDS),
        "trim_fdm_near_margin_v0", "trim_fdm_hover_time_s", "trim_roll_margin_max", "trim_roll_n_speeds",
        "trim_roll_fdm_margin_max", "trim_roll_fdm_n_speeds", "trim_roll_fdm_max_speed_m_s",
        "trim_fdm_margin_max", "trim_fdm_n_speeds", "trim_fdm_max_speed_m_s", "trim_fdm_max_distance_m",
        "trim_fdm_near_margin_max", "trim_fdm_near_n_speeds", "trim_fdm_near_max_speed_m_s",
        "trim_fdm_near_max_distance_m", "trim_root_n_speeds", "trim_root_slack_max", "trim_root_max_distance_m"]
    out = dict.fromkeys(keys, 0.0)
    out["trim_root_slack_max"] = -1.0
    n = len(t_cap)
    if n == 0 or weight <= 0 or not np.any(t_cap > 0):
        return out
    rolls = _lift_rolls_rad(axes, t_cap)
    roll_half = math.radians(_ROLL_HALF_STEP_DEG)

    def grid(speeds, pitches_rad, half_step_rad, rolls_rad=None):
        return _trim_grid(weight, arms, axes, spin, q_per_t, tables, asm, catalog, cg, drag_areas, drag_arm, speeds,
                          pitches_rad, half_step_rad, rolls_rad, roll_half)

    n_s, n_p = len(_TRIM_SPEEDS), len(_TRIM_PITCHES_DEG)
    pitch_grid = np.radians(_TRIM_PITCHES_DEG)
    speeds = np.asarray(_TRIM_SPEEDS)
    moving = np.flatnonzero(speeds > 0)
    n_m = len(moving)
    # the level grid, then one block per roll for the forward speeds on a coarser pitch grid: rotors that
    # lift best with the body rolled (knife-edge designs) may roll in the turns' trims, not in the straight
    # pass (and so the hover)
    roll_pitches = np.radians(_ROLL_PITCHES_DEG)
    n_r = len(roll_pitches)
    n_level = n_s * n_p
    coarse = grid(np.concatenate([np.repeat(speeds, n_p)] + [np.repeat(speeds[moving], n_r)] * len(rolls)),
                  np.concatenate([np.tile(pitch_grid, n_s)] + [np.tile(roll_pitches, n_m)] * len(rolls)),
                  np.repeat([math.radians(_TRIM_PITCH_HALF_STEP_DEG), math.radians(_ROLL_PITCH_HALF_STEP_DEG)],
                            [n_level, n_m * n_r * len(rolls)]),
                  np.concatenate([np.zeros(n_level)] + [np.full(n_m * n_r, roll) for roll in rolls]))
    margins = np.nan_to_num(margin_lps(coarse.a, coarse.r, coarse.tol, coarse.caps, 2.0))
    level = margins[:n_level].reshape(n_s, n_p)
    chosen = np.arange(n_s) * n_p + np.argmax(level, axis=1)     # the level rows ``best`` starts from
    best, top = coarse.take(chosen), level.max(axis=1)
    refined = np.zeros(n_s, dtype=bool)
    if rolls:
        # the rolled blocks give features of their own; the level ones keep the level grid (a rolled row's
        # least-power estimates would mislead the range and speed regressors: 5-fold R² of the range
        # 0.849 -> 0.843 when the rolled rows replaced the level ones)
        flat = margins[n_level:].reshape(len(rolls), n_m, n_r).transpose(1, 0, 2).reshape(n_m, -1)
        roll_block, pitch = np.divmod(np.argmax(flat, axis=1), n_r)
        rolled = coarse.take(n_level + (roll_block * n_m + np.arange(n_m)) * n_r + pitch)
        top_roll = flat.max(axis=1)
        strict_roll = np.nan_to_num(margin_lps(rolled.a, rolled.r, fdm_tol, rolled.caps, 2.0))
        out["trim_roll_margin_max"], out["trim_roll_n_speeds"] = float(top_roll.max()), float(np.sum(top_roll >= 1.0))
        out["trim_roll_fdm_margin_max"] = float(strict_roll.max())
        out["trim_roll_fdm_n_speeds"] = float(np.sum(strict_roll >= 1.0))
        out["trim_roll_fdm_max_speed_m_s"] = float(speeds[moving][strict_roll >= 1.0].max(initial=0.0))
    near = np.flatnonzero((top >= _TRIM_REFINE_FROM) & (speeds > 0))
    if asm.wings and len(near):
        # wing lift is far from linear over a grid step: search finer pitches around the best of each speed
        # that is near a trim
        offsets = np.radians(_TRIM_REFINE_OFFSETS_DEG)
        n_o = len(offsets)
        lim = FDM_SETTINGS.max_pitch_rad
        fine = grid(np.repeat(speeds[near], n_o), np.clip(np.repeat(best.pitch_rad[near], n_o)
                                                          + np.tile(offsets, len(near)), -lim, lim),
                    math.radians(_TRIM_REFINE_HALF_STEP_DEG))
        m_fine = np.nan_to_num(margin_lps(fine.a, fine.r, fine.tol, fine.caps, 2.0)).reshape(len(near), n_o)
        better = np.flatnonzero(m_fine.max(axis=1) > top[near])
        if len(better):
            best = best.replace(near[better], fine.take(better * n_o + np.argmax(m_fine[better], axis=1)))
            refined[near[better]] = True
            top[near] = np.maximum(top[near], m_fine.max(axis=1))
    energy = PROPULSION.usable_capacity_fraction * f["battery_capacity_Ah"] * 3600.0
    _trim_readout(out, best, top, fdm_tol, energy, statics, tables)
    # the root solves: each speed's best LP and every other level-grid pitch near a trim
    near_rows = np.setdiff1d(np.flatnonzero((margins[:n_level] >= _ROOT_FROM_MARGIN) & (np.repeat(speeds, n_p) > 0)),
                             chosen[~refined])
    _trim_root_readout(out, best.concat(coarse.take(near_rows)), np.r_[top, margins[near_rows]], fdm_tol, energy,
                       axes, spin, q_per_t, tables)
    return out


def _trim_root_readout(out, best: _TrimGrid, top, fdm_tol, energy, axes, spin, q_per_t, tables) -> None:
    """Fill the ``trim_root_*`` entries of ``out``: the forward-speed LPs of ``best`` (row by row, with their
    loose margins ``top``) near a trim (margin ≥ ``_ROOT_FROM_MARGIN``) and with at most
    :data:`MAX_ROOT_VARIABLES` free variables, solved as a square system with the rotors' tabulated torque
    (:mod:`aircraftverse.learn._roots`)."""
    n_free = (best.caps > 0).sum(axis=1)
    rows = np.flatnonzero((best.speed_m_s > 0) & (top >= _ROOT_FROM_MARGIN) & (n_free <= MAX_ROOT_VARIABLES))
    if len(rows) == 0 or not tables:
        return
    sub = best.take(rows)
    roots = trim_roots(sub.a, sub.r, sub.caps, sub.v_axial, fdm_tol, axes, spin, q_per_t, tables)
    solved = roots.residual <= 1.0
    if solved.any():
        out["trim_root_slack_max"] = max(-1.0, float(roots.slack[solved].max()))
    ok = np.flatnonzero(solved & (roots.slack >= 0.0))
    out["trim_root_n_speeds"] = float(len(np.unique(sub.speed_m_s[ok])))
    for k in ok:
        i_batt = _electric_at_speed(roots.thrust_N[k], sub.v_axial[k], tables)[0] / PROPULSION.esc_efficiency
        if i_batt > 0 and energy > 0:
            out["trim_root_max_distance_m"] = max(out["trim_root_max_distance_m"],
                                                  float(sub.speed_m_s[k]) * energy / i_batt)


def _lift_rolls_rad(axes, t_cap) -> tuple:
    """Centres [rad] of the rolled LPs: the body rolls within ±90° that turn the rotors' strongest thrust
    direction in the body's y-z plane upwards (both signs when they lift alike), each kept a half roll step
    inside the FDM's bound; none when level flight gives within ``_ROLL_GAIN`` of that thrust."""
    if len(axes) == 0:
        return ()
    psi = np.radians(_ROLL_SEARCH_DEG)
    up = np.stack([np.zeros_like(psi), -np.sin(psi), -np.cos(psi)], axis=1)   # "up" in the body at roll psi
    lift = (np.clip(la.matmul(up, np.asarray(axes, dtype=float).T), 0.0, None) * np.asarray(t_cap)[None, :]).sum(axis=1)
    k = int(np.argmax(lift))
    if not lift[k] > _ROLL_GAIN * float(lift[len(psi) // 2]):
        return ()
    edge = FDM_SETTINGS.max_roll_rad - math.radians(_ROLL_HALF_STEP_DEG)
    centre = float(np.clip(psi[k], -edge, edge))
    mirror = len(psi) - 1 - k      # the grid is symmetric about 0
    return (centre, -centre) if lift[mirror] >= 0.99 * lift[k] else (centre,)


@dataclass
class _TrimGrid:
    """The trim LPs of the whole (speed, pitch) grid, row g = speed-major: ``|a x − α r| ≤ tol``, ``0 ≤ x ≤ caps``.

    Variables: the rotor thrusts (capped at their inflow), the pitch offset within its grid step, the roll
    offset (0 wide at 0 m/s: the straight pass hovers level), one control-surface share per wing."""

    a: np.ndarray           # (G, 6, n + 1 [+ 1] + wings)
    r: np.ndarray           # (G, 6)
    tol: np.ndarray         # (6,)
    caps: np.ndarray        # (G, n + 1 [+ 1] + wings)
    v_axial: np.ndarray     # (G, n): each rotor's axial inflow [m/s]
    speed_m_s: np.ndarray   # (G,)
    pitch_rad: np.ndarray   # (G,): the centre of each LP's pitch interval
    roll_rad: np.ndarray    # (G,): the centre of each LP's body roll (a forward speed's level row: the bank)

    def take(self, rows) -> "_TrimGrid":
        """The LPs of some rows (the tolerances are shared)."""
        return _TrimGrid(self.a[rows], self.r[rows], self.tol, self.caps[rows], self.v_axial[rows],
                         self.speed_m_s[rows], self.pitch_rad[rows], self.roll_rad[rows])

    def concat(self, other: "_TrimGrid") -> "_TrimGrid":
        """The LPs of both (same columns and tolerances)."""
        return _TrimGrid(*(np.concatenate([getattr(self, k), getattr(other, k)]) if k != "tol" else self.tol
                           for k in ("a", "r", "tol", "caps", "v_axial", "speed_m_s", "pitch_rad", "roll_rad")))

    def replace(self, rows, other: "_TrimGrid") -> "_TrimGrid":
        """A copy with some rows replaced by the LPs of ``other`` (same columns)."""
        out = _TrimGrid(*(np.array(getattr(self, k)) for k in ("a", "r", "tol", "caps", "v_axial", "speed_m_s",
                                                                 "pitch_rad", "roll_rad")))
        for k in ("a", "r", "caps", "v_axial", "speed_m_s", "pitch_rad", "roll_rad"):
            getattr(out, k)[rows] = getattr(other, k)
        return out


def _trim_grid(weight, arms, axes, spin, q_per_t, tables, asm, catalog, cg, drag_areas, drag_arm, speeds_m_s,
               pitches_rad, half_step_rad, rolls_rad=None, roll_half_step_rad=0.0) -> _TrimGrid:
    """The :class:`_TrimGrid` of a design at (speed, pitch) points; each LP may move the pitch by up to
    ``half_step_rad`` (one for all rows, or one per row) either way.

    The pitch offset moves gravity and the wings' forces linearly (their slopes over the interval); body
    drag and the rotors' inflow are taken at the interval's centre. Every forward-speed row is a trim of the
    turn in the FDM's turning frame (fdm-spec §1.8): the velocity, gravity and centripetal load as the turn's
    trim sees them at the row's body roll, the rotor gyroscopic and rotation-damping terms left out. A row
    without a roll (``rolls_rad`` 0) flies at the coordinated bank, where weight and turn load add up along
    the body's z axis. The turn passes trim (uc, φ, θ), so with ``roll_half_step_rad`` > 0 every
    forward-speed row has its roll free by up to that much either way (linearised); a 0 m/s row is the
    straight pass's level hover.
    """
    from ..physics.aero import wing_coefficients
    from ..physics.designs import wing_models
    from ..physics.dynamics import body_frame

    s_fdm = FDM_SETTINGS
    c = PROPULSION
    rho = c.air_density
    rot = _rotor_columns(arms, axes, spin, q_per_t)
    tol = _tolerances(weight, arms)
    wings = wing_models(asm, catalog, first_channel=0)
    v, th = np.asarray(speeds_m_s, dtype=float), np.asarray(pitches_rad, dtype=float)
    n_g = len(v)
    h = np.broadcast_to(np.asarray(half_step_rad, dtype=float), th.shape)
    phi = np.zeros(n_g) if rolls_rad is None else np.array(rolls_rad, dtype=float)
    level_turn = (phi == 0.0) & (v > 0)
    phi[level_turn] = np.arctan(v[level_turn] ** 2 / (c.gravity * _TURN_RADIUS_M))   # the coordinated bank
    rolled = v > 0

    yaw_rate = v / _TURN_RADIUS_M

    def body_velocity(pitch):
        return body_frame(pitch, phi, v, yaw_rate).v_body

    def turn_load(pitch, roll):
        """Weight plus the turn's centripetal load [N] in the body frame of the turning rows (FDM frame)."""
        fr = body_frame(pitch, roll, v, yaw_rate)
        return weight * fr.c_z - (weight / c.gravity) * np.cross(fr.rates, fr.v_body)

    u = body_velocity(th)
    # gravity, linearised in the pitch: th - h + d with the pitch column's variable d in [0, 2h] (the level
    # hover rows; the turning rows below)
    fixed = np.stack([-weight * np.sin(th - h), np.zeros(n_g), weight * np.cos(th - h)], axis=1)
    pitch_col = np.zeros((n_g, 6, 1))
    pitch_col[:, 0, 0], pitch_col[:, 2, 0] = -weight * np.cos(th), -weight * np.sin(th)
    hr = roll_half_step_rad
    roll_col = np.zeros((n_g, 6, 1 if hr > 0 else 0))
    if rolled.any():
        lo, hi = turn_load(th - h, phi - hr), turn_load(th + h, phi - hr)
        fixed[rolled] = lo[rolled]
        pitch_col[rolled, :3, 0] = ((hi - lo) / (2.0 * h[:, None]))[rolled]
        if hr > 0:
            roll_col[rolled, :3, 0] = ((turn_load(th, phi + hr) - turn_load(th, phi - hr)) / (2.0 * hr))[rolled]
    body_drag = -0.5 * rho * np.asarray(drag_areas)[None, :] * u * np.abs(u)   # at the drag centre
    fixed += body_drag
    mom = np.cross(drag_arm[None, :], body_drag)
    cols = [np.broadcast_to(rot, (n_g, *rot.shape)), pitch_col, roll_col]
    if wings:
        normals = np.array([w.normal for w in wings], dtype=float)
        horizontal = np.abs(normals[:, 1]) < 1e-9
        w_ny = np.where(horizontal, 0.0, normals[:, 1])
        w_nz = np.where(horizontal, 1.0, normals[:, 2])
        w_inc = np.arcsin(np.clip(normals[:, 0], -1.0, 1.0))
        w_r = np.array([w.position_m for w in wings], dtype=float) - cg
        area = np.array([w.area_m2 for w in wings])[None, :]
        coef = [np.array([getattr(w, k) for w in wings]) for k in
                ("lift_slope_per_rad", "cl0", "cl_max", "cl_min", "cd0", "k", "cd_flat_plate")]
        d_lo = math.radians(s_fdm.wing_delta_min_deg) * s_fdm.wing_tau_a
        d_hi = math.radians(s_fdm.wing_delta_max_deg) * s_fdm.wing_tau_a

        def angle_of_attack(pitch):
            uw = body_velocity(pitch)
            vn = uw[:, 2:3] * w_nz[None, :] + uw[:, 1:2] * w_ny[None, :]
            return uw, vn, np.arctan2(vn, uw[:, 0:1])

        def wing_loads(pitch, delta):
            """(force (G, 3), moment about the CG (G, 3)) of all wings at a body pitch and control deflection."""
            uw, vn, alpha = angle_of_attack(pitch)
            qs = 0.5 * rho * (uw[:, 0:1] ** 2 + vn**2) * area
            sa, ca = np.sin(alpha), np.cos(alpha)
            cl, cd = wing_coefficients(alpha + delta + w_inc[None, :], *coef)
            lift, drag = qs * cl, qs * cd
            fperp = -lift * ca - drag * sa
            fw = np.stack([lift * sa - drag * ca, fperp * w_ny[None, :], fperp * w_nz[None, :]], axis=2)
            return fw, np.cross(w_r[None, :, :], fw)

        # the control share moves each wing's deflection over the part of its range where the lift stays
        # linear (a column between both ends of the range would average in the stalled end)
        slope, cl0, cl_max, cl_min = coef[0], coef[1], coef[2], coef[3]
        base = angle_of_attack(th)[2] + w_inc[None, :]
        d_a = np.clip((cl_min - cl0) / slope - base, d_lo, d_hi)
        d_b = np.clip((cl_max - cl0) / slope - base, d_lo, d_hi)
        # a wing stalled over its whole range (a flat plate to the flow) keeps the whole range: its force
        # still moves with the deflection, and a column of zero width would pin it at one end
        stalled = d_b - d_a < 1e-9
        d_a, d_b = np.where(stalled, d_lo, d_a), np.where(stalled, d_hi, d_b)
        f_lo, m_lo = wing_loads(th - h, d_a)
        f_hi, m_hi = wing_loads(th + h, d_a)
        fixed += f_lo.sum(axis=1)
        mom += m_lo.sum(axis=1)
        pitch_col[:, :3, 0] += (f_hi - f_lo).sum(axis=1) / (2.0 * h[:, None])
        pitch_col[:, 3:, 0] += (m_hi - m_lo).sum(axis=1) / (2.0 * h[:, None])
        f0, m0 = wing_loads(th, d_a)
        f1, m1 = wing_loads(th, d_b)
        cols.append(np.concatenate([f1 - f0, m1 - m0], axis=2).transpose(0, 2, 1))
    a_all = np.ascontiguousarray(np.concatenate(cols, axis=2))
    r_all = -np.concatenate([fixed, mom], axis=1)
    v_axial = np.clip(la.matmul(u, axes.T), 0.0, None)
    rotor_caps = np.stack([tb.cap_at(v_axial[:, i]) for i, tb in enumerate(tables)], axis=1)
    roll_cap = np.where(rolled, 2.0 * hr, 0.0)[:, None][:, : roll_col.shape[2]]
    caps = np.concatenate([rotor_caps, (2.0 * h)[:, None], roll_cap, np.ones((n_g, len(wings)))], axis=1)
    return _TrimGrid(a_all, r_all, tol, caps, v_axial, v, th, phi)


def _electric_at_speed(thrusts, v_axial, tables) -> tuple[float, float]:
    """(motor current sum [A], electrical power [W]) of rotor thrusts at their axial inflows (off when 0)."""
    cur = pw = 0.0
    for tb, t, va in zip(tables, thrusts, v_axial):
        if t > 1e-9:
            i_m, p_m = tb.electric_at(va, float(t))
            cur, pw = cur + i_m, pw + p_m
    return cur, pw


def _trim_readout(out, best: _TrimGrid, top, fdm_tol, energy, statics, tables) -> None:
    """Fill ``out`` from each speed's best LP (``best``, row k = ``_TRIM_SPEEDS[k]``) and its margin ``top``:
    trimmable speeds, the least-power trims' best distance, and the margins and distance within the FDM's
    tolerance (and 10 x it)."""
    c = PROPULSION
    a_all, r_all, caps = best.a, best.r, best.caps

    def distance(k, tolerance):
        """(distance [m], flight time [s], battery power [W]) of the least-power trim of LP ``k`` (0s if none)."""
        thrusts = _least_power(a_all[k], r_all[k], tolerance, caps[k], statics)
        if thrusts is None or energy <= 0:
            return 0.0, 0.0, 0.0
        cur, pw = _electric_at_speed(thrusts, best.v_axial[k], tables)
        i_batt = cur / c.esc_efficiency
        t_flight = energy / i_batt if i_batt > 0 else 0.0
        return _TRIM_SPEEDS[k] * t_flight, t_flight, pw / c.esc_efficiency

    # the FDM's judgement at each speed's best pitch, and with 10 x its tolerance (the CG and drag centre
    # are estimates)
    strict = np.nan_to_num(margin_lps(a_all, r_all, fdm_tol, caps, 2.0))
    near = np.nan_to_num(margin_lps(a_all, r_all, _FDM_TOL_NEAR * fdm_tol, caps, 2.0))
    best_trim = {"distance": 0.0}
    speeds_ok, fdm_ok, near_ok = [], [], []
    for k, speed in enumerate(_TRIM_SPEEDS):
        if speed in _TRIM_FDM_SPEEDS:
            out[f"trim_fdm_margin_v{int(speed)}"] = float(strict[k])
        if speed == 0:
            # the hover as the FDM judges it: its straight pass trims V = 0 with the pitch free
            out["trim_fdm_near_margin_v0"] = float(near[k])
            if strict[k] >= 1.0:
                out["trim_fdm_hover_time_s"] = distance(k, fdm_tol)[1]
        else:
            out["trim_fdm_near_margin_max"] = max(out["trim_fdm_near_margin_max"], float(near[k]))
            out["trim_fdm_margin_max"] = max(out["trim_fdm_margin_max"], float(strict[k]))
            if strict[k] >= 1.0:
                fdm_ok.append(speed)
                out["trim_fdm_max_distance_m"] = max(out["trim_fdm_max_distance_m"], distance(k, fdm_tol)[0])
            if near[k] >= 1.0:
                near_ok.append(speed)
                out["trim_fdm_near_max_distance_m"] = max(out["trim_fdm_near_max_distance_m"],
                                                          distance(k, _FDM_TOL_NEAR * fdm_tol)[0])
        if speed in _TRIM_MARGIN_SPEEDS:
            out[f"trim_margin_v{int(speed)}"] = float(top[k])
        out["trim_margin_max"] = max(out["trim_margin_max"], float(top[k]))
        if top[k] < 1.0 or energy <= 0:
            continue
        speeds_ok.append(speed)
        dist, t_flight, power = distance(k, best.tol)
        if dist > best_trim["distance"]:
            best_trim = {"distance": dist, "speed": speed, "pitch": math.degrees(best.pitch_rad[k]), "power": power,
                         "time": t_flight}
    if fdm_ok:
        out["trim_fdm_n_speeds"], out["trim_fdm_max_speed_m_s"] = float(len(fdm_ok)), max(fdm_ok)
    if near_ok:
        out["trim_fdm_near_n_speeds"], out["trim_fdm_near_max_speed_m_s"] = float(len(near_ok)), max(near_ok)
    if speeds_ok:
        out["trim_n_speeds"] = float(len(speeds_ok))
        out["trim_min_speed_m_s"], out["trim_max_speed_m_s"] = min(speeds_ok), max(speeds_ok)
    if best_trim["distance"] > 0:
        out["trim_max_distance_m"] = best_trim["distance"]
        out["trim_speed_at_max_distance_m_s"] = best_trim["speed"]
        out["trim_pitch_at_max_distance_deg"] = best_trim["pitch"]
        out["trim_power_at_max_distance_W"] = best_trim["power"]
        out["trim_time_at_max_distance_s"] = best_trim["time"]


def _forward_flight(f, weight, t_cap, asm, catalog) -> dict:
    """Speed, distance and power estimates over 1-50 m/s from momentum theory, a drag area and the wings' lift."""
    c = PROPULSION
    rho = c.air_density
    drag_area = 0.5 * f["fuselage_frontal_area_m2"] + _CARGO_CASE_DRAG_M2 + _PROPULSOR_DRAG_M2 * len(t_cap)
    out = {"ff_drag_area_m2": drag_area, "ff_max_speed_m_s": 0.0, "ff_max_distance_m": 0.0,
           "ff_speed_at_max_distance_m_s": 0.0, "ff_power_at_10_m_s_W": 0.0}
    thrust_avail = float(np.sum(t_cap))
    disc = max(f["prop_disc_area_m2"], 1e-6)
    cl = [getattr(catalog.airfoils.get(w.naca[-4:]), "cl_max", 1.0) for w in asm.wings]
    wing_cl_area = sum(_WING_CL_SHARE * cl_max * 0.5 * (w.chord1_mm + w.chord2_mm) * 1e-3 * w.span_mm * 1e-3
                       for w, cl_max in zip(asm.wings, cl))
    energy_J = c.usable_capacity_fraction * f["battery_energy_Wh"] * 3600.0
    if weight <= 0 or thrust_avail <= 0 or energy_J <= 0:
        return out
    v = np.arange(1.0, 51.0)
    q = 0.5 * rho * v * v
    drag = q * drag_area
    lift = np.minimum(q * wing_cl_area, weight)
    thrust = np.hypot(weight - lift, drag)
    vi = np.sqrt(thrust / (2.0 * rho * disc))                       # hover induced velocity, then Glauert
    for _ in range(20):
        vi = thrust / (2.0 * rho * disc * np.sqrt(v * v + vi * vi))
    power = (thrust * vi / _FIGURE_OF_MERIT + drag * v / _PROPULSIVE_EFF) / c.esc_efficiency
    ok = thrust <= thrust_avail
    best = (0.0, 0.0)
    if ok.any():
        out["ff_max_speed_m_s"] = float(v[ok][-1])
        out["ff_power_at_10_m_s_W"] = float(power[9]) if ok[9] else 0.0
        dist = np.where(ok, v * energy_J / power, 0.0)
        k = int(np.argmax(dist))
        if dist[k] > 0:
            best = (float(dist[k]), float(v[k]))
    out["ff_max_distance_m"], out["ff_speed_at_max_distance_m_s"] = best
    return out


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
    """Compute the rotor tables (:mod:`aircraftverse.learn._atspeed`) of many ``(netlist, assembly)`` designs
    in a few batched calls before their features (the same tables as computed one design at a time)."""
    from ._atspeed import prefetch

    wanted = []
    for netlist, asm in designs:
        volt = battery_voltage_V(netlist, catalog)
        wanted += [(pu.motor_choice, pu.propeller_choice, volt) for pu in asm.propulsors]
    prefetch(catalog, wanted)


def stored_netlist(path):
    """The ``design_low_level.json`` netlist of a design folder, or None (then the tree is compiled)."""
    from ..design.load import LOW_LEVEL, read_netlist

    path = Path(path)
    return read_netlist(path / LOW_LEVEL) if path.is_dir() and (path / LOW_LEVEL).is_file() else None
