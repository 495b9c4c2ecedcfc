"""OpenCascade B-rep solids of the parts (build123d); :mod:`.step` writes them as ``Geom.stp``.

Each solid is built in its part frame (same local shapes as :mod:`.shapes`) and placed with the part's
Creo frame. ``Geom.stp`` holds each distinct part shape once (one product) and one named usage per netlist
instance whose ``AXIS2_PLACEMENT_3D`` is the Creo placement; local solids are built once per process (LRU).
"""

from __future__ import annotations

import math
from collections import OrderedDict

import numpy as np

from ..errors import GeometryBuildError
from . import constants as K
from .assembly import Assembly, Part
from .shapes import HUB_SLEEVE_LENGTH, HUB_SLEEVE_OD, PER_DESIGN_KINDS, hub_directions, shape_key, wing_sections


def _b3d():
    try:
        import build123d as bd
    except ImportError as err:  # pragma: no cover - optional dependency
        raise GeometryBuildError(
            f"B-rep/STEP output needs build123d (pip install 'aircraftverse[cad]'): {err}") from None
    return bd


def _axis_loc(bd, axis, origin=(0.0, 0.0, 0.0)):
    """Location whose local +z is ``axis``."""
    axis = np.asarray(axis, float)
    ref = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(ref, axis)
    x /= np.linalg.norm(x)
    return bd.Location(bd.Plane(origin=tuple(origin), x_dir=tuple(x), z_dir=tuple(axis)))


def _cyl(bd, r, h, z0=0.0, axis=(0.0, 0.0, 1.0)):
    c = bd.Solid.make_cylinder(r, h, bd.Plane(origin=(0, 0, z0)))
    return c if tuple(axis) == (0.0, 0.0, 1.0) else c.moved(_axis_loc(bd, axis))


def _box(bd, lx, ly, lz, cx=0.0, cy=0.0, cz=0.0):
    return bd.Solid.make_box(lx, ly, lz, bd.Plane(origin=(cx - lx / 2, cy - ly / 2, cz - lz / 2)))


def _scaled_sphere(bd, sx, sy, sz, center):
    from OCP.BRepBuilderAPI import BRepBuilderAPI_GTransform
    from OCP.gp import gp_GTrsf, gp_Mat, gp_XYZ

    sph = bd.Solid.make_sphere(1.0)
    g = gp_GTrsf()
    g.SetVectorialPart(gp_Mat(sx, 0, 0, 0, sy, 0, 0, 0, sz))
    g.SetTranslationPart(gp_XYZ(*center))
    return bd.Solid(BRepBuilderAPI_GTransform(sph.wrapped, g, True).Shape())


def _revolved_capsule(bd, length, r):
    """Round capsule along x (cylinder ``length`` + hemispheres of radius ``r``): one revolved face, no boolean."""
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeEdge, BRepBuilderAPI_MakeFace, BRepBuilderAPI_MakeWire
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeRevol
    from OCP.GC import GC_MakeArcOfCircle
    from OCP.gp import gp_Ax1, gp_Dir, gp_Pnt

    h, s = length / 2.0, math.sqrt(0.5)

    def pt(x, z):
        return gp_Pnt(x, 0.0, z)

    wire = BRepBuilderAPI_MakeWire()
    for e in (GC_MakeArcOfCircle(pt(-h - r, 0), pt(-h - r * s, r * s), pt(-h, r)).Value(),
              (pt(-h, r), pt(h, r)),
              GC_MakeArcOfCircle(pt(h, r), pt(h + r * s, r * s), pt(h + r, 0)).Value(),
              (pt(h + r, 0), pt(-h - r, 0))):
        wire.Add(BRepBuilderAPI_MakeEdge(*e).Edge() if isinstance(e, tuple) else BRepBuilderAPI_MakeEdge(e).Edge())
    face = BRepBuilderAPI_MakeFace(wire.Wire()).Face()
    return bd.Solid(BRepPrimAPI_MakeRevol(face, gp_Ax1(gp_Pnt(0, 0, 0), gp_Dir(1, 0, 0)), 2 * math.pi).Shape())


