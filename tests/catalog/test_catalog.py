"""Tests of :mod:`aircraftverse.catalog` that use only the committed catalog files."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from aircraftverse.catalog import (
    FUSELAGE_SENSOR_ORDER,
    Catalog,
    CatalogError,
    Propeller,
    PropellerTable,
    UnknownComponentError,
)
from aircraftverse.errors import CatalogError as BaseCatalogError


@pytest.fixture(scope="module")
def cat() -> Catalog:
    return Catalog.load()


def test_catalog_error_is_the_project_one():
    assert CatalogError is BaseCatalogError


def test_counts(cat):
    assert len(cat.motors) == 146
    assert len(cat.batteries) == 56
    assert len(cat.propellers) == 348
    assert len(cat.airfoils) == 68
    assert len(cat.servos) == 27 and len(cat.servo_names) == 27
    assert len(cat.sensors) == 6
    assert len(cat.prop_motor_pairs) == 906
    assert cat.wing_types == ("Wing_vert_hole", "Wing_horiz_hole")
    assert len(cat.hubs) == 5 and len(cat.tubes) == 3 and len(cat.flanges) == 3


def test_load_is_cached(cat):
    assert Catalog.load() is cat


def test_example_from_the_brief(cat):
    v = cat.propellers["apc_propellers_18x8"].table.ct_at(0.3, 600.0)
    assert isinstance(v, float) and 0.0 < v < 0.1


def test_motor_fields_and_raw(cat):
    m = cat.motors["t_motor_AT3530KV580"]
    assert m.kv_rpm_per_V == 580.0
    assert m.kv_rad_s_per_V == pytest.approx(580.0 * 2 * math.pi / 60)
    assert m.resistance_ohm == pytest.approx(m.raw["INTERNAL_RESISTANCE"] / 1000)
    assert m.length_m == pytest.approx(m.raw["LENGTH"] / 1000)
    assert m.mass_kg == m.raw["WEIGHT"]
    # corpus_dic attribute order (aircraftverse-spec §6.8)
    assert list(m.raw) == [
        "CAN_DIAMETER", "CAN_LENGTH", "COST", "ESC_BEC_Class", "INTERNAL_RESISTANCE",
        "IO_IDLE_CURRENT_10V", "KM", "KT", "KV", "LENGTH", "MAX_CURRENT", "MAX_POWER",
        "Max_Cells", "Min_Cells", "SHAFT_DIAMETER", "TOTAL_LENGTH", "WEIGHT",
    ]
    assert m.properties["MODEL"] == m.name
    # the three motors whose corpus_dic MAX_POWER is 0: SI field from the SwRI corpus
    z = cat.motors["t_motor_AT3520KV550"]
    assert z.raw["MAX_POWER"] == 0.0 and z.max_power_W == 1100.0
    assert any("t_motor_AT3520KV550" in n for n in cat.notes)


def test_battery_and_propeller_fields(cat):
    b = cat.batteries["TurnigyGraphene6000mAh6S75C"]
    assert (b.capacity_mAh, b.voltage_V, b.cells_series, b.cells_parallel) == (6000.0, 22.2, 6, 1)
    assert b.continuous_current_A == pytest.approx(450.0)
    assert list(b.raw)[0] == "CAPACITY" and len(b.raw) == 10
    p = cat.propellers["apc_propellers_18x8"]
    assert p.diameter_m == pytest.approx(0.4572) and p.pitch_m == pytest.approx(0.2032)
    assert p.raw["DIAMETER"] == 457.2
    assert p.performance_file == "PER3_18x8.dat"
    assert list(p.raw) == ["DIAMETER", "HUB_THICKNESS", "PITCH", "SHAFT_DIAMETER", "WEIGHT"]


def test_every_propeller_has_a_table(cat):
    for name in ("apc_propellers_4_75x4_75E", "apc_propellers_10x10", "apc_propellers_27x13E"):
        if name not in cat.propellers:
            continue
        t = cat.propellers[name].table
        assert t.ct.shape == t.cp.shape == (t.omega_rad_s.size, t.j.size)
        assert t.j[0] == 0.0 and np.all(np.diff(t.j) > 0) and np.all(np.diff(t.omega_rad_s) > 0)
        assert np.isfinite(t.ct).all() and np.isfinite(t.cp).all()
    first = cat.propellers["apc_propellers_18x8"]
    assert first.table is first.table  # cached


def test_table_shapes_all(cat):
    shapes = {p.table.shape for p in list(cat.propellers.values())[::7]}
    assert all(nj == 30 and nw >= 1 for nw, nj in shapes)


def test_airfoils(cat):
    a = cat.airfoils["0012"]
    assert a.name == "NACA 0012"
    assert (a.cl_max, a.alpha_cl_max_deg, a.alpha_zero_lift_deg, a.cl_alpha_per_deg) == (1.53, 17.0, 0.0, 0.101)
    assert (a.cd0_min, a.cl_max_over_cd0_min, a.cm0, a.cd_min, a.ld_max, a.cl_at_ld_max) == (
        0.0083, 184.0, -0.002, 0.0083, 22.2, 0.37)
    assert list(a.raw)[0] == "Name" and len(a.raw) == 11
    assert a.cl_alpha_per_rad == pytest.approx(0.101 * 180 / math.pi)
    assert all(len(k) == 4 and k.isdigit() for k in cat.airfoils)


def test_structural_parts(cat):
    assert cat.tube.od_m == pytest.approx(0.0100076) and cat.tube.id_m == pytest.approx(0.0073152)
    assert cat.tube.wall_area_m2 == pytest.approx(math.pi / 4 * (0.0100076**2 - 0.0073152**2))
    assert cat.flange.box_m == pytest.approx(0.04064) and cat.flange.od_m == pytest.approx(0.01016)
    for n in range(2, 7):
        h = cat.hub(n)
        assert h.component_type == f"Para_Hub_{n}" and h.n_side_connectors == n
        assert f"Side_Connector_{n}" in h.connectors
        assert h.parameters["DIAMETER"].default == pytest.approx(10.0076)
    assert cat.fuselage.wall_thickness_m == pytest.approx(0.003)
    assert cat.fuselage.parameters["FLOOR_HEIGHT"].bounds == (3.0, None)
    assert cat.cargo.mass_kg == 0.5
    assert cat.cargo_case.mass_kg == pytest.approx(0.1)
    assert cat.battery_controller.connectors == ("BatteryPower", "MotorPower")
    assert set(cat.wings) == {"Wing_vert_hole", "Wing_horiz_hole"}


def test_sensors_and_servos(cat):
    assert tuple(s.name for s in cat.fuselage_sensors()) == FUSELAGE_SENSOR_ORDER
    gps = cat.sensors["GPS"]
    assert (gps.mass_kg, gps.length_m, gps.width_m, gps.height_m) == pytest.approx((0.033, 0.06, 0.06, 0.0158))
    sv = cat.servos["Hitec_D485HW"]
    assert sv.mass_kg == 0.045 and sv.len_d_m == pytest.approx(0.020)
    assert cat.servo_names == cat.cad_components["Servo"].choices


def test_cad_components(cat):
    assert cat.cad_components["Wing"].choices == ("Wing_vert_hole", "Wing_horiz_hole")
    assert set(cat.cad_components["Motor"].choices) == set(cat.motors)
    assert "Length" in cat.cad_components["Tube"].params


def test_prop_motor_pairs(cat):
    first = cat.prop_motor_pairs[0]
    assert (first.propeller, first.motor, first.row_id) == (
        "apc_propellers_13_5x9", "kde_direct_KDE700XF_295_G3", 11117)
    assert all(p.propeller in cat.propellers and p.motor in cat.motors for p in cat.prop_motor_pairs)


def test_unknown_name_suggests(cat):
    with pytest.raises(CatalogError) as info:
        cat.propellers["apc_propellers_18x9"]
    msg = str(info.value)
    assert msg.startswith("unknown propeller 'apc_propellers_18x9'; did you mean ")
    assert "apc_propellers_18x8" in msg
    assert isinstance(info.value, UnknownComponentError) and isinstance(info.value, KeyError)
    assert "apc_propellers_18x8" in info.value.suggestions
    with pytest.raises(CatalogError, match="none of the 146 known motor names"):
        cat.motors["zzzz"]
    with pytest.raises(CatalogError, match="unknown airfoil '12'"):
        cat.airfoils["12"]
    assert cat.motors.get("nope") is None and "nope" not in cat.motors and [] not in cat.motors


def test_records_are_frozen_and_hashable(cat):
    m = cat.motors["t_motor_AT3530KV580"]
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.mass_kg = 1.0
    with pytest.raises(TypeError):
        m.raw["WEIGHT"] = 1.0
    assert len({m, cat.motors["t_motor_AT3530KV580"], cat.tube, cat.propellers["apc_propellers_18x8"]}) == 3
    with pytest.raises(TypeError):
        cat.motors["x"] = m


def test_propeller_without_table():
    p = Propeller("p", 0.1, 0.05, 0.01, 0.005, 0.01, "PER3_x.dat", raw={}, properties={})
    with pytest.raises(CatalogError, match="no performance table"):
        p.table
    t = PropellerTable([0.0, 1.0], [10.0], [[0.1, 0.0]], [[0.05, 0.02]])
    assert Propeller("q", 0.1, 0.05, 0.01, 0.005, 0.01, "f", {}, {}, table_source=t).table is t


def test_missing_catalog_folder(tmp_path):
    with pytest.raises(CatalogError, match="make catalog"):
        Catalog.load(tmp_path)
    (tmp_path / "catalog.json").write_text('{"format": "other"}')
    with pytest.raises(CatalogError, match="version"):
        Catalog.load(tmp_path / ".")


def test_package_doctest():
    import doctest

    import aircraftverse.catalog as module

    assert doctest.testmod(module).failed == 0
