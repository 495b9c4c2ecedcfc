"""``build --artifacts``: a build that leaves files out writes the others byte-identical to a full build."""

from __future__ import annotations

import pytest

from aircraftverse.cli import main

pytest.importorskip("build123d")


@pytest.mark.slow  # two builds
def test_learning_artifacts_are_byte_identical_to_a_full_build(tmp_path):
    common = ["--n", "6", "--seed", "3", "--workers", "1", "-q", "--no-turns", "--points", "200"]
    assert main(["build", *common, "--out", str(tmp_path / "full")]) == 0
    assert main(["build", *common, "--out", str(tmp_path / "lean"), "--artifacts", "learning"]) == 0
    folders = sorted(p.name for p in (tmp_path / "full").glob("design_*"))
    assert folders == sorted(p.name for p in (tmp_path / "lean").glob("design_*"))
    assert folders
    for name in folders:
        full, lean = tmp_path / "full" / name, tmp_path / "lean" / name
        assert sorted(p.name for p in lean.iterdir()) == sorted(
            p.name for p in full.iterdir() if p.name not in ("Geom.stp", "cadfile.stl"))
        for f in lean.iterdir():
            assert f.read_bytes() == (full / f.name).read_bytes(), f"{name}/{f.name}"


def test_artifact_lists(tmp_path, capsys):
    from aircraftverse.cli.pipeline import parse_artifacts

    assert parse_artifacts("tree,points,output") == ("design_tree.json", "pointCloud.npy", "output.json")
    assert "Geom.stp" not in parse_artifacts("-step,-stl") and len(parse_artifacts("-step,-stl")) == 6
    assert main(["build", "--n", "1", "--out", str(tmp_path / "x"), "--artifacts", "tree,bogus"]) == 2
    assert "unknown file 'bogus'" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()