def _elliptic_capsule(bd, length, r, fy, z_cut):
    """Capsule of section 2r·fy (y) × 2r (z) along x, cut flat at local z ≥ ``z_cut``.

    Scaling the revolved capsule before the cut is ~20× cheaper than scaling the cut solid (the cut's
    trimmed faces make OCC's GTransform slow); a z plane is unchanged by the y scale.
    """
    body = _scale_y(bd, _revolved_capsule(bd, length, r), fy)
    zc = min(z_cut, r - 1e-6)
    big = 4 * (length + 2 * r * max(fy, 1.0))
    cut = bd.Solid.make_box(big, big, big, bd.Plane(origin=(-big / 2, -big / 2, zc)))
    return body.cut(cut)


def _tube(bd, ro, ri, h):
    """Hollow cylinder as the prism of an annulus (no boolean)."""
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeEdge, BRepBuilderAPI_MakeFace, BRepBuilderAPI_MakeWire
    from OCP.BRepPrimAPI import BRepPrimAPI_MakePrism
    from OCP.gp import gp_Ax2, gp_Circ, gp_Dir, gp_Pnt, gp_Vec

    ax = gp_Ax2(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1))
    outer = BRepBuilderAPI_MakeWire(BRepBuilderAPI_MakeEdge(gp_Circ(ax, ro)).Edge()).Wire()
    inner = BRepBuilderAPI_MakeWire(BRepBuilderAPI_MakeEdge(gp_Circ(ax, ri)).Edge()).Wire()
    inner.Reverse()
    mk = BRepBuilderAPI_MakeFace(outer)
    mk.Add(inner)
    return bd.Solid(BRepPrimAPI_MakePrism(mk.Face(), gp_Vec(0, 0, h)).Shape())


def _scale_y(bd, solid, fy):
    from OCP.BRepBuilderAPI import BRepBuilderAPI_GTransform
    from OCP.gp import gp_GTrsf, gp_Mat

    g = gp_GTrsf()
    g.SetVectorialPart(gp_Mat(1, 0, 0, 0, fy, 0, 0, 0, 1))
    return bd.Solid(BRepBuilderAPI_GTransform(solid.wrapped, g, True).Shape())


def _hollow(bd, outer, inner):
    """Solid bounded by ``outer``'s shell with ``inner`` as an internal void (no boolean needed)."""
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeSolid
    from OCP.TopAbs import TopAbs_SHELL
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS

    def shell(s):
        exp = TopExp_Explorer(s.wrapped, TopAbs_SHELL)
        return TopoDS.Shell(exp.Current())

    mk = BRepBuilderAPI_MakeSolid(shell(outer))
    mk.Add(TopoDS.Shell(shell(inner).Reversed()))
    return bd.Solid(mk.Solid())


