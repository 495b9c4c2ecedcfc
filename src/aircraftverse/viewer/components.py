"""What each design is made of, for the list's component filters: motors, propellers, batteries, wing profiles
and arm lengths read from ``design_tree.json`` (once per dataset, then from the user's cache)."""

from __future__ import annotations

import json
import math
from pathlib import Path

from ..design.load import TREE
from ..pipeline.dataset import cached_folder_rows, scan_cache_path
from .files import design_file

#: the list's component columns: key → the tree keys whose values it collects (every occurrence)
PART_KEYS = {"motor": ("motorType",), "propeller": ("propType",), "battery": ("batteryType",),
             "wing_profile": ("nacaProfile",)}
#: the tree keys of arm lengths [mm] (propeller arms and the two arms of a split segment)
ARM_KEYS = ("armLength", "arm1Length", "arm2Length")
#: bump when :func:`design_parts` changes, so that older cached rows are not used
PARTS_VERSION = 1


def design_parts(tree) -> dict:
    """``{motor, propeller, battery, wing_profile: sorted distinct names; arm_min_mm, arm_max_mm}`` of a tree
    (its JSON data); arms are None for a design without any."""
    found = {key: set() for key in PART_KEYS}
    arms: list[float] = []
    by_tree_key = {tk: key for key, tks in PART_KEYS.items() for tk in tks}
    stack = [tree]
    while stack:
        node = stack.pop()
        if isinstance(node, dict):
            for k, v in node.items():
                if k in by_tree_key and isinstance(v, str):
                    found[by_tree_key[k]].add(v)
                elif k in ARM_KEYS and isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v):
                    arms.append(float(v))
                elif isinstance(v, (dict, list)):
                    stack.append(v)
        elif isinstance(node, list):
            stack.extend(node)
    out: dict = {key: sorted(values) for key, values in found.items()}
    out["arm_min_mm"] = min(arms) if arms else None
    out["arm_max_mm"] = max(arms) if arms else None
    return out


def _read(root: Path, folder: Path) -> dict:
    path = design_file(root, folder.name, TREE)
    try:
        tree = json.loads(path.read_bytes()) if path is not None else None
    except (OSError, ValueError):
        tree = None
    return design_parts(tree) if isinstance(tree, dict) else {**{k: [] for k in PART_KEYS},
                                                               "arm_min_mm": None, "arm_max_mm": None}


def component_frame(root: Path, folders: list[str], known: dict[str, Path] | None = None):
    """One row of :func:`design_parts` per design folder name (``folder`` column), cached per dataset;
    ``known`` maps folder names to their paths where the caller has them already."""
    import pandas as pd

    known = known or {}
    paths = [known.get(f) or root / f for f in dict.fromkeys(f for f in folders if f)]
    if not paths:
        return pd.DataFrame(columns=["folder", *PART_KEYS, "arm_min_mm", "arm_max_mm"])
    return cached_folder_rows(paths, lambda folder: _read(root, folder), (TREE,),
                              scan_cache_path(root, True, kind="parts", version=PARTS_VERSION))
