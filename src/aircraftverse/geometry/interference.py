"""Interfering part pairs: closed-mesh intersections (manifold3d) with a bounding-box prefilter.

A pair counts when the volume of the intersection of the two solids exceeds ``volume_tol_mm3``, and the
pair is not *meant* to touch: parts connected in the netlist, a part and the part it is mounted on
(placement parent), and a propeller with its motor's flange (the shaft region) are excluded — except
* a servo and its wing: Creo's wing solid has no servo pocket, so it counts that pair, and so do we;
* a payload body and its container (battery or sensor in the fuselage, cargo in its case): they are only
  placed on the floor, and Creo counts the pair when the container's wall cuts into the body. That is what
  happens in the small capsule (VERT_DIAMETER 52.5): its elliptical inner wall dips below the floor plane
  near |y| ≈ 100 mm, into the sensors standing there (design_1/2/11, found by intersecting the parts of
  the reference ``cadfile.stl``; docs/geometry.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .assembly import Assembly
from .shapes import assembly_manifolds

VOLUME_TOL_MM3 = 1.0
"""Intersections smaller than this [mm³] are contact noise, not interferences."""
COUNTED_WITH_MOUNT = ("servo", "battery", "sensor", "cargo")
"""Kinds whose overlap with the part they are mounted on counts (Creo has no pocket for them)."""


@dataclass(frozen=True)
class Interference:
    """Two overlapping parts and the overlap volume [mm³]."""

    part1: str
    part2: str
    volume_mm3: float


def allowed_contacts(asm: Assembly) -> set[frozenset[str]]:
    """Pairs meant to touch: netlist neighbours, mounts, and grand-parent mounts of motors/propellers."""
    pairs = set(asm.contacts)
    for p in asm.parts:
        if p.kind in ("propeller",) and p.mounted_on in asm:
            motor = asm[p.mounted_on]
            if motor.mounted_on:
                pairs.add(frozenset((p.name, motor.mounted_on)))
    for p in asm.parts:
        if p.kind in COUNTED_WITH_MOUNT and p.mounted_on is not None:
            pairs.discard(frozenset((p.name, p.mounted_on)))
    return pairs


def interferences(asm: Assembly, manifolds=None, volume_tol_mm3: float = VOLUME_TOL_MM3) -> list[Interference]:
    """All interfering pairs, in assembly order."""
    if manifolds is None:
        manifolds = assembly_manifolds(asm)
    names = [p.name for p in asm.parts if p.name in manifolds]
    if not names:
        return []
    boxes = np.array([manifolds[n].bounding_box() for n in names])  # (k, 6) min xyz, max xyz
    lo, hi = boxes[:, :3], boxes[:, 3:]
    overlap = np.all((lo[:, None, :] < hi[None, :, :]) & (lo[None, :, :] < hi[:, None, :]), axis=2)
    skip = allowed_contacts(asm)
    out = []
    for i, j in zip(*np.nonzero(np.triu(overlap, 1))):
        a, b = names[i], names[j]
        if frozenset((a, b)) in skip:
            continue
        vol = (manifolds[a] ^ manifolds[b]).volume()
        if vol > volume_tol_mm3:
            out.append(Interference(a, b, float(vol)))
    return out
