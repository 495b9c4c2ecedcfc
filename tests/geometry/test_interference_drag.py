"""Interference counts and body drag areas against what the reference designs show."""

from __future__ import annotations

import json

import numpy as np
import pytest

from georef import DESIGNS, REFERENCE, needs_shared



@needs_shared
@pytest.mark.parametrize("design", DESIGNS)
def test_interference_count(design, ref_assemblies):
    from aircraftverse.geometry.interference import interferences

    ref = json.loads((REFERENCE / design / "output.json").read_text())["Interferences"]
    found = interferences(ref_assemblies[design])
    assert len(found) == ref, [(i.part1, i.part2) for i in found]
    asm = ref_assemblies[design]
    for i in found:
        if frozenset((i.part1, i.part2)) in asm.contacts:  # only bodies with their mount (servo–wing, sensor–shell)
            assert {asm[i.part1].kind, asm[i.part2].kind} & {"servo", "sensor", "battery", "cargo"}


def _fit_drag(design):
    from scipy.optimize import least_squares

    t = np.load(REFERENCE / design / "trims.npy")
    v = np.arange(len(t))
    ok = (t[:, 6] > 0) & (v > 0)
    th, speed, drag = np.radians(t[ok, 2]), v[ok], t[ok, 6]

    def res(p):
        return 0.5 * 1.225 * speed**2 * np.hypot(p[0] * np.cos(th) ** 2, p[1] * np.sin(th) ** 2) - drag

    return least_squares(res, [0.05, 0.08]).x


@needs_shared
@pytest.mark.parametrize("design", ["design_1", "design_3"])
def test_drag_areas_near_trims_fit(design, ref_assemblies):
    from aircraftverse.geometry.drag import drag_areas

    fit_x, fit_z = _fit_drag(design)
    da = drag_areas(ref_assemblies[design])
    assert da.X_fuseuu == pytest.approx(fit_x, rel=0.35)
    assert da.Z_fuseww == pytest.approx(fit_z, rel=0.35)
    assert da.Y_fusevv > 0
    assert np.all(np.isfinite(da.center_m))


@needs_shared
def test_trims_fit_design_1():
    x, z = _fit_drag("design_1")
    assert x == pytest.approx(0.0569, abs=5e-4) and z == pytest.approx(0.0869, abs=5e-4)


@needs_shared
@pytest.mark.parametrize("design", ["design_1", "design_2", "design_11"])
def test_small_fuselage_wall_cuts_the_outer_sensors(design, ref_assemblies):
    """The two pairs found by intersecting the parts of the reference cadfile.stl: fuselage vs the sensors at |y| ≈ 100."""
    from aircraftverse.geometry.interference import interferences

    asm = ref_assemblies[design]
    shell = {frozenset((i.part1, i.part2)): i.volume_mm3 for i in interferences(asm) if "Fuselage_1" in (i.part1, i.part2)}
    assert set(shell) == {frozenset(("Fuselage_1", "Sensor_1")), frozenset(("Fuselage_1", "Sensor_4"))}
    # Creo's overlaps (filleted sensors, exact ellipse): 25.0 and 5.9 mm³; ours are the same order
    for v in shell.values():
        assert 3.0 < v < 80.0