def _local_solid(bd, part: Part, blades: bool):
    # build from exactly the values of the cache key, so that a cached solid is bit-identical to a
    # fresh one whatever part created it (deterministic STEP files whatever the build order)
    d, k = {name: round(float(v), 9) for name, v in part.dims.items()}, part.kind
    if k == "tube":
        return _tube(bd, d["od"] / 2, d["id"] / 2, max(d["length"], 1e-3))
    if k == "hub":
        r = K.HUB_CONNECTOR_RADIUS
        body = _cyl(bd, r + 1.5, 2 * r, -r, (0.0, 1.0, 0.0))
        dirs = hub_directions(part)
        extra = [np.array([0.0, 1.0, 0.0])] if part.info.get("has_top") else []
        sleeves = [_cyl(bd, HUB_SLEEVE_OD / 2, r + HUB_SLEEVE_LENGTH, 0.0, tuple(v)) for v in dirs + extra]
        return body.fuse(*sleeves).clean()  # sockets not bored in the B-rep (speed); the meshes have them
    if k == "side_flange":
        top = K.SIDE_FLANGE_ORIGIN_DROP + K.SIDE_FLANGE_MOTOR_BASE
        back = K.SIDE_FLANGE_BACK
        body = _box(bd, 16.0, top, 2 * back, 0, top / 2, 0).fuse(_box(bd, d["box"], 4.0, d["box"], 0, top - 2.0, 0))
        bore = _cyl(bd, K.TUBE_OD / 2, 2 * back + 2, -back - 1).moved(bd.Location((0, K.SIDE_FLANGE_ORIGIN_DROP, 0)))
        return body.cut(bore).clean()
    if k == "axial_flange":
        back = K.AXIAL_FLANGE_BACK
        top = back + K.AXIAL_FLANGE_MOTOR_BASE
        body = _cyl(bd, 8.0, top - 3.0, 0.0, (0.0, 1.0, 0.0)).fuse(_box(bd, d["box"], 3.0, d["box"], 0, top - 1.5, 0))
        return body.cut(_cyl(bd, K.TUBE_OD / 2, back + 1.0, -1.0, (0.0, 1.0, 0.0))).clean()
    if k == "motor":
        length = d["length"]
        can_r = d.get("can_diameter", 30.0) / 2
        can_len = min(max(d.get("can_length", 0.6 * length), 0.2 * length), length)
        pieces = [_cyl(bd, can_r, can_len, -can_len)]
        if length - can_len > 1e-6:
            pieces.append(_cyl(bd, 0.7 * can_r, length - can_len, -length))
        shaft = d.get("total_length", length) - length
        if shaft > 0.5 and d.get("shaft_diameter", 0) > 0:
            pieces.append(_cyl(bd, d["shaft_diameter"] / 2, shaft, -0.01))
        solid = pieces[0].fuse(*pieces[1:]).clean() if len(pieces) > 1 else pieces[0]
        local_thrust = np.round(part.frame.matrix.T @ part.info["thrust_axis"], 9) + 0.0  # as in shape_key; no -0.0
        return solid.moved(_axis_loc(bd, local_thrust))
    if k == "propeller":
        r, t = d["diameter"] / 2, d["hub_thickness"]
        if not blades:
            return _cyl(bd, r, t)
        hub_r = max(0.06 * r, 6.0)
        chord = max(0.16 * r, 8.0)
        pieces = [_cyl(bd, hub_r, t)] + [
            _box(bd, r - 0.5 * hub_r, chord, 0.35 * t, s * (r + 0.5 * hub_r) / 2, 0, t / 2) for s in (1.0, -1.0)]
        return pieces[0].fuse(*pieces[1:]).clean()
    if k == "wing":
        root, tip = wing_sections(part)
        wires = []
        for sec in (root, tip):
            pts = [tuple(p) for p in sec]
            le = int(np.argmin(sec[:, 0]))
            upper = bd.Edge.make_spline(pts[: le + 1])
            lower = bd.Edge.make_spline(pts[le:] + [pts[0]])
            wires.append(bd.Wire([upper, lower]))
        return bd.Solid.make_loft(wires, ruled=True)
    if k == "fuselage":
        length, vert, horz = max(d["length"], 1e-3), d["vert_diameter"], d["horz_diameter"]
        w = d.get("wall", K.FUSELAGE_WALL)
        outer = _elliptic_capsule(bd, length, vert / 2, horz / vert, vert / 2 - K.FUSELAGE_BOTTOM_Z)
        ri = vert / 2 - w
        inner = _elliptic_capsule(bd, length, ri, (horz / 2 - w) / ri, vert / 2 - d["floor_height"])
        return _hollow(bd, outer, inner)
    if k == "battery":
        return _box(bd, d["thickness"], d["width"], d["length"], 0, d["width"] / 2, 0)
    if k == "sensor":
        return _box(bd, d["length"], d["width"], d["height"], 0, 0, d["height"] / 2)
    if k == "servo":
        return _box(bd, d["thickness"], d["length"], d["height"])
    if k == "cargo_case":
        h = d["height"] + 30.0
        outer = _box(bd, d["length"], d["width"], h, 0, 0, h / 2)
        return outer.cut(_box(bd, d["length"] - 6, d["width"] - 6, h - 36, 0, 0, 3 + (h - 36) / 2))
    if k == "cargo":
        s = 0.9
        return _box(bd, s * d["length"], s * d["width"], s * d["height"], 0, 0, s * d["height"] / 2)
    return None


