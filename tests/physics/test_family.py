"""The trim family: reference rows that differ from our trim lie inside our model's family of trims."""

from __future__ import annotations

import numpy as np
import pytest

from aircraftverse.physics import trim_range
from aircraftverse.pipeline.reference import design_model
from aircraftverse.physics.trim import TrimProblem

from physref import DESIGNS, need

#: the reference tables are printed with two decimals
ROUNDING = 5e-4


@pytest.mark.parametrize("name", ["design_2", "design_10", "design_12"])
def test_reference_hover_lies_in_our_trim_family(name):
    """design_10 (−9 %) and design_12 (+4 %) hover at other members of a wide family than ours;
    design_2's family is narrow (70.7–71.4 A) and still holds the reference's 71.38 A."""
    dm = design_model(need(DESIGNS / name))
    model, ref = dm.model, dm.reference.trims[0]
    cur = trim_range(model, 0.0, polish=False)
    power = trim_range(model, 0.0, quantity="power", polish=False)
    assert cur.contains(ref[7], ROUNDING), (ref[7], cur.low, cur.high)
    assert power.contains(ref[8], ROUNDING), (ref[8], power.low, power.high)


def test_trim_range_ends_are_valid_trims(swri_model):
    """Both ends are trims within the limits, and the fast solver's own trim lies between them."""
    from aircraftverse.physics import sweep

    r = trim_range(swri_model, 36.0, polish=False)
    problem = TrimProblem(swri_model)
    for y in (r.y_low, r.y_high):
        out = problem.state(y[None], np.array([36.0]))
        assert np.abs(out.acc).max() <= problem.tol
        assert np.all(out.motor_current_A <= problem.current_limit_A)
    fast = next(p for p in sweep(swri_model, speeds=[36.0]).straight.points)
    assert r.low <= fast.current_A <= r.high
    assert r.width > 1.0   # 36 m/s is over-actuated (8 rotors, flaps): a real family


def test_swri_outliers_lie_in_our_trim_family(swri_model, swri_output):
    """The original's 36 m/s straight trim (1.24 % from ours) and its R = −300 m trims on another
    roll branch (34–35 m/s, +20 %) are members of our model's trim families."""
    straight = swri_output[0]["summary"][36.0]
    assert trim_range(swri_model, 36.0, polish=False).contains(straight[7], ROUNDING)
    turn = swri_output[2]["summary"]
    for v in (34.0, 35.0):
        assert trim_range(swri_model, v, radius_m=-300.0, polish=False).contains(turn[v][8], ROUNDING), v


def test_fly_cli_prints_the_family(tmp_path, capsys):
    from aircraftverse.cli import main

    from physref import SWRI

    inp = need(SWRI / "fdm_input_8prop.inp")
    assert main(["fly", str(inp), "--out", str(tmp_path / "o"), "--quiet", "--family", "0"]) == 0
    assert "trim family at 0 m/s: current" in capsys.readouterr().out
    assert main(["fly", str(inp), "--out", str(tmp_path / "p"), "--family", "-1"]) == 2
    assert not (tmp_path / "p").exists()
