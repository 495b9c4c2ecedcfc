"""``Geom.stp``: a design's STEP AP214 assembly, each distinct part shape written once.

Layout (what :func:`read_step` and any AP214 reader see): an assembly product ``UAV_ASM``; one product
per distinct local solid (:func:`.partshape.shape_key`, named ``kind:choice``) holding its
``ADVANCED_BREP_SHAPE_REPRESENTATION``; one ``NEXT_ASSEMBLY_USAGE_OCCURRENCE`` per netlist instance,
named as the instance (``Motor_3``), whose ``ITEM_DEFINED_TRANSFORMATION`` places the shape at the
part's Creo frame (mm). Creo writes one product per instance instead; :func:`read_step` reads both.

The B-rep entities of a shape come from OpenCascade's STEP translator once per process and are kept as
text (``BLOCK_CACHE_SIZE``, by shape key); the assembly entities around them are written here. A shape's
entities are numbered ``#<j><6-digit local id>`` for the j-th shape of the file, so that a cached block
is placed with one string replacement, and the same design always gives the same bytes.
"""

from __future__ import annotations

import itertools
import re
from collections import OrderedDict
from dataclasses import dataclass
from pathlib import Path

from .._cache import code_tag, shape_cache
from .._io import write_atomic
from ..errors import GeometryBuildError
from .assembly import Assembly, Part
from .brep import _key, local_solid
from .partshape import PER_DESIGN_KINDS

STEP_TIMESTAMP = "2023-01-01T00:00:00"
"""Fixed ``FILE_NAME`` time stamp, so that the same design always gives the same bytes."""
ASSEMBLY_NAME = "UAV_ASM"
STEP_PCURVES = False
"""Write the faces' parameter-space curves too. They are redundant (readers rebuild them from the 3D
edges): leaving them out halves the file, and re-imported volumes and centroids still agree to 1e-7."""
BLOCK_CACHE_SIZE = 1024
"""STEP text blocks kept per process (LRU): a tube's is ~3 kB, a hub's ~40 kB."""
_CREO_USAGE_NAME = "Next assembly relationship"  # Creo's usage name; its instance names are the products'
_MARK = "@"  # stands for the shape number j in a cached block's entity ids
_LOCAL_DIGITS = 6
_ENTITY = re.compile(r"#(\d+)\s*=\s*(.*?);\s*(?=#\d+\s*=|ENDSEC;)", re.S)
_REF = re.compile(r"#(\d+)")
_WRAP = re.compile(r"\r?\n\s*")


@dataclass(frozen=True)
class ShapeBlock:
    """One solid's B-rep entities as Part 21 text, ids ``#@nnnnnn``; ``items`` are its representation items."""

    text: str
    items: tuple[int, ...]


_BLOCK_CACHE: OrderedDict = OrderedDict()


def clear_block_cache() -> None:
    """Forget the cached STEP text blocks (tests, memory)."""
    _BLOCK_CACHE.clear()


def _quiet_occ() -> None:
    from OCP.Message import Message, Message_Gravity

    for printer in Message.DefaultMessenger_s().Printers():
        printer.SetTraceLevel(Message_Gravity.Message_Fail)


