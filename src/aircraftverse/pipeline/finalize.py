"""End of a build: index, splits, data card, Croissant metadata and the summary figure."""

from __future__ import annotations

import hashlib
import json
from collections import Counter
from datetime import date
from pathlib import Path

from .. import __version__
from .._io import write_atomic
from .index import OUTPUT_KEYS, SPLIT_FRACTIONS, index_rows, write_index, write_splits
from .provenance import Environment
from .record import failed_mask, status_kinds
from .store import BUILD_INFO, CROISSANT, DATACARD, FIGURES_DIR, INDEX, read_build_info
from .stats import PAPER_PROPELLER_COUNTS, PAPER_WING_COUNTS, summary_figure, summary_table

FIGURE = f"{FIGURES_DIR}/summary.png"


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _earlier_environments(old: dict, current: dict) -> list[dict]:
    """The environments of an earlier ``build.json`` that differ from the one that follows them (oldest first),
    without those at the end that are ``current``."""
    envs = [e for e in old.get("earlier_environments", []) if isinstance(e, dict)]
    if isinstance(old.get("environment"), dict):
        envs.append(old["environment"])
    out = [e for i, e in enumerate(envs) if i == 0 or e != envs[i - 1]]
    while out and out[-1] == current:
        out.pop()
    return out


def finalize_dataset(root, spec, result=None, environment: Environment | None = None) -> dict:
    """Write ``index.parquet``, ``splits.json``, ``DATACARD.md``, ``croissant.json``, the figure and ``build.json``
    (``environment``: the run's, default this process's)."""
    import pandas as pd

    root = Path(root)
    rows = index_rows(root)
    write_index(root, rows)
    write_splits(root, rows)
    df = pd.DataFrame(rows)
    if not df.empty:
        summary_figure(df, root / FIGURE)
    env = (environment or Environment.current()).to_dict()
    info = {"spec": spec.to_dict(), "aircraftverse_version": __version__, "environment": env}
    earlier = _earlier_environments(read_build_info(root), env)
    if earlier:
        info["earlier_environments"] = earlier
    if result is not None:
        info["last_run"] = {"built": result.built, "failed": result.failed, "skipped": result.skipped,
                            "wall_s": round(result.wall_s, 3)}
        if result.screening is not None:
            info["screening"] = result.screening
    write_atomic(root / BUILD_INFO, json.dumps(info, indent=1))
    write_atomic(root / DATACARD, datacard(df, spec, info))
    write_atomic(root / CROISSANT, json.dumps(croissant(root, df, spec), indent=1))
    return info


def _count_table(df, col, paper) -> str:
    ok = df[~failed_mask(df["status"])]
    ours = ok[col].dropna().astype(int).value_counts().to_dict() if col in ok else {}
    keys = sorted(set(ours) | set(paper))
    n_ours, n_paper = max(1, sum(ours.values())), sum(paper.values())
    lines = ["| count | this dataset | share | paper (27,714) | share |", "|---|---|---|---|---|"]
    for k in keys:
        lines.append(f"| {k} | {ours.get(k, 0)} | {ours.get(k, 0) / n_ours:.1%} | {paper.get(k, 0)} | "
                     f"{paper.get(k, 0) / n_paper:.1%} |")
    return "\n".join(lines)


