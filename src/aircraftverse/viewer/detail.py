"""``DesignDetail``: what a design page shows — its row, metrics, trims, tree and the state of its eight files."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..physics.outputs import OUTPUT_KEYS, OUTPUT_UNITS, TRIMS_COLUMNS, TRIMS_UNITS
from ..pipeline.record import DESIGN_FILES
from .columns import DesignRow
from .files import FileEntry, check_file, design_file, without_root


@dataclass(frozen=True)
class Metric:
    """One ``output.json`` value with its unit (None when the value is not a finite number)."""

    key: str
    value: float | None
    unit: str


@dataclass(frozen=True)
class TrimsColumn:
    """One column of ``trims.npy`` over the speeds (None at speeds without a trim)."""

    name: str
    unit: str
    values: list[float | None]


@dataclass(frozen=True)
class Trims:
    """``trims.npy``: one row per speed [m/s] (the row index), ``trimmed`` where the row is not all zeros."""

    speed_m_s: list[float]
    trimmed: list[bool]
    columns: list[TrimsColumn]


@dataclass(frozen=True)
class DesignDetail:
    """Everything a design page shows; ``output``, ``trims`` and ``tree`` are None when their file is not ok."""

    row: DesignRow
    files: list[FileEntry]
    output: list[Metric] | None
    trims: Trims | None
    tree: object | None


def _finite(value) -> float | None:
    try:
        v = float(value)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def read_metrics(path: Path) -> list[Metric]:
    """The ``output.json`` metrics, the 16 AircraftVerse keys first, then any others (raises on a bad file)."""
    doc = json.loads(path.read_bytes())
    if not isinstance(doc, dict):
        raise ValueError("output.json is not an object")
    keys = [k for k in OUTPUT_KEYS if k in doc] + sorted(k for k in doc if k not in OUTPUT_KEYS)
    return [Metric(str(k), _finite(doc[k]), OUTPUT_UNITS.get(k, "")) for k in keys]


def read_trims(path: Path) -> Trims:
    """``trims.npy`` as columns over speed (raises on a file that is not a numeric (n, 12) array)."""
    arr = np.load(path, allow_pickle=False)
    if arr.ndim != 2 or arr.shape[1] != len(TRIMS_COLUMNS) or not np.issubdtype(arr.dtype, np.number):
        raise ValueError(f"trims.npy has shape {arr.shape} and dtype {arr.dtype}, expected (n, {len(TRIMS_COLUMNS)})")
    arr = arr.astype(float)
    trimmed = np.any(arr != 0.0, axis=1)
    columns = []
    for j, (name, unit) in enumerate(zip(TRIMS_COLUMNS, TRIMS_UNITS)):
        col = arr[:, j]
        columns.append(TrimsColumn(name, unit, [float(v) if t and math.isfinite(v) else None
                                                for v, t in zip(col, trimmed)]))
    return Trims([float(i) for i in range(len(arr))], trimmed.tolist(), columns)


_READ_HERE = ("output.json", "trims.npy", "design_tree.json")


def _existing(root: Path, folder: str | None, name: str) -> Path:
    path = design_file(root, folder, name)
    if path is None:  # removed since it was checked
        raise FileNotFoundError(name)
    return path


def read_detail(root: Path, row: DesignRow) -> DesignDetail:
    """Read a design's page data; a missing or damaged file shows in ``files`` and leaves its part None."""
    files = [check_file(root, row.folder, name, deep=name not in _READ_HERE) for name in DESIGN_FILES]
    state = {f.name: f for f in files}
    output = trims = tree = None
    if state["output.json"].status == "ok":
        try:
            output = read_metrics(_existing(root, row.folder, "output.json"))
        except (OSError, ValueError, TypeError) as err:
            state["output.json"] = FileEntry("output.json", "damaged", state["output.json"].size,
                                              without_root(str(err), root)[:160])
    if state["trims.npy"].status == "ok":
        try:
            trims = read_trims(_existing(root, row.folder, "trims.npy"))
        except (OSError, ValueError, TypeError) as err:
            state["trims.npy"] = FileEntry("trims.npy", "damaged", state["trims.npy"].size,
                                            without_root(str(err), root)[:160])
    if state["design_tree.json"].status == "ok":
        try:
            tree = json.loads(_existing(root, row.folder, "design_tree.json").read_bytes())
        except (OSError, ValueError) as err:
            state["design_tree.json"] = FileEntry("design_tree.json", "damaged", None,
                                                  without_root(str(err), root)[:160])
    return DesignDetail(row, [state[name] for name in DESIGN_FILES], output, trims, tree)