def _occ_step_text(solids: list) -> str:
    """OpenCascade's STEP text of a document with each solid as a free product named ``S<i>``."""
    from io import BytesIO

    from OCP.IFSelect import IFSelect_ReturnStatus
    from OCP.Interface import Interface_Static
    from OCP.STEPCAFControl import STEPCAFControl_Controller, STEPCAFControl_Writer
    from OCP.STEPControl import STEPControl_StepModelType
    from OCP.TCollection import TCollection_ExtendedString
    from OCP.TDataStd import TDataStd_Name
    from OCP.TDocStd import TDocStd_Document
    from OCP.XCAFDoc import XCAFDoc_DocumentTool
    from OCP.XSControl import XSControl_WorkSession

    doc = TDocStd_Document(TCollection_ExtendedString("XCAF"))
    tool = XCAFDoc_DocumentTool.ShapeTool_s(doc.Main())
    for i, solid in enumerate(solids):
        TDataStd_Name.Set_s(tool.AddShape(solid.wrapped, False), TCollection_ExtendedString(f"S{i}"))
    _quiet_occ()
    STEPCAFControl_Controller.Init_s()
    Interface_Static.SetCVal_s("write.step.unit", "MM")
    Interface_Static.SetIVal_s("write.surfacecurve.mode", int(STEP_PCURVES))
    Interface_Static.SetIVal_s("write.precision.mode", 0)
    writer = STEPCAFControl_Writer(XSControl_WorkSession(), False)
    writer.SetNameMode(True)
    writer.SetColorMode(False)
    writer.SetLayerMode(False)
    stream = BytesIO()
    if not writer.Transfer(doc, STEPControl_StepModelType.STEPControl_AsIs) or \
            writer.WriteStream(stream) != IFSelect_ReturnStatus.IFSelect_RetDone:
        raise GeometryBuildError("OpenCascade could not translate a part solid to STEP")
    return stream.getvalue().decode("ascii", errors="replace")


def _has_text(body: str) -> bool:
    """Whether an entity body holds a non-empty string literal (most B-rep entities have only ``''``)."""
    return "'" in body.replace("''", "")


def _outside_strings(body: str, fn) -> str:
    """``body`` with ``fn`` applied to the text outside its quoted strings."""
    parts = body.split("'")
    return "'".join(fn(p) if i % 2 == 0 else p for i, p in enumerate(parts))


_SHAREABLE = ("CARTESIAN_POINT(", "DIRECTION(", "VECTOR(", "AXIS2_PLACEMENT_3D(", "LINE(", "CIRCLE(", "PLANE(",
              "CYLINDRICAL_SURFACE(", "CONICAL_SURFACE(", "SPHERICAL_SURFACE(", "TOROIDAL_SURFACE(")
"""Pure geometry that OpenCascade writes once per use: equal ones are written once and shared (topology,
vertices and edges included, is never merged)."""


def _shared_geometry(ent: dict[int, str], ids: set[int]) -> dict[int, int]:
    """``{duplicate id: kept id}`` for equal geometric entities among ``ids`` (refs compared after merging)."""
    same: dict[int, int] = {}

    def find(i: int) -> int:
        while i in same:
            i = same[i]
        return i

    def key(i: int) -> str:
        return _REF.sub(lambda m: f"#{find(int(m.group(1)))}", _WRAP.sub("", ent[i]))

    candidates = sorted(i for i in ids if ent[i].startswith(_SHAREABLE))
    for _ in range(4):  # points and directions, then vectors and axes, then lines and surfaces
        first: dict[str, int] = {}
        merged = len(same)
        for i in candidates:
            if i in same:
                continue
            k = key(i)
            if k in first:
                same[i] = first[k]
            else:
                first[k] = i
        if len(same) == merged:
            break
    return {i: find(i) for i in same}


