"""``DesignTable``: the dataset index read once, normalised to the list's columns, with sort keys per column."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..design.load import DESIGN_FOLDER, natural_key
from .columns import COLUMN_BY_KEY, COLUMNS, ROW_FIELDS, DesignRow
from ..physics.outputs import INTERFERENCES

_INT_FIELDS = ("k", "n_propellers", "n_wings", "n_batteries", INTERFERENCES)


def _text(value) -> str | None:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return None
    return str(value)


def _number(value) -> float | None:
    try:
        v = float(value)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


class SortKeys(dict):
    """``{column: float64 sort key}``, each computed when a list is first sorted by that column (text columns
    rank their distinct values in natural order, which costs time on a large dataset: not at startup)."""

    def __init__(self, values: dict[str, np.ndarray]):
        super().__init__()
        self._values = values

    def __missing__(self, key: str) -> np.ndarray:
        if key in COLUMN_BY_KEY and COLUMN_BY_KEY[key].kind == "parts":
            raise KeyError(key)
        arr = self._values[key]
        if arr.dtype == object:
            present = sorted({v for v in arr if v is not None}, key=natural_key)
            rank = {v: float(i) for i, v in enumerate(present)}
            arr = np.array([rank.get(v, np.nan) for v in arr], dtype=float)
        self[key] = arr
        return arr


@dataclass(eq=False)
class DesignTable:
    """The designs of a dataset as numpy columns (one array per list column, in index order).

    ``values[key]`` holds objects (text columns, None for missing) or float64 (numeric columns, NaN for
    missing); ``sort_keys[key]`` is a float64 array whose order is the column's order (text columns:
    natural-order ranks, so ``design_2`` sorts before ``design_10``).
    """

    values: dict[str, np.ndarray]
    sort_keys: dict[str, np.ndarray]
    position: dict[str, int] = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.values["name"])

    @classmethod
    def from_index(cls, df) -> "DesignTable":
        """Build the table from an index DataFrame (``index.parquet`` or a scanned original layout)."""
        n = len(df)
        folders = [_folder(v) for v in _column(df, "folder", n)]
        ids = [_text(v) for v in _column(df, "id", n)]
        names = [i if _addressable(i) else (f or f"row_{r}") for r, (i, f) in enumerate(zip(ids, folders))]
        if len(set(names)) < n:  # duplicate ids: the folder (unique in a dataset) names those rows
            seen: dict[str, int] = {}
            for name in names:
                seen[name] = seen.get(name, 0) + 1
            names = [(folders[r] or f"row_{r}") if seen[name] > 1 else name for r, name in enumerate(names)]
        values: dict[str, np.ndarray] = {
            "name": np.array(names, dtype=object),
            "folder": np.array(folders, dtype=object),
            "k": np.array([_number(v) for v in _column(df, "k", n)], dtype=float),
        }
        for col in COLUMNS:
            if col.key in values:
                continue
            raw = _column(df, col.key, n)
            if col.kind == "parts":  # a tuple of names per design (none where unknown)
                values[col.key] = _tuples(raw)
                continue
            if col.is_numeric:
                values[col.key] = np.array([_number(v) for v in raw], dtype=float)
            else:
                values[col.key] = np.array([_text(v) for v in raw], dtype=object)
        sort_keys = SortKeys(values)
        table = cls(values, sort_keys)
        for r, (name, folder) in enumerate(zip(names, folders)):
            table.position.setdefault(name, r)
            if folder:
                table.position.setdefault(folder, r)
        return table

    @cached_property
    def lowered(self) -> list[str]:
        """Each design's name and folder in lower case (the free-text search finds either)."""
        return [f"{name} {folder or ''}".lower() for name, folder in zip(self.values["name"], self.values["folder"])]

    def find(self, name: str) -> int | None:
        """Row position of a design given by its name or its folder (``design_<k>``), or None."""
        return self.position.get(name)

    def row(self, r: int) -> DesignRow:
        """The row record at position ``r``."""
        out = {}
        for key in ROW_FIELDS:
            v = self.values[key][r]
            if isinstance(v, float):
                v = None if math.isnan(v) else (int(v) if key in _INT_FIELDS else float(v))
            out[key] = v
        return DesignRow(**out)

    def rows(self, positions) -> list[DesignRow]:
        """Row records at the given positions."""
        return [self.row(int(r)) for r in positions]

    def frame(self, positions):
        """The rows at ``positions`` as a pandas DataFrame of the row fields (nullable integers where counts)."""
        import pandas as pd

        positions = np.asarray(positions, dtype=np.int64)
        data = {}
        for key in ROW_FIELDS:
            v = self.values[key][positions]
            data[key] = pd.array(np.where(np.isnan(v), None, v).tolist(), dtype="Int64") if key in _INT_FIELDS else v
        return pd.DataFrame(data, columns=list(ROW_FIELDS))

    def choices(self, key: str) -> list:
        """The distinct values of a column, in the column's order (None left out)."""
        arr = self.values[key]
        if COLUMN_BY_KEY[key].kind == "parts":
            return sorted({name for names in arr for name in names}, key=natural_key)
        present = {v for v in arr.tolist() if v is not None and not (isinstance(v, float) and math.isnan(v))}
        if arr.dtype == object:
            return sorted(present, key=natural_key)
        return sorted(int(v) if float(v).is_integer() else v for v in present)


def _tuples(raw) -> np.ndarray:
    """A column of name lists (from a DataFrame: lists, arrays, or None) as an object array of tuples."""
    out = np.empty(len(raw), dtype=object)
    for i, v in enumerate(raw):
        out[i] = tuple(str(x) for x in v) if v is not None and not isinstance(v, (float, str)) else ()
    return out


def _column(df, key: str, n: int) -> list:
    if key not in df.columns:
        return [None] * n
    return df[key].tolist()


def _addressable(name: str | None) -> bool:
    """Whether a design id can be one URL path segment (no ``/`` or ``\\``, not ``.`` or ``..``)."""
    return bool(name) and "/" not in name and "\\" not in name and name not in (".", "..") and len(name) <= 500


def _folder(value) -> str | None:
    """A design folder name from the index, or None when it is not ``design_<k>`` (never a path)."""
    text = _text(value)
    return text if text and DESIGN_FOLDER.fullmatch(text) else None
