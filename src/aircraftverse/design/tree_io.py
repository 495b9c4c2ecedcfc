"""``design_tree.json`` ↔ :class:`DesignTree`: structural parsing with JSON-path errors, exact writing."""

from __future__ import annotations

from pathlib import Path

from .._io import parse_json_text, read_json, write_atomic
from ..errors import AircraftVerseError, GrammarError
from .jsonfmt import json4s_pretty
from .nodes import SCALAR_EXPECTED, DesignTree, FieldSpec, Node, base_of, scalar_value



def _join(path: str, name: str) -> str:
    return f"{path}.{name}" if path else name


def _scalar(spec: FieldSpec, value, path: str):
    checked = scalar_value(spec.kind, value)
    if checked is None:
        raise GrammarError(f"expected {SCALAR_EXPECTED[spec.kind]}, got {value!r}", path=path)
    return checked


def _object(cls: type[Node], obj, path: str) -> Node:
    if not isinstance(obj, dict):
        raise GrammarError(f"expected an object ({cls.__name__}), got {obj!r}", path=path or "top level")
    known = {f.name for f in cls.FIELDS}
    if cls.POLYMORPHIC:
        known.add("node_type")
    extra = [k for k in obj if k not in known]
    if extra:
        raise GrammarError(
            f"unexpected field {extra[0]!r} in {cls.__name__} (expected: {', '.join(f.name for f in cls.FIELDS)})",
            path=_join(path, extra[0]),
        )
    values = {}
    for spec in cls.FIELDS:
        here = _join(path, spec.name)
        if spec.name not in obj:
            what = SCALAR_EXPECTED[spec.kind] if spec.kind in SCALAR_EXPECTED else f"a {spec.cls.__name__} object"
            raise GrammarError(f"missing field {spec.name!r} of {cls.__name__} (expected {what})", path=here)
        values[spec.name] = _value(spec, obj[spec.name], here)
    return cls(**values)


def _value(spec: FieldSpec, value, path: str):
    if spec.kind in SCALAR_EXPECTED:
        return _scalar(spec, value, path)
    if spec.kind == "leaf":
        return _object(spec.cls, value, path)
    registry = base_of(spec.kind)
    if not isinstance(value, dict):
        raise GrammarError(f"expected an object with a node_type, got {value!r}", path=path)
    node_type = value.get("node_type")
    if not isinstance(node_type, str) or node_type not in registry:
        raise GrammarError(
            f"unknown node_type {node_type!r} (expected one of: {', '.join(registry)})",
            path=_join(path, "node_type"),
        )
    return _object(registry[node_type], value, path)


def tree_from_dict(obj) -> DesignTree:
    """Build a :class:`DesignTree` from parsed JSON; raises :class:`GrammarError` naming the JSON path."""
    return _object(DesignTree, obj, "")


def node_to_dict(node: Node) -> dict:
    """The JSON object of a node, with ``node_type`` first for polymorphic nodes."""
    out: dict = {}
    if node.POLYMORPHIC:
        out["node_type"] = node.node_type
    for spec in node.FIELDS:
        value = getattr(node, spec.name)
        out[spec.name] = node_to_dict(value) if isinstance(value, Node) else value
    return out


def tree_to_dict(tree: DesignTree) -> dict:
    """The ``design_tree.json`` object of a design."""
    return node_to_dict(tree)


def dumps_tree(tree: DesignTree) -> str:
    """The exact ``design_tree.json`` text (json4s pretty format, Java number format)."""
    return json4s_pretty(tree_to_dict(tree))


def loads_tree(text: str, file: str | None = None) -> DesignTree:
    """Parse ``design_tree.json`` text."""
    try:
        return tree_from_dict(parse_json_text(text, file=file))
    except AircraftVerseError as err:
        raise err.with_file(file) if file else err


def load_tree(path) -> DesignTree:
    """Read a ``design_tree.json`` file."""
    try:
        return tree_from_dict(read_json(path))
    except AircraftVerseError as err:
        raise err.with_file(path)


def save_tree(tree: DesignTree, path) -> None:
    """Write ``design_tree.json`` atomically."""
    write_atomic(Path(path), dumps_tree(tree))
