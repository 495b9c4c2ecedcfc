"""The AircraftVerse 749-dim token encoding of ``design_seq.json`` (spec §6) and its fitted normaliser.

A design sequence ``[{key: value}, ...]`` becomes a float32 matrix ``X`` of shape ``(L − 2, D)``
(the ``generator_version`` and ``name`` entries are dropped). With K keys, V values and the
corpus attribute columns (Motor 17, Battery 10, Propeller 5) the layout of one row is::

    [0, K)              key one-hot
    [K, K+V)            value one-hot (string values; index V−1 = 'Value' marks a number)
    [K+V, K+V+17)       Motor attributes     (raw corpus values, motorType tokens only)
    [K+V+17, K+V+27)    Battery attributes   (batteryType tokens only)
    [K+V+27, K+V+32)    Propeller attributes (propType tokens only)
    D−1                 float slot (numbers; booleans 1.0/0.0)

For the released vocabulary K = 43, V = 673, D = 749, bit-compatible with the encoding of the
released AircraftVerse models. :class:`NormStats` is the normaliser of spec §6.4: per-key mean and
standard deviation of the float slot fitted on a training set, and per-column z-scores of the
attribute blocks over all corpus components of that type.

Examples
--------
>>> tok = Tokenizer()
>>> X = tok.encode([{"generator_version": "UAV2_gen12"}, {"name": "d"},
...                 {"node_type": "PropArm"}, {"armLength": 400.0}])
>>> X.shape, float(X[1, -1])
((2, 749), 400.0)
"""

from __future__ import annotations

import difflib
import math
import warnings
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Literal

import numpy as np

from .._io import read_json
from ..errors import AircraftVerseError

__all__ = [
    "ATTRIBUTE_KEYS",
    "DATA_DIR",
    "ENCODING_FILE",
    "FLOAT_MARKER",
    "HEADER_KEYS",
    "KEY_ALIASES",
    "NormStats",
    "Tokenizer",
    "UnknownMode",
    "Vocabulary",
    "normalize",
]

#: Folder of the packaged vocabulary file.
DATA_DIR = Path(__file__).resolve().parent / "data"
#: The packaged 749-dim vocabulary (key and value index order of the released models).
ENCODING_FILE = DATA_DIR / "encoding_749.json"
#: Lower-case key spellings of older sequences, mapped to the canonical key (spec §6.1).
KEY_ALIASES = {"arm1length": "arm1Length", "arm2length": "arm2Length"}
#: Keys whose string value is a corpus component, and that component's corpus category.
ATTRIBUTE_KEYS = {"motorType": "Motor", "batteryType": "Battery", "propType": "Propeller"}
#: The special value whose one-hot marks a numeric (or boolean) token.
FLOAT_MARKER = "Value"
#: The two header entries every sequence starts with; they are not tokens.
HEADER_KEYS = ("generator_version", "name")

UnknownMode = Literal["error", "ignore"]
_UNKNOWN_MODES = ("error", "ignore")
_VOCAB_FORMAT = "aircraftverse-token-vocabulary"
_NORM_FORMAT = "aircraftverse-norm-stats"
_SCHEMA_VERSION = 1


# --------------------------------------------------------------------------- vocabulary


def _ordered(index: Mapping, what: str) -> tuple:
    """``{name: index}`` with indices 0…n−1 → names in index order."""
    items = sorted(index.items(), key=lambda kv: kv[1])
    if [i for _, i in items] != list(range(len(items))):
        raise ValueError(f"{what} indices must be 0…{len(items) - 1} without gaps")
    return tuple(name for name, _ in items)


