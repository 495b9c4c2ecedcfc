"""Tabular features: documented columns, finite values, invariants, agreement with reference labels, timing."""

from __future__ import annotations

import json
import time

import numpy as np
import pytest
from refdata import REFERENCE, REFERENCE_DESIGNS, require_shared

from aircraftverse.design import count_parts
from aircraftverse.learn import FEATURE_NAMES, FEATURE_UNITS, design_features, feature_matrix, read_features
from aircraftverse.learn.features import features
from aircraftverse.learn.features import FEATURES, MATERIALS, PROPULSION


def col(name: str) -> int:
    return FEATURE_NAMES.index(name)


@pytest.fixture(scope="module")
def generated_matrix(generated, catalog):
    return feature_matrix(((d.tree, d.netlist) for d in generated), catalog)


@pytest.fixture(scope="module")
def reference(catalog):
    """(feature matrix, output.json dicts) of the seven reference designs."""
    folders = [require_shared(REFERENCE / name) for name in REFERENCE_DESIGNS]
    X = read_features(folders, catalog)
    outs = [json.loads((f / "output.json").read_text()) for f in folders]
    return X, outs


def test_columns_are_documented():
    assert len(FEATURE_NAMES) == len(FEATURES) == 113
    assert len(set(FEATURE_NAMES)) == len(FEATURE_NAMES)
    assert set(FEATURE_UNITS) == set(FEATURE_NAMES)
    assert all(desc for _n, _u, desc in FEATURES)
    for name, unit in FEATURE_UNITS.items():  # the unit is in the name unless dimensionless
        suffix = {"kg": "_kg", "m": "_m", "m^2": "_m2", "N": "_N", "W": "_W", "A": "_A", "V": "_V", "s": "_s",
                  "A*h": "_Ah", "W*h": "_Wh", "ohm": "_ohm", "rpm/V": "_rpm_per_V", "W/kg": "_W_per_kg",
                  "N/m^2": "_N_per_m2", "W*h/kg": "_Wh_per_kg", "m/s": "_m_s", "deg": "_deg"}.get(unit)
        assert unit == "-" or (suffix and name.endswith(suffix)), name


def test_generated_designs_are_finite(generated, generated_matrix, catalog):
    X = generated_matrix
    assert X.shape == (len(generated), len(FEATURE_NAMES)) and X.dtype == np.float64
    assert np.isfinite(X).all()
    for d, row in zip(generated, X):
        counts = count_parts(d.tree)
        assert row[col("n_propellers")] == counts.propellers == row[col("n_motors")]
        assert row[col("n_wings")] == counts.wings
        assert row[col("n_batteries")] == 1 + row[col("is_dual_battery")]
        assert row[col("mass_estimate_kg")] > row[col("catalog_mass_kg")] > row[col("battery_mass_kg")] > 0
        assert row[col("static_thrust_N")] >= row[col("static_thrust_up_N")] >= 0
        assert 0 <= row[col("hover_time_estimate_s")] < 3600
        assert row[col("arm_length_max_m")] <= row[col("arm_length_sum_m")]


def test_deterministic_and_record(generated, catalog):
    d = generated[5]
    a = features(d.tree, d.netlist, catalog)
    np.testing.assert_array_equal(a, features(d.tree, None, catalog))  # compiled netlist == given one
    rec = design_features(d.tree, d.netlist, catalog)
    np.testing.assert_array_equal(rec.values, a)
    assert rec["n_propellers"] == a[col("n_propellers")]
    assert list(rec.as_dict()) == list(FEATURE_NAMES)


def test_more_propellers_more_thrust(reference):
    X, _ = reference
    r = {name: X[i] for i, name in enumerate(REFERENCE_DESIGNS)}
    # design_3 (6 props) vs design_1 (4 props); design_12 and design_10 carry 10
    assert r["design_3"][col("n_propellers")] > r["design_1"][col("n_propellers")]
    assert r["design_12"][col("n_propellers")] == r["design_10"][col("n_propellers")] == 10
    assert r["design_11"][col("n_wings")] == r["design_12"][col("n_wings")] == 2
    assert r["design_3"][col("is_dual_battery")] == 1 and r["design_1"][col("is_dual_battery")] == 0
    # design_1: a symmetric quad (18x8 props on 413.6 mm arms): no overlaps, CG over the thrust centre
    assert r["design_1"][col("n_prop_overlaps")] == 0 and r["design_1"][col("min_prop_clearance_m")] > 0.1
    assert r["design_1"][col("cg_thrust_offset_m")] < 1e-3
    assert r["design_1"][col("arm_length_max_m")] == pytest.approx(0.4135996, abs=1e-6)


def test_mass_estimate_tracks_reference_mass(reference):
    X, outs = reference
    mass = np.array([o["Mass"] for o in outs])
    r_cat = np.corrcoef(X[:, col("catalog_mass_kg")], mass)[0, 1]
    r_est = np.corrcoef(X[:, col("mass_estimate_kg")], mass)[0, 1]
    rel = X[:, col("mass_estimate_kg")] / mass - 1.0
    print(f"\ncorrelation with reference Mass: catalog_mass_kg {r_cat:.4f}, mass_estimate_kg {r_est:.4f}; "
          f"mass_estimate relative error {np.round(rel, 3).tolist()}")
    assert r_cat > 0.98 and r_est > 0.99
    assert np.all(np.abs(rel) < 0.15)


def test_hover_features_agree_with_reference_labels(reference):
    X, outs = reference
    hover = np.array([o["Hover_Time"] for o in outs])
    tw = X[:, col("thrust_to_weight")]
    assert np.all(tw[hover > 0] > 1.0)                              # every hovering design can lift itself
    no_lift = tw < 1.0
    assert np.all(hover[no_lift] == 0) and np.all(X[no_lift, col("hover_time_estimate_s")] == 0)
    est = X[hover > 0, col("hover_time_estimate_s")]
    assert np.all((est > 0.5 * hover[hover > 0]) & (est < 2.0 * hover[hover > 0]))


def test_constants_match_the_stages():
    massprops = pytest.importorskip("aircraftverse.geometry.massprops")
    m = massprops.DEFAULT_MATERIALS
    assert MATERIALS.tube_density_kg_m3 == pytest.approx(m.tube_density * 1e9)
    assert MATERIALS.fuselage_density_kg_m3 == pytest.approx(m.fuselage_density * 1e9)
    assert MATERIALS.wing_density_kg_m3 == pytest.approx(m.wing_density * 1e9)
    assert MATERIALS.fixed_mass_kg == m.fixed_mass_kg
    constants = pytest.importorskip("aircraftverse.physics.constants")
    s = constants.DEFAULT_SETTINGS
    assert (PROPULSION.gravity, PROPULSION.air_density, PROPULSION.esc_efficiency,
            PROPULSION.usable_capacity_fraction, PROPULSION.ct_scale, PROPULSION.cp_scale) == (
        s.gravity, s.air_density, s.esc_efficiency, s.usable_capacity_fraction, s.ct_scale, s.cp_scale)


def test_timing_per_design(generated, catalog):
    pairs = [(d.tree, d.netlist) for d in generated]
    feature_matrix(pairs[:2], catalog)  # warm the propeller tables
    t0 = time.perf_counter()
    feature_matrix(pairs, catalog)
    dt = (time.perf_counter() - t0) / len(pairs)
    print(f"\nfeatures: {dt * 1e3:.2f} ms per design ({len(pairs)} generated designs, one core)")