def _blocks_from_occ(solids: list) -> list[ShapeBlock]:
    """Translate solids with OpenCascade and cut its text into one :class:`ShapeBlock` per solid."""
    text = _occ_step_text(solids)
    ent = {int(m.group(1)): m.group(2) for m in _ENTITY.finditer(text[text.index("DATA;"):])}

    def refs(i: int) -> list[int]:
        body = ent[i]
        if _has_text(body):  # a '#' inside a string is no reference
            body = "".join(part for k, part in enumerate(body.split("'")) if k % 2 == 0)
        return [int(r) for r in _REF.findall(body)]

    by_name = {}
    for i, body in ent.items():
        if body.startswith("SHAPE_DEFINITION_REPRESENTATION("):
            pds, rep = refs(i)[:2]
            pdf = refs(refs(pds)[0])[0]
            product = refs(pdf)[0]
            by_name[re.match(r"PRODUCT\('([^']*)'", ent[product]).group(1)] = rep
    out = []
    for s in range(len(solids)):
        rep = by_name[f"S{s}"]
        if not ent[rep].startswith("ADVANCED_BREP_SHAPE_REPRESENTATION("):
            raise GeometryBuildError(f"unexpected STEP representation {ent[rep][:40]!r}")
        items = [r for r in refs(rep)[:-1] if not ent[r].startswith("AXIS2_PLACEMENT_3D(")]
        seen, stack = set(), list(items)
        while stack:  # every entity the solid's items reach
            i = stack.pop()
            if i not in seen:
                seen.add(i)
                stack.extend(refs(i))
        same = _shared_geometry(ent, seen)
        kept = [old for old in sorted(seen) if old not in same]
        local = {old: n for n, old in enumerate(kept, start=1)}
        local.update({old: local[to] for old, to in same.items()})
        if len(local) >= 10**_LOCAL_DIGITS:
            raise GeometryBuildError(f"a part solid has {len(local)} STEP entities (limit {10**_LOCAL_DIGITS - 1})")

        def renumber(chunk: str) -> str:
            chunk = _WRAP.sub("", chunk)
            return _REF.sub(lambda m: f"#{_MARK}{local[int(m.group(1))]:0{_LOCAL_DIGITS}d}", chunk)

        lines = [f"#{_MARK}{local[old]:0{_LOCAL_DIGITS}d}="
                 f"{_outside_strings(ent[old], renumber) if _has_text(ent[old]) else renumber(ent[old])};\n"
                 for old in kept]
        out.append(ShapeBlock("".join(lines), tuple(local[i] for i in items)))
    return out


_MISSING = object()


def _disk_key(key: tuple) -> str:
    return f"step:{code_tag()}:{key!r}"


def _is_block(value) -> bool:
    """Whether a cached value is a block as :func:`_to_disk` stores it: (text, tuple of item ids)."""
    return (type(value) is tuple and len(value) == 2 and type(value[0]) is str and type(value[1]) is tuple
            and all(type(i) is int for i in value[1]))


def _from_disk(todo: list[tuple[tuple, Part]]) -> list[tuple[tuple, Part]]:
    """Take the blocks of ``todo`` that the shape cache holds into the process cache; return the others."""
    cache = shape_cache()
    if cache is None:
        return todo
    left = []
    for k, p in todo:
        if p.kind in PER_DESIGN_KINDS:
            left.append((k, p))
            continue
        try:
            got = cache.get(_disk_key(k), default=_MISSING)
        except Exception:  # noqa: BLE001 - a busy or damaged cache is a miss, never an error
            got = _MISSING
        if got is None or _is_block(got):
            _BLOCK_CACHE[k] = None if got is None else ShapeBlock(got[0], got[1])
        else:
            left.append((k, p))
    return left


def _to_disk(made: list[tuple[tuple, Part]]) -> None:
    """Keep the blocks just translated in the shape cache (the kinds that repeat across designs)."""
    cache = shape_cache()
    if cache is None:
        return
    for k, p in made:
        if p.kind in PER_DESIGN_KINDS:
            continue
        block = _BLOCK_CACHE.get(k)
        try:
            cache.set(_disk_key(k), None if block is None else (block.text, block.items))
        except Exception:  # noqa: BLE001 - a full disk or a busy cache only costs the next build the time
            return


def shape_blocks(parts: list[Part], prop_blades: bool = False) -> list[ShapeBlock | None]:
    """The STEP block of each part's local solid (None: no geometry): from the process cache, the shape
    cache on disk (:func:`aircraftverse._cache.shape_cache`) or translated now."""
    keys = [_key(p, prop_blades) for p in parts]
    todo = _from_disk([(k, p) for k, p in zip(keys, parts) if k not in _BLOCK_CACHE])
    solids = [(k, local_solid(p, prop_blades, k)) for k, p in todo]
    with_geometry = [(k, s) for k, s in solids if s is not None]
    new = dict(zip([k for k, _ in with_geometry], _blocks_from_occ([s for _, s in with_geometry]))) \
        if with_geometry else {}
    for k, _ in solids:
        _BLOCK_CACHE[k] = new.get(k)
    _to_disk(todo)
    out = []
    for k in keys:
        _BLOCK_CACHE.move_to_end(k)
        out.append(_BLOCK_CACHE[k])
    while len(_BLOCK_CACHE) > BLOCK_CACHE_SIZE:
        _BLOCK_CACHE.popitem(last=False)
    return out


