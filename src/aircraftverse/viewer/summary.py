"""The dataset page: the ``aircraftverse stats`` summary as data for interactive plots (Figure 4 analogue)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..pipeline.record import failed_mask
from .columns import COLUMN_BY_KEY
from .table import DesignTable
from ..physics.outputs import HOVER_TIME, MASS, MAX_DISTANCE, MAX_SPEED

#: the Figure 4 analogue: counts of these columns, then scatters of (x, y)
COUNT_KEYS = ("n_propellers", "n_wings")
SCATTERS = ((MASS, HOVER_TIME), (MASS, MAX_SPEED), (MASS, MAX_DISTANCE), (HOVER_TIME, MAX_DISTANCE))


@dataclass(frozen=True)
class Counts:
    """How many designs have each value of a column."""

    key: str
    label: str
    values: list[int]
    counts: list[int]


@dataclass(frozen=True)
class Series:
    """One column over the designs shown (None where missing)."""

    key: str
    label: str
    unit: str
    values: list[float | None]


@dataclass(frozen=True)
class DatasetSummary:
    """The dataset page: the text summary, counts, and per-design series (names, statuses) for the scatters."""

    designs: int
    shown: int
    table: str
    counts: list[Counts]
    scatters: list[tuple[str, str]]
    names: list[str]
    series: list[Series]
    status: list[str | None]


def _values(arr: np.ndarray) -> list[float | None]:
    return [None if math.isnan(v) else float(v) for v in arr.tolist()]


def dataset_summary(table: DesignTable, text: str) -> DatasetSummary:
    """Summarise the designs that did not fail (as ``aircraftverse stats`` does); ``text`` is its table."""
    status = table.values["status"]
    keep = ~failed_mask(status)
    counts = []
    for key in COUNT_KEYS:
        v = table.values[key][keep]
        v = v[~np.isnan(v)].astype(int)
        uniq, n = np.unique(v, return_counts=True)
        counts.append(Counts(key, COLUMN_BY_KEY[key].label, uniq.tolist(), n.tolist()))
    # every numeric column: the scatters' axes and what the points can be coloured by
    keys = [c.key for c in COLUMN_BY_KEY.values() if c.is_numeric]
    series = [Series(k, COLUMN_BY_KEY[k].label, COLUMN_BY_KEY[k].unit, _values(table.values[k][keep])) for k in keys]
    return DatasetSummary(len(table), int(keep.sum()), text, counts, [tuple(p) for p in SCATTERS],
                          table.values["name"][keep].tolist(), series, status[keep].tolist())