@dataclass(frozen=True)
class Vocabulary:
    """Key and value index order and the attribute columns of a token encoding.

    Attributes
    ----------
    keys
        Token keys in one-hot index order (43 for the released encoding).
    values
        String values in one-hot index order; the last one is :data:`FLOAT_MARKER` (673).
    attribute_columns
        ``((category, (column, ...)), ...)`` for Motor, Battery, Propeller, in block order.
    """

    keys: tuple
    values: tuple
    attribute_columns: tuple

    def __post_init__(self):
        if len(set(self.keys)) != len(self.keys) or len(set(self.values)) != len(self.values):
            raise ValueError("vocabulary keys and values must be unique")
        if not self.values or self.values[-1] != FLOAT_MARKER:
            raise ValueError(f"the last vocabulary value must be {FLOAT_MARKER!r}")
        cats = tuple(c for c, _ in self.attribute_columns)
        if cats != tuple(ATTRIBUTE_KEYS.values()):
            raise ValueError(f"attribute blocks must be {tuple(ATTRIBUTE_KEYS.values())!r}, got {cats!r}")

    # ------------------------------------------------------------------ layout
    @cached_property
    def key_index(self) -> dict:
        """``{key: column}`` of the key one-hot."""
        return {k: i for i, k in enumerate(self.keys)}

    @cached_property
    def value_index(self) -> dict:
        """``{value: index}`` of the value one-hot (add :attr:`n_keys` for the column)."""
        return {v: i for i, v in enumerate(self.values)}

    @property
    def n_keys(self) -> int:
        """Number of keys K [-]."""
        return len(self.keys)

    @property
    def n_values(self) -> int:
        """Number of values V, the float marker included [-]."""
        return len(self.values)

    @property
    def n_attributes(self) -> int:
        """Total number of attribute columns (32) [-]."""
        return sum(len(cols) for _, cols in self.attribute_columns)

    @property
    def dim(self) -> int:
        """Token dimension D = K + V + attributes + 1 [-]."""
        return self.n_keys + self.n_values + self.n_attributes + 1

    @property
    def marker_column(self) -> int:
        """Column of the float marker's one-hot [-]."""
        return self.n_keys + self.n_values - 1

    @cached_property
    def attribute_slices(self) -> dict:
        """``{category: slice}`` of each attribute block in a token row."""
        out, start = {}, self.n_keys + self.n_values
        for cat, cols in self.attribute_columns:
            out[cat] = slice(start, start + len(cols))
            start += len(cols)
        return out

    # ------------------------------------------------------------------ files
    @classmethod
    def load(cls, path=None) -> "Vocabulary":
        """Read a vocabulary file (default: the packaged :data:`ENCODING_FILE`).

        Parameters
        ----------
        path
            A file in this project's format or the released ``encoding_749.json`` layout
            (``encoding_dict_keys``/``encoding_dict_values`` dicts).

        Raises
        ------
        AircraftVerseError
            If the file is missing or malformed.
        """
        path = ENCODING_FILE if path is None else Path(path)
        return cls.from_dict(read_json(path), file=str(path))

    @classmethod
    def from_dict(cls, doc, file: str | None = None) -> "Vocabulary":
        """Build a vocabulary from a parsed file of either layout (see :meth:`load`)."""
        try:
            if isinstance(doc, dict) and "encoding_dict_keys" in doc:
                keys = _ordered(doc["encoding_dict_keys"], "key")
                values = _ordered(doc["encoding_dict_values"], "value")
            elif isinstance(doc, dict) and doc.get("format") == _VOCAB_FORMAT:
                if doc.get("schema_version") != _SCHEMA_VERSION:
                    raise ValueError(f"schema_version {doc.get('schema_version')!r}, expected {_SCHEMA_VERSION}")
                keys, values = tuple(doc["keys"]), tuple(doc["values"])
            else:
                raise ValueError(f"not a token vocabulary (expected format {_VOCAB_FORMAT!r})")
            cols = doc["attribute_columns"]
            attrs = tuple((cat, tuple(cols[cat])) for cat in ATTRIBUTE_KEYS.values())
            vocab = cls(keys, values, attrs)
            if "dim" in doc and doc["dim"] != vocab.dim:
                raise ValueError(f"dim {doc['dim']!r} does not match the vocabulary ({vocab.dim})")
            return vocab
        except (KeyError, TypeError, ValueError, AttributeError) as err:
            raise AircraftVerseError(f"malformed token vocabulary: {err}", file=file) from None

    def to_dict(self) -> dict:
        """The vocabulary in this project's JSON layout (the packaged file's format)."""
        return {
            "format": _VOCAB_FORMAT,
            "schema_version": _SCHEMA_VERSION,
            "dim": self.dim,
            "keys": list(self.keys),
            "values": list(self.values),
            "attribute_columns": {cat: list(cols) for cat, cols in self.attribute_columns},
        }