def _real(v: float) -> str:
    """A Part 21 REAL: shortest round-trip digits, always with a decimal point (``1.E-15``, ``0.``)."""
    s = repr(float(v) + 0.0).upper()
    mantissa, _, exponent = s.partition("E")
    if "." not in mantissa:
        mantissa += "."
    elif mantissa.endswith(".0"):
        mantissa = mantissa[:-1]
    return mantissa + (f"E{exponent}" if exponent else "")


def _string(text: str) -> str:
    """A Part 21 string literal of ASCII ``text`` (quotes doubled, backslashes escaped)."""
    clean = "".join(c if " " <= c <= "~" else "_" for c in text)
    return "'" + clean.replace("\\", "\\\\").replace("'", "''") + "'"


def _shape_names(parts: list[Part]) -> list[str]:
    """A product name per distinct solid: its kind and catalog choice, numbered where one choice has several."""
    names, seen = [], {}
    for p in parts:
        stem = f"{p.kind}:{p.choice}" if p.choice else p.kind
        seen[stem] = seen.get(stem, 0) + 1
        names.append(stem if seen[stem] == 1 else f"{stem}#{seen[stem]}")
    return names


class _Ids:
    """Entity ids handed out in order (``next``), with a look at the next one (``peek``)."""

    def __init__(self) -> None:
        self._next = 1

    def __next__(self) -> int:
        self._next += 1
        return self._next - 1

    def peek(self) -> int:
        return self._next

    def claim(self, n: int) -> int:
        """Hand out ``n``, an id computed ahead (referenced before it is written); it must be the next one."""
        if n != self._next:
            raise GeometryBuildError(f"STEP writer: entity #{n} expected, #{self._next} is next")
        return next(self)


