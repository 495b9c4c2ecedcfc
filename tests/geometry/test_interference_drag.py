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
    # SwRI primitive model, no calibration: measured −3 % / −10 % (design_1), +0.5 % / −5 % (design_3)
    assert da.X_fuseuu == pytest.approx(fit_x, rel=0.08)
    assert da.Z_fuseww == pytest.approx(fit_z, rel=0.15)
    assert da.Y_fusevv > 0
    assert np.all(np.isfinite(da.center_m))


@needs_shared
def test_trims_fit_design_1():
    x, z = _fit_drag("design_1")
    assert x == pytest.approx(0.0569, abs=5e-4) and z == pytest.approx(0.0869, abs=5e-4)


@needs_shared
@pytest.mark.parametrize("design", ["design_1", "design_2", "design_11"])
def test_small_fuselage_wall_cuts_the_outer_sensors(design, ref_assemblies):
    """The two pairs found by intersecting the reference cadfile.stl's parts: fuselage vs the sensors at |y| ≈ 100."""
    from aircraftverse.geometry.interference import interferences

    asm = ref_assemblies[design]
    shell = {frozenset((i.part1, i.part2)): i.volume_mm3 for i in interferences(asm)
             if "Fuselage_1" in (i.part1, i.part2)}
    assert set(shell) == {frozenset(("Fuselage_1", "Sensor_1")), frozenset(("Fuselage_1", "Sensor_4"))}
    # Creo's overlaps (filleted sensors, exact ellipse): 25.0 and 5.9 mm³; ours are the same order
    for v in shell.values():
        assert 3.0 < v < 80.0


@needs_shared
@pytest.mark.parametrize("design", ["design_1", "design_2", "design_3", "design_10"])
def test_drag_areas_reproduce_trim_drag(design, ref_assemblies):
    """Body drag ½ρV²·|(X cos²θ, Z sin²θ)| against the trimmed drag column of each wingless design."""
    from aircraftverse.geometry.drag import drag_areas

    da = drag_areas(ref_assemblies[design])
    t = np.load(REFERENCE / design / "trims.npy")
    v = np.arange(len(t))
    ok = (t[:, 6] > 0) & (v > 0)
    th = np.radians(t[ok, 2])
    pred = 0.5 * 1.225 * v[ok] ** 2 * np.hypot(da.X_fuseuu * np.cos(th) ** 2, da.Z_fuseww * np.sin(th) ** 2)
    ratio = pred / t[ok, 6]
    assert 0.9 < np.median(ratio) < 1.1, ratio  # measured 0.97, 0.97, 1.00, 0.94


def _one_part(kind, frame, dims, info=None):
    from aircraftverse.geometry.assembly import Assembly, Part

    return Assembly("t", [Part(name="P", kind=kind, type="", choice="", frame=frame, dims=dims, info=info or {})])


def test_cylinder_coefficients():
    """A tube across the wind: 1.18(1 − 0.5 d/L)·L·d plus small friction; along the wind: 0.8·πd²/4."""
    from aircraftverse.geometry import drag
    from aircraftverse.geometry.frames import Frame

    d, length = 10.0, 400.0
    across = drag._cylinder_cda(d, length, np.array([0.0, 1.0, 0.0]))
    pressure = 1.18 * (1 - 0.5 * d / length) * d * length * 1e-6
    assert pressure < across < 1.01 * pressure
    along = drag._cylinder_cda(d, length, np.array([1.0, 0.0, 0.0]))
    assert along == pytest.approx(0.8 * np.pi * (d * 1e-3) ** 2 / 4, rel=0.02)
    # a tube along CAD y: side case sees its end, forward and vertical cases its side
    asm = _one_part("tube", Frame.make([0, 0, 0], [0, 1, 0], [1, 0, 0]), {"length": length, "od": d, "id": 7.0})
    da = drag.drag_areas(asm)
    assert da.X_fuseuu == pytest.approx(across) and da.Z_fuseww == pytest.approx(across)
    assert da.Y_fusevv == pytest.approx(along)


def test_box_front_face_and_shielding():
    """A cargo-case box: 1.18 × the face the wind sees (+ friction); a box right behind it is shielded."""
    from aircraftverse.geometry import drag
    from aircraftverse.geometry.assembly import Assembly, Part
    from aircraftverse.geometry.frames import Frame

    dims = {"length": 250.0, "width": 250.0, "height": 125.0}
    asm = _one_part("cargo_case", Frame.make([0, 0, 0], [0, 0, 1], [1, 0, 0]), dims)
    da = drag.drag_areas(asm)
    assert 1.18 * 0.25 * 0.125 < da.X_fuseuu < 1.03 * 1.18 * 0.25 * 0.125
    assert 1.18 * 0.25 * 0.25 < da.Z_fuseww < 1.03 * 1.18 * 0.25 * 0.25
    two = Assembly("t2", [
        Part(name=n, kind="cargo_case", type="", choice="", frame=Frame.make([x, 0, 0], [0, 0, 1], [1, 0, 0]),
             dims=dims)
        for n, x in (("A", 0.0), ("B", -300.0))])
    d2 = drag.drag_areas(two)
    # forward case: wind along +x, A is upstream; B sits 50 mm (xd ≈ 0.2) behind → m = 0.01, IA = 1
    assert d2.per_part_m2["A"][0] == pytest.approx(da.X_fuseuu)
    assert d2.per_part_m2["B"][0] == pytest.approx(0.01 * da.X_fuseuu)
    # side case: side by side, no shielding
    assert d2.Y_fusevv == pytest.approx(2 * da.Y_fusevv)


@needs_shared
def test_excluded_parts_have_no_drag(ref_assemblies):
    from aircraftverse.geometry.drag import drag_areas

    asm = ref_assemblies["design_11"]
    da = drag_areas(asm)
    kinds = {asm[n].kind for n in da.per_part_m2}
    assert kinds <= {"tube", "motor", "side_flange", "axial_flange", "fuselage", "cargo_case"}
    assert not kinds & {"hub", "propeller", "battery", "sensor", "servo", "cargo", "wing"}
