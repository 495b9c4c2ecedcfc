"""Part frames against the Creo ``Geom.stp`` placements of the 7 reference designs (spec §4)."""

from __future__ import annotations

import numpy as np
import pytest

from georef import DESIGNS, REFERENCE, needs_shared, read_placements

ORIGIN_TOL_MM = 0.01
AXIS_TOL_DEG = 0.01


def _angle_deg(a, b) -> float:
    return float(np.degrees(np.arctan2(np.linalg.norm(np.cross(a, b)), np.dot(a, b))))


@needs_shared
@pytest.mark.parametrize("design", DESIGNS)
def test_frames_match_step(design, ref_assemblies):
    ref = read_placements(REFERENCE / design / "Geom.stp")
    asm = ref_assemblies[design]
    placed = {p.name.upper(): p for p in asm}
    # every STEP product is placed (the battery controller has no CAD part)
    assert set(ref) <= set(placed), sorted(set(ref) - set(placed))
    checked = {"motor": 0, "propeller": 0}
    for name, (origin, z, x) in ref.items():
        part = placed[name]
        if part.kind == "servo":  # servo placement inside the wing model is approximate (docs/geometry.md)
            assert np.linalg.norm(part.frame.origin - origin) < 5.0, name
            continue
        err = np.linalg.norm(part.frame.origin - origin)
        assert err < ORIGIN_TOL_MM, f"{design} {name} ({part.kind}): origin off by {err:.4g} mm"
        assert _angle_deg(part.frame.z, z) < AXIS_TOL_DEG, f"{design} {name}: z axis {part.frame.z} vs {z}"
        assert _angle_deg(part.frame.x, x) < AXIS_TOL_DEG, f"{design} {name}: x axis {part.frame.x} vs {x}"
        checked[part.kind] = checked.get(part.kind, 0) + 1
    assert checked["motor"] == checked["propeller"] == len(asm.propulsors) > 0


@needs_shared
@pytest.mark.parametrize("design", DESIGNS)
def test_propulsors_thrust_axis(design, ref_assemblies):
    """Thrust axis = −(STEP propeller z); thrust point = STEP propeller origin."""
    ref = read_placements(REFERENCE / design / "Geom.stp")
    for pr in ref_assemblies[design].propulsors:
        origin, z, _ = ref[pr.propeller.upper()]
        assert np.linalg.norm(pr.position_mm - origin) < ORIGIN_TOL_MM
        assert _angle_deg(pr.thrust_axis, -z) < AXIS_TOL_DEG
        assert pr.direction in (-1, 1) and pr.prop_type in (-1, 1)


@needs_shared
def test_wing_info(ref_assemblies):
    wings = ref_assemblies["design_11"].wings + ref_assemblies["design_12"].wings
    assert len(wings) == 4
    for w in wings:
        assert abs(np.linalg.norm(w.normal) - 1) < 1e-12
        assert abs(np.dot(w.normal, w.span_axis)) < 1e-12
        assert w.chord_axis[0] > 0  # leading edge faces −x (grammar Forward)
