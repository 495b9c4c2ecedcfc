"""The part split of ``cadfile.stl``: which triangles belong to which kind of part, where it can be known."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

from .files import design_file, stl_triangles


@dataclass(frozen=True)
class PartRun:
    """``triangles`` consecutive STL triangles of parts of one kind (``motor``, ``wing`` …)."""

    kind: str
    triangles: int


@dataclass(frozen=True)
class PartSplit:
    """The STL's triangles as runs of part kinds (``known``), or why that is not known (``reason``)."""

    known: bool
    reason: str = ""
    runs: list[PartRun] = field(default_factory=list)


def _stl_count(path: Path) -> int:
    n = stl_triangles(path)
    return n if n is not None else path.read_bytes().count(b"endfacet")


@lru_cache(maxsize=512)
def _split(stl: str, netlist: str, stamp: tuple) -> PartSplit:
    try:
        from ..design import load_netlist
        from ..geometry import place
        from ..geometry.shapes import to_meshes
    except ImportError as err:  # the cad extra (manifold3d) is not installed
        return PartSplit(False, f"the part split needs the cad extra ({err.name} is not installed)")
    try:
        asm = place(load_netlist(netlist))
        meshes = to_meshes(asm)
    except Exception as err:  # a netlist made elsewhere may fail anywhere in placement: best effort only
        return PartSplit(False, f"the parts cannot be placed from design_low_level.json ({type(err).__name__})")
    total = _stl_count(Path(stl))
    if sum(len(m.faces) for m in meshes) != total:
        return PartSplit(False, "cadfile.stl was not meshed by this project from design_low_level.json "
                                "(its triangles do not match the placed parts)")
    runs: list[PartRun] = []
    for m in meshes:
        kind = asm[m.name].kind
        if runs and runs[-1].kind == kind:
            runs[-1] = PartRun(kind, runs[-1].triangles + len(m.faces))
        else:
            runs.append(PartRun(kind, len(m.faces)))
    return PartSplit(True, "", runs)


def part_split(root: Path, folder: str | None) -> PartSplit:
    """Re-place the design's parts from its netlist and match their meshes to ``cadfile.stl`` (cached)."""
    stl = design_file(root, folder, "cadfile.stl")
    netlist = design_file(root, folder, "design_low_level.json")
    if stl is None or netlist is None:
        return PartSplit(False, "cadfile.stl or design_low_level.json is missing")
    try:
        stamp = (stl.stat().st_mtime_ns, netlist.stat().st_mtime_ns)
    except OSError:
        return PartSplit(False, "cadfile.stl or design_low_level.json is missing")
    return _split(str(stl), str(netlist), stamp)
