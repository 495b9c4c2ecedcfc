"""``design_seq.json``: the pre-order (and breadth-first) flattening of a design tree (spec §5).

A sequence is a list of one-entry ``{key: value}`` objects. The depth-first form walks the tree
in field order, recursing into objects without emitting their field names; the breadth-first
form (``design_seq_bf.json``) emits the same entries level by level. Parsing matches keys
case-insensitively, as the original parser does (old sequences say ``arm1length``).
"""

from __future__ import annotations

import warnings
from collections import deque
from pathlib import Path

from .._io import parse_json_text, read_json, write_atomic
from ..errors import AircraftVerseError, SequenceError
from .jsonfmt import python_json
from .nodes import GENERATOR_VERSION, SCALAR_EXPECTED, DesignTree, FieldSpec, Node, base_of, scalar_value

Entry = dict  # a one-entry {key: value} mapping
_SCALARS = ("float", "str", "bool")


# --------------------------------------------------------------------------- writing


def _emit(node: Node, out: list, visit_child) -> None:
    """Emit a node's header (node_type, scalar fields) and hand each object field to ``visit_child``."""
    if node.POLYMORPHIC:
        out.append({"node_type": node.node_type})
    for spec in node.FIELDS:
        value = getattr(node, spec.name)
        if spec.kind in _SCALARS:
            out.append({spec.name: value})
        else:
            visit_child(value)


def to_sequence(tree: DesignTree, breadth_first: bool = False) -> list[Entry]:
    """Flatten a tree to its sequence of ``{key: value}`` entries (pre-order unless ``breadth_first``)."""
    out: list[Entry] = []
    if not breadth_first:
        def depth_first(node):
            _emit(node, out, depth_first)

        depth_first(tree)
        return out
    queue = deque([tree])
    while queue:
        _emit(queue.popleft(), out, queue.append)
    return out


def dumps_sequence(tree: DesignTree, breadth_first: bool = False) -> str:
    """The exact ``design_seq.json`` text (Python ``json.dumps(indent=4)``, as the originals)."""
    return python_json(to_sequence(tree, breadth_first))


def save_sequence(tree: DesignTree, path, breadth_first: bool = False) -> None:
    """Write ``design_seq.json`` (or ``design_seq_bf.json``) atomically."""
    write_atomic(Path(path), dumps_sequence(tree, breadth_first))


# --------------------------------------------------------------------------- reading


class _Cursor:
    """Reads entries in order; every read names the key it expects."""

    def __init__(self, entries):
        if not isinstance(entries, list):
            raise SequenceError(f"a sequence must be a JSON list of {{key: value}} objects, "
                                f"got {type(entries).__name__}")
        self.entries = entries
        self.i = 0

    def read(self, key: str, kind: str):
        if self.i >= len(self.entries):
            raise SequenceError(f"sequence ended early: expected {key!r}", path=f"entry {self.i}")
        entry = self.entries[self.i]
        if not isinstance(entry, dict) or len(entry) != 1:
            raise SequenceError(f"expected a one-entry object {{{key!r}: value}}, got {entry!r}",
                                path=f"entry {self.i}")
        (got, value), = entry.items()
        if not isinstance(got, str) or got.lower() != key.lower():
            raise SequenceError(f"unexpected key {got!r}, expected {key!r}", path=f"entry {self.i}")
        value = _check_scalar(kind, value, key, self.i)
        self.i += 1
        return value

    def finish(self) -> None:
        if self.i != len(self.entries):
            extra = self.entries[self.i]
            raise SequenceError(f"unexpected entries after the end of the design (first: {extra!r})",
                                path=f"entry {self.i}")


def _check_scalar(kind: str, value, key: str, i: int):
    checked = scalar_value(kind, value)
    if checked is None:
        raise SequenceError(f"{key!r} must be {SCALAR_EXPECTED[kind]}, got {value!r}", path=f"entry {i}")
    return checked


def _resolve(cursor: _Cursor, spec_kind: str) -> type[Node]:
    registry = base_of(spec_kind)
    at = cursor.i
    node_type = cursor.read("node_type", "str")
    if node_type not in registry:
        raise SequenceError(f"unknown node_type {node_type!r} (expected one of: {', '.join(registry)})",
                            path=f"entry {at}")
    return registry[node_type]


def _parse_depth_first(cursor: _Cursor, cls: type[Node]) -> Node:
    values = {}
    for spec in cls.FIELDS:
        values[spec.name] = _parse_field(cursor, spec)
    return cls(**values)


def _parse_field(cursor: _Cursor, spec: FieldSpec):
    if spec.kind in _SCALARS:
        return cursor.read(spec.name, spec.kind)
    if spec.kind == "leaf":
        return _parse_depth_first(cursor, spec.cls)
    return _parse_depth_first(cursor, _resolve(cursor, spec.kind))


def _parse_breadth_first(cursor: _Cursor) -> DesignTree:
    # FIFO of slots: each slot is [class-or-kind, values dict, spec]; objects are built at the end
    root = {"cls": DesignTree, "values": {}}
    queue = deque([root])
    while queue:
        slot = queue.popleft()
        cls = slot["cls"]
        if cls is None:
            cls = slot["cls"] = _resolve(cursor, slot["kind"])
        for spec in cls.FIELDS:
            if spec.kind in _SCALARS:
                slot["values"][spec.name] = cursor.read(spec.name, spec.kind)
            else:
                child = {"cls": spec.cls if spec.kind == "leaf" else None, "kind": spec.kind, "values": {}}
                slot["values"][spec.name] = child
                queue.append(child)

    def build(slot):
        vals = {k: build(v) if isinstance(v, dict) and "values" in v else v for k, v in slot["values"].items()}
        return slot["cls"](**vals)

    return build(root)


def from_sequence(entries, breadth_first: bool = False, file: str | None = None) -> DesignTree:
    """Parse a sequence (list of ``{key: value}``) into a tree; raises :class:`SequenceError`."""
    try:
        cursor = _Cursor(entries)
        tree = _parse_breadth_first(cursor) if breadth_first else _parse_depth_first(cursor, DesignTree)
        cursor.finish()
    except AircraftVerseError as err:
        raise err.with_file(file) if file else err
    except RecursionError:
        raise SequenceError("sequence nested too deeply", file=file) from None
    if tree.generator_version != GENERATOR_VERSION:
        warnings.warn(f"generator_version {tree.generator_version!r} is not {GENERATOR_VERSION!r}", stacklevel=2)
    return tree


def loads_sequence(text: str, breadth_first: bool = False, file: str | None = None) -> DesignTree:
    """Parse ``design_seq.json`` text into a tree."""
    return from_sequence(parse_json_text(text, file=file), breadth_first, file=file)


def load_sequence(path, breadth_first: bool = False) -> DesignTree:
    """Read a ``design_seq.json`` (or ``design_seq_bf.json``) file into a tree."""
    return from_sequence(read_json(path), breadth_first, file=str(path))
