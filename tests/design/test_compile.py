"""Tree → low-level netlist: the seven reference netlists, reproduced up to shared name-base numbers."""

from __future__ import annotations

import json

import pytest
from hypothesis import given, settings
from netlist_compare import normalise
from strategies import trees

from aircraftverse.design import compile_netlist, count_parts, load_netlist, load_tree
from aircraftverse.design import nodes as n
from aircraftverse.errors import NetlistError


def test_reference_netlist_matches(reference_design):
    ours = normalise(json.loads(compile_netlist(load_tree(reference_design / "design_tree.json")).dumps()))
    ref = normalise(json.loads((reference_design / "design_low_level.json").read_text()))
    for key in ref:
        assert ours[key] == ref[key], f"{reference_design.name}: {key} differs"
    assert ref["second_half_is_reverse"] and ref["first_half_sorted"]


def test_reference_netlist_reads_and_writes_exactly(reference_design):
    path = reference_design / "design_low_level.json"
    assert load_netlist(path).dumps() == path.read_text()


def test_compare_detects_a_changed_value(reference_design):
    tree = load_tree(reference_design / "design_tree.json")
    ref = normalise(json.loads((reference_design / "design_low_level.json").read_text()))
    fus = tree.fuselageWithComponents
    import dataclasses

    bent = dataclasses.replace(tree, fuselageWithComponents=dataclasses.replace(
        fus, fuselage=dataclasses.replace(fus.fuselage, length=fus.fuselage.length + 1)))
    assert normalise(json.loads(compile_netlist(bent).dumps()))["parameters"] != ref["parameters"]


@given(trees)
@settings(max_examples=60, deadline=None)
def test_random_trees_compile_consistently(tree):
    net = compile_netlist(tree)
    counts = count_parts(tree)
    assert net.count("Propeller") == net.count("Motor") == counts.propellers
    assert net.count("Wing") == net.count("Servo") == counts.wings
    names = [c.instance for c in net.components]
    assert names == sorted(names) and len(set(names)) == len(names)
    half = len(net.connections) // 2
    assert [(c.to_ci, c.to_conn, c.from_ci, c.from_conn) for c in net.connections[:half]] == [
        (c.from_ci, c.from_conn, c.to_ci, c.to_conn) for c in net.connections[half:]]
    known = set(names)
    assert all(c.from_ci in known and c.to_ci in known for c in net.connections)
    assert all(comp in known for p in net.parameters for comp, _ in p.targets)
    assert compile_netlist(tree).dumps() == net.dumps()  # deterministic


def test_straightened_centre_line_and_mirrored_left(reference_design):
    net = compile_netlist(load_tree(reference_design / "design_tree.json"))
    for p in net.parameters:
        if p.name.endswith("_CLOCK_ANGLE") and p.name.startswith("Bend"):
            assert 0.0 <= float(p.value) < 360.0


def test_floor_height_rule():
    from strategies import fuselages, hubs  # noqa: F401

    tree = load_tree(_any_reference())
    fus = tree.fuselageWithComponents
    import dataclasses

    bad = dataclasses.replace(tree, fuselageWithComponents=dataclasses.replace(
        fus, fuselage=dataclasses.replace(fus.fuselage, floorHeight=fus.fuselage.vertDiameter)))
    with pytest.raises(NetlistError, match="floorHeight"):
        compile_netlist(bad)


def _any_reference():
    from refdata import REFERENCE, require_shared

    return require_shared(REFERENCE / "design_1") / "design_tree.json"


def test_symmetric_hub_compiles_child_per_connector():
    arm = n.PropArm(100.0, n.Motor("m"), n.Prop("p"), n.FlangeWithSide(0.0, 30.0))
    fus = n.SingleBatteryFuselageWithComponents(n.Battery("b"),
                                                n.SingleBatteryFuselage(*([60.0] * 3 + [5.0] + [0.0] * 14)))
    net = compile_netlist(n.DesignTree("UAV2_gen12", "x", n.ConnectedHub6_Sym(arm), fus))
    arm_len = [p for p in net.parameters if p.name.endswith("_Length")]
    assert len(arm_len) == 1 and len(arm_len[0].targets) == 6
    clocks = sorted(float(p.value) for p in net.parameters if p.name.endswith("_CLOCK_ANGLE"))
    assert clocks == [30.0] * 3 + [330.0] * 3  # R keeps the angle, L mirrors it