# --------------------------------------------------------------------------- corpus attributes


def _corpus_attributes(vocab: Vocabulary, catalog) -> dict:
    """``{category: (names → row, (n, ncols) float64 raw values)}`` from the catalog's ``raw`` dicts."""
    from ..errors import CatalogError

    collections = {"Motor": catalog.motors, "Battery": catalog.batteries, "Propeller": catalog.propellers}
    out = {}
    for cat, cols in vocab.attribute_columns:
        coll = collections[cat]
        names = tuple(coll)
        rows = np.empty((len(names), len(cols)), dtype=np.float64)
        for i, name in enumerate(names):
            raw = coll[name].raw
            try:
                rows[i] = [float(raw[c]) for c in cols]
            except KeyError as err:
                raise CatalogError(
                    f"{cat} {name!r} has no corpus attribute {err.args[0]!r}; rebuild the catalog (make catalog)"
                ) from None
        rows.setflags(write=False)
        out[cat] = ({n: i for i, n in enumerate(names)}, rows)
    return out


# --------------------------------------------------------------------------- sequences


def _token_entries(entries, file: str | None):
    """Check a sequence and yield ``(entry index, key, value)`` for every token (header dropped)."""
    if not isinstance(entries, list):
        raise AircraftVerseError(
            f"a design sequence must be a JSON list of one-entry {{key: value}} objects, got {type(entries).__name__}",
            file=file,
        )
    for i, entry in enumerate(entries):
        if not isinstance(entry, dict) or len(entry) != 1:
            raise AircraftVerseError(f"expected a one-entry object {{key: value}}, got {entry!r}",
                                     file=file, path=f"entry {i}")
        ((key, value),) = entry.items()
        if i < len(HEADER_KEYS):
            if key != HEADER_KEYS[i]:
                raise AircraftVerseError(
                    f"expected the header key {HEADER_KEYS[i]!r}, got {key!r} "
                    "(a sequence starts with generator_version and name)",
                    file=file, path=f"entry {i}",
                )
            continue
        yield i, KEY_ALIASES.get(key, key), value
    if len(entries) < len(HEADER_KEYS):
        raise AircraftVerseError("sequence ended before its generator_version and name entries",
                                 file=file, path=f"entry {len(entries)}")


def _as_entries(seq):
    """A sequence given as entries, or a :class:`~aircraftverse.design.nodes.DesignTree` (flattened)."""
    from ..design.nodes import DesignTree

    if isinstance(seq, DesignTree):
        from ..design.sequence import to_sequence

        return to_sequence(seq)
    return seq


def _suggest(word: str, known) -> str:
    """A ``; did you mean …?`` hint (up to three close matches), or an empty string."""
    close = difflib.get_close_matches(str(word), list(known), n=3, cutoff=0.75)
    return f"; did you mean {', '.join(repr(c) for c in close)}?" if close else ""


def _is_number(value) -> bool:
    """True for a JSON number or boolean (the values that go to the float slot)."""
    return isinstance(value, (bool, int, float))


# --------------------------------------------------------------------------- normaliser


