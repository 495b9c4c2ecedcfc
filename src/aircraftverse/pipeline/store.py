"""Durable dataset writing: each design folder appears whole (temporary folder + rename) or not at all."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

from .._io import write_atomic, write_folder
from .record import DESIGN_FILES, DesignRecord, is_failed

# The layout of a dataset folder (besides the design_<k>/ folders): one description for the builder,
# the readers and the command line.
RECORDS_DIR = "records"            # one JSON record per design: status, error, summary, timings
INDEX = "index.parquet"            # one row per design (pipeline.index)
SPLITS = "splits.json"             # the fixed, seeded train/val/test split
BUILD_INFO = "build.json"          # the build specification and the last run's counts
DATACARD = "DATACARD.md"
CROISSANT = "croissant.json"
FIGURES_DIR = "figures"
SCREENING = "screening.jsonl"      # every draw a --filter build screened
LEARN_CACHE = "learn_cache"        # the learning package's feature cache
DATASET_ENTRIES = (RECORDS_DIR, INDEX, SPLITS, DATACARD, CROISSANT, FIGURES_DIR, BUILD_INFO, SCREENING, LEARN_CACHE)
"""Every entry a dataset folder holds besides its design folders."""


def read_build_info(root) -> dict:
    """A dataset's ``build.json`` as a dict; {} when it is missing, unreadable or not a JSON object."""
    try:
        info = json.loads((Path(root) / BUILD_INFO).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    return info if isinstance(info, dict) else {}


def design_folder_name(k: int) -> str:
    """Folder name of design ``k`` (``design_<k>``, as in AircraftVerse)."""
    return f"design_{k}"


def write_design_folder(record: DesignRecord, folder: Path) -> None:
    """Write the record's files into ``folder`` atomically (replacing an older folder of that name)."""
    write_folder(folder, {name: record.files[name] for name in DESIGN_FILES if name in record.files},
                 replace=True, fsync=True)


def record_meta(record: DesignRecord, seed: int) -> dict:
    """The per-design metadata kept beside the folders (status, error, timings, summary)."""
    meta = {"k": record.k, "name": record.name, "seed": seed, "status": str(record.status), "error": record.error,
            "timings_s": {k: round(v, 6) for k, v in record.timings_s.items()}}
    meta.update(record.summary.to_row())
    if record.summary.traceback is not None:
        meta["traceback"] = record.summary.traceback
    return meta


def store_record(record: DesignRecord, root: Path, seed: int) -> dict:
    """Write design ``record.k`` under ``root``: its folder (if it got that far) then its metadata.

    A failed design gets no folder (a stale folder of an earlier run is removed) but its metadata
    is written, so the failure is recorded in the index.
    """
    root = Path(root)
    folder = root / design_folder_name(record.k)
    if record.is_ok:
        write_design_folder(record, folder)
    elif folder.exists():
        shutil.rmtree(folder)
    meta = record_meta(record, seed)
    write_atomic(root / RECORDS_DIR / f"{design_folder_name(record.k)}.json",
                 json.dumps(meta, indent=1, sort_keys=True))
    return meta


def finished_designs(root: Path) -> dict[int, dict]:
    """Designs already finished under ``root``: ``{k: metadata}`` for ok/no_trim records whose folder exists."""
    root = Path(root)
    done = {}
    rec_dir = root / RECORDS_DIR
    if not rec_dir.is_dir():
        return done
    for path in rec_dir.glob("design_*.json"):
        try:
            meta = json.loads(path.read_text())
            k = int(meta["k"])
        except (ValueError, KeyError, TypeError, OSError):
            continue
        if not is_failed(meta.get("status", "")) and (root / design_folder_name(k)).is_dir():
            done[k] = meta
    return done


def clean_temporaries(root: Path) -> int:
    """Remove temporary folders left by an interrupted run; return how many."""
    root = Path(root)
    n = 0
    if root.is_dir():
        for p in root.glob(".design_*.*-*"):
            shutil.rmtree(p, ignore_errors=True)
            n += 1
    return n
