"""validate(): reference designs pass; every rule reports the JSON path, the value and what was expected."""

from __future__ import annotations

import dataclasses

import pytest

from aircraftverse.catalog import Catalog
from aircraftverse.design import Limits, check, count_parts, load_tree, tree_to_dict, validate
from aircraftverse.design import nodes as n
from aircraftverse.errors import DesignValidationError

CAT = Catalog.load()
ARM = n.PropArm(200.0, n.Motor("t_motor_AT3530KV580"), n.Prop("apc_propellers_18x8"), n.FlangeWithSide(0.0, 0.0))
FUS = n.SingleBatteryFuselageWithComponents(
    n.Battery("TurnigyGraphene2200mAh3S75C"), n.SingleBatteryFuselage(*([100.0] * 3 + [10.0] + [0.0] * 14)))


def design(hub=None, fus=FUS, name="d_1"):
    return n.DesignTree("UAV2_gen12", name, hub or n.ConnectedHub4_Sym(ARM), fus)


def test_reference_designs_are_valid(reference_design):
    assert validate(load_tree(reference_design / "design_tree.json"), CAT) == []


def test_valid_minimal_design():
    assert validate(design(), CAT) == []


def _paths(problems):
    return [p.path for p in problems]


def test_unknown_component_names_suggest_close_matches():
    bad = dataclasses.replace(ARM, motor=n.Motor("t_motor_AT3530KV58"))
    problems = validate(design(n.ConnectedHub4_Sym(bad)), CAT)
    assert _paths(problems) == ["hub.mainSegment.motor.motorType"]
    assert "t_motor_AT3530KV580" in problems[0].message


def test_negative_arm_length():
    problems = validate(design(n.ConnectedHub4_Sym(dataclasses.replace(ARM, armLength=-5.0))), CAT)
    assert _paths(problems) == ["hub.mainSegment.armLength"] and "-5.0" in problems[0].message


def test_non_finite_and_bias_ranges():
    wing = n.Wing("Wing_vert_hole", "0012", 500.0, 200.0, 100.0, False, 1.5, float("nan"), 300.0, 40.0, 270.0)
    hub = n.ConnectedHub4_2_2(ARM, n.WingArm(100.0, wing, n.Servo("Hitec_HS_82MG")))
    assert sorted(_paths(validate(design(hub), CAT))) == ["hub.rearSegment.wing.aileronBias",
                                                          "hub.rearSegment.wing.flapBias"]


def test_unknown_naca_and_wing_type():
    wing = n.Wing("Wing_round_hole", "9999", 500.0, 200.0, 100.0, False, 0.5, 0.5, 300.0, 40.0, 270.0)
    hub = n.ConnectedHub4_2_2(ARM, n.WingArm(100.0, wing, n.Servo("Hitec_HS_82MG")))
    assert sorted(_paths(validate(design(hub), CAT))) == ["hub.rearSegment.wing.nacaProfile",
                                                          "hub.rearSegment.wing.wingType"]


def test_floor_height_rule():
    fus = dataclasses.replace(FUS, fuselage=dataclasses.replace(FUS.fuselage, floorHeight=51.0))
    assert _paths(validate(design(fus=fus), CAT)) == ["fuselageWithComponents.fuselage.floorHeight"]


def test_propeller_and_wing_limits_after_symmetry():
    cross = n.CrossSegment(100.0, ARM, ARM)  # 3 props per application
    hub = n.ConnectedHub6_Sym(cross)  # 18 props
    assert count_parts(design(hub)).propellers == 18
    problems = validate(design(hub), CAT)
    assert len(problems) == 1 and "18 propellers" in problems[0].message
    assert validate(design(hub), CAT, Limits(max_props=20)) == []
    wing = n.Wing("Wing_vert_hole", "0012", 500.0, 200.0, 100.0, False, 0.5, 0.5, 300.0, 40.0, 270.0)
    wings = n.CrossSegment(100.0, n.WingArm(100.0, wing, n.Servo("Hitec_HS_82MG")), ARM)
    counts = count_parts(design(n.ConnectedHub6_Sym_Aligned(n.BranchSegment_Sym(100.0, 120.0, wings))))
    assert counts.wings == 24 and counts.propellers == 12


def test_no_propeller_is_a_problem():
    wing = n.Wing("Wing_vert_hole", "0012", 500.0, 200.0, 100.0, False, 0.5, 0.5, 300.0, 40.0, 270.0)
    problems = validate(design(n.ConnectedHub2_Sym_Wide(n.WingArm(100.0, wing, n.Servo("Hitec_HS_82MG")))), CAT)
    assert "0 propellers" in problems[0].message


def test_bad_name_and_structure_from_dict():
    assert _paths(validate(design(name="bad name!"), CAT)) == ["name"]
    obj = tree_to_dict(design())
    del obj["hub"]["mainSegment"]["prop"]
    assert _paths(validate(obj, CAT)) == ["hub.mainSegment.prop"]


def test_check_raises_with_all_problems():
    with pytest.raises(DesignValidationError) as info:
        check(design(n.ConnectedHub4_Sym(dataclasses.replace(ARM, armLength=-1.0, motor=n.Motor("x")))), CAT)
    assert len(info.value.problems) == 2 and "and 1 more" in str(info.value)
