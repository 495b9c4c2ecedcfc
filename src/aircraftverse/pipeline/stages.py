"""The geometry and physics stages of :func:`~aircraftverse.pipeline.evaluate.evaluate`.

Geometry: placement, closed part meshes, mass properties, interferences, drag areas and the point
cloud (:func:`aircraftverse.geometry.stage.build_geometry`), then the B-rep assembly as
``Geom.stp`` and the meshes as ``cadfile.stl``. Physics: the flight model of the placed design
with the geometry's mass properties and drag areas, the trim sweep (straight flight and, by
default, the two turning passes), ``trims.npy`` and ``output.json``.
"""

from __future__ import annotations

import hashlib
import json
from typing import TYPE_CHECKING

import numpy as np

from .._io import npy_bytes
from ..geometry.step import STEP_TIMESTAMP as _step_timestamp
from ..geometry.step import step_bytes  # Geom.stp of an assembly (re-exported: the stage's file writer)

if TYPE_CHECKING:
    from .evaluate import StageContext

#: fixed STEP header time stamp, so that the same design always gives the same bytes
STEP_TIMESTAMP = _step_timestamp.encode()


def point_seed(seed: int, k: int) -> int:
    """Seed of design ``k``'s point-cloud sampling, derived from the dataset seed."""
    digest = hashlib.sha256(f"points:{seed}:{k}".encode()).digest()
    return int.from_bytes(digest[:8], "big")


def geometry(ctx: StageContext, rec, catalog, options) -> None:
    """Run the geometry stage: fills ``Geom.stp``, ``cadfile.stl``, ``pointCloud.npy`` and the summary."""
    from ..geometry.files import stl_bytes
    from ..geometry.stage import build_geometry

    res = build_geometry(ctx.netlist, catalog, n_points=options.points, seed=point_seed(ctx.seed, ctx.k))
    ctx.geometry = res
    if "Geom.stp" in options.artifacts:
        rec.files["Geom.stp"] = step_bytes(res.assembly)
    if "cadfile.stl" in options.artifacts:
        rec.files["cadfile.stl"] = stl_bytes(res.meshes, ascii=options.stl_ascii)
    rec.files["pointCloud.npy"] = npy_bytes(np.asarray(res.points, dtype=np.float32))
    d = res.drag
    s = rec.summary
    s.mass_kg, s.interference_count = float(res.mass.mass_kg), len(res.interferences)
    s.drag_X_fuseuu_m2, s.drag_Y_fusevv_m2, s.drag_Z_fuseww_m2 = float(d.X_fuseuu), float(d.Y_fusevv), float(d.Z_fuseww)
    s.geometry_times_s = {step: float(seconds) for step, seconds in res.timings_s.items()}


def physics(ctx: StageContext, rec, catalog, options) -> None:
    """Run the flight-dynamics stage: fills ``trims.npy``, ``output.json`` and the summary."""
    from ..physics import sweep
    from ..physics.designs import model_from_assembly

    res = ctx.geometry
    d = res.drag
    model = model_from_assembly(
        res.assembly, ctx.netlist, catalog,
        mass_kg=res.mass.mass_kg, cg_m=res.mass.cg_m, inertia_kg_m2=res.mass.inertia_kg_m2,
        drag_areas_m2=(d.X_fuseuu, d.Y_fusevv, d.Z_fuseww), drag_center_m=d.center_m, source=rec.name,
    )
    report = sweep(model, turns=options.turns, interferences=len(res.interferences))
    trims = np.asarray(report.trims_array(), dtype=np.float64)[:51]
    output = report.output_json()
    rec.files["output.json"] = json.dumps(output).encode()
    rec.files["trims.npy"] = npy_bytes(trims)
    rec.summary.output = output
    trimmed = int(np.count_nonzero(np.any(trims != 0.0, axis=1)))
    rec.summary.trimmed_speed_count = trimmed
    ctx.trimmed_speeds = trimmed
