"""What each part kind looks like, described once: primitives and booleans with their dimensions [mm].

:func:`describe` turns a placed :class:`~.assembly.Part` into a small tree of the nodes below, in the part's
own frame; :mod:`.shapes` interprets it as a manifold3d mesh (meshes, mass, interferences) and :mod:`.brep`
as an OpenCascade solid (``Geom.stp``). The numbers of a shape live here only; what the two back ends do
differently is a property of the interpreter or written on the node:

* mesh resolution: :attr:`Cylinder.segments`, :attr:`Capsule.segments` (the B-rep is exact);
* ``Cut(..., mesh_only=True)``: the hub's tube sockets are bored in the meshes, not in the B-rep (speed);
* a :class:`HollowCylinder` is an annulus prism in the B-rep and a boolean (with overshoot) in the mesh;
  a :class:`Hollow` is a void shell in the B-rep and a boolean in the mesh;
* the B-rep is built from the dimensions rounded as its cache key (:func:`shape_key` with ``ndigits=9``),
  the mesh from the exact values (``describe(part, ndigits=...)``).

The shapes follow the Creo parts as far as the reference ``cadfile.stl`` files show them (solid propeller
disc, hollow capsule fuselage cut flat at z = 0, cargo case with a cavity, …); the dimensions not visible
there are documented approximations (docs/geometry.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _libm as libm
from .._linalg import matmul
from . import constants as K
from .assembly import Part
from .placement import _connector_angle

SEGMENTS = 24
"""Circular segments of round parts in the meshes (tubes, hubs, motors, flanges)."""
DISC_SEGMENTS = 48
"""Circular segments of the propeller disc in the meshes."""
CAPSULE_SEGMENTS = 32
"""Circular segments of the fuselage capsule in the meshes."""
WING_CHORD_POINTS = 24
"""Points per airfoil surface (upper and lower) of the wing sections."""
HUB_SLEEVE_LENGTH = 25.0
"""Hub sleeve length past each mating face [mm]."""
HUB_SLEEVE_OD = 14.6
"""Hub sleeve outer diameter [mm]."""
MOTOR_CAN_MIN_SHARE = 0.2
"""A motor's can covers at least this share of its LENGTH [-]."""
MOTOR_BODY_DIAMETER_SHARE = 0.7
"""A motor's body behind the can has this share of the can's diameter [-]."""
MOTOR_SHAFT_MIN_LENGTH = 0.5
"""A motor's shaft (TOTAL_LENGTH past LENGTH) is drawn when longer than this [mm]."""
MOTOR_SHAFT_START = -0.01
"""Where the shaft starts along the thrust, from the motor origin [mm] (just inside the can)."""
PER_DESIGN_KINDS = frozenset({"tube", "wing", "propeller", "battery", "servo", "sensor", "cargo"})
"""Kinds cheap to build or nearly unique per design (tube lengths, wing sections): shared within one
assembly only, so that they never push the costly shapes out of the process caches."""
Y_AXIS = (0.0, 1.0, 0.0)
Z_AXIS = (0.0, 0.0, 1.0)


# ----------------------------------------------------------------------------------------------- primitives
@dataclass(frozen=True)
class Cylinder:
    """Solid cylinder of radius ``r`` along local +z, from ``z0`` to ``z0 + h``."""

    r: float
    h: float
    z0: float = 0.0
    segments: int = SEGMENTS
    """Mesh only."""


@dataclass(frozen=True)
class HollowCylinder:
    """Tube of outer radius ``ro`` and inner radius ``ri`` along local +z, from 0 to ``h``."""

    ro: float
    ri: float
    h: float


@dataclass(frozen=True)
class Box:
    """Axis-aligned box of edges ``size`` (x, y, z) centred on ``center``."""

    size: tuple[float, float, float]
    center: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Capsule:
    """Capsule along local x, cut flat above ``z_cut`` (local z > ``z_cut`` removed).

    A cylinder of ``length`` with an elliptic section 2 ``half_width`` (y) × 2 ``radius`` (z), closed by
    half-ellipsoid caps of semi-axes (``radius``, ``half_width``, ``radius``), centred on the origin.
    """

    length: float
    half_width: float
    radius: float
    z_cut: float
    segments: int = CAPSULE_SEGMENTS
    """Mesh only."""


