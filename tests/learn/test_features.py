"""Tabular features: documented columns, finite values, invariants, agreement with reference labels, timing."""

from __future__ import annotations

import json

import numpy as np
import pytest
from refdata import REFERENCE, REFERENCE_DESIGNS, require_shared

from aircraftverse.design import count_parts
from aircraftverse.learn import FEATURE_NAMES, FEATURE_UNITS, design_features, feature_matrix, read_features
from aircraftverse.learn.features import features
from aircraftverse.learn.features import FEATURES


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
    assert len(FEATURE_NAMES) == len(FEATURES) == 189
    assert len(set(FEATURE_NAMES)) == len(FEATURE_NAMES)
    assert set(FEATURE_UNITS) == set(FEATURE_NAMES)
    assert all(desc for _n, _u, desc in FEATURES)
    for name, unit in FEATURE_UNITS.items():  # the unit is in the name unless dimensionless
        suffix = {"kg": "_kg", "m": "_m", "m^2": "_m2", "N": "_N", "W": "_W", "A": "_A", "V": "_V", "s": "_s",
                  "A*h": "_Ah", "W*h": "_Wh", "ohm": "_ohm", "rpm/V": "_rpm_per_V", "W/kg": "_W_per_kg",
                  "N/m^2": "_N_per_m2", "W*h/kg": "_Wh_per_kg", "m/s": "_m_s", "deg": "_deg",
                  "kg*m^2": "_kg_m2"}.get(unit)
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


@pytest.fixture(scope="module")
def stage_mass(generated, catalog):
    """The geometry stage's mass properties of eight generated designs (meshes: the slow path the features avoid)."""
    from aircraftverse.geometry.massprops import mass_properties
    from aircraftverse.geometry.placement import place

    return [(d, mass_properties(place(d.netlist, catalog))) for d in generated[:8]]


def test_mass_and_cg_match_the_geometry_stage(stage_mass, catalog):
    """Printed hubs and flanges, the floored fuselage and the fixed mass make the closed form the stage's mass;
    the CG and point-mass inertia (the arms and tolerances of the balance LPs) follow the stage's."""
    from aircraftverse.learn import features as F
    from aircraftverse.geometry.placement import place

    for d, mp in stage_mass:
        x = features(d.tree, d.netlist, catalog)
        assert x[col("mass_estimate_kg")] == pytest.approx(mp.mass_kg, rel=0.005)
        assert x[col("printed_mass_kg")] > 0
        est = x[[col("inertia_xx_kg_m2"), col("inertia_yy_kg_m2"), col("inertia_zz_kg_m2")]]
        exact = np.diag(mp.inertia_kg_m2)
        assert np.all(est <= exact * 1.02) and np.all(est >= 0.25 * exact)  # point masses: no own inertia
        f = F._compute(d.tree, d.netlist, catalog, place(d.netlist, catalog))
        centre = f["drag_centre_dx_m"]  # relative to the estimated CG: finite and within the design
        assert abs(centre) < max(f["extent_x_m"], 0.1)
    cg_err = [np.linalg.norm(_estimated_cg(d, catalog) - mp.cg_m) for d, mp in stage_mass]
    assert max(cg_err) < 0.01


def _estimated_cg(design, catalog):
    """The closed-form CG estimate the features and the screen use [m]."""
    from aircraftverse.geometry.massprops import estimate
    from aircraftverse.geometry.placement import place

    return estimate(place(design.netlist, catalog), catalog).cg_m


def test_local_shapes_in_closed_form(generated, catalog):
    """Motors, hubs, boxes and discs: closed-form centroids and volumes agree with the meshes."""
    from aircraftverse.geometry.massprops import mesh_mass_properties
    from aircraftverse.geometry.placement import place
    from aircraftverse.geometry import massprops as F
    from aircraftverse.geometry.shapes import local_manifold, manifold_arrays

    seen = set()
    for d in generated[:10]:
        for part in place(d.netlist, catalog).parts:
            if part.kind not in ("motor", "hub", "battery", "servo", "sensor", "propeller") or part.kind in seen:
                continue
            seen.add(part.kind)
            vol, com, _i = mesh_mass_properties(*manifold_arrays(local_manifold(part)))
            mesh_centre = (part.frame.origin + part.frame.matrix @ com) * 1e-3
            assert np.linalg.norm(F._centroid_m(part) - mesh_centre) < 2e-4, part.kind
            if part.kind != "motor":
                assert F._local_shape(part)[0] == pytest.approx(vol, rel=0.03 if part.kind == "hub" else 0.01)
    assert {"motor", "hub", "battery", "propeller"} <= seen


def test_features_do_not_depend_on_what_came_before(generated, catalog):
    """The shape cache holds only shapes that fix their centroid: a design's row is the same in any order."""
    from aircraftverse.geometry import massprops as F

    F._LOCAL_SHAPES.clear()
    first = features(generated[7].tree, generated[7].netlist, catalog)
    for d in generated[8:20]:
        features(d.tree, d.netlist, catalog)
    np.testing.assert_array_equal(features(generated[7].tree, generated[7].netlist, catalog), first)


def test_body_drag_tracks_the_primitive_drag_model(generated, catalog):
    """The fitted primitive drag areas follow geometry.drag (shielded primitives) along x and z."""
    from aircraftverse.geometry.drag import drag_areas
    from aircraftverse.geometry.placement import place

    est, exact = [], []
    for d in generated:
        asm = place(d.netlist, catalog)
        x = features(d.tree, d.netlist, catalog, assembly=asm)
        est.append(x[[col("body_drag_area_x_m2"), col("body_drag_area_y_m2"), col("body_drag_area_z_m2")]])
        a = drag_areas(asm)
        exact.append([a.X_fuseuu, a.Y_fusevv, a.Z_fuseww])
    est, exact = np.array(est), np.array(exact)
    assert np.all(est > 0)
    for axis in (0, 2):
        assert np.corrcoef(est[:, axis], exact[:, axis])[0, 1] > 0.7
        assert np.median(np.abs(est[:, axis] / exact[:, axis] - 1.0)) < 0.3


def test_fdm_tolerance_margins_are_ordered(generated_matrix):
    """The FDM's own tolerance is the strictest: its margins never exceed those at 10 x that tolerance."""
    X = generated_matrix
    assert np.all(X[:, col("trim_fdm_margin_max")] <= X[:, col("trim_fdm_near_margin_max")] + 1e-9)
    assert np.all(X[:, col("trim_fdm_n_speeds")] <= X[:, col("trim_fdm_near_n_speeds")])
    assert np.all((X[:, col("trim_fdm_max_speed_m_s")] > 0) == (X[:, col("trim_fdm_n_speeds")] > 0))
    assert np.all(X[:, col("trim_fdm_max_distance_m")] >= 0)


def test_hover_at_the_fdm_tolerance_is_ordered(generated_matrix):
    """The pitch-free hover at the FDM's tolerance is no looser than at 10 x it, and has a flight time only
    where it holds."""
    X = generated_matrix
    assert np.all(X[:, col("trim_fdm_margin_v0")] <= X[:, col("trim_fdm_near_margin_v0")] + 1e-9)
    holds = X[:, col("trim_fdm_margin_v0")] >= 1.0
    assert np.all((X[:, col("trim_fdm_hover_time_s")] > 0) <= holds)
    assert np.all(X[holds, col("trim_fdm_hover_time_s")] > 0)
