"""Fuzzing: mutated trees, sequences and JSON text may only ever raise the project's own error type."""

from __future__ import annotations

import json

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import trees

from aircraftverse.design import (
    compile_netlist,
    from_sequence,
    loads_sequence,
    loads_tree,
    to_sequence,
    tree_from_dict,
    tree_to_dict,
    validate,
)
from aircraftverse.errors import AircraftVerseError

pytestmark = pytest.mark.slow  # fuzzing (hypothesis): left out of make test-fast; make test runs it

JUNK = st.one_of(st.none(), st.booleans(), st.integers(-10**6, 10**6), st.floats(allow_nan=True, allow_infinity=True),
                 st.text(max_size=8), st.just([]), st.just({}), st.just({"node_type": "PropArm"}),
                 st.sampled_from(["PropArm", "CrossSegment", "ConnectedHub3_2_1", "0012", "apc_propellers_18x8"]))
SETTINGS = settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _paths(obj, prefix=()):
    yield prefix
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from _paths(v, prefix + (i,))


def _mutate(obj, data):
    paths = [p for p in _paths(obj) if p]
    path = data.draw(st.sampled_from(paths))
    parent = obj
    for key in path[:-1]:
        parent = parent[key]
    action = data.draw(st.sampled_from(["replace", "delete", "add", "rename"]))
    key = path[-1]
    if action == "replace":
        parent[key] = data.draw(JUNK)
    elif action == "delete":
        del parent[key]
    elif action == "add" and isinstance(parent, dict):
        parent[data.draw(st.text(max_size=6))] = data.draw(JUNK)
    elif isinstance(parent, dict):
        parent[str(key).lower() + "x"] = parent.pop(key)
    return obj


def _only_our_errors(fn, *args, **kw):
    try:
        return fn(*args, **kw)
    except AircraftVerseError:
        return None


@given(trees, st.data())
@SETTINGS
def test_mutated_trees(tree, data):
    obj = json.loads(json.dumps(tree_to_dict(tree)))
    for _ in range(data.draw(st.integers(1, 3))):
        obj = _mutate(obj, data) if isinstance(obj, (dict, list)) and obj else obj
    problems = _only_our_errors(validate, obj, catalog=False)
    assert problems is None or isinstance(problems, list)
    parsed = _only_our_errors(tree_from_dict, obj)
    if parsed is not None:
        _only_our_errors(compile_netlist, parsed)
        _only_our_errors(validate, parsed, catalog=False)


@given(trees, st.data())
@SETTINGS
def test_mutated_sequences(tree, data):
    seq = json.loads(json.dumps(to_sequence(tree)))
    op = data.draw(st.sampled_from(["drop", "dup", "swap", "value", "key", "wrap"]))
    i = data.draw(st.integers(0, len(seq) - 1))
    j = data.draw(st.integers(0, len(seq) - 1))
    if op == "drop":
        del seq[i]
    elif op == "dup":
        seq.insert(i, seq[j])
    elif op == "swap":
        seq[i], seq[j] = seq[j], seq[i]
    elif op == "value":
        (k,) = seq[i]
        seq[i] = {k: data.draw(JUNK)}
    elif op == "key":
        seq[i] = {data.draw(st.text(max_size=10)): 1.0}
    else:
        seq[i] = data.draw(JUNK)
    for bf in (False, True):
        parsed = _only_our_errors(from_sequence, seq, breadth_first=bf)
        if parsed is not None:
            _only_our_errors(compile_netlist, parsed)


@given(trees, st.data())
@SETTINGS
def test_mutated_json_text(tree, data):
    from aircraftverse.design import dumps_sequence, dumps_tree

    for text, load in ((dumps_tree(tree), loads_tree), (dumps_sequence(tree), loads_sequence)):
        cut = data.draw(st.integers(0, len(text)))
        junk = data.draw(st.text(max_size=3))
        mutated = text[:cut] + junk + text[cut + data.draw(st.integers(0, 3)):]
        _only_our_errors(load, mutated, file="fuzz.json")
