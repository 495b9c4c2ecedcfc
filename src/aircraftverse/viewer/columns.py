"""The columns of the designs list: one description each (key, label, unit, kind), and the row record."""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Literal

ColumnKind = Literal["text", "choice", "count", "number"]


@dataclass(frozen=True)
class Column:
    """One column of the designs list.

    ``key`` is the index column (the AircraftVerse ``output.json`` keys stay verbatim), ``kind`` says which
    filters apply: ``text`` (free-text search), ``choice`` (``key=VALUE``), ``count`` (``key=VALUE`` and
    ``key_min`` / ``key_max``) and ``number`` (``key_min`` / ``key_max``).
    """

    key: str
    label: str
    kind: ColumnKind
    unit: str = ""

    @property
    def is_numeric(self) -> bool:
        """Whether the column holds numbers (range filters apply)."""
        return self.kind in ("count", "number")


#: the list's columns, in display order
COLUMNS = (
    Column("name", "name", "text"),
    Column("status", "status", "choice"),
    Column("hub_type", "hub type", "choice"),
    Column("n_propellers", "propellers", "count"),
    Column("n_wings", "wings", "count"),
    Column("n_batteries", "batteries", "count"),
    Column("Mass", "mass", "number", "kg"),
    Column("Hover_Time", "hover time", "number", "s"),
    Column("Max_Distance", "max distance", "number", "m"),
    Column("Max_Speed", "max speed", "number", "m/s"),
    Column("Interferences", "interferences", "count"),
    Column("split", "split", "choice"),
)
COLUMN_BY_KEY = {c.key: c for c in COLUMNS}
#: the sort keys: every column plus ``k`` (the dataset order, the default)
SORT_KEYS = ("k", *COLUMN_BY_KEY)


@dataclass(frozen=True)
class DesignRow:
    """One design as the list shows it (None where the index has no value)."""

    name: str
    folder: str | None
    k: int | None
    status: str | None
    hub_type: str | None
    n_propellers: int | None
    n_wings: int | None
    n_batteries: int | None
    Mass: float | None
    Hover_Time: float | None
    Max_Distance: float | None
    Max_Speed: float | None
    Interferences: int | None
    split: str | None


ROW_FIELDS = tuple(f.name for f in fields(DesignRow))
