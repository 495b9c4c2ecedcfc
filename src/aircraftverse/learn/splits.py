"""The benchmark's splits of a dataset: its fixed random split, by topology (whole groups of designs that share a
tree but for its numbers and catalog choices) and with one hub family held out (all ``ConnectedHub6_*``)."""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from ..errors import AircraftVerseError
from ..design.load import TREE
from .data import LearningSet

RANDOM = "random"
TOPOLOGY = "topology"
#: a hub-family split is named ``hub:<family>``, the family being a hub type's first word (``ConnectedHub6``)
HUB_PREFIX = "hub:"
#: the splits a trustworthy benchmark reports, the random one first
DEFAULT_SPLITS = (RANDOM, TOPOLOGY, HUB_PREFIX + "ConnectedHub6")
#: the shares of topology groups (by hash) that go to train and validation; the rest is the test side
TOPOLOGY_SHARES = (0.7, 0.1)
#: the label of a design that takes no part in a split (the random test side of a hub-family split)
UNUSED = ""


def check_split(name: str) -> str:
    """The split name, or a user error that lists the accepted ones."""
    if name in (RANDOM, TOPOLOGY) or (name.startswith(HUB_PREFIX) and len(name) > len(HUB_PREFIX)):
        return name
    raise AircraftVerseError(f"unknown split {name!r}; expected {RANDOM}, {TOPOLOGY} or {HUB_PREFIX}<hub family> "
                             "(e.g. hub:ConnectedHub6)")


def _shape(node):
    """A tree with every number and every catalog choice left out: the keys, their nesting and the node types."""
    if isinstance(node, dict):
        return {k: _shape(v) for k, v in sorted(node.items())
                if k == "node_type" or isinstance(v, (dict, list))}
    if isinstance(node, list):
        return [_shape(v) for v in node]
    return node


def topology_key(tree: dict) -> str:
    """The design's topology: a hash of its ``design_tree.json`` without numbers, names or catalog choices."""
    body = {k: v for k, v in tree.items() if isinstance(v, (dict, list))}
    text = json.dumps(_shape(body), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def hub_family(tree: dict) -> str:
    """The first word of the design's hub type (``ConnectedHub6_Sym`` -> ``ConnectedHub6``)."""
    hub = tree.get("hub") if isinstance(tree, dict) else None
    kind = hub.get("node_type") if isinstance(hub, dict) else None
    if not isinstance(kind, str):
        raise AircraftVerseError("the design tree has no hub node_type", path="hub.node_type")
    return kind.split("_")[0]


def _trees(data: LearningSet) -> Iterable[dict]:
    for name, folder in zip(data.inputs.names, data.inputs.folders or [None] * len(data)):
        if folder is None:
            raise AircraftVerseError(f"design {name} has no folder: the topology and hub splits read design_tree.json")
        path = Path(folder) / TREE
        try:
            yield json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError) as err:
            raise AircraftVerseError(f"cannot read the design tree ({type(err).__name__})", file=str(path)) from None


def _fraction(key: str) -> float:
    """A topology group's place in [0, 1), from its hash (the same on every machine and for every seed)."""
    return int(hashlib.sha256(f"topology split:{key}".encode()).hexdigest()[:15], 16) / 16**15


def assign(data: LearningSet, split: str) -> np.ndarray:
    """Each design's side (``train``, ``val``, ``test`` or :data:`UNUSED`) under a split.

    * ``random``: the dataset's own fixed split (index.parquet).
    * ``topology``: designs grouped by :func:`topology_key`; each group goes whole to train (70 % of the hash
      range), validation (10 %) or test (20 %), so no test design has a training design of its topology.
    * ``hub:<family>``: every design of the family is the test side; the others keep their train and validation
      sides, and their random test side takes no part (the training split is the random split's, less the family).
    """
    split = check_split(split)
    if split == RANDOM:
        return np.asarray(data.split).astype(object)
    trees = list(_trees(data))
    if split == TOPOLOGY:
        place = np.array([_fraction(topology_key(t)) for t in trees])
        a, b = TOPOLOGY_SHARES
        return np.where(place < a, "train", np.where(place < a + b, "val", "test")).astype(object)
    family = split[len(HUB_PREFIX):]
    held = np.array([hub_family(t) == family for t in trees])
    if not held.any():
        raise AircraftVerseError(f"no design of the hub family {family!r} in the dataset", file=str(data.root))
    own = np.asarray(data.split).astype(object)
    return np.where(held, "test", np.where(own == "test", UNUSED, own)).astype(object)
