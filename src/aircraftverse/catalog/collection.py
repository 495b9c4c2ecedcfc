"""Read-only name → record mappings whose unknown-name error suggests close matches."""

from __future__ import annotations

import difflib
from collections.abc import Iterable, Iterator, Mapping
from typing import Generic, TypeVar

from ..errors import CatalogError

__all__ = ["Collection", "UnknownComponentError"]

R = TypeVar("R")


class UnknownComponentError(CatalogError, KeyError):
    """An unknown component name; a :class:`CatalogError` that is also a ``KeyError``.

    Being a ``KeyError`` keeps ``Mapping`` behaviour (``get``, ``in``) working, while callers
    catch it as the project's :class:`~aircraftverse.errors.CatalogError`.

    Attributes
    ----------
    kind
        The collection, e.g. ``"propeller"``.
    name
        The name that was looked up.
    suggestions
        Close matches (difflib), best first; may be empty.
    """

    def __init__(self, kind: str, name, suggestions: Iterable[str], n_known: int):
        self.kind = kind
        self.name = name
        self.suggestions = tuple(suggestions)
        if self.suggestions:
            hint = "did you mean " + ", ".join(self.suggestions) + "?"
        else:
            hint = f"none of the {n_known} known {kind} names is close (list them with `aircraftverse catalog`)"
        super().__init__(f"unknown {kind} {name!r}; {hint}")

    def __str__(self) -> str:  # KeyError would quote the message; keep the project's format
        return CatalogError.__str__(self)


class Collection(Mapping, Generic[R]):
    """An ordered, read-only mapping name → record.

    Looking up an unknown name raises :class:`UnknownComponentError` (a ``CatalogError`` and a
    ``KeyError``) whose message lists up to five close matches.

    Parameters
    ----------
    kind
        Singular noun used in messages, e.g. ``"motor"``.
    records
        ``(name, record)`` pairs or a mapping, in catalog order.
    """

    __slots__ = ("_kind", "_d", "_lower")

    def __init__(self, kind: str, records):
        self._kind = kind
        self._d = dict(records)
        self._lower = None

    @property
    def kind(self) -> str:
        """Singular noun of the records, e.g. ``"propeller"``."""
        return self._kind

    @property
    def names(self) -> tuple:
        """All names, in catalog order."""
        return tuple(self._d)

    def __getitem__(self, name) -> R:
        try:
            return self._d[name]
        except (KeyError, TypeError):
            raise self._unknown(name) from None

    def __contains__(self, name) -> bool:
        try:
            return name in self._d
        except TypeError:
            return False

    def get(self, name, default=None):
        """Return the record of ``name``, or ``default`` when the name is unknown."""
        try:
            return self._d.get(name, default)
        except TypeError:
            return default

    def __iter__(self) -> Iterator[str]:
        return iter(self._d)

    def __len__(self) -> int:
        return len(self._d)

    def __repr__(self) -> str:
        return f"<Collection of {len(self._d)} {self._kind} records>"

    def suggest(self, name: str, n: int = 5) -> list[str]:
        """Return up to ``n`` known names close to ``name`` (difflib ratio ≥ 0.6, best first)."""
        text = str(name)
        hits = difflib.get_close_matches(text, self._d, n=n, cutoff=0.6)
        if not hits:  # case-insensitive fallback, then substring
            if self._lower is None:
                self._lower = {k.lower(): k for k in self._d}
            hits = [self._lower[k] for k in difflib.get_close_matches(text.lower(), self._lower, n=n)]
        if not hits:
            low = text.lower()
            hits = [k for k in self._d if low and low in k.lower()][:n]
        return hits

    def find(self, query: str | None = None) -> list[R]:
        """Return the records whose name contains ``query`` (case-insensitive; all if empty)."""
        if not query:
            return list(self._d.values())
        q = query.lower()
        return [rec for name, rec in self._d.items() if q in name.lower()]

    def _unknown(self, name) -> UnknownComponentError:
        """Build the error for an unknown ``name``."""
        return UnknownComponentError(self._kind, name, self.suggest(name), len(self._d))
