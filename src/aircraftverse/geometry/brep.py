"""OpenCascade B-rep solids of the parts (build123d); :mod:`.step` writes them as ``Geom.stp``.

Each solid is built in its part frame from the part's :mod:`.partshape` description (the one the meshes of
:mod:`.shapes` come from; :func:`to_solid` is the B-rep interpreter) and placed with the part's
Creo frame. ``Geom.stp`` holds each distinct part shape once (one product) and one named usage per netlist
instance whose ``AXIS2_PLACEMENT_3D`` is the Creo placement; local solids are built once per process (LRU).
"""

from __future__ import annotations

import math
from collections import OrderedDict

import numpy as np

from .._linalg import norm
from ..errors import GeometryBuildError
from . import partshape as ps
from .assembly import Assembly, Part
from .partshape import PER_DESIGN_KINDS, shape_key

KEY_DIGITS = 9
"""Decimals of the dimensions B-rep solids are built from and cached by (:func:`.partshape.shape_key`)."""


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
    x /= norm(x)
    return bd.Location(bd.Plane(origin=tuple(origin), x_dir=tuple(x), z_dir=tuple(axis)))


def _box(bd, lx, ly, lz, cx=0.0, cy=0.0, cz=0.0):
    return bd.Solid.make_box(lx, ly, lz, bd.Plane(origin=(cx - lx / 2, cy - ly / 2, cz - lz / 2)))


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


def _brep(bd, s: ps.Shape):
    """The OpenCascade solid of a shape description, not cleaned (see :func:`to_solid`)."""
    if isinstance(s, ps.Cylinder):
        return bd.Solid.make_cylinder(s.r, s.h, bd.Plane(origin=(0, 0, s.z0)))
    if isinstance(s, ps.Box):
        return _box(bd, *s.size, *s.center)
    if isinstance(s, ps.HollowCylinder):
        return _tube(bd, s.ro, s.ri, s.h)
    if isinstance(s, ps.Capsule):
        return _elliptic_capsule(bd, s.length, s.radius, s.half_width / s.radius, s.z_cut)
    if isinstance(s, ps.Loft):
        return _loft(bd, s)
    if isinstance(s, ps.Union):
        first, *rest = (_brep(bd, p) for p in s.parts)
        return first.fuse(*rest) if rest else first
    if isinstance(s, ps.Cut):
        base = _brep(bd, s.base)
        return base if s.mesh_only else base.cut(_brep(bd, s.tool))
    if isinstance(s, ps.Hollow):
        return _hollow(bd, _brep(bd, s.outer), _brep(bd, s.inner))
    if isinstance(s, ps.Turned):
        if isinstance(s.shape, ps.Cylinder) and tuple(s.axis) == ps.Z_AXIS:
            return _brep(bd, s.shape)  # turning a cylinder about its own axis would only move its seam
        return to_solid(bd, s.shape).moved(_axis_loc(bd, s.axis))
    if isinstance(s, ps.Moved):
        return to_solid(bd, s.shape).moved(bd.Location(tuple(s.offset)))
    raise TypeError(f"not a shape description: {s!r}")


def _fuses(s: ps.Shape) -> bool:
    """Whether the B-rep of ``s`` fuses solids (down to the next :class:`~.partshape.Turned`/``Moved``)."""
    if isinstance(s, ps.Union):
        return len(s.parts) > 1 or _fuses(s.parts[0])
    if isinstance(s, ps.Cut):
        return _fuses(s.base) or (not s.mesh_only and _fuses(s.tool))
    if isinstance(s, ps.Hollow):
        return _fuses(s.outer) or _fuses(s.inner)
    return False


def to_solid(bd, s: ps.Shape):
    """The OpenCascade solid of a shape description (:mod:`.partshape`), in the part frame [mm].

    A fused solid is cleaned once, after its last boolean (``clean``: same-domain faces merged); a
    ``mesh_only`` cut is skipped; a :class:`~.partshape.HollowCylinder` is an annulus prism and a
    :class:`~.partshape.Hollow` a void shell (no boolean).
    """
    solid = _brep(bd, s)
    return solid.clean() if _fuses(s) else solid


def _loft(bd, s: ps.Loft):
    """Ruled loft through two splined sections (each split at its leading edge)."""
    wires = []
    for sec in (s.root, s.tip):
        pts = [tuple(p) for p in sec]
        le = int(np.argmin(sec[:, 0]))
        upper = bd.Edge.make_spline(pts[: le + 1])
        lower = bd.Edge.make_spline(pts[le:] + [pts[0]])
        wires.append(bd.Wire([upper, lower]))
    return bd.Solid.make_loft(wires, ruled=True)


def _local_solid(bd, part: Part, blades: bool):
    # build from exactly the values of the cache key, so that a cached solid is bit-identical to a
    # fresh one whatever part created it (deterministic STEP files whatever the build order)
    shape = ps.describe(part, blades, ndigits=KEY_DIGITS)
    return None if shape is None else to_solid(bd, shape)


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
    return shape_key(part, blades, ndigits=KEY_DIGITS)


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


__all__ = ["to_brep", "local_solid", "solid_volume_mm3", "to_solid"]