def datacard(df, spec, info) -> str:
    """The data card, written from the actual run (counts, distributions, failures, provenance)."""
    n = len(df)
    status = dict(Counter(status_kinds(df["status"])).most_common()) if n else {}
    failures = df[failed_mask(df["status"])]["status"].value_counts().to_dict() if n else {}
    s = spec
    shares = "/".join(str(int(SPLIT_FRACTIONS[part] * 100)) for part in ("train", "val", "test"))
    env = Environment.from_dict(info.get("environment"))
    env_text = env.summary() if env is not None else "an unrecorded environment."
    earlier = [e for e in map(Environment.from_dict, info.get("earlier_environments", [])) if e is not None]
    earlier_text = (f" Earlier runs of this build: {' '.join(e.summary() for e in earlier)}" if earlier else "")
    text = f"""# Data card: aircraftverse dataset

Generated {date.today().isoformat()} by aircraftverse {info['aircraftverse_version']} (an open
re-implementation of AircraftVerse, Cobb et al. 2023) with
`aircraftverse build --n {s.n} --seed {s.seed} --points {s.points}`.

## Motivation

A large, multimodal set of electric UAV designs with performance labels, for learning surrogate
models of aircraft performance and for generative design — the purpose of AircraftVerse, rebuilt
with open tools so that anyone can regenerate, extend or enlarge it.

## Summary

{"```" + chr(10) + summary_table(df) + chr(10) + "```" if n else "(no designs)"}

Status counts: {", ".join(f"{k} {v}" for k, v in status.items()) or "none"}.
Failures by stage: {", ".join(f"{k} {v}" for k, v in failures.items()) or "none"}.

## Composition

Each `design_<k>/` folder holds the eight AircraftVerse files: `design_tree.json` (symbolic design
tree), `design_seq.json` (its pre-order sequence), `design_low_level.json` (component netlist),
`Geom.stp` (STEP assembly, mm), `cadfile.stl` (mm, z down), `pointCloud.npy` (float32, {s.points} × 3,
mm), `output.json` (16 performance metrics) and `trims.npy` (51 × 12 steady trims at 0–50 m/s).
`index.parquet` has one row per design (status, hub type, counts, every `output.json` field,
per-stage timings, split); `splits.json` holds the fixed {shares} split (hash of the design id);
`records/` the per-design status and timings.

Propellers per design, against the paper's Figure 4:

{_count_table(df, "n_propellers", PAPER_PROPELLER_COUNTS) if n else ""}

Wings per design:

{_count_table(df, "n_wings", PAPER_WING_COUNTS) if n else ""}

The paper's dataset was half raw generator output and half output filtered by a hover classifier,
then curated for diversity; this dataset is the raw generator (with the released data's
battery-driven fuselage sizing), limited to {s.min_props}–{s.max_props} propellers and
{s.min_wings}–{s.max_wings} wings, so the counts differ.

## Collection process

Designs are drawn by the probabilistic grammar generator (design k depends only on (seed, k)),
compiled to a netlist, placed and meshed without CAD licences (OpenCascade/manifold3d), and flown
through an open flight-dynamics model reproducing the SwRI FDM's trim procedure. No people or
personal data are involved.

Computed with {env_text}{earlier_text} The chain's arithmetic does not depend on the BLAS kernel the
CPU selects, so the same versions (`requirements.lock`) give the same files on other x86-64 machines; on a
CPU without FMA, glibc's libm changes the last digits of some numbers (the project's docs/pipeline.md).

## Preprocessing

None beyond the pipeline itself: every generated design within the propeller/wing limits is kept,
including designs that cannot fly (all-zero `output.json`, status `no_trim`) and designs whose
evaluation failed (status `failed:<stage>` in the index, no folder).

## Uses and limits

For surrogate modelling of UAV performance, generative design and geometric learning. The physics
is a steady-trim model (no transients, constant-voltage battery, analytic body drag); geometry is a
re-derivation of the original CAD, not Creo output. Mass, drag and interference counts are
estimates calibrated on the public reference designs.

## Distribution and maintenance

Rebuild or extend the dataset with the same command (`--resume` continues an interrupted build;
design k depends only on (seed, k), so a larger `--n` adds designs without changing existing ones).
Issues and updates: the aircraftverse project.

## Licences and provenance

Code: MIT. Component figures: AircraftVerse corpus (MIT), APC propeller performance data, SwRI
UAV corpus (see the project's NOTICE). Generated data: CC BY 4.0 suggested, attribution to the
aircraftverse project and to AircraftVerse (Cobb et al. 2023).
"""
    return text


