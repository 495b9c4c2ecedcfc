"""Test helpers: where the reference data lives, and a tiny reader for Creo STEP AP203 placements.

Only what the tests need: for every ``NEXT_ASSEMBLY_USAGE_OCCURRENCE`` of the top assembly, the
instance name (the usage's name in this project's files, where one product serves every instance of
a shape; the child product's name in Creo's, one product per instance) and its
``AXIS2_PLACEMENT_3D`` (origin, z axis, x axis) in mm.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
SHARED = REPO.parent / "shared"
REFERENCE = SHARED / "reference" / "aircraftverse"
CORPUS = SHARED / "data" / "corpus"
DESIGNS = ["design_1", "design_2", "design_3", "design_10", "design_11", "design_12", "design_14"]

needs_shared = pytest.mark.skipif(
    not (REFERENCE.is_dir() and CORPUS.is_dir()),
    reason=f"reference designs / corpus not found under {SHARED} (../shared relative to the repository root)",
)

_ENTITY = re.compile(r"#(\d+)\s*=\s*(.*?);\s*(?=#\d+\s*=|ENDSEC)", re.S)
_REF = re.compile(r"#(\d+)")


def _entities(text: str) -> dict[int, str]:
    data = text[text.index("DATA;") + 5:]
    return {int(m.group(1)): " ".join(m.group(2).split()) for m in _ENTITY.finditer(data)}


_NUM = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def _floats(s: str) -> np.ndarray:
    inner = s[s.index("(", s.index("(") + 1) + 1:]
    return np.array([float(v) for v in _NUM.findall(inner)])


def read_placements(path) -> dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """``{instance name: (origin (3,), z axis (3,), x axis (3,))}`` for every placed part [mm]."""
    ent = _entities(Path(path).read_text(errors="replace"))

    def refs(i):
        return [int(r) for r in _REF.findall(ent[i])]

    def point(i):
        return _floats(ent[i])

    out = {}
    for i, body in ent.items():
        if not body.startswith("CONTEXT_DEPENDENT_SHAPE_REPRESENTATION"):
            continue
        rel, pds = refs(i)[:2]
        nauo = refs(pds)[-1]
        related_pd = refs(nauo)[1]
        pdf = refs(related_pd)[0]
        product = refs(pdf)[0]
        usage = re.match(r"NEXT_ASSEMBLY_USAGE_OCCURRENCE\('[^']*','([^']*)'", ent[nauo]).group(1)
        name = usage if usage and usage != "Next assembly relationship" else \
            re.match(r"PRODUCT\('([^']*)'", ent[product]).group(1)
        m = re.search(r"WITH_TRANSFORMATION\(#(\d+)\)", ent[rel])
        idt = int(m.group(1))
        ax = refs(idt)[-1]
        p, z, x = refs(ax)[:3]
        out[name] = (point(p), point(z), point(x))
    return out
