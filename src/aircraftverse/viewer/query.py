"""The designs-list query: parse URL parameters into a ``DesignQuery`` (400 on bad input) and run it on a table."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterable, Literal

import numpy as np

from ..errors import AircraftVerseError
from .columns import COLUMN_BY_KEY, COLUMNS, SORT_KEYS, DesignRow
from .table import DesignTable

DEFAULT_LIMIT = 50
MAX_LIMIT = 1000
MAX_OFFSET = 10**9
MAX_TEXT = 200
_SCALARS = ("sort", "order", "q", "limit", "offset", "lasso")
#: a lasso selection's polygon may have at most this many corners (the page thins a hand-drawn one to 64)
MAX_LASSO_POINTS = 200
MAX_LASSO_TEXT = 8000


class QueryError(AircraftVerseError):
    """A malformed query parameter (the API answers 400 with this message)."""


@dataclass(frozen=True)
class RangeFilter:
    """``low <= column <= high`` (either bound may be None); rows without a value never match."""

    key: str
    low: float | None = None
    high: float | None = None


@dataclass(frozen=True)
class ChoiceFilter:
    """The column equals one of ``values`` (text, or numbers for count columns)."""

    key: str
    values: tuple


@dataclass(frozen=True)
class DesignQuery:
    """A view of the designs list: filters, search terms, sort and page."""

    sort: str = "k"
    order: Literal["asc", "desc"] = "asc"
    terms: tuple[str, ...] = ()
    ranges: tuple[RangeFilter, ...] = ()
    choices: tuple[ChoiceFilter, ...] = ()
    limit: int = DEFAULT_LIMIT
    offset: int = 0
    lasso: "LassoFilter | None" = None


@dataclass(frozen=True)
class LassoFilter:
    """The designs whose (``x_key``, ``y_key``) point lies inside a polygon (a lasso drawn on a scatter)."""

    x_key: str
    y_key: str
    xs: tuple[float, ...]
    ys: tuple[float, ...]


@dataclass(frozen=True)
class Page:
    """One page of the list: how many designs match and the rows of the page."""

    total: int
    offset: int
    limit: int
    rows: list[DesignRow]


@dataclass(frozen=True)
class Neighbours:
    """Where a design sits in a list view: its 0-based position (None if filtered out) and its neighbours."""

    total: int
    position: int | None
    prev: str | None
    next: str | None


def _integer(name: str, text: str, low: int, high: int) -> int:
    try:
        value = int(text)
    except ValueError:
        raise QueryError(f"{name}: expected an integer in {low}..{high}, got {text[:40]!r}") from None
    if not low <= value <= high:
        raise QueryError(f"{name}: expected an integer in {low}..{high}, got {value}")
    return value


def _finite(name: str, text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        raise QueryError(f"{name}: expected a finite number, got {text[:40]!r}")
    return value


def _lasso(text: str) -> LassoFilter:
    """``XCOL,YCOL,x1,y1,x2,y2,...`` (three corners or more) → :class:`LassoFilter`."""
    parts = text.split(",")
    if len(parts) < 8 or len(parts) % 2:
        raise QueryError("lasso: expected XCOL,YCOL and three or more x,y corners, e.g. "
                         "lasso=Mass,Hover_Time,1,0,5,0,5,100")
    x_key, y_key = parts[0], parts[1]
    for key in (x_key, y_key):
        if key not in COLUMN_BY_KEY or not COLUMN_BY_KEY[key].is_numeric:
            raise QueryError(f"lasso: {key[:40]!r} is not a numeric column")
    numbers = [_finite("lasso", t) for t in parts[2:]]
    if len(numbers) // 2 > MAX_LASSO_POINTS:
        raise QueryError(f"lasso: at most {MAX_LASSO_POINTS} corners, got {len(numbers) // 2}")
    return LassoFilter(x_key, y_key, tuple(numbers[0::2]), tuple(numbers[1::2]))


def inside_polygon(x: np.ndarray, y: np.ndarray, xs, ys) -> np.ndarray:
    """Whether each point (x, y) lies inside the polygon of corners (xs, ys) (even-odd rule; NaN: outside)."""
    inside = np.zeros(len(x), dtype=bool)
    n = len(xs)
    with np.errstate(invalid="ignore", divide="ignore"):
        for i in range(n):
            x1, y1, x2, y2 = xs[i], ys[i], xs[(i + 1) % n], ys[(i + 1) % n]
            crosses = (y1 > y) != (y2 > y)
            at_x = x1 + (y - y1) * (x2 - x1) / (y2 - y1) if y2 != y1 else np.full(len(x), np.inf)
            inside ^= crosses & (x < at_x)
    return inside


def parse_query(items: Iterable[tuple[str, str]]) -> DesignQuery:
    """Parse ``(name, value)`` URL parameters (repeatable ``col=VALUE``) into a :class:`DesignQuery`.

    Raises
    ------
    QueryError
        For an unknown parameter, a repeated scalar parameter, or a value of the wrong type or range.
    """
    scalars: dict[str, str] = {}
    bounds: dict[str, dict[str, float]] = {}
    picked: dict[str, list] = {}
    for name, value in items:
        longest = MAX_LASSO_TEXT if name == "lasso" else MAX_TEXT
        if len(value) > longest:
            raise QueryError(f"{name[:40]}: value longer than {longest} characters")
        if name in _SCALARS:
            if name in scalars:
                raise QueryError(f"{name}: given more than once")
            scalars[name] = value
        elif name.endswith(("_min", "_max")) and name[:-4] in COLUMN_BY_KEY and COLUMN_BY_KEY[name[:-4]].is_numeric:
            key, side = name[:-4], name[-3:]
            if side in bounds.get(key, {}):
                raise QueryError(f"{name}: given more than once")
            if value.strip():  # an empty form field means no bound
                bounds.setdefault(key, {})[side] = _finite(name, value)
        elif name in COLUMN_BY_KEY and COLUMN_BY_KEY[name].kind in ("choice", "count", "parts"):
            col = COLUMN_BY_KEY[name]
            picked.setdefault(name, []).append(_finite(name, value) if col.kind == "count" else value)
        else:
            filters = ", ".join(f"{c.key}_min/_max" if c.kind == "number" else c.key for c in COLUMNS[1:])
            raise QueryError(f"unknown parameter {name[:40]!r}; expected sort, order, q, limit, offset, lasso or a "
                             f"filter: {filters}")
    sort = scalars.get("sort", "k") or "k"
    if sort not in SORT_KEYS:
        raise QueryError(f"sort: unknown column {sort[:40]!r}; expected one of {', '.join(SORT_KEYS)}")
    order = scalars.get("order", "asc") or "asc"
    if order not in ("asc", "desc"):
        raise QueryError(f"order: expected asc or desc, got {order[:40]!r}")
    ranges = []
    for key, b in bounds.items():
        if "min" in b and "max" in b and b["min"] > b["max"]:
            raise QueryError(f"{key}_min ({b['min']:g}) is above {key}_max ({b['max']:g})")
        ranges.append(RangeFilter(key, b.get("min"), b.get("max")))
    lasso = _lasso(scalars["lasso"]) if scalars.get("lasso") else None
    return DesignQuery(
        lasso=lasso, sort=sort, order=order, terms=tuple(scalars.get("q", "").lower().split()), ranges=tuple(ranges),
        choices=tuple(ChoiceFilter(k, tuple(v)) for k, v in picked.items()),
        limit=_integer("limit", scalars["limit"], 1, MAX_LIMIT) if scalars.get("limit") else DEFAULT_LIMIT,
        offset=_integer("offset", scalars["offset"], 0, MAX_OFFSET) if scalars.get("offset") else 0,
    )


def matching(table: DesignTable, query: DesignQuery) -> np.ndarray:
    """Positions of the rows that pass the query's filters and search, in the query's order."""
    n = len(table)
    mask = np.ones(n, dtype=bool)
    for f in query.ranges:
        v = table.values[f.key]
        with np.errstate(invalid="ignore"):
            if f.low is not None:
                mask &= v >= f.low
            if f.high is not None:
                mask &= v <= f.high
    for f in query.choices:
        v = table.values[f.key]
        if COLUMN_BY_KEY[f.key].kind == "parts":  # the design has at least one of the names
            wanted = set(f.values)
            mask &= np.fromiter((not wanted.isdisjoint(names) for names in v), dtype=bool, count=n)
        elif v.dtype == object:  # text: a set lookup (np.isin would sort a mix of str and None)
            wanted = set(f.values)
            mask &= np.fromiter((x in wanted for x in v), dtype=bool, count=n)
        else:
            mask &= np.isin(v, np.array(f.values, dtype=float))
    if query.lasso is not None:
        f = query.lasso
        mask &= inside_polygon(table.values[f.x_key], table.values[f.y_key], f.xs, f.ys)
    if query.terms:
        lowered = table.lowered
        for term in query.terms:
            mask &= np.fromiter((term in s for s in lowered), dtype=bool, count=n)
    idx = np.flatnonzero(mask)
    key = table.sort_keys[query.sort][idx]
    missing = np.isnan(key)
    filled = np.where(missing, 0.0, key)
    if query.order == "desc":
        filled = -filled
    order = np.lexsort((idx, filled, missing))  # rows without a value last, ties in dataset order
    return idx[order]


def run_query(table: DesignTable, query: DesignQuery) -> Page:
    """The page of rows the query asks for."""
    idx = matching(table, query)
    offset = query.offset
    if offset >= len(idx) > 0:  # past the end (an old link, a shrunk filter): the last page
        offset = (len(idx) - 1) // query.limit * query.limit
    page = idx[offset:offset + query.limit]
    return Page(total=len(idx), offset=offset, limit=query.limit, rows=table.rows(page))


def neighbours(table: DesignTable, query: DesignQuery, position: int) -> Neighbours:
    """The previous and next design of the row at ``position`` in the list the query describes."""
    idx = matching(table, query)
    where = np.flatnonzero(idx == position)
    if not len(where):
        return Neighbours(total=len(idx), position=None, prev=None, next=None)
    i = int(where[0])
    names = table.values["name"]
    return Neighbours(total=len(idx), position=i, prev=names[idx[i - 1]] if i > 0 else None,
                      next=names[idx[i + 1]] if i + 1 < len(idx) else None)
