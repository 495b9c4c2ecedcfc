"""Generated designs of every hub and segment type build valid, closed solids."""

from __future__ import annotations

import collections
import os

import numpy as np
import pytest

N_FAST = 40
N_SLOW = 300


def _draws(n, seed=11):
    from aircraftverse.design.generator import Generator

    gen = Generator()
    return [gen.draw(seed, k, compile=True) for k in range(1, n + 1)]


def _node_types(tree):
    from aircraftverse.design.nodes import Node

    out = set()

    def walk(o):
        if isinstance(o, Node):
            out.add(type(o).__name__)
            for f in o.FIELDS:
                walk(getattr(o, f.name))

    walk(tree)
    return out


def _check(draw):
    from aircraftverse.geometry.stage import build_geometry

    res = build_geometry(draw.netlist, n_points=500, seed=0)
    names = {m.name for m in res.meshes}
    for part in res.assembly.parts:
        if part.kind not in ("orient", "battery_controller"):
            assert part.name in names, part.name
    for m in res.meshes:
        assert len(m.faces) > 0 and np.isfinite(m.vertices).all(), m.name
    assert res.mass.mass_kg > 0 and np.all(np.linalg.eigvalsh(res.mass.inertia_kg_m2) > 0)
    assert len(res.assembly.propulsors) == draw.netlist.count("Propeller")
    return res


@pytest.mark.slow  # left out of make test-fast (under 2 minutes); make test runs it
def test_generated_designs_build():
    draws = _draws(N_FAST)
    seen = collections.Counter()
    for d in draws:
        seen.update(_node_types(d.tree))
        _check(d)
    assert len([t for t in seen if t.startswith("ConnectedHub")]) >= 6, seen


@pytest.mark.slow  # left out of make test-fast (under 2 minutes); make test runs it
def test_generated_brep_valid():
    pytest.importorskip("build123d")
    from aircraftverse.geometry.brep import to_brep
    from aircraftverse.geometry.placement import place

    draws = _draws(8, seed=5)
    for d in draws:
        solids = to_brep(place(d.netlist))
        assert all(s.is_valid for s in solids.values()), d.k


@pytest.mark.slow
@pytest.mark.skipif(not os.environ.get("AIRCRAFTVERSE_SLOW"), reason="slow (~60 s): set AIRCRAFTVERSE_SLOW=1")
def test_many_generated_designs_cover_all_types():
    draws = _draws(N_SLOW, seed=2)
    seen = collections.Counter()
    for d in draws:
        seen.update(_node_types(d.tree))
        _check(d)
    segments = {"PropArm", "AngledPropArm", "WingArm", "AngledWingArm", "BendSegment", "DoubleBendSegment",
                "SidewaysBendSegment", "SidewaysBendWithTopSegment", "CrossSegment", "BranchSegment_Sym",
                "BranchSegment_Asym", "BranchWithTopSegment_Sym", "BranchWithTopSegment_Asym"}
    assert segments <= set(seen), segments - set(seen)
    assert len([t for t in seen if t.startswith("ConnectedHub")]) == 10
