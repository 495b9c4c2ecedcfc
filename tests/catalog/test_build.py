"""Tests of ``tools/build_catalog.py`` against ``../shared/data`` (skipped when it is absent)."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np

from aircraftverse.catalog import DATA_DIR, Catalog, read_per3

REPO_ROOT = Path(__file__).resolve().parents[2]


def _builder():
    spec = importlib.util.spec_from_file_location("build_catalog", REPO_ROOT / "tools" / "build_catalog.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_rebuild_is_byte_identical(shared_data, tmp_path):
    builder = _builder()
    notes = builder.build(shared_data, tmp_path)
    for name in ("catalog.json", "propeller_tables.npz"):
        assert (tmp_path / name).read_bytes() == (DATA_DIR / name).read_bytes(), (
            f"{name} is out of date: run `make catalog`")
    assert len(notes) == 3 and all("MAX_POWER" in n for n in notes)


def test_every_table_matches_the_per3_file(shared_data):
    cat = Catalog.load()
    for prop in cat.propellers.values():
        path = shared_data / "apc_per3" / prop.performance_file
        assert prop.table == read_per3(path), prop.name


def test_fixed_columns_equal_whitespace_split_on_all_files(shared_data):
    files = sorted((shared_data / "apc_per3").glob("PER3_*.dat"))
    assert len(files) == 348
    for path in files:
        text = path.read_text(encoding="latin-1")
        assert read_per3(text) == read_per3(text, columns="whitespace"), path.name


def test_raw_values_equal_corpus_dic(shared_data):
    dic = json.loads((shared_data / "corpus" / "corpus_dic.json").read_text())
    cat = Catalog.load()
    for key, coll in (("Motor", cat.motors), ("Battery", cat.batteries), ("Propeller", cat.propellers)):
        assert list(coll) == list(dic[key])
        for name, attrs in dic[key].items():
            raw = coll[name].raw
            assert list(raw.items()) == list(attrs.items()), name


def test_sources_digests_recorded(shared_data):
    import hashlib

    cat = Catalog.load()
    for rel, digest in cat.sources.items():
        assert hashlib.sha256((shared_data / rel).read_bytes()).hexdigest() == digest, rel


def test_npz_is_exact_int_encoding():
    with np.load(DATA_DIR / "propeller_tables.npz") as z:
        assert z["rows"].dtype == np.int16 and z["rows"].shape[1] == 3
        assert list(z["scale"]) == [100.0, 10000.0, 10000.0]
        assert z["prop_block_start"].size == 349 and z["prop_block_start"][-1] == z["rpm"].size