#: the JSON-LD context of Croissant 1.0 (the dataset's and its exports' metadata)
CROISSANT_CONTEXT = {
    "@language": "en", "@vocab": "https://schema.org/", "sc": "https://schema.org/",
    "cr": "http://mlcommons.org/croissant/", "rai": "http://mlcommons.org/croissant/RAI/",
    "dct": "http://purl.org/dc/terms/", "citeAs": "cr:citeAs", "column": "cr:column",
    "equivalentProperty": "cr:equivalentProperty",
    "conformsTo": "dct:conformsTo", "data": {"@id": "cr:data", "@type": "@json"},
    "dataType": {"@id": "cr:dataType", "@type": "@vocab"}, "examples": {"@id": "cr:examples", "@type": "@json"},
    "extract": "cr:extract", "field": "cr:field", "fileProperty": "cr:fileProperty",
    "fileObject": "cr:fileObject", "fileSet": "cr:fileSet", "format": "cr:format", "includes": "cr:includes",
    "isLiveDataset": "cr:isLiveDataset", "jsonPath": "cr:jsonPath", "key": "cr:key", "md5": "cr:md5",
    "parentField": "cr:parentField", "path": "cr:path", "recordSet": "cr:recordSet",
    "references": "cr:references", "regex": "cr:regex", "repeated": "cr:repeated", "replace": "cr:replace",
    "samplingRate": "cr:samplingRate", "separator": "cr:separator", "source": "cr:source",
    "subField": "cr:subField", "transform": "cr:transform",
}


def croissant_provenance() -> dict:
    """The Croissant fields every dataset and export shares: licence, source, version, date, citation, creator."""
    return {
        "license": "https://creativecommons.org/licenses/by/4.0/",
        "url": "https://doi.org/10.5281/zenodo.6525446",
        "version": "1.0.0",
        "datePublished": date.today().isoformat(),
        "citeAs": "Cobb et al., AircraftVerse: A Large-Scale Multimodal Dataset of Aerial Vehicle Designs, "
                  "NeurIPS 2023 Datasets and Benchmarks",
        "creator": {"@type": "sc:Organization", "name": "aircraftverse project"},
    }


def croissant(root, df, spec) -> dict:
    """Croissant 1.0 metadata (JSON-LD) for the dataset: files, file sets and the index record set."""
    root = Path(root)
    fields = []
    dtypes = {"id": "sc:Text", "folder": "sc:Text", "status": "sc:Text", "error": "sc:Text", "hub_type": "sc:Text",
              "battery": "sc:Text", "split": "sc:Text"}
    for col in (df.columns if len(df) else ["id", "status", "split"]):
        kind = dtypes.get(col, "sc:Integer" if col in ("k", "n_propellers", "n_wings", "n_batteries", "n_components",
                                                       "sequence_length") else "sc:Float")
        fields.append({
            "@type": "cr:Field", "@id": f"designs/{col}", "name": col,
            "description": f"AircraftVerse output.json key {col}" if col in OUTPUT_KEYS else f"index column {col}",
            "dataType": kind, "source": {"fileObject": {"@id": "index.parquet"}, "extract": {"column": col}},
        })
    index_path = root / INDEX
    return {
        "@context": CROISSANT_CONTEXT,
        "@type": "sc:Dataset",
        "conformsTo": "http://mlcommons.org/croissant/1.0",
        "name": "aircraftverse-dataset",
        "description": (f"{len(df)} procedurally generated electric UAV designs (seed {spec.seed}) in the "
                        "AircraftVerse format: design trees, sequences, netlists, STEP, STL, point clouds, "
                        "trim tables and performance metrics."),
        **croissant_provenance(),
        "distribution": [
            {"@type": "cr:FileObject", "@id": "index.parquet", "name": "index.parquet", "contentUrl": "index.parquet",
             "encodingFormat": "application/x-parquet", "sha256": _sha256(index_path) if index_path.exists() else ""},
            {"@type": "cr:FileSet", "@id": "design-json", "name": "design-json", "encodingFormat": "application/json",
             "includes": "design_*/*.json"},
        ] + [file_set for file_set, artifact in (
            ({"@type": "cr:FileSet", "@id": "design-geometry", "name": "design-geometry",
              "encodingFormat": "model/stl", "includes": "design_*/cadfile.stl"}, "cadfile.stl"),
            ({"@type": "cr:FileSet", "@id": "design-step", "name": "design-step", "encodingFormat": "model/step",
              "includes": "design_*/Geom.stp"}, "Geom.stp"),
            ({"@type": "cr:FileSet", "@id": "design-arrays", "name": "design-arrays",
              "encodingFormat": "application/x-npy", "includes": "design_*/*.npy"}, None),
        ) if artifact is None or artifact in spec.artifacts],
        "recordSet": [{"@type": "cr:RecordSet", "@id": "designs", "name": "designs",
                       "description": "one record per design (index.parquet)", "field": fields}],
    }
