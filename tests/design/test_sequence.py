"""design_seq.json: exact pre-order round trip, breadth-first variant, case-insensitive keys, errors."""

from __future__ import annotations

import json

import pytest
from hypothesis import given, settings
from strategies import trees

from aircraftverse.design import dumps_sequence, from_sequence, load_sequence, load_tree, to_sequence
from aircraftverse.errors import SequenceError


def test_reference_sequence_matches_and_parses(reference_design):
    tree = load_tree(reference_design / "design_tree.json")
    text = (reference_design / "design_seq.json").read_text()
    assert dumps_sequence(tree) == text
    assert load_sequence(reference_design / "design_seq.json") == tree


def test_reference_breadth_first_round_trip(reference_design):
    tree = load_tree(reference_design / "design_tree.json")
    bf = to_sequence(tree, breadth_first=True)
    assert sorted(map(json.dumps, bf)) == sorted(map(json.dumps, to_sequence(tree)))
    assert from_sequence(bf, breadth_first=True) == tree


def test_breadth_first_levels(reference_design):
    tree = load_tree(reference_design / "design_tree.json")
    bf = to_sequence(tree, breadth_first=True)
    assert [next(iter(e)) for e in bf[:4]] == ["generator_version", "name", "node_type", *(
        ["angle"] if tree.hub.node_type.startswith("ConnectedHub3") else ["node_type"])]


@given(trees)
@settings(max_examples=80, deadline=None)
def test_random_sequences_round_trip(tree):
    assert from_sequence(to_sequence(tree)) == tree
    assert from_sequence(to_sequence(tree, True), True) == tree
    assert from_sequence(json.loads(dumps_sequence(tree))) == tree


def test_keys_match_case_insensitively(reference_design):
    seq = json.loads((reference_design / "design_seq.json").read_text())
    shouted = [{k.upper(): v} for e in seq for k, v in e.items()]
    assert from_sequence(shouted) == load_tree(reference_design / "design_tree.json")


def _seq():
    return [{"generator_version": "UAV2_gen12"}, {"name": "d"}, {"node_type": "ConnectedHub2_Sym_Wide"},
            {"node_type": "AngledPropArm"}, {"armLength": 100.0}, {"motorType": "m"}, {"propType": "p"},
            {"node_type": "SingleBatteryFuselageWithComponents"}, {"batteryType": "b"}] + [
        {k: 1.0} for k in ("length vertDiameter horzDiameter floorHeight batteryX batteryY rpmX rpmY autoPilotX "
                           "autoPilotY currentX currentY voltageX voltageY gpsX gpsY varioX varioY").split()]


@pytest.mark.parametrize(
    "mutate, where, words",
    [
        (lambda s: s[:-1], "entry 26", "ended early"),
        (lambda s: s + [{"extra": 1.0}], "entry 27", "unexpected entries"),
        (lambda s: s[:4] + [{"armLenth": 100.0}] + s[5:], "entry 4", "unexpected key 'armLenth'"),
        (lambda s: s[:3] + [{"node_type": "Spaceship"}] + s[4:], "entry 3", "unknown node_type"),
        (lambda s: s[:4] + [{"armLength": "far"}] + s[5:], "entry 4", "must be a number"),
        (lambda s: s[:4] + [{"armLength": 1.0, "x": 2}] + s[5:], "entry 4", "one-entry"),
    ],
)
def test_sequence_errors_name_the_entry(mutate, where, words):
    assert from_sequence(_seq()).hub.mainSegment.armLength == 100.0
    with pytest.raises(SequenceError) as info:
        from_sequence(mutate(_seq()), file="x.json")
    assert info.value.path == where and words in info.value.message and "x.json" in str(info.value)