def step_bytes(asm: Assembly, prop_blades: bool = False) -> bytes:
    """``Geom.stp`` of an assembly (see the module docstring): deterministic bytes."""
    distinct: dict[tuple, int] = {}
    first: list[Part] = []
    usage_shape: list[int] = []
    for p in asm.parts:
        key = _key(p, prop_blades)
        if key not in distinct:
            distinct[key] = len(first)
            first.append(p)
        usage_shape.append(distinct[key])
    blocks = shape_blocks(first, prop_blades)
    drawn = [i for i, b in enumerate(blocks) if b is not None]  # shapes with geometry, in walk order
    number = {i: j for j, i in enumerate(drawn, start=1)}      # shape -> j of its #j...... ids
    usages = [(p, number[i]) for p, i in zip(asm.parts, usage_shape) if i in number]

    ids = _Ids()
    lines: list[str] = []

    def put(n: int, body: str) -> None:
        lines.append(f"#{n}={body};\n")

    def product(name: str, representation: int) -> tuple[int, int]:
        """The product entities of a part or the assembly; returns (product definition, product) ids."""
        sdr, pds, pd, pdf, prod, pc, pdc = (next(ids) for _ in range(7))
        put(sdr, f"SHAPE_DEFINITION_REPRESENTATION(#{pds},#{representation})")
        put(pds, f"PRODUCT_DEFINITION_SHAPE('','',#{pd})")
        put(pd, f"PRODUCT_DEFINITION('design','',#{pdf},#{pdc})")
        put(pdf, f"PRODUCT_DEFINITION_FORMATION('','',#{prod})")
        put(prod, f"PRODUCT({_string(name)},{_string(name)},'',(#{pc}))")
        put(pc, "PRODUCT_CONTEXT('',#2,'mechanical')")
        put(pdc, "PRODUCT_DEFINITION_CONTEXT('part definition',#2,'design')")
        return pd, prod

    def axis(origin, z, x) -> int:
        a, o, dz, dx = (next(ids) for _ in range(4))
        put(a, f"AXIS2_PLACEMENT_3D('',#{o},#{dz},#{dx})")
        put(o, "CARTESIAN_POINT('',({}))".format(",".join(_real(v) for v in origin)))
        put(dz, "DIRECTION('',({}))".format(",".join(_real(v) for v in z)))
        put(dx, "DIRECTION('',({}))".format(",".join(_real(v) for v in x)))
        return a

    put(next(ids), "APPLICATION_PROTOCOL_DEFINITION('international standard','automotive_design',2000,#2)")
    put(next(ids), "APPLICATION_CONTEXT('core data for automotive mechanical design processes')")
    top_rep = ids.peek() + 7  # the shape representation right after the assembly's seven product entities
    top_pd, top_prod = product(ASSEMBLY_NAME, top_rep)
    ids.claim(top_rep)
    identity = top_rep + 1
    n_axes = 1 + len(usages)
    ctx = identity + 4 * n_axes
    put(top_rep, "SHAPE_REPRESENTATION('',({}),#{})".format(
        ",".join(f"#{identity + 4 * u}" for u in range(n_axes)), ctx))
    axis((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), (1.0, 0.0, 0.0))
    placements = [axis(p.frame.origin, p.frame.z, p.frame.x) for p, _ in usages]
    length, angle, solid_angle, uncertainty = ctx + 1, ctx + 2, ctx + 3, ctx + 4
    for n in (ctx, length, angle, solid_angle, uncertainty):
        ids.claim(n)
    put(ctx, f"( GEOMETRIC_REPRESENTATION_CONTEXT(3) GLOBAL_UNCERTAINTY_ASSIGNED_CONTEXT((#{uncertainty})) "
             f"GLOBAL_UNIT_ASSIGNED_CONTEXT((#{length},#{angle},#{solid_angle})) "
             "REPRESENTATION_CONTEXT('Context #1','3D Context with UNIT and UNCERTAINTY') )")
    put(length, "( LENGTH_UNIT() NAMED_UNIT(*) SI_UNIT(.MILLI.,.METRE.) )")
    put(angle, "( NAMED_UNIT(*) PLANE_ANGLE_UNIT() SI_UNIT($,.RADIAN.) )")
    put(solid_angle, "( NAMED_UNIT(*) SI_UNIT($,.STERADIAN.) SOLID_ANGLE_UNIT() )")
    put(uncertainty, f"UNCERTAINTY_MEASURE_WITH_UNIT(LENGTH_MEASURE(1.E-07),#{length},"
                     "'distance_accuracy_value','confusion accuracy')")
    put(next(ids), f"PRODUCT_RELATED_PRODUCT_CATEGORY('part',$,(#{top_prod}))")

    names = _shape_names([first[i] for i in drawn])
    usage_number = itertools.count(1)
    by_shape: dict[int, list[int]] = {}
    for u, (_, j) in enumerate(usages):
        by_shape.setdefault(j, []).append(u)
    for j, i in enumerate(drawn, start=1):
        block = blocks[i]
        rep = ids.peek() + 7  # the representation follows the product's seven entities
        pd, prod = product(names[j - 1], rep)
        ids.claim(rep)
        items = ",".join(f"#{j}{k:0{_LOCAL_DIGITS}d}" for k in block.items)
        put(rep, f"ADVANCED_BREP_SHAPE_REPRESENTATION('',(#{identity},{items}),#{ctx})")
        lines.append(block.text.replace(_MARK, str(j)))
        for u in by_shape[j]:
            cdsr, rr, idt, pds, nauo = (next(ids) for _ in range(5))
            put(cdsr, f"CONTEXT_DEPENDENT_SHAPE_REPRESENTATION(#{rr},#{pds})")
            put(rr, f"( REPRESENTATION_RELATIONSHIP('','',#{rep},#{top_rep}) "
                    f"REPRESENTATION_RELATIONSHIP_WITH_TRANSFORMATION(#{idt}) SHAPE_REPRESENTATION_RELATIONSHIP() )")
            put(idt, f"ITEM_DEFINED_TRANSFORMATION('','',#{identity},#{placements[u]})")
            put(pds, f"PRODUCT_DEFINITION_SHAPE('Placement','Placement of an item',#{nauo})")
            put(nauo, f"NEXT_ASSEMBLY_USAGE_OCCURRENCE('{next(usage_number)}',{_string(usages[u][0].name)},'',"
                      f"#{top_pd},#{pd},$)")
        put(next(ids), f"PRODUCT_RELATED_PRODUCT_CATEGORY('part',$,(#{prod}))")

    header = ("ISO-10303-21;\nHEADER;\nFILE_DESCRIPTION(('aircraftverse design assembly'),'2;1');\n"
              f"FILE_NAME({_string(ASSEMBLY_NAME)},'{STEP_TIMESTAMP}',(''),(''),'aircraftverse','aircraftverse','');\n"
              "FILE_SCHEMA(('AUTOMOTIVE_DESIGN { 1 0 10303 214 1 1 1 1 }'));\nENDSEC;\nDATA;\n")
    return (header + "".join(lines) + "ENDSEC;\nEND-ISO-10303-21;\n").encode("ascii")