@dataclass(frozen=True, eq=False)
class Loft:
    """Ruled loft between two closed section loops (k, 3) with the same point count (end caps closed)."""

    root: np.ndarray
    tip: np.ndarray


# ----------------------------------------------------------------------------------------------- operations
@dataclass(frozen=True)
class Union:
    """All ``parts`` together (the first is the base of the B-rep fuse)."""

    parts: tuple[Shape, ...]


@dataclass(frozen=True)
class Cut:
    """``base`` without ``tool``; ``mesh_only``: the B-rep keeps ``base`` uncut."""

    base: Shape
    tool: Shape
    mesh_only: bool = False


@dataclass(frozen=True)
class Hollow:
    """``outer`` with ``inner`` (inside it, not touching) as an internal void."""

    outer: Shape
    inner: Shape


@dataclass(frozen=True)
class Turned:
    """``shape`` rotated so that its local +z goes to the unit vector ``axis``."""

    shape: Shape
    axis: tuple[float, float, float]


@dataclass(frozen=True)
class Moved:
    """``shape`` translated by ``offset``."""

    shape: Shape
    offset: tuple[float, float, float]


Shape = Cylinder | HollowCylinder | Box | Capsule | Loft | Union | Cut | Hollow | Turned | Moved
"""A shape description: a primitive or an operation on descriptions."""


# ----------------------------------------------------------------------------------------------- helpers
def hub_directions(part: Part) -> list[np.ndarray]:
    """Local unit directions of the side connectors of a hub (in its xz plane; axis = local y)."""
    n = int(part.dims["n"])
    a = part.info.get("anghorzconn", 360.0 / n if n > 2 else 180.0)
    ref = _connector_angle(2, a) if n == 2 else 0.0
    out = []
    for j in range(1, n + 1):
        psi = math.radians(_connector_angle(j, a) - ref)
        out.append(np.array([math.sin(psi), 0.0, math.cos(psi)]))
    return out


def naca4(code: str, n: int = WING_CHORD_POINTS) -> np.ndarray:
    """Closed NACA 4-digit section, unit chord: (2n − 2, 2) points (x, y) counter-clockwise, y = thickness side."""
    m, p, t = int(code[0]) / 100.0, int(code[1]) / 10.0, int(code[2:]) / 100.0
    beta = np.linspace(0.0, np.pi, n)
    x = 0.5 * (1 - np.cos(beta))
    yt = 5 * t * (0.2969 * np.sqrt(x) - 0.1260 * x - 0.3516 * x**2 + 0.2843 * libm.power(x, 3)
                  - 0.1036 * libm.power(x, 4))
    if m > 0 and 0 < p < 1:
        yc = np.where(x < p, m / p**2 * (2 * p * x - x**2), m / (1 - p) ** 2 * (1 - 2 * p + 2 * p * x - x**2))
        dyc = np.where(x < p, 2 * m / p**2 * (p - x), 2 * m / (1 - p) ** 2 * (p - x))
    else:
        yc = np.zeros_like(x)
        dyc = np.zeros_like(x)
    th = libm.arctan(dyc)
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


def _local_thrust(part: Part, ndigits: int | None) -> tuple[float, float, float]:
    t = matmul(part.frame.matrix.T, part.info["thrust_axis"])
    if ndigits is not None:
        t = np.round(t, ndigits) + 0.0  # as in shape_key; no -0.0
    return tuple(float(v) for v in t)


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
        extra = _local_thrust(part, ndigits)   # the axis the solid is built along, rounded the same way
    elif k == "wing":
        extra = (part.info.get("naca", "0012"), wing_camber_sign(part))
    elif k == "propeller":
        extra = (bool(prop_blades),)
    else:
        extra = ()
    return (k, dims, extra)


# ----------------------------------------------------------------------------------------------- the kinds
def tube(d) -> Shape:
    return HollowCylinder(d["od"] / 2.0, d["id"] / 2.0, max(d["length"], 1e-3))