def _bake(bd, solid):
    """The same solid with its location baked into the geometry (identity location)."""
    from OCP.BRepBuilderAPI import BRepBuilderAPI_Transform
    from OCP.TopLoc import TopLoc_Location

    loc = solid.wrapped.Location()
    if loc.IsIdentity():
        return solid
    base = solid.wrapped.Located(TopLoc_Location())
    return bd.Solid(BRepBuilderAPI_Transform(base, loc.Transformation(), True).Shape())


def _key(part: Part, blades: bool) -> tuple:
    return shape_key(part, blades, ndigits=9)


SOLID_CACHE_SIZE = 512
"""Local solids kept per process (LRU), keyed by part kind + dimensions: hubs, fuselages, flanges, motors
… repeat across designs (1,000 generated designs have 243 distinct hubs and 103 distinct fuselages), so a
dataset build constructs each only once."""
_SOLID_CACHE: OrderedDict = OrderedDict()


def clear_solid_cache() -> None:
    """Forget the cached local solids (tests, memory)."""
    _SOLID_CACHE.clear()


def local_solid(part: Part, prop_blades: bool = False, key: tuple | None = None):
    """The part's baked B-rep solid in its own frame (None for parts without geometry), from the caches.

    Costly kinds stay in the process LRU (``SOLID_CACHE_SIZE``); the others are built per call
    (``PER_DESIGN_KINDS``), so that they never push hubs and fuselages out.
    """
    key = _key(part, prop_blades) if key is None else key
    if key in _SOLID_CACHE:
        _SOLID_CACHE.move_to_end(key)
        return _SOLID_CACHE[key]
    bd = _b3d()
    try:
        local = _local_solid(bd, part, prop_blades)
        solid = None if local is None else _bake(bd, local)
    except GeometryBuildError:
        raise
    except Exception as err:  # OCC failures come as many exception types
        raise GeometryBuildError(f"{part.name} ({part.kind}): B-rep construction failed: {err}") from err
    if part.kind not in PER_DESIGN_KINDS:
        _SOLID_CACHE[key] = solid
        while len(_SOLID_CACHE) > SOLID_CACHE_SIZE:
            _SOLID_CACHE.popitem(last=False)
    return solid


def _local_shapes(asm: Assembly, prop_blades: bool) -> tuple[list, list[tuple[Part, int]]]:
    """The distinct local solids of an assembly and, per drawn part, the index of its solid (walk order)."""
    shapes, index, instances = [], {}, []
    for p in asm.parts:
        key = _key(p, prop_blades)
        if key not in index:
            solid = local_solid(p, prop_blades, key)
            index[key] = None if solid is None else len(shapes)
            if solid is not None:
                shapes.append(solid)
        if index[key] is not None:
            instances.append((p, index[key]))
    return shapes, instances


def _placement(bd, part: Part):
    f = part.frame
    return bd.Location(bd.Plane(origin=tuple(f.origin), x_dir=tuple(f.x), z_dir=tuple(f.z)))


def to_brep(asm: Assembly, prop_blades: bool = False):
    """``{part name: build123d Solid}`` placed in the CAD frame (mm), labelled with the instance name.

    Local solids come from a process-wide LRU cache (``SOLID_CACHE_SIZE``); parts with the same
    shape share one local solid, each placed by its own location.
    """
    bd = _b3d()
    shapes, instances = _local_shapes(asm, prop_blades)
    out = {}
    for p, i in instances:
        placed = shapes[i].moved(_placement(bd, p))
        placed.label = p.name
        out[p.name] = placed
    return out


def solid_volume_mm3(solid) -> float:
    """Volume of a B-rep solid by adaptive integration (OCC's default is ~20 % off on lofts)."""
    from OCP.BRepGProp import BRepGProp
    from OCP.GProp import GProp_GProps

    props = GProp_GProps()
    BRepGProp.VolumeProperties_s(solid.wrapped, props, 1e-6, False, False)
    return float(props.Mass())


__all__ = ["to_brep", "local_solid", "solid_volume_mm3"]
_ = math