@dataclass(frozen=True)
class NormStats:
    """Fitted normalisation of token matrices (spec §6.4); plain data, saved as JSON.

    Float slot of a numeric token with key k: unchanged when k was boolean in the fitted set
    (``taperOffset``); ``v − mean[k]`` when ``std[k] == 0`` (also for a key seen once, where the
    original's unbiased std would be NaN); else ``(v − mean[k]) / std[k]`` (unbiased, ddof = 1).
    A key never seen while fitting (``count == 0``) gets 0.0 and a warning. Attribute blocks of
    component tokens: ``(attr − mean) / std`` per column over all corpus components of that type.

    Attributes
    ----------
    keys
        Vocabulary keys in index order (checked against the tokenizer that uses the stats).
    mean, std
        Per key, float-slot mean and unbiased standard deviation (0.0 where undefined) [units of the key].
    count
        Per key, number of numeric occurrences in the fitted set [-].
    is_boolean
        Per key, True when every fitted value was a boolean [-].
    attribute_columns
        As :attr:`Vocabulary.attribute_columns`.
    attribute_mean, attribute_std
        Per attribute column (block order), corpus mean and unbiased std [corpus units].
    n_values
        Size V of the value one-hot [-].
    """

    keys: tuple
    mean: tuple
    std: tuple
    count: tuple
    is_boolean: tuple
    attribute_columns: tuple
    attribute_mean: tuple
    attribute_std: tuple
    n_values: int

    def __post_init__(self):
        k = len(self.keys)
        for name in ("mean", "std", "count", "is_boolean"):
            if len(getattr(self, name)) != k:
                raise ValueError(f"NormStats.{name} must have one entry per key ({k}), got {len(getattr(self, name))}")
        n_attr = sum(len(c) for _, c in self.attribute_columns)
        for name in ("attribute_mean", "attribute_std"):
            if len(getattr(self, name)) != n_attr:
                raise ValueError(f"NormStats.{name} must have {n_attr} entries, got {len(getattr(self, name))}")
        values = (*self.mean, *self.std, *self.attribute_mean, *self.attribute_std)
        if not all(isinstance(v, float) and math.isfinite(v) for v in values):
            raise ValueError("NormStats means and stds must be finite floats")

    @property
    def dim(self) -> int:
        """Token dimension the stats apply to [-]."""
        return len(self.keys) + self.n_values + len(self.attribute_mean) + 1

    def normalize(self, X) -> np.ndarray:
        """Return the normalised copy ``X_norm`` of a raw token matrix; see :func:`normalize`."""
        return normalize(X, self)

    def to_dict(self) -> dict:
        """Plain JSON-able dict (lists, floats, ints, bools; no pickle)."""
        return {
            "format": _NORM_FORMAT,
            "schema_version": _SCHEMA_VERSION,
            "keys": list(self.keys),
            "mean": list(self.mean),
            "std": list(self.std),
            "count": list(self.count),
            "is_boolean": list(self.is_boolean),
            "attribute_columns": {cat: list(cols) for cat, cols in self.attribute_columns},
            "attribute_mean": list(self.attribute_mean),
            "attribute_std": list(self.attribute_std),
            "n_values": self.n_values,
        }

    @classmethod
    def from_dict(cls, doc, file: str | None = None) -> "NormStats":
        """Rebuild stats from :meth:`to_dict` output; malformed input raises :class:`AircraftVerseError`."""
        try:
            if doc.get("format") != _NORM_FORMAT or doc.get("schema_version") != _SCHEMA_VERSION:
                raise ValueError(f"expected format {_NORM_FORMAT!r} version {_SCHEMA_VERSION}")
            cols = doc["attribute_columns"]
            return cls(
                keys=tuple(str(k) for k in doc["keys"]),
                mean=tuple(float(v) for v in doc["mean"]),
                std=tuple(float(v) for v in doc["std"]),
                count=tuple(int(v) for v in doc["count"]),
                is_boolean=tuple(bool(v) for v in doc["is_boolean"]),
                attribute_columns=tuple((cat, tuple(cols[cat])) for cat in ATTRIBUTE_KEYS.values()),
                attribute_mean=tuple(float(v) for v in doc["attribute_mean"]),
                attribute_std=tuple(float(v) for v in doc["attribute_std"]),
                n_values=int(doc["n_values"]),
            )
        except (AttributeError, KeyError, TypeError, ValueError) as err:
            raise AircraftVerseError(f"malformed normalisation stats: {err}", file=file) from None


