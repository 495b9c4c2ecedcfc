"""trims.npy, output.json, the JSON record and the ``fly`` command."""

from __future__ import annotations

import json

import numpy as np
import pytest

from aircraftverse.cli import main
from aircraftverse.physics import OUTPUT_KEYS, sweep

from physref import SWRI, need
from test_submodels import _pair


def _quad(mass=2.0):
    from aircraftverse.physics import AircraftModel, Battery, Propeller

    prop, table, motor = _pair()
    props = [Propeller(f"p{i}", [x, y, -0.05], [0, 0, -1], s, 0.3, table, motor, channel=i)
             for i, (x, y, s) in enumerate([(0.3, 0.3, 1), (-0.3, 0.3, -1), (-0.3, -0.3, 1), (0.3, -0.3, -1)])]
    return AircraftModel("quad", mass, [0, 0, 0], np.diag([0.05, 0.05, 0.09]), props,
                         batteries=[Battery("b", 14.8, 5000, 25)], drag_areas_m2=[0.05, 0.05, 0.1])


def test_trims_array_shape_rounding_and_columns():
    rep = sweep(_quad(), speeds=np.arange(0.0, 6.0))
    t = rep.trims_array()
    assert t.shape == (51, 12) and t.dtype == np.float64
    assert np.all(t[6:] == 0)
    row = t[3]
    assert row[0] == pytest.approx(3 * row[1], abs=0.02)          # distance = V·t
    assert row[1] == pytest.approx(0.8 * 5000 * 3.6 / row[7], rel=2e-3)
    assert np.all(np.round(t[:, :9], 2) == t[:, :9]) and np.all(np.round(t[:, 9:], 3) == t[:, 9:])
    assert t[0, 4] == pytest.approx(2.0 * 9.8, abs=0.01)


def test_the_file_columns_are_described_once():
    """output.json keys and trims.npy columns: one description each (physics.outputs), with a unit for every one;
    the trims columns are TrimPoint fields in file order."""
    from aircraftverse.physics.outputs import OUTPUT_UNITS, TRIMS_COLUMNS, TRIMS_DECIMALS, TRIMS_SPEC, TRIMS_UNITS
    from aircraftverse.physics.sweep import TrimPoint
    from aircraftverse.pipeline.index import OUTPUT_KEYS as INDEX_KEYS
    from aircraftverse.viewer.detail import OUTPUT_UNITS as VIEWER_UNITS

    assert len(OUTPUT_KEYS) == 16 and tuple(OUTPUT_UNITS) == OUTPUT_KEYS and all(OUTPUT_UNITS.values())
    assert INDEX_KEYS is OUTPUT_KEYS and VIEWER_UNITS is OUTPUT_UNITS
    with pytest.raises(TypeError):
        OUTPUT_UNITS["Mass"] = "g"  # read-only
    assert len(TRIMS_SPEC) == 12 and TRIMS_COLUMNS[0] == "distance" and TRIMS_COLUMNS[-1] == "frac_current"
    assert (TRIMS_UNITS, TRIMS_DECIMALS) == (tuple(c.unit for c in TRIMS_SPEC), tuple(c.decimals for c in TRIMS_SPEC))
    assert {c.field for c in TRIMS_SPEC} <= set(TrimPoint.__dataclass_fields__)
    pt = sweep(_quad(), speeds=[0.0]).straight.points[0]
    assert pt.summary_row() == [getattr(pt, c.field) for c in TRIMS_SPEC]


def test_output_json_keys_and_failure_encodings():
    ok = sweep(_quad(), speeds=np.arange(0.0, 4.0))
    out = ok.output_json()
    assert tuple(out) == OUTPUT_KEYS and out["Hover_Time"] > 0 and out["Max_Speed"] == 3.0
    heavy = sweep(_quad(mass=50.0), speeds=np.arange(0.0, 3.0))  # cannot lift itself
    bad = heavy.output_json()
    assert bad["Hover_Time"] == 0 and all(bad[k] == 0 and isinstance(bad[k], int) for k in OUTPUT_KEYS[2:])
    assert heavy.trims_array().sum() == 0


