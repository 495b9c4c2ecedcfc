"""Addressing inside design trees: field paths, the generator source of every segment, content hashes.

A *path* is the tuple of field names from the tree root to a node, e.g.
``("hub", "mainSegment", "sideSegment")``. Every segment position has a *source*: the name of the
generator's segment generator that would have drawn it (``"general"`` or ``"center"``; spec §2.7:
hub centre-line fields and the CrossSegment side of a general segment come from the centre
generator). Operators only put a segment where its source matches, so every candidate stays
inside the generator's language (e.g. no wing on a centre-line arm).
"""

from __future__ import annotations

import dataclasses
import hashlib
from dataclasses import dataclass

from ..design import nodes as n
from ..design.generator import GeneratorConfig, GrammarSegmentGenerator
from ..design.tree_io import dumps_tree, loads_tree

FieldPath = tuple[str, ...]


def node_at(tree: n.Node, path: FieldPath) -> n.Node:
    """The node at ``path``."""
    node = tree
    for name in path:
        node = getattr(node, name)
    return node


def replaced(tree: n.Node, path: FieldPath, new) -> n.Node:
    """A copy of ``tree`` with the value at ``path`` replaced by ``new`` (the nodes are immutable)."""
    if not path:
        return new
    head, rest = path[0], path[1:]
    return dataclasses.replace(tree, **{head: replaced(getattr(tree, head), rest, new)})


def design_hash(tree: n.DesignTree) -> str:
    """SHA-256 (hex) of the tree's ``design_tree.json`` text with the name left out: equal for equal designs."""
    return hashlib.sha256(dumps_tree(dataclasses.replace(tree, name="")).encode()).hexdigest()


def named(tree: n.DesignTree, k: int, digest: str) -> n.DesignTree:
    """The tree named ``design_<k>_<first 32 hex digits of its hash>``, as its ``design_tree.json`` reads back.

    Operators may leave one node object at two places of a tree; the compiler would take it for a
    symmetry-shared node (it keys shared name bases by object identity), which the file cannot say.
    The copy read back from the JSON text has one object per place, so the evaluated design is
    exactly the one in its ``design_tree.json``.
    """
    return loads_tree(dumps_tree(dataclasses.replace(tree, name=f"design_{k}_{digest[:32]}")))


@dataclass(frozen=True)
class SegmentSite:
    """A segment position: its path, the generator source that draws it, and its depth (1 = hub child)."""

    path: FieldPath
    source: str
    depth: int


def child_source(config: GeneratorConfig, source: str, node_type: str, field: str) -> str:
    """The source of a child field of a segment drawn by ``source`` (its parent's segment generator)."""
    gen = config.segment_generators.get(source)
    if isinstance(gen, GrammarSegmentGenerator):
        return dict(gen.child_overrides).get((node_type, field), gen.children)
    return source


def segment_sites(tree: n.DesignTree, config: GeneratorConfig) -> list[SegmentSite]:
    """Every segment position of ``tree`` in pre-order, with its source."""
    hub = tree.hub
    sources = config.sources_of(hub.node_type)
    out: list[SegmentSite] = []

    def walk(path: FieldPath, seg: n.MainSegment, source: str, depth: int) -> None:
        out.append(SegmentSite(path, source, depth))
        for f in seg.CHILD_FIELDS:
            walk(path + (f,), getattr(seg, f), child_source(config, source, seg.node_type, f), depth + 1)

    for f in hub.child_fields():
        walk(("hub", f), getattr(hub, f), sources[f], 1)
    return out


@dataclass(frozen=True)
class ParameterSite:
    """A scalar field of a node that a mutation may change: the node's path, class and field."""

    path: FieldPath
    cls_name: str
    field: str
    kind: str


#: node classes whose fields have no effect on the evaluation (flange offset and clock angle) or
#: are set by the fuselage sizing from the battery
_FIXED_CLASSES = ("FlangeWithSide", "SingleBatteryFuselage", "DualBatteryFuselage")


def parameter_sites(tree: n.DesignTree) -> list[ParameterSite]:
    """Every mutable float / bool field of the hub, the segments and the wings, in pre-order."""
    out: list[ParameterSite] = []

    def walk(path: FieldPath, node: n.Node) -> None:
        cls = type(node).__name__
        for spec in node.FIELDS:
            if spec.kind in ("float", "bool") and cls not in _FIXED_CLASSES:
                out.append(ParameterSite(path, cls, spec.name, spec.kind))
            elif spec.kind in ("leaf", "segment"):
                walk(path + (spec.name,), getattr(node, spec.name))

    walk(("hub",), tree.hub)
    return out


def propulsion_sites(tree: n.DesignTree) -> list[FieldPath]:
    """Paths of the segments with a motor and a propeller (PropArm, AngledPropArm)."""
    return [s for s in _segment_paths(tree) if isinstance(node_at(tree, s), (n.PropArm, n.AngledPropArm))]


def wing_sites(tree: n.DesignTree) -> list[FieldPath]:
    """Paths of the segments with a wing and a servo (WingArm, AngledWingArm)."""
    return [s for s in _segment_paths(tree) if isinstance(node_at(tree, s), (n.WingArm, n.AngledWingArm))]


def _segment_paths(tree: n.DesignTree) -> list[FieldPath]:
    out: list[FieldPath] = []

    def walk(path: FieldPath, seg: n.MainSegment) -> None:
        out.append(path)
        for f in seg.CHILD_FIELDS:
            walk(path + (f,), getattr(seg, f))

    for f in tree.hub.child_fields():
        walk(("hub", f), getattr(tree.hub, f))
    return out