def normalize(X, stats: NormStats) -> np.ndarray:
    """Return ``X_norm``: a float32 copy of raw tokens ``X`` normalised with ``stats`` (spec §6.4).

    Parameters
    ----------
    X
        (L, D) float array of raw tokens (:meth:`Tokenizer.encode`); all-zero padding rows pass.
    stats
        The fitted :class:`NormStats`.

    Returns
    -------
    (L, D) float32 ndarray
        One-hots unchanged; float slots and attribute blocks normalised as :class:`NormStats`
        describes. A numeric row without a key one-hot (an ignored unknown key) gets float slot 0.

    Raises
    ------
    ValueError
        If ``X`` is not 2-D with ``stats.dim`` columns.
    """
    X = np.asarray(X, dtype=np.float32)
    if X.ndim != 2 or X.shape[1] != stats.dim:
        raise ValueError(f"X must have shape (L, {stats.dim}), got {X.shape!r}")
    out = X.copy()
    n_keys = len(stats.keys)
    key_part = X[:, :n_keys]
    has_key = key_part.max(axis=1, initial=0.0) > 0
    k = key_part.argmax(axis=1) if n_keys else np.zeros(len(X), dtype=np.intp)
    is_number = X[:, n_keys + stats.n_values - 1] > 0

    mean = np.asarray(stats.mean, dtype=np.float64)
    std = np.asarray(stats.std, dtype=np.float64)
    count = np.asarray(stats.count, dtype=np.int64)
    boolean = np.asarray(stats.is_boolean, dtype=bool)
    rows = np.flatnonzero(is_number & has_key)
    kk = k[rows]
    v = X[rows, -1].astype(np.float64)
    res = v - mean[kk]
    s = std[kk]
    scaled = s > 0
    res[scaled] /= s[scaled]
    res[boolean[kk]] = v[boolean[kk]]
    unseen = count[kk] == 0
    if unseen.any():
        names = sorted({stats.keys[i] for i in kk[unseen]})
        warnings.warn(f"keys {names} were not in the fitted set; their float slots are set to 0", stacklevel=3)
        res[unseen] = 0.0
    out[rows, -1] = res
    out[is_number & ~has_key, -1] = 0.0

    a_mean = np.asarray(stats.attribute_mean, dtype=np.float64)
    a_std = np.asarray(stats.attribute_std, dtype=np.float64)
    start, col = n_keys + stats.n_values, 0
    key_of = {key: i for i, key in enumerate(stats.keys)}
    for (cat, cols), key in zip(stats.attribute_columns, ATTRIBUTE_KEYS):
        block = slice(start, start + len(cols))
        m, sd = a_mean[col : col + len(cols)], a_std[col : col + len(cols)]
        ki = key_of.get(key)
        if ki is not None:
            sel = np.flatnonzero(has_key & (k == ki) & ~is_number & np.any(X[:, block] != 0, axis=1))
            z = X[sel, block].astype(np.float64) - m
            z = np.where(sd > 0, z / np.where(sd > 0, sd, 1.0), z)
            out[sel, block] = z
        start += len(cols)
        col += len(cols)
    return out


# --------------------------------------------------------------------------- tokenizer


