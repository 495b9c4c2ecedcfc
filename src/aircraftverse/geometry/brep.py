"""OpenCascade B-rep solids of the parts (build123d) and the ``Geom.stp`` writer.

Each solid is built in its part frame (same local shapes as :mod:`.shapes`) and placed with the part's
Creo frame, so the STEP file has one product per netlist instance whose ``AXIS2_PLACEMENT_3D`` is the
Creo placement. Identical local solids (symmetric arms) are built once per call and re-located.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .._io import write_atomic
from ..errors import GeometryBuildError
from . import constants as K
from .assembly import Assembly, Part
from .shapes import HUB_SLEEVE_LENGTH, HUB_SLEEVE_OD, hub_directions, wing_sections


def _b3d():
    try:
        import build123d as bd
    except ImportError as err:  # pragma: no cover - optional dependency
        raise GeometryBuildError(f"B-rep/STEP output needs build123d (pip install 'aircraftverse[cad]'): {err}") from None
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


def _round_capsule(bd, length, r, z_cut):
    """Capsule of radius ``r`` along x (cylinder ``length`` + hemispheres), cut flat at local z ≤ ``z_cut``."""
    zc = min(z_cut, r - 1e-6)
    half = length / 2.0
    # half profile in the x–z plane (z = radius direction), revolved about the x axis
    xs = math.sqrt(max(r * r - zc * zc, 0.0))
    pts_arc_r = [(half, 0.0, r), (half + r * math.sin(math.radians(45)), 0.0, r * math.cos(math.radians(45)))]
    _ = pts_arc_r
    top = bd.Solid.make_cylinder(r, length, bd.Plane(origin=(-half, 0, 0), z_dir=(1, 0, 0)))
    caps = [bd.Solid.make_sphere(r).moved(bd.Location((s * half, 0, 0))) for s in (-1.0, 1.0)]
    body = top.fuse(*caps).clean()
    big = 4 * (length + 2 * r)
    cut = bd.Solid.make_box(big, big, big, bd.Plane(origin=(-big / 2, -big / 2, zc)))
    _ = xs
    return body.cut(cut).clean()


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
    d, k = part.dims, part.kind
    if k == "tube":
        return _cyl(bd, d["od"] / 2, max(d["length"], 1e-3)) - _cyl(bd, d["id"] / 2, max(d["length"], 1e-3))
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
        local_thrust = part.frame.matrix.T @ part.info["thrust_axis"]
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
        outer = _scale_y(bd, _round_capsule(bd, length, vert / 2, vert / 2 - K.FUSELAGE_BOTTOM_Z), horz / vert)
        ri = vert / 2 - w
        inner = _scale_y(bd, _round_capsule(bd, length, ri, vert / 2 - d["floor_height"]), (horz / 2 - w) / ri)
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


def _key(part: Part, blades: bool):
    extra = ()
    if part.kind == "motor":
        extra = tuple(np.round(part.frame.matrix.T @ part.info["thrust_axis"], 9))
    elif part.kind == "hub":
        extra = (part.info.get("anghorzconn"), part.info.get("has_top", False))
    elif part.kind == "wing":
        extra = (part.choice, part.info.get("naca"), round(float(part.frame.y[2]), 6))
    return (part.kind, blades, tuple(sorted((k, round(float(v), 9)) for k, v in part.dims.items())), extra)


def to_brep(asm: Assembly, prop_blades: bool = False):
    """``{part name: build123d Solid}`` placed in the CAD frame (mm), labelled with the instance name."""
    bd = _b3d()
    cache: dict = {}
    used: set = set()
    out = {}
    for p in asm.parts:
        key = _key(p, prop_blades)
        if key not in cache:
            try:
                local = _local_solid(bd, p, prop_blades)
                cache[key] = None if local is None else _bake(bd, local)
            except GeometryBuildError:
                raise
            except Exception as err:  # OCC failures come as many exception types
                raise GeometryBuildError(f"{p.name} ({p.kind}): B-rep construction failed: {err}") from err
        solid = cache[key]
        if solid is None:
            continue
        if key in used:  # a distinct TShape per part, else XCAF merges them into one STEP product
            from OCP.BRepBuilderAPI import BRepBuilderAPI_Copy

            solid = bd.Solid(BRepBuilderAPI_Copy(solid.wrapped, True, False).Shape())
        used.add(key)
        f = p.frame
        loc = bd.Location(bd.Plane(origin=tuple(f.origin), x_dir=tuple(f.x), z_dir=tuple(f.z)))
        placed = solid.moved(loc)
        placed.label = p.name
        out[p.name] = placed
    return out


def write_step(asm: Assembly, path, solids=None, prop_blades: bool = False) -> None:
    """Write ``Geom.stp``: an assembly ``UAV_ASM`` with one product per part (instance name), mm."""
    bd = _b3d()
    solids = to_brep(asm, prop_blades) if solids is None else solids
    comp = bd.Compound(children=list(solids.values()))
    comp.label = "UAV_ASM"
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp.stp")
    try:
        ok = bd.export_step(comp, str(tmp), unit=bd.Unit.MM)
        if ok is False:
            raise GeometryBuildError("STEP export failed", file=str(path))
        write_atomic(path, tmp.read_bytes())
    finally:
        if tmp.exists():
            tmp.unlink()


def solid_volume_mm3(solid) -> float:
    """Volume of a B-rep solid by adaptive integration (OCC's default is ~20 % off on lofts)."""
    from OCP.BRepGProp import BRepGProp
    from OCP.GProp import GProp_GProps

    props = GProp_GProps()
    BRepGProp.VolumeProperties_s(solid.wrapped, props, 1e-6, False, False)
    return float(props.Mass())


__all__ = ["to_brep", "write_step", "solid_volume_mm3"]
_ = math
