"""The AircraftVerse reference designs: hover against their trims.npy / output.json.

Models are built from design_low_level.json with the geometry stage's placement and mass
properties, the reference ``Mass`` and (for forward flight) drag areas fitted to the reference
drag column (fdm-spec §1.3), since the dataset does not ship the drag model's numbers.
"""

from __future__ import annotations

import numpy as np
import pytest

from aircraftverse.physics import sweep
from aircraftverse.pipeline.reference import design_model

from physref import DESIGNS, need


def _hover(name, **kw):
    dm = design_model(need(DESIGNS / name), **kw)
    return sweep(dm.model, speeds=[0.0]), dm.reference


@pytest.mark.parametrize("name, tol", [("design_1", 0.001), ("design_3", 0.01), ("design_2", 0.015)])
def test_hover_current_power_and_time(name, tol):
    report, ref = _hover(name)
    h = report.trims_array()[0]
    r = ref.trims[0]
    assert h[7] == pytest.approx(r[7], rel=tol), f"{name} hover current"
    assert h[8] == pytest.approx(r[8], rel=tol), f"{name} hover power"
    assert report.output_json()["Hover_Time"] == pytest.approx(ref.output["Hover_Time"], rel=tol), f"{name} Hover_Time"
    assert h[4] == pytest.approx(r[4], abs=0.01 * r[4]), f"{name} hover thrust = m·g"


@pytest.mark.parametrize("name", ["design_11", "design_14"])
def test_designs_that_cannot_hover(name):
    report, ref = _hover(name)
    assert ref.output["Hover_Time"] == 0
    assert report.output_json()["Hover_Time"] == 0


def test_design_1_forward_flight_with_fitted_drag():
    dm = design_model(need(DESIGNS / "design_1"), fit_reference_drag=True)
    ours = sweep(dm.model).trims_array()
    ref = dm.reference.trims
    common = [v for v in range(51) if ref[v].any() and ours[v].any()]
    assert set(np.flatnonzero(ref.any(axis=1))) <= set(common)
    for v in common:
        assert ours[v, 7] == pytest.approx(ref[v, 7], rel=0.01), f"design_1 current at {v} m/s"
        assert ours[v, 1] == pytest.approx(ref[v, 1], rel=0.01), f"design_1 flight time at {v} m/s"