class Tokenizer:
    """Encodes design sequences as AircraftVerse token matrices and fits their normaliser.

    Parameters
    ----------
    vocabulary
        A :class:`Vocabulary`; default the packaged 749-dim one (:data:`ENCODING_FILE`).
    catalog
        The :class:`aircraftverse.catalog.Catalog` that gives the raw corpus attributes of motors,
        batteries and propellers; default ``Catalog.load()``.
    unknown
        ``"error"`` (default): an unknown key or value raises :class:`AircraftVerseError` naming the
        file and entry; ``"ignore"``: the unknown part of the token is left zero (an unknown key
        leaves the key one-hot zero, an unknown value its value one-hot and attribute block).

    Notes
    -----
    A component name missing from the value vocabulary but present in the catalog is "unknown"
    for its one-hot only: in ``"ignore"`` mode its attribute block is still filled. A propeller
    name that the catalog lacks is looked up as ``name + 'E'`` for its attributes (spec §6.3).
    """

    def __init__(self, vocabulary: Vocabulary | None = None, catalog=None, unknown: UnknownMode = "error"):
        if unknown not in _UNKNOWN_MODES:
            raise ValueError(f"unknown must be one of {_UNKNOWN_MODES!r}, got {unknown!r}")
        if catalog is None:
            from ..catalog import Catalog

            catalog = Catalog.load()
        self.vocabulary = Vocabulary.load() if vocabulary is None else vocabulary
        self.catalog = catalog
        self.unknown = unknown
        self._attrs = _corpus_attributes(self.vocabulary, catalog)

    def __repr__(self) -> str:
        v = self.vocabulary
        return (f"<Tokenizer D={v.dim} (K={v.n_keys}, V={v.n_values}, attributes={v.n_attributes}) "
                f"unknown={self.unknown!r}>")

    @property
    def dim(self) -> int:
        """Token dimension D (749 for the packaged vocabulary) [-]."""
        return self.vocabulary.dim

    def corpus_attributes(self, category: str) -> tuple[tuple, np.ndarray]:
        """Names and the (n, ncols) float64 raw attribute matrix of a corpus category.

        Parameters
        ----------
        category
            ``"Motor"``, ``"Battery"`` or ``"Propeller"``.
        """
        index, rows = self._attrs[category]
        return tuple(index), rows

    def missing_components(self) -> tuple:
        """Vocabulary values that neither the catalog nor the grammar knows (empty when complete).

        Known are the catalog's motors, batteries, propellers, servos, airfoil profiles and wing
        types, the grammar's node types and :data:`FLOAT_MARKER`.
        """
        from ..design.nodes import FUSELAGE_TYPES, HUB_TYPES, SEGMENT_TYPES

        cat = self.catalog
        known = {FLOAT_MARKER, *HUB_TYPES, *SEGMENT_TYPES, *FUSELAGE_TYPES}
        for coll in (cat.motors, cat.batteries, cat.propellers, cat.servos, cat.airfoils):
            known.update(coll)
        known.update(cat.wing_types)
        return tuple(v for v in self.vocabulary.values if v not in known)

    # ------------------------------------------------------------------ encoding
    def _unknown(self, message: str, file, i: int) -> None:
        """Raise for an unknown key/value unless the tokenizer ignores them."""
        if self.unknown == "error":
            raise AircraftVerseError(message, file=file, path=f"entry {i}")

    def _attribute_row(self, category: str, value: str):
        """Raw attribute vector of a component (props fall back to ``name + 'E'``), or None."""
        index, rows = self._attrs[category]
        r = index.get(value)
        if r is None and category == "Propeller":
            r = index.get(value + "E")
        return None if r is None else rows[r]

    def encode(self, entries, file: str | None = None) -> np.ndarray:
        """Encode one design sequence as raw tokens ``X``.

        Parameters
        ----------
        entries
            The parsed ``design_seq.json``: a list of one-entry ``{key: value}`` objects starting
            with ``generator_version`` and ``name``; or a
            :class:`~aircraftverse.design.nodes.DesignTree` (flattened with ``to_sequence``).
        file
            File name used in error messages.

        Returns
        -------
        (L − 2, D) float32 ndarray
            One row per token (header entries dropped).

        Raises
        ------
        AircraftVerseError
            A malformed sequence, or (``unknown="error"``) an unknown key or value; the message names
            ``file`` and the entry index in the JSON list (header entries included).
        """
        entries = _as_entries(entries)
        vocab = self.vocabulary
        tokens = list(_token_entries(entries, file))
        X = np.zeros((len(tokens), vocab.dim), dtype=np.float32)
        kidx, vidx, n_keys = vocab.key_index, vocab.value_index, vocab.n_keys
        marker = vocab.marker_column
        slices = vocab.attribute_slices
        for row, (i, key, value) in enumerate(tokens):
            k = kidx.get(key)
            if k is None:
                self._unknown(f"unknown key {key!r}{_suggest(key, kidx)}", file, i)
            else:
                X[row, k] = 1.0
            if _is_number(value):
                if not math.isfinite(float(value)):  # never a valid design value, even for unknown keys
                    raise AircraftVerseError(f"{key}: {value!r} is not a finite number", file=file, path=f"entry {i}")
                X[row, marker] = 1.0
                X[row, -1] = float(value)
                continue
            if not isinstance(value, str):
                self._unknown(f"unexpected value {value!r} for key {key!r} (expected a string, number or boolean)",
                              file, i)
                continue
            v = vidx.get(value)
            if v is None or value == FLOAT_MARKER:
                self._unknown(f"unknown value {value!r} for key {key!r}{_suggest(value, vidx)}", file, i)
            else:
                X[row, n_keys + v] = 1.0
            cat = ATTRIBUTE_KEYS.get(key)
            if cat is not None:
                attrs = self._attribute_row(cat, value)
                if attrs is None:
                    if v is not None:  # in the vocabulary but not a corpus component of this type
                        self._unknown(f"{value!r} for key {key!r} is not a {cat.lower()} of the catalog", file, i)
                else:
                    X[row, slices[cat]] = attrs
        return X

    def encode_file(self, path) -> np.ndarray:
        """Encode a ``design_seq.json``, a ``design_tree.json`` or a design folder (its sequence, else its tree)."""
        from ..design.load import SEQ, TREE

        path = Path(path)
        if path.is_dir():
            if (path / SEQ).is_file():
                path = path / SEQ
            elif (path / TREE).is_file():
                path = path / TREE
            else:
                raise AircraftVerseError(f"folder has neither {SEQ} nor {TREE}", file=str(path))
        data = read_json(path)
        if isinstance(data, dict):
            from ..design.tree_io import tree_from_dict

            try:
                data = tree_from_dict(data)
            except AircraftVerseError as err:
                raise err.with_file(path)
        return self.encode(data, file=str(path))

    # ------------------------------------------------------------------ normaliser
    def fit_norm(self, sequences: Iterable, files: Sequence[str] | None = None) -> NormStats:
        """Fit the normaliser on a set of sequences (a model's training split).

        Parameters
        ----------
        sequences
            Sequences as for :meth:`encode` (lists of entries or design trees).
        files
            Optional file names, one per sequence, for error messages.

        Returns
        -------
        NormStats
            Per-key float-slot mean/std over every numeric token of the set (alias keys merged
            into their canonical key; NaN and infinite values left out), and corpus attribute
            mean/std per column.

        Raises
        ------
        AircraftVerseError
            A malformed sequence, or (``unknown="error"``) an unknown key.
        """
        vocab = self.vocabulary
        numbers: list[list[float]] = [[] for _ in vocab.keys]
        all_bool = [True] * vocab.n_keys
        for n, seq in enumerate(sequences):
            file = files[n] if files is not None else None
            for i, key, value in _token_entries(_as_entries(seq), file):
                k = vocab.key_index.get(key)
                if k is None:
                    self._unknown(f"unknown key {key!r}{_suggest(key, vocab.key_index)}", file, i)
                    continue
                if _is_number(value) and math.isfinite(value):
                    numbers[k].append(float(value))
                    all_bool[k] = all_bool[k] and isinstance(value, bool)
        mean, std = [], []
        for vals in numbers:
            a = np.asarray(vals, dtype=np.float64)
            mean.append(float(a.mean()) if a.size else 0.0)
            std.append(float(a.std(ddof=1)) if a.size > 1 else 0.0)
        a_mean, a_std = [], []
        for cat, _cols in vocab.attribute_columns:
            rows = self._attrs[cat][1]
            a_mean += rows.mean(axis=0).tolist()
            a_std += (rows.std(axis=0, ddof=1) if len(rows) > 1 else np.zeros(rows.shape[1])).tolist()
        return NormStats(
            keys=vocab.keys,
            mean=tuple(mean),
            std=tuple(std),
            count=tuple(len(v) for v in numbers),
            is_boolean=tuple(bool(b and v) for b, v in zip(all_bool, numbers)),
            attribute_columns=vocab.attribute_columns,
            attribute_mean=tuple(a_mean),
            attribute_std=tuple(a_std),
            n_values=vocab.n_values,
        )

    def normalize(self, X, stats: NormStats) -> np.ndarray:
        """Return ``X_norm`` of raw tokens ``X`` (see :func:`normalize`); checks the stats' keys."""
        if tuple(stats.keys) != self.vocabulary.keys or stats.n_values != self.vocabulary.n_values:
            raise ValueError("these NormStats were fitted with another vocabulary")
        return normalize(X, stats)