def test_record_is_json_and_complete():
    rec = sweep(_quad(), speeds=[0.0, 1.0]).record()
    text = json.dumps(rec, allow_nan=False)
    back = json.loads(text)
    pt = back["passes"][0]["points"][0]
    assert back["schema"] == "aircraftverse.flight/1"
    assert len(pt["omega_rad_s"]) == 4 and len(pt["motor_current_a"]) == 4 and len(pt["controls"]) == 4


def test_reference_solver_trims_hover_like_fast():
    m = _quad()
    fast = sweep(m, speeds=[0.0, 2.0]).straight.points
    ref = sweep(m, speeds=[0.0, 2.0], solver="reference").straight.points
    for a, b in zip(fast, ref):
        assert a.is_valid and b.is_valid
        assert a.current_A == pytest.approx(b.current_A, rel=0.01)


def test_fly_cli_on_namelist(tmp_path, capsys):
    inp = need(SWRI / "fdm_input_8prop.inp")
    code = main(["fly", str(inp), "--out", str(tmp_path / "o"), "--quiet"])
    assert code == 0
    t = np.load(tmp_path / "o" / "trims.npy")
    assert t.shape == (51, 12) and t[0, 1] == pytest.approx(731.93, abs=0.01)
    out = json.loads((tmp_path / "o" / "output.json").read_text())
    assert tuple(out) == OUTPUT_KEYS
    assert (tmp_path / "o" / "flight.json").is_file()


def test_fly_cli_user_errors_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad.inp"
    bad.write_text("&aircraft_data\n aircraft%mass = heavy\n/\n")
    assert main(["fly", str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "bad.inp" in err[0] and "line 2" in err[0]
    assert main(["fly", str(tmp_path / "missing.inp"), "--out", str(tmp_path / "o")]) == 2
    assert not (tmp_path / "o").exists()


def test_flight_metrics_read_an_output_json():
    """The headline figures by name; a missing or non-numeric value is NaN, and only numbers decide `flies`."""
    import math

    from aircraftverse.physics.outputs import OUTPUT_KEYS, FlightMetrics

    m = FlightMetrics.from_output({"Mass": 2.5, "Hover_Time": 0, "Max_Speed": 12.0, "Max_Distance": "x",
                                   "Interferences": True})
    assert m.mass_kg == 2.5 and m.hover_time_s == 0.0 and m.max_speed_m_s == 12.0
    assert math.isnan(m.max_distance_m) and math.isnan(m.interferences)
    assert m.flies and not m.hovers
    assert not FlightMetrics.from_output({"Hover_Time": 0, "Max_Speed": 0, "Max_Distance": 0}).flies
    assert not FlightMetrics.from_output({}).flies
    assert set(FlightMetrics.KEYS.values()) <= set(OUTPUT_KEYS)


def test_the_headline_keys_are_spelled_once():
    """Outside physics/outputs.py the code names the headline output.json keys by their constants (docstrings and
    comments may still say them)."""
    import ast
    from pathlib import Path

    from aircraftverse.physics.outputs import HEADLINE_KEYS

    src = Path(__file__).resolve().parents[2] / "src" / "aircraftverse"
    spelled = []
    for path in sorted(src.rglob("*.py")):
        if path.relative_to(src).as_posix() == "physics/outputs.py":
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        docstrings = {id(n.value) for n in ast.walk(tree)
                      if isinstance(n, ast.Expr) and isinstance(n.value, ast.Constant)}
        spelled += [f"{path.relative_to(src)}:{n.lineno}" for n in ast.walk(tree)
                    if isinstance(n, ast.Constant) and n.value in HEADLINE_KEYS and id(n) not in docstrings]
    assert spelled == []
