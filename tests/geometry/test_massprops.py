"""Mass properties: mesh integrals, the calibrated mass against the reference ``Mass`` values."""

from __future__ import annotations

import json

import numpy as np
import pytest

from georef import DESIGNS, REFERENCE, needs_shared

MAX_REL_ERR = 0.03
MEDIAN_REL_ERR = 0.015


def test_mesh_integrals_box_and_cylinder():
    import manifold3d as mf

    from aircraftverse.geometry.massprops import mesh_mass_properties
    from aircraftverse.geometry.shapes import manifold_arrays

    box = mf.Manifold.cube((2.0, 4.0, 6.0), True).translate((1.0, 2.0, 3.0))
    vol, com, inertia = mesh_mass_properties(*manifold_arrays(box))
    assert vol == pytest.approx(48.0)
    assert np.allclose(com, [1, 2, 3])
    assert np.allclose(np.diag(inertia), 48.0 / 12 * np.array([16 + 36, 4 + 36, 4 + 16]))
    assert np.allclose(inertia - np.diag(np.diag(inertia)), 0, atol=1e-9)


@needs_shared
def test_mass_matches_reference(ref_assemblies):
    from aircraftverse.geometry.massprops import mass_properties

    errs = {}
    for d in DESIGNS:
        ref = json.loads((REFERENCE / d / "output.json").read_text())["Mass"]
        mp = mass_properties(ref_assemblies[d])
        errs[d] = (mp.mass_kg - ref) / ref
        # inertia tensor is symmetric positive definite
        assert np.allclose(mp.inertia_kg_m2, mp.inertia_kg_m2.T)
        assert np.all(np.linalg.eigvalsh(mp.inertia_kg_m2) > 0)
    worst = max(errs, key=lambda k: abs(errs[k]))
    assert abs(errs[worst]) < MAX_REL_ERR, f"{worst}: mass off by {100 * errs[worst]:.2f} % ({errs})"
    assert np.median(np.abs(list(errs.values()))) < MEDIAN_REL_ERR


@needs_shared
def test_symmetric_design_cg_on_axis(ref_assemblies):
    from aircraftverse.geometry.massprops import mass_properties

    mp = mass_properties(ref_assemblies["design_1"])  # 4 identical arms: x = 0; battery/sensors offset y a little
    assert abs(mp.cg_mm[0]) < 1e-6
    assert mp.fdm_dict()["Ixx"] > 0 and mp.fdm_dict()["mass"] == pytest.approx(mp.mass_kg)


@needs_shared
def test_calibration_reproduces_default_materials(ref_assemblies):
    from aircraftverse.geometry.massprops import DEFAULT_MATERIALS, calibrate_materials

    masses = [json.loads((REFERENCE / d / "output.json").read_text())["Mass"] for d in DESIGNS]
    fitted, rel = calibrate_materials([ref_assemblies[d] for d in DESIGNS], masses)
    assert fitted.printed_density_kg_m3 == pytest.approx(DEFAULT_MATERIALS.printed_density_kg_m3, rel=0.02)
    assert fitted.fuselage_density_kg_m3 == pytest.approx(DEFAULT_MATERIALS.fuselage_density_kg_m3, rel=0.02)
    assert fitted.wing_density_kg_m3 == pytest.approx(DEFAULT_MATERIALS.wing_density_kg_m3, rel=0.02)
    assert np.max(np.abs(rel)) < MAX_REL_ERR
