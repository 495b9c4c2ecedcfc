"""Durable dataset writing: each design folder appears whole (temporary folder + rename) or not at all."""

from __future__ import annotations

import hashlib
import json
import shutil
from collections.abc import Callable, Mapping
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
FILES_KEY = "files"                # a record's list of its design folder's files: {name: {bytes, sha256}}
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


def folder_files(record: DesignRecord) -> dict[str, bytes]:
    """The files of a record that go into its design folder (the eight names, in their order)."""
    return {name: record.files[name] for name in DESIGN_FILES if name in record.files}


def write_design_folder(record: DesignRecord, folder: Path) -> None:
    """Write the record's files into ``folder`` atomically (replacing an older folder of that name)."""
    write_folder(folder, folder_files(record),
                 replace=True, fsync=True)


def record_meta(record: DesignRecord, seed: int) -> dict:
    """The per-design metadata kept beside the folders (status, error, timings, summary)."""
    meta = {"k": record.k, "name": record.name, "seed": seed, "status": str(record.status), "error": record.error,
            "timings_s": {k: round(v, 6) for k, v in record.timings_s.items()}}
    meta.update(record.summary.to_row())
    if record.is_ok:
        meta[FILES_KEY] = file_digests(folder_files(record))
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


def file_digests(files: Mapping[str, bytes | str]) -> dict[str, dict]:
    """``{name: {"bytes": size, "sha256": hex}}`` of a design folder's files, as its record keeps them."""
    out = {}
    for name, data in sorted(files.items()):
        raw = data.encode("utf-8") if isinstance(data, str) else bytes(data)
        out[name] = {"bytes": len(raw), "sha256": hashlib.sha256(raw).hexdigest()}
    return out


def design_damage(folder: Path, meta: Mapping) -> str | None:
    """What is wrong with a finished design's folder, or None when it is intact.

    Intact means: the files its record lists (:data:`FILES_KEY`), each of the recorded size and sha256, and
    no other. A record of a build before the list was kept is checked by reading: every file non-empty,
    JSON files parse, ``.npy`` files load without pickles.
    """
    listed = meta.get(FILES_KEY)
    try:
        present = {p.name: p for p in folder.iterdir() if p.is_file()}
    except OSError as err:
        return f"cannot be read ({err.strerror or err})"
    if isinstance(listed, dict):
        for name, want in sorted(listed.items()):
            path = present.pop(name, None)
            if path is None:
                return f"{name} is missing"
            data = path.read_bytes()
            if not isinstance(want, dict) or len(data) != want.get("bytes") \
                    or hashlib.sha256(data).hexdigest() != want.get("sha256"):
                return f"{name} differs from its record ({len(data)} bytes)"
        return f"{sorted(present)[0]} is not one of its files" if present else None
    if not present:
        return "has no files"
    for name, path in sorted(present.items()):
        problem = _unreadable(path)
        if problem:
            return f"{name} {problem}"
    return None


def _unreadable(path: Path) -> str | None:
    """Why a design file of an older build cannot be read back, or None."""
    data = path.read_bytes()
    if not data:
        return "is empty"
    try:
        if path.suffix == ".json":
            json.loads(data.decode("utf-8"))
        elif path.suffix == ".npy":
            import io

            import numpy as np

            np.load(io.BytesIO(data), allow_pickle=False)
    except (ValueError, UnicodeDecodeError, EOFError, OSError) as err:
        return f"is damaged ({type(err).__name__})"
    return None


def rewrite_design_folder(record: DesignRecord, root: Path) -> None:
    """Replace a stored design's folder with ``record``'s files (e.g. all eight for a search's best designs)
    and update the file list of its record to match."""
    root = Path(root)
    write_design_folder(record, root / design_folder_name(record.k))
    path = root / RECORDS_DIR / f"{design_folder_name(record.k)}.json"
    meta = json.loads(path.read_text(encoding="utf-8"))
    meta[FILES_KEY] = file_digests(folder_files(record))
    write_atomic(path, json.dumps(meta, indent=1, sort_keys=True))


def finished_designs(root: Path, on_damaged: Callable[[int, str], None] | None = None) -> dict[int, dict]:
    """Designs already finished under ``root``: ``{k: metadata}`` for ok/no_trim records whose folder exists.

    With ``on_damaged``, each folder is also checked (:func:`design_damage`); a damaged one is left out
    (so a resumed build makes it again) and reported as ``on_damaged(k, what)``.
    """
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
        folder = root / design_folder_name(k)
        if is_failed(meta.get("status", "")) or not folder.is_dir():
            continue
        if on_damaged is not None:
            damage = design_damage(folder, meta)
            if damage is not None:
                on_damaged(k, damage)
                continue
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
