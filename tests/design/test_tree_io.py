"""design_tree.json: exact round trip on the reference designs, structural errors with JSON paths."""

from __future__ import annotations

import json

import pytest
from hypothesis import given, settings
from strategies import trees

from aircraftverse.design import dumps_tree, load_tree, loads_tree, tree_from_dict, tree_to_dict
from aircraftverse.design.jsonfmt import java_double
from aircraftverse.errors import GrammarError


def test_reference_tree_round_trips_byte_for_byte(reference_design):
    path = reference_design / "design_tree.json"
    assert dumps_tree(load_tree(path)) == path.read_text()


@given(trees)
@settings(max_examples=60, deadline=None)
def test_random_tree_round_trips(tree):
    assert loads_tree(dumps_tree(tree)) == tree
    assert tree_from_dict(json.loads(json.dumps(tree_to_dict(tree)))) == tree


@pytest.mark.parametrize(
    "value, text",
    [(45.0, "45.0"), (0.5, "0.5"), (413.5996130739701, "413.5996130739701"), (1e-4, "1.0E-4"),
     (-2.5e-7, "-2.5E-7"), (1.2345e7, "1.2345E7"), (0.001, "0.001"), (9999999.0, "9999999.0"), (-0.0, "-0.0")],
)
def test_java_double_format(value, text):
    assert java_double(value) == text


def _minimal():
    return {
        "generator_version": "UAV2_gen12",
        "name": "d",
        "hub": {"node_type": "ConnectedHub2_Sym_Wide", "mainSegment": {
            "node_type": "AngledPropArm", "armLength": 100.0,
            "motor": {"motorType": "t_motor_AT3530KV580"}, "prop": {"propType": "apc_propellers_18x8"}}},
        "fuselageWithComponents": {"node_type": "SingleBatteryFuselageWithComponents",
                                   "battery": {"batteryType": "TurnigyGraphene2200mAh3S75C"},
                                   "fuselage": {k: 10.0 for k in (
                                       "length vertDiameter horzDiameter floorHeight batteryX batteryY rpmX rpmY "
                                       "autoPilotX autoPilotY currentX currentY voltageX voltageY "
                                       "gpsX gpsY varioX varioY").split()}},
    }


def test_hub4_1_2_1_needs_no_main_segment():
    # the original JSON schema wrongly requires mainSegment here; we follow the grammar
    obj = json.loads((_text := dumps_tree(tree_from_dict(_minimal()))))
    seg = obj["hub"]["mainSegment"]
    obj["hub"] = {"node_type": "ConnectedHub4_1_2_1", "frontSegment": seg, "middleSegment": seg, "rearSegment": seg}
    assert tree_from_dict(obj).hub.node_type == "ConnectedHub4_1_2_1"
    assert _text


@pytest.mark.parametrize(
    "mutate, path, words",
    [
        (lambda o: o["hub"]["mainSegment"]["motor"].pop("motorType"), "hub.mainSegment.motor.motorType", "missing"),
        (lambda o: o["hub"]["mainSegment"].__setitem__("armLength", "long"), "hub.mainSegment.armLength", "number"),
        (lambda o: o["hub"]["mainSegment"].__setitem__("node_type", "PropArmX"), "hub.mainSegment.node_type",
         "unknown node_type"),
        (lambda o: o["hub"].__setitem__("colour", "red"), "hub.colour", "unexpected field"),
        (lambda o: o.__setitem__("hub", []), "hub", "object"),
    ],
)
def test_structural_errors_name_the_path(mutate, path, words):
    obj = _minimal()
    mutate(obj)
    with pytest.raises(GrammarError) as info:
        tree_from_dict(obj)
    assert info.value.path == path
    assert words in info.value.message


def test_malformed_json_names_file_and_line(tmp_path):
    bad = tmp_path / "design_tree.json"
    bad.write_text('{"generator_version": "UAV2_gen12",\n "name": }')
    with pytest.raises(GrammarError.__mro__[1]) as info:
        load_tree(bad)
    assert str(bad) in str(info.value) and "line 2" in str(info.value)
