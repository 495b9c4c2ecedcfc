"""The dataset index (``index.parquet``) and the fixed, seeded train/val/test split (``splits.json``)."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from .._io import write_atomic
from ..physics.outputs import OUTPUT_KEYS  # the output.json keys, described in physics
from .record import DesignSummary, is_failed
from .store import INDEX, RECORDS_DIR, SPLITS, design_folder_name

SPLIT_FRACTIONS = {"train": 0.7, "val": 0.1, "test": 0.2}
SPLIT_SEED = 0
_COLUMNS = ("id", "k", "folder", "status", "error", "hub_type", "n_propellers", "n_wings", "n_batteries",
            "battery", "n_components", "sequence_length")


def split_of(design_id: str, seed: int = SPLIT_SEED, fractions=SPLIT_FRACTIONS) -> str:
    """The split of a design: a hash of (seed, design id) mapped to [0, 1) and cut at 70/80 %."""
    h = hashlib.sha256(f"{seed}:{design_id}".encode()).digest()
    u = int.from_bytes(h[:8], "big") / 2**64
    acc = 0.0
    for name, frac in fractions.items():
        acc += frac
        if u < acc:
            return name
    return list(fractions)[-1]


def index_rows(root) -> list[dict]:
    """One flat row per design from the per-design records, ordered by k."""
    root = Path(root)
    rows = []
    for path in sorted((root / RECORDS_DIR).glob("design_*.json"), key=lambda p: int(p.stem.split("_")[1])):
        meta = json.loads(path.read_text())
        k = int(meta["k"])
        failed = is_failed(meta.get("status"))
        row = {
            "id": meta.get("name"), "k": k, "folder": None if failed else design_folder_name(k),
            "status": meta.get("status"), "error": meta.get("error"),
        }
        for col in _COLUMNS[5:]:
            row[col] = meta.get(col)
        output = meta.get("output") or {}
        for key in OUTPUT_KEYS:
            v = output.get(key)
            row[key] = None if v is None else float(v)
        for key, value in sorted(DesignSummary.from_row(meta).index_facts().items()):
            row.setdefault(key, value)
        for stage, seconds in (meta.get("timings_s") or {}).items():
            row[f"time_{stage}_s"] = float(seconds)
        row["split"] = split_of(row["id"] or f"design_{k}")
        rows.append(row)
    return rows


def write_index(root, rows: list[dict]) -> Path:
    """Write ``index.parquet`` (atomically) and return its path."""
    import pandas as pd

    root = Path(root)
    df = pd.DataFrame(rows)
    if df.empty:
        df = pd.DataFrame(columns=list(_COLUMNS) + list(OUTPUT_KEYS) + ["split"])
    tmp = root / ".index.parquet.tmp"
    df.to_parquet(tmp, index=False)
    tmp.replace(root / INDEX)
    return root / INDEX


def write_splits(root, rows: list[dict], seed: int = SPLIT_SEED) -> Path:
    """Write ``splits.json``: the split seed, fractions and the design ids of each split."""
    root = Path(root)
    usable = [r for r in rows if not is_failed(r["status"])]
    splits = {name: [r["id"] for r in usable if r["split"] == name] for name in SPLIT_FRACTIONS}
    doc = {"seed": seed, "fractions": SPLIT_FRACTIONS, "method": "sha256(f'{seed}:{design id}') mapped to [0,1)",
           **splits}
    write_atomic(root / SPLITS, json.dumps(doc, indent=1))
    return root / SPLITS
