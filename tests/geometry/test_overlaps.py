"""The placement's pairwise part overlaps (oriented boxes, no solids) against the mesh interferences."""

from __future__ import annotations

import math

import numpy as np
import pytest


def _box(center, half, angle_deg=0.0):
    """(centre, axes, half) arrays of one box rotated about z."""
    a = math.radians(angle_deg)
    axes = np.array([[math.cos(a), math.sin(a), 0.0], [-math.sin(a), math.cos(a), 0.0], [0.0, 0.0, 1.0]])
    return np.array([center], float), axes[None], np.array([half], float)


def test_sat_depth_of_axis_aligned_boxes():
    from aircraftverse.geometry.overlaps import sat_depth

    unit = _box((0, 0, 0), (1, 1, 1))
    assert sat_depth(*unit, *_box((1.5, 0, 0), (1, 1, 1)))[0] == pytest.approx(0.5)
    assert sat_depth(*unit, *_box((3.0, 0, 0), (1, 1, 1)))[0] == pytest.approx(-1.0)
    assert sat_depth(*unit, *_box((0, 0, 0), (0.2, 0.2, 0.2)))[0] == pytest.approx(1.2)  # inside: the exit depth


def test_sat_depth_finds_the_separating_edge_axis():
    from aircraftverse.geometry.overlaps import sat_depth

    # a box turned 45° whose corner would reach x = 1 + √2 along x: centre at 2.5 leaves a gap of 2.5 − 1 − √2
    depth = sat_depth(*_box((0, 0, 0), (1, 1, 1)), *_box((2.5, 0, 0), (1, 1, 1), 45.0))[0]
    assert depth == pytest.approx(1 + math.sqrt(2) - 2.5)


def _draws(n, seed=11):
    from aircraftverse.design.generator import Generator

    gen = Generator()
    return [gen.draw(seed, k, compile=True) for k in range(1, n + 1)]


def test_every_mesh_interference_is_an_overlapping_pair():
    """The boxes bound the solids, so every pair the meshes find is among the overlaps, with a positive depth
    except where the fuselage's sampled shell or a cavity decides (the hollow parts)."""
    from aircraftverse.geometry.interference import interferences
    from aircraftverse.geometry.overlaps import pair_overlaps
    from aircraftverse.geometry.placement import place
    from aircraftverse.geometry.shapes import assembly_manifolds

    found = 0
    for draw in _draws(30):
        asm = place(draw.netlist)
        overlaps = {frozenset((o.part1, o.part2)): o for o in pair_overlaps(asm)}
        for i in interferences(asm, assembly_manifolds(asm)):
            o = overlaps[frozenset((i.part1, i.part2))]
            if not {o.kind1, o.kind2} & {"fuselage", "cargo_case"}:
                assert o.depth_mm > 0, (i, o)
            found += 1
    assert found > 20


def test_overlaps_are_deterministic_and_skip_allowed_contacts():
    from aircraftverse.geometry.interference import allowed_contacts
    from aircraftverse.geometry.overlaps import pair_overlaps
    from aircraftverse.geometry.placement import place

    for draw in _draws(5, seed=3):
        asm = place(draw.netlist)
        first, second = pair_overlaps(asm), pair_overlaps(place(draw.netlist))
        assert first == second
        skip = allowed_contacts(asm)
        assert not any(frozenset((o.part1, o.part2)) in skip for o in first)


def test_overlap_features_group_the_pairs():
    from aircraftverse.learn.feature_columns import OVERLAP_CLASSES, OVERLAP_FEATURES, OVERLAP_FLOOR_M
    from aircraftverse.learn.features import FEATURE_NAMES, features
    from aircraftverse.geometry.overlaps import pair_overlaps
    from aircraftverse.geometry.placement import place

    draw = _draws(1, seed=5)[0]
    f = dict(zip(FEATURE_NAMES, features(draw.tree, draw.netlist)))
    ov = pair_overlaps(place(draw.netlist))
    assert f["overlap_n"] == sum(o.depth_mm > 0 for o in ov)
    assert f["overlap_depth_max_m"] == pytest.approx(max([o.depth_mm * 1e-3 for o in ov] + [-OVERLAP_FLOOR_M]))
    assert all(f[n] >= -OVERLAP_FLOOR_M for n in OVERLAP_FEATURES if n.endswith("_depth_m"))
    assert set(OVERLAP_CLASSES) >= {o.kind1 for o in ov} | {o.kind2 for o in ov}
