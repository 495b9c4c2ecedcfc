"""The whole geometry stage in one call: place → solids → meshes → mass, interferences, drag (+ files)."""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._io import npy_bytes, write_atomic
from .assembly import Assembly
from .drag import DragAreas, drag_areas
from .files import DEFAULT_POINTS, sample_points, stl_bytes
from .interference import Interference, interferences
from .massprops import DEFAULT_MATERIALS, MassProperties, Materials, mass_properties
from .placement import place
from .shapes import PartMesh, assembly_manifolds, manifold_arrays


@dataclass(eq=False)
class GeometryResult:
    """Everything the geometry stage computes for one design (``timings_s`` per step [s])."""

    assembly: Assembly
    meshes: list[PartMesh]
    mass: MassProperties
    interferences: list[Interference]
    drag: DragAreas
    points: np.ndarray
    timings_s: dict = field(default_factory=dict)

    def summary(self) -> dict:
        """JSON-ready ``massprops.json`` content (SI plus the FDM mm / kg·mm² forms)."""
        m, d = self.mass, self.drag
        return {
            "name": self.assembly.name,
            "mass_kg": m.mass_kg,
            "cg_m": m.cg_m.tolist(),
            "inertia_kgm2": m.inertia_kg_m2.tolist(),
            "fdm": {**m.fdm_dict(), **d.fdm_dict()},
            "drag_areas_m2": {"X_fuseuu": d.X_fuseuu, "Y_fusevv": d.Y_fusevv, "Z_fuseww": d.Z_fuseww},
            "drag_center_m": d.center_m.tolist(),
            "interferences": [{"part1": i.part1, "part2": i.part2, "volume_mm3": i.volume_mm3}
                              for i in self.interferences],
            "propellers": [{"motor": p.motor, "propeller": p.propeller, "position_mm": p.position_mm.tolist(),
                            "thrust_axis": p.thrust_axis.tolist(), "direction": p.direction,
                            "prop_type": p.prop_type, "diameter_mm": p.diameter_mm}
                           for p in self.assembly.propulsors],
            "wings": [{"name": w.name, "position_mm": w.position_mm.tolist(), "normal": w.normal.tolist(),
                       "span_mm": w.span_mm, "chord1_mm": w.chord1_mm, "chord2_mm": w.chord2_mm,
                       "naca": w.naca, "load": w.load} for w in self.assembly.wings],
            "coordinate_frame": "AircraftVerse CAD frame: x aft (grammar Forward = -x), y right, z down",
        }


def build_geometry(design, catalog=None, n_points: int = DEFAULT_POINTS, seed: int = 0,
                   materials: Materials = DEFAULT_MATERIALS, prop_blades: bool = False) -> GeometryResult:
    """Run the geometry stage (no B-rep, no files): the fast path used for datasets."""
    t = {}
    t0 = time.perf_counter()
    asm = design if isinstance(design, Assembly) else place(design, catalog)
    t["place"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    manifolds = assembly_manifolds(asm, prop_blades)
    t["solids"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    meshes = [PartMesh(n, *manifold_arrays(m)) for n, m in manifolds.items()]
    t["meshes"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    mass = mass_properties(asm, materials, manifolds)
    t["mass"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    inter = interferences(asm, manifolds)
    t["interferences"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    drag = drag_areas(asm)
    t["drag"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    pts = sample_points(meshes, n_points, seed)
    t["points"] = time.perf_counter() - t0
    return GeometryResult(asm, meshes, mass, inter, drag, pts, t)


def cad_files(result: GeometryResult, ascii_stl: bool = False, step: bool = True,
              prop_blades: bool = False) -> tuple[dict[str, bytes], dict]:
    """The bytes of ``Geom.stp`` (if ``step``), ``cadfile.stl``, ``pointCloud.npy``, ``massprops.json``; timings [s]."""
    t, files = {}, {}
    if step:
        from .step import step_bytes

        t0 = time.perf_counter()
        files["Geom.stp"] = step_bytes(result.assembly, prop_blades)
        t["step"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    files["cadfile.stl"] = stl_bytes(result.meshes, ascii=ascii_stl)
    files["pointCloud.npy"] = npy_bytes(np.asarray(result.points, dtype=np.float32))
    files["massprops.json"] = (json.dumps(result.summary(), indent=2) + "\n").encode()
    t["files"] = time.perf_counter() - t0
    return files, t


def write_cad(result: GeometryResult, out_dir, ascii_stl: bool = False, step: bool = True,
              prop_blades: bool = False) -> dict:
    """Write ``Geom.stp``, ``cadfile.stl``, ``pointCloud.npy`` and ``massprops.json``; returns step timings [s]."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    files, t = cad_files(result, ascii_stl, step, prop_blades)
    for name, data in files.items():
        write_atomic(out / name, data)
    return t