def hub(d, directions: list[np.ndarray], has_top: bool) -> Shape:
    """Axis cylinder (local y) + a sleeve past each mating face; the side sockets bored in the meshes only."""
    r = K.HUB_CONNECTOR_RADIUS
    core = Turned(Cylinder(r + 1.5, 2 * r, -r), Y_AXIS)
    sleeve_dirs = [tuple(v) for v in directions] + ([Y_AXIS] if has_top else [])
    sleeves = [Turned(Cylinder(HUB_SLEEVE_OD / 2.0, r + HUB_SLEEVE_LENGTH), v) for v in sleeve_dirs]
    bores = [Turned(Cylinder(d["diameter"] / 2.0, HUB_SLEEVE_LENGTH + 1.0, r), tuple(v)) for v in directions]
    return Cut(Union((core, *sleeves)), Union(tuple(bores)), mesh_only=True)


def side_flange(d) -> Shape:
    axis_y = K.SIDE_FLANGE_ORIGIN_DROP
    top = axis_y + K.SIDE_FLANGE_MOTOR_BASE
    back = K.SIDE_FLANGE_BACK
    clamp = Box((16.0, top, 2 * back), (0.0, top / 2.0, 0.0))
    plate = Box((d["box"], 4.0, d["box"]), (0.0, top - 2.0, 0.0))
    bore = Moved(Cylinder(d["tube_od"] / 2.0, 2 * back + 2.0, -back - 1.0), (0.0, axis_y, 0.0))
    return Cut(Union((clamp, plate)), bore)


def axial_flange(d) -> Shape:
    back = K.AXIAL_FLANGE_BACK
    top = back + K.AXIAL_FLANGE_MOTOR_BASE
    sleeve = Turned(Cylinder(8.0, top - 3.0), Y_AXIS)
    plate = Box((d["box"], 3.0, d["box"]), (0.0, top - 1.5, 0.0))
    bore = Turned(Cylinder(d["tube_od"] / 2.0, back + 1.0, -1.0), Y_AXIS)
    return Cut(Union((sleeve, plate)), bore)


def motor(d, local_thrust: tuple[float, float, float]) -> Shape:
    """Can + body (0.7 can diameter) behind the motor origin + shaft to TOTAL_LENGTH, turned onto the thrust."""
    length = d["length"]
    can_r = d["can_diameter"] / 2.0
    can_len = min(max(d["can_length"], MOTOR_CAN_MIN_SHARE * length), length)
    pieces = [Cylinder(can_r, can_len, -can_len)]
    if length - can_len > 1e-6:
        pieces.append(Cylinder(MOTOR_BODY_DIAMETER_SHARE * can_r, length - can_len, -length))
    shaft = d["total_length"] - length
    if shaft > MOTOR_SHAFT_MIN_LENGTH and d["shaft_diameter"] > 0:
        pieces.append(Cylinder(d["shaft_diameter"] / 2.0, shaft, MOTOR_SHAFT_START))
    return Turned(Union(tuple(pieces)), local_thrust)


def propeller(d, blades: bool) -> Shape:
    """Solid disc from the propeller origin back to the motor (local z = −thrust), or a hub and two blades."""
    r = d["diameter"] / 2.0
    t = d["hub_thickness"]
    if not blades:
        return Cylinder(r, t, 0.0, DISC_SEGMENTS)
    hub_r = max(0.06 * r, 6.0)
    chord = max(0.16 * r, 8.0)
    blade_pieces = tuple(Box((r - 0.5 * hub_r, chord, 0.35 * t), (sgn * (r + 0.5 * hub_r) / 2.0, 0.0, t / 2.0))
                         for sgn in (1.0, -1.0))
    return Union((Cylinder(hub_r, t, 0.0), *blade_pieces))


def wing(root: np.ndarray, tip: np.ndarray) -> Shape:
    return Loft(root, tip)


def fuselage(d) -> Hollow:
    """Hollow elliptic capsule cut flat at the hub top face (CAD z = 0), with a solid floor below FLOOR_HEIGHT."""
    length, vert, horz = max(d["length"], 1e-3), d["vert_diameter"], d["horz_diameter"]
    w = d["wall"]
    outer = Capsule(length, horz / 2.0, vert / 2.0, vert / 2.0 - K.FUSELAGE_BOTTOM_Z)
    inner = Capsule(length, horz / 2.0 - w, vert / 2.0 - w, vert / 2.0 - d["floor_height"])
    return Hollow(outer, inner)


