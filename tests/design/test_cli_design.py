"""The validate and convert subcommands: outputs, exit codes and one-line errors without output files."""

from __future__ import annotations

import json
import shutil

import pytest
from refdata import REFERENCE, require_shared

from aircraftverse.cli import main


@pytest.fixture
def design_dir(tmp_path):
    src = require_shared(REFERENCE / "design_12")
    dst = tmp_path / "design_12"
    dst.mkdir()
    for name in ("design_tree.json", "design_seq.json", "design_low_level.json"):
        shutil.copy(src / name, dst / name)
    return dst


def test_validate_ok_and_problem(design_dir, tmp_path, capsys):
    assert main(["validate", str(design_dir / "design_tree.json"), str(design_dir / "design_seq.json")]) == 0
    tree = json.loads((design_dir / "design_tree.json").read_text())
    tree["hub"]["frontSegment"]["armLength"] = -3.0
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(tree))
    capsys.readouterr()
    assert main(["validate", str(bad)]) == 1
    out = capsys.readouterr().out
    assert out.strip() == f"{bad}: hub.frontSegment.armLength: -3.0 is out of range, expected a value in (0, 10000] mm"


def test_convert_round_trip_files(design_dir, tmp_path):
    seq, tree, low = tmp_path / "s.json", tmp_path / "t.json", tmp_path / "l.json"
    assert main(["convert", "tree2seq", str(design_dir / "design_tree.json"), str(seq)]) == 0
    assert seq.read_text() == (design_dir / "design_seq.json").read_text()
    assert main(["convert", "seq2tree", str(seq), str(tree)]) == 0
    assert tree.read_text() == (design_dir / "design_tree.json").read_text()
    assert main(["convert", "tree2lowlevel", str(tree), str(low)]) == 0
    assert json.loads(low.read_text())["name"] == json.loads(tree.read_text())["name"]


def test_convert_folder_of_designs(design_dir, tmp_path):
    out = tmp_path / "out"
    assert main(["convert", "tree2seq", str(design_dir.parent), str(out)]) == 0
    assert (out / "design_12" / "design_seq.json").read_text() == (design_dir / "design_seq.json").read_text()
    assert main(["convert", "tree2seq", str(design_dir.parent), str(out), "--bf"]) == 0
    assert (out / "design_12" / "design_seq_bf.json").exists()


@pytest.mark.parametrize(
    "kind, content, words",
    [
        ("tree2seq", '{"generator_version": "UAV2_gen12", "name": ', "malformed JSON"),
        ("seq2tree", '[{"generator_version": "UAV2_gen12"}, {"name": "x"}]', "at entry 2: sequence ended early"),
        ("seq2tree", '[{"generator_version": "UAV2_gen12"}, {"nam": "x"}]', "at entry 1: unexpected key 'nam'"),
        ("tree2lowlevel", "MUTATE:node_type", "unknown node_type 'Spaceship'"),
        ("tree2lowlevel", "MUTATE:motor", "unknown motor 'no_such_motor'"),
        ("tree2seq", "MUTATE:length", "hub.frontSegment.armLength: -3.0 is out of range"),
    ],
)
def test_bad_input_one_line_exit_2_no_output(design_dir, tmp_path, capsys, kind, content, words):
    src = tmp_path / "in.json"
    if content.startswith("MUTATE:"):
        tree = json.loads((design_dir / "design_tree.json").read_text())
        what = content.split(":")[1]
        if what == "node_type":
            tree["hub"]["middleSegment"]["node_type"] = "Spaceship"
        elif what == "motor":
            tree["hub"]["frontSegment"]["motor"]["motorType"] = "no_such_motor"
        else:
            tree["hub"]["frontSegment"]["armLength"] = -3.0
        content = json.dumps(tree)
    src.write_text(content)
    out = tmp_path / "out.json"
    capsys.readouterr()
    assert main(["convert", kind, str(src), str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and str(src) in err and words in err, err
    assert not out.exists() and list(tmp_path.glob("*.tmp")) == [] and list(tmp_path.glob(".out*")) == []


def test_cli_entry_point_runs_as_a_process(design_dir):
    import subprocess
    import sys

    r = subprocess.run([sys.executable, "-m", "aircraftverse", "validate", "-q", str(design_dir)],
                       capture_output=True, text=True)
    assert r.returncode == 0 and r.stdout == ""
    r = subprocess.run([sys.executable, "-m", "aircraftverse", "validate", str(design_dir / "nope.json")],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "Traceback" not in r.stderr and "file not found" in r.stderr
