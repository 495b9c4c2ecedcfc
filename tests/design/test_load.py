"""One design loader for every command: folders, trees, sequences and netlists."""

from __future__ import annotations

import shutil

import pytest

from aircraftverse.design import Generator, compile_netlist, dumps_sequence, dumps_tree
from aircraftverse.design.load import read_netlist, read_tree
from aircraftverse.errors import AircraftVerseError


@pytest.fixture(scope="module")
def tree():
    return Generator().design(3, 1)


def test_every_input_form_gives_the_same_netlist(tmp_path, tree):
    net = compile_netlist(tree)
    (tmp_path / "t.json").write_text(dumps_tree(tree))
    (tmp_path / "s.json").write_text(dumps_sequence(tree))
    (tmp_path / "n.json").write_text(net.dumps())
    folder = tmp_path / "d"
    folder.mkdir()
    shutil.copy(tmp_path / "s.json", folder / "design_seq.json")
    for src in ("t.json", "s.json", "n.json"):
        assert read_netlist(tmp_path / src).dumps() == net.dumps(), src
    assert read_netlist(folder).dumps() == net.dumps()
    assert dumps_tree(read_tree(folder)) == dumps_tree(tree)
    # a folder's design_low_level.json wins over its tree
    other = compile_netlist(Generator().design(3, 2))
    (folder / "design_low_level.json").write_text(other.dumps())
    assert read_netlist(folder).dumps() == other.dumps() != net.dumps()


def test_loader_errors_name_the_file(tmp_path, tree):
    (tmp_path / "n.json").write_text(compile_netlist(tree).dumps())
    with pytest.raises(AircraftVerseError, match="n.json.*netlist"):
        read_tree(tmp_path / "n.json")
    with pytest.raises(AircraftVerseError, match="folder has none"):
        read_netlist(tmp_path)
    with pytest.raises(AircraftVerseError, match="missing.json"):
        read_netlist(tmp_path / "missing.json")
    (tmp_path / "bad.json").write_text('{"hub": 3}')
    with pytest.raises(AircraftVerseError, match="bad.json"):
        read_netlist(tmp_path / "bad.json")


def test_a_folder_with_only_the_breadth_first_sequence(tmp_path, tree):
    folder = tmp_path / "bf"
    folder.mkdir()
    (folder / "design_seq_bf.json").write_text(dumps_sequence(tree, breadth_first=True))
    assert dumps_tree(read_tree(folder)) == dumps_tree(tree)
    assert read_netlist(folder).dumps() == compile_netlist(tree).dumps()


def test_a_number_beyond_the_float_range_is_a_field_error(tmp_path, tree):
    text = dumps_tree(tree)
    import re

    huge = re.sub(r'("armLength"\s*:\s*)[0-9.eE+-]+', lambda m: m.group(1) + "9" * 400, text, count=1)
    assert huge != text
    (tmp_path / "huge.json").write_text(huge)
    with pytest.raises(AircraftVerseError, match="huge.json"):
        read_netlist(tmp_path / "huge.json")
