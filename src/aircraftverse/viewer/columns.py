"""The columns of the designs list: one description each (key, label, unit, kind), and the row record."""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Literal
from ..physics.outputs import HOVER_TIME, INTERFERENCES, MASS, MAX_DISTANCE, MAX_SPEED

ColumnKind = Literal["text", "choice", "count", "number", "parts"]


@dataclass(frozen=True)
class Column:
    """One column of the designs list.

    ``key`` is the index column (the AircraftVerse ``output.json`` keys stay verbatim), ``kind`` says which
    filters apply: ``text`` (free-text search), ``choice`` (``key=VALUE``), ``count`` (``key=VALUE`` and
    ``key_min`` / ``key_max``), ``number`` (``key_min`` / ``key_max``) and ``parts`` (the names of a kind of
    component a design has, e.g. its motors: ``key=NAME`` keeps the designs that have one of the names).
    ``listed`` columns are shown in the list; the others are filters only.
    """

    key: str
    label: str
    kind: ColumnKind
    unit: str = ""
    listed: bool = True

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
    Column(MASS, "mass", "number", "kg"),
    Column(HOVER_TIME, "hover time", "number", "s"),
    Column(MAX_DISTANCE, "max distance", "number", "m"),
    Column(MAX_SPEED, "max speed", "number", "m/s"),
    Column(INTERFERENCES, "interferences", "count"),
    Column("split", "split", "choice"),
    # what a design is made of (viewer.components, read from the trees): filters only
    Column("motor", "motor", "parts", listed=False),
    Column("propeller", "propeller", "parts", listed=False),
    Column("battery", "battery", "parts", listed=False),
    Column("wing_profile", "wing profile", "parts", listed=False),
    Column("arm_min_mm", "shortest arm", "number", "mm", listed=False),
    Column("arm_max_mm", "longest arm", "number", "mm", listed=False),
)
COLUMN_BY_KEY = {c.key: c for c in COLUMNS}
#: the sort keys: every listed column, plus ``k`` (the dataset order, the default)
SORT_KEYS = ("k", *(c.key for c in COLUMNS if c.listed))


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
