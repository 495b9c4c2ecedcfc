"""``evaluate(tree)``: run one design through every stage and collect its eight files.

Stages run in order — ``design`` (sequence + netlist), ``geometry`` (placement, solids, STEP, STL,
point cloud, mass properties, interferences, drag areas), ``physics`` (flight-dynamics model and
trim sweep → ``trims.npy``, ``output.json``). A stage that raises marks the record
``failed:<stage>`` with the error message and stops that design; it never stops a dataset build.
"""

from __future__ import annotations

import json
import time
import traceback
from dataclasses import dataclass
from typing import TYPE_CHECKING

from ..design import compile_netlist, count_parts
from ..design.nodes import DesignTree
from ..design.load import SEQ, design_files
from ..errors import AircraftVerseError
from .record import DESIGN_FILES, DesignRecord, Status, StatusKind

if TYPE_CHECKING:  # the geometry stage (OpenCascade) loads only when a design reaches it
    from ..design.netlist import Netlist
    from ..geometry.stage import GeometryResult

DEFAULT_POINTS = 10_000


@dataclass(frozen=True)
class EvaluateOptions:
    """What to compute for each design.

    Attributes
    ----------
    points
        Number of point-cloud samples (10,000 as in the paper; the released files hold 1000).
    geometry, physics
        Run those stages (turning one off leaves its files out).
    turns
        Also run the two turning trim passes (their metrics feed ``output.json`` as in the original).
    stl_ascii
        Write ``cadfile.stl`` as ASCII (the original's form) instead of binary.
    artifacts
        Which of the eight files to produce (default all); work whose only result is a file left
        out is skipped (no B-rep without ``Geom.stp``, no STL bytes without ``cadfile.stl``). The
        files that are produced are byte-identical to a full evaluation's.
    """

    points: int = DEFAULT_POINTS
    geometry: bool = True
    physics: bool = True
    turns: bool = True
    stl_ascii: bool = False
    artifacts: tuple[str, ...] = DESIGN_FILES

    def __post_init__(self):
        unknown = [a for a in self.artifacts if a not in DESIGN_FILES]
        if unknown:
            raise AircraftVerseError(f"unknown artifact {unknown[0]!r}; expected some of: {', '.join(DESIGN_FILES)}")


@dataclass
class StageContext:
    """What one design's stages hand on to the next: the inputs, then each stage's result."""

    tree: DesignTree
    seed: int = 0
    k: int = 0
    netlist: Netlist | None = None
    geometry: GeometryResult | None = None  # the geometry stage's result (typing only: geometry loads lazily)
    trimmed_speeds: int | None = None


def _stage_design(ctx: StageContext, rec: DesignRecord, catalog, options) -> None:
    tree = ctx.tree
    netlist = compile_netlist(tree, catalog)
    ctx.netlist = netlist
    rec.files.update(design_files(tree, netlist))
    counts = count_parts(tree)
    fwc = tree.fuselageWithComponents
    s = rec.summary
    s.hub_type, s.battery = tree.hub.node_type, fwc.battery.batteryType
    s.n_propellers, s.n_wings, s.n_batteries = counts.propellers, counts.wings, fwc.N_BATTERIES
    s.n_components, s.sequence_length = len(netlist.components), len(json.loads(rec.files[SEQ]))


def _stage_geometry(ctx: StageContext, rec: DesignRecord, catalog, options: EvaluateOptions) -> None:
    from . import stages

    stages.geometry(ctx, rec, catalog, options)


def _stage_physics(ctx: StageContext, rec: DesignRecord, catalog, options: EvaluateOptions) -> None:
    from . import stages

    stages.physics(ctx, rec, catalog, options)


STAGES = (("design", _stage_design), ("geometry", _stage_geometry), ("physics", _stage_physics))


def evaluate(tree: DesignTree, catalog=None, options: EvaluateOptions = EvaluateOptions(), *,
             k: int | None = None, seed: int = 0) -> DesignRecord:
    """Evaluate one design through every stage; never raises for a design's own failure.

    Parameters
    ----------
    tree
        The design.
    catalog
        The component catalog (default ``Catalog.load()``).
    options
        What to compute (:class:`EvaluateOptions`).
    k, seed
        The design's index and dataset seed; the point-cloud sampling is seeded from them.

    Returns
    -------
    DesignRecord
        Files, status (``ok``, ``no_trim`` or ``failed:<stage>``), error, timings, summary.
    """
    if catalog is None:
        from ..catalog import Catalog

        catalog = Catalog.load()
    rec = DesignRecord(name=tree.name, k=k)
    ctx = StageContext(tree, seed, k if k is not None else 0)
    for stage, fn in STAGES:
        skipped = (stage == "geometry" and not options.geometry) or \
            (stage == "physics" and not (options.physics and options.geometry))
        if skipped:
            continue
        t0 = time.perf_counter()
        try:
            fn(ctx, rec, catalog, options)
        except Exception as err:  # a design's failure is data, not a crash
            rec.status = Status.failed(stage)
            rec.error = f"{type(err).__name__}: {err}"
            rec.summary.traceback = traceback.format_exc(limit=6)
            rec.timings_s[stage] = time.perf_counter() - t0
            break
        rec.timings_s[stage] = time.perf_counter() - t0
    if rec.is_ok and ctx.trimmed_speeds == 0:
        rec.status = Status(StatusKind.NO_TRIM)
    rec.files = {name: data for name, data in rec.files.items() if name in options.artifacts}
    rec.timings_s["total"] = sum(rec.timings_s.values())
    return rec
