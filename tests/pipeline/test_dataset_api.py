"""Dataset API on the original AircraftVerse layout; index, splits and metadata of a small build."""

from __future__ import annotations


import numpy as np
import pytest
from refdata import REFERENCE, require_shared

from aircraftverse.errors import AircraftVerseError
from aircraftverse.pipeline import Dataset
from aircraftverse.pipeline.index import OUTPUT_KEYS, split_of


def test_opens_original_layout():
    ds = Dataset(require_shared(REFERENCE))
    assert len(ds) == 7
    df = ds.index
    assert set(OUTPUT_KEYS) <= set(df.columns)
    row = df.set_index("folder").loc["design_1"]
    assert row["n_propellers"] == 4 and row["n_wings"] == 0 and row["hub_type"] == "ConnectedHub4_Sym"
    assert row["Mass"] == pytest.approx(3.433, abs=1e-3)
    d1 = ds["design_1"]
    assert d1.trims.shape == (51, 12) and d1.point_cloud.shape == (1000, 3)
    assert d1.tree.name == row["id"] and d1.netlist.count("Propeller") == 4
    assert d1.output["Hover_Time"] == pytest.approx(d1.trims[0, 1], abs=0.01)
    assert ds[12].sequence[0] == {"generator_version": "UAV2_gen12"}


def test_bad_folder(tmp_path):
    with pytest.raises(AircraftVerseError):
        Dataset(tmp_path / "nope")
    with pytest.raises(AircraftVerseError):
        Dataset(tmp_path)


def test_split_is_fixed_and_proportional():
    ids = [f"design_{k}_{k:032x}" for k in range(20000)]
    splits = [split_of(i) for i in ids]
    assert splits == [split_of(i) for i in ids]
    frac = {s: splits.count(s) / len(ids) for s in ("train", "val", "test")}
    assert frac["train"] == pytest.approx(0.7, abs=0.015)
    assert frac["val"] == pytest.approx(0.1, abs=0.01)
    assert frac["test"] == pytest.approx(0.2, abs=0.015)
    assert split_of("x", seed=1) in ("train", "val", "test")
    assert np.mean([split_of(i) == split_of(i, seed=1) for i in ids[:2000]]) < 0.7


@pytest.mark.parametrize("argv, words", [
    (["--hubs", "NoSuchHub"], "unknown hub type 'NoSuchHub'"),
    (["--max-props", "0"], "max_props"),
    (["--workers", "0"], "--workers"),
    (["--n", "0"], "expected an integer in 1..1,000,000"),
    (["--scheduler", "udp://x"], "--scheduler"),
])
def test_build_cli_rejects_bad_options_before_any_work(tmp_path, capsys, argv, words):
    from aircraftverse.cli import main

    out = tmp_path / "ds"
    assert main(["build", "--out", str(out), "-q", *argv]) == 2
    err = capsys.readouterr().err
    assert words in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_the_scan_of_an_original_layout_folder_is_cached_and_follows_its_files(tmp_path, monkeypatch):
    """A second open reads the cached scan (no design is read again); a changed file is read again; the cache
    lives in the user's cache folder, not in the dataset."""
    import json
    import shutil

    import pandas as pd

    from aircraftverse.pipeline import dataset as D

    root = tmp_path / "aircraftverse"
    for k in (1, 2, 3):
        shutil.copytree(require_shared(REFERENCE / f"design_{k}"), root / f"design_{k}")
    monkeypatch.setenv("AIRCRAFTVERSE_CACHE", str(tmp_path / "cache"))
    first = Dataset(root).index
    cache = D.scan_cache_path(root.resolve(), False)
    assert cache.is_file() and cache.is_relative_to(tmp_path / "cache")
    before = sorted(p.name for p in root.rglob("*"))
    calls = []
    original = D.scan_folder
    monkeypatch.setattr(D, "scan_folder", lambda folder, r=None: calls.append(folder.name) or original(folder, r))
    again = Dataset(root).index
    assert calls == [] and sorted(p.name for p in root.rglob("*")) == before
    pd.testing.assert_frame_equal(again.reset_index(drop=True), first.reset_index(drop=True), check_dtype=False)
    out = root / "design_2" / "output.json"
    data = json.loads(out.read_text())
    data["Mass"] = 123.0
    out.write_text(json.dumps(data))
    changed = Dataset(root).index
    assert calls == ["design_2"] and changed.set_index("folder").loc["design_2", "Mass"] == 123.0
    shutil.rmtree(root / "design_3")
    assert sorted(Dataset(root).index["folder"]) == ["design_1", "design_2"]
    monkeypatch.setenv("AIRCRAFTVERSE_CACHE", str(out / "not_a_folder"))  # an unwritable cache: still opens
    assert len(Dataset(root).index) == 2