def write_step(asm: Assembly, path, prop_blades: bool = False) -> None:
    """Write ``Geom.stp`` (see :func:`step_bytes`) atomically."""
    write_atomic(Path(path), step_bytes(asm, prop_blades))


def read_step(path) -> dict:
    """``{instance name: build123d Solid}`` of a ``Geom.stp``, placed in the CAD frame (mm).

    Names come from the usage occurrences (this project's files) or, where those carry none, from
    the products (one product per instance, as Creo writes them).
    """
    from OCP.IFSelect import IFSelect_ReturnStatus
    from OCP.STEPCAFControl import STEPCAFControl_Reader
    from OCP.TCollection import TCollection_AsciiString, TCollection_ExtendedString
    from OCP.TDataStd import TDataStd_Name
    from OCP.TDF import TDF_Label
    from OCP.TDocStd import TDocStd_Document
    from OCP.TopLoc import TopLoc_Location
    from OCP.XCAFDoc import XCAFDoc_DocumentTool
    from OCP.collections import Sequence_TDF_Label

    from .brep import _b3d

    bd = _b3d()
    _quiet_occ()
    doc = TDocStd_Document(TCollection_ExtendedString("XCAF"))
    reader = STEPCAFControl_Reader()
    reader.SetNameMode(True)
    if reader.ReadFile(str(path)) != IFSelect_ReturnStatus.IFSelect_RetDone or not reader.Transfer(doc):
        raise GeometryBuildError("cannot read STEP file", file=str(path))
    tool = XCAFDoc_DocumentTool.ShapeTool_s(doc.Main())

    def name(label) -> str:
        attr = TDataStd_Name()
        if not label.FindAttribute(TDataStd_Name.GetID_s(), attr):
            return ""
        return TCollection_AsciiString(attr.Get()).ToCString()

    out = {}

    def walk(label, loc) -> None:
        children = Sequence_TDF_Label()
        tool.GetComponents_s(label, children)
        for j in range(1, children.Length() + 1):
            usage = children.Value(j)
            ref = TDF_Label()
            tool.GetReferredShape_s(usage, ref)
            here = loc * tool.GetLocation_s(usage)
            if tool.IsAssembly_s(ref):
                walk(ref, here)
                continue
            label_name = name(usage)
            if not label_name or label_name.startswith("=>") or label_name == _CREO_USAGE_NAME:
                label_name = name(ref)
            solid = bd.Solid(tool.GetShape_s(ref).Located(here))
            solid.label = label_name
            out[label_name] = solid

    free = Sequence_TDF_Label()
    tool.GetFreeShapes(free)
    for j in range(1, free.Length() + 1):
        walk(free.Value(j), TopLoc_Location())
    return out


__all__ = ["step_bytes", "write_step", "read_step", "shape_blocks", "clear_block_cache", "ShapeBlock"]