def battery(d) -> Shape:
    return Box((d["thickness"], d["width"], d["length"]), (0.0, d["width"] / 2.0, 0.0))


def sensor(d) -> Shape:
    return Box((d["length"], d["width"], d["height"]), (0.0, 0.0, d["height"] / 2.0))


def servo(d) -> Shape:
    return Box((d["thickness"], d["length"], d["height"]))


def cargo_case(d) -> Shape:
    """Creo case: 250 × 250 × 155 with a closed 244 × 244 × 119 cavity (3 mm walls, 33 mm lid)."""
    lx, ly = d["length"], d["width"]
    h = d["height"] + 30.0
    outer = Box((lx, ly, h), (0.0, 0.0, h / 2.0))
    cavity = Box((lx - 6.0, ly - 6.0, h - 36.0), (0.0, 0.0, 3.0 + (h - 36.0) / 2.0))
    return Cut(outer, cavity)


def cargo(d) -> Shape:
    """Creo cargo block: 225 × 225 × 112.5 for the corpus 250 × 250 × 125."""
    s = 0.9
    return Box((s * d["length"], s * d["width"], s * d["height"]), (0.0, 0.0, s * d["height"] / 2.0))


_BY_DIMS = {"tube": tube, "side_flange": side_flange, "axial_flange": axial_flange, "fuselage": fuselage,
            "battery": battery, "sensor": sensor, "servo": servo, "cargo_case": cargo_case, "cargo": cargo}
"""Kinds whose shape depends on their dimensions only."""


def describe(part: Part, prop_blades: bool = False, ndigits: int | None = None) -> Shape | None:
    """The part's shape in its own frame [mm], or None for parts without geometry (Orient, controller).

    ``ndigits``: build from the dimensions (and the motor's local thrust axis) rounded as
    ``shape_key(part, ndigits=ndigits)`` rounds them, so that parts with equal keys get equal shapes
    (the wing sections are always computed from the exact dimensions).
    """
    k = part.kind
    d = part.dims if ndigits is None else {name: round(float(v), ndigits) for name, v in part.dims.items()}
    if k in _BY_DIMS:
        return _BY_DIMS[k](d)
    if k == "hub":
        return hub(d, hub_directions(part), bool(part.info.get("has_top")))
    if k == "motor":
        return motor(d, _local_thrust(part, ndigits))
    if k == "propeller":
        return propeller(d, prop_blades)
    if k == "wing":
        return wing(*wing_sections(part))
    return None


def capsule_below(c: Capsule) -> tuple[float, float]:
    """(volume, first moment in z) of the uncut capsule ``c`` where local z <= ``c.z_cut`` (closed form)."""
    a_y, b, cap_x = c.half_width, c.radius, c.radius
    t = max(-1.0, min(1.0, c.z_cut / b))
    section = a_y * b * (math.asin(t) + t * math.sqrt(1.0 - t * t) + math.pi / 2.0)
    section_z = -(2.0 * a_y * b * b / 3.0) * libm.power(1.0 - t * t, 1.5)
    z = t * b
    caps = math.pi * cap_x * a_y * ((z + b) - (libm.power(z, 3) + libm.power(b, 3)) / (3.0 * b * b))
    caps_z = math.pi * cap_x * a_y * ((z * z - b * b) / 2.0 - (libm.power(z, 4) - libm.power(b, 4)) / (4.0 * b * b))
    return c.length * section + caps, c.length * section_z + caps_z


def fuselage_centroid_mm(d) -> np.ndarray:
    """Centroid of the :func:`fuselage` shape in its own frame [mm], in closed form (no solid is built)."""
    shell = fuselage(d)
    v_out, m_out = capsule_below(shell.outer)
    v_in, m_in = capsule_below(shell.inner)
    vol = v_out - v_in
    return np.array([0.0, 0.0, (m_out - m_in) / vol if vol > 0 else 0.0])
