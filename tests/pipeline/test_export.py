"""``export`` / ``import``: the ecosystem's own loaders (datasets, webdataset, mlcroissant, torch's DataLoader) read
the shards, the round trip gives back every file byte for byte, an interrupted export resumes to the same bytes,
and bad input is one line, exit 2, nothing written."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np
import pytest

from aircraftverse.cli import main
from aircraftverse.pipeline import export as export_mod
from aircraftverse.pipeline.export import ExportManifest, export_dataset, import_export
from aircraftverse.pipeline.shards import HF, MANIFEST, WEBDATASET, NpyCodec
from aircraftverse.pipeline.store import LEARN_CACHE

REFERENCE = Path(__file__).resolve().parents[2] / ".." / "shared" / "reference" / "aircraftverse"
N = 50
SHARD = 400_000  # small shards: several per split, so that shard boundaries and resumes are exercised


def tree_digests(root: Path, skip=(LEARN_CACHE,)) -> dict[str, str]:
    """sha256 of every file under ``root`` (the dataset's content), by relative path."""
    return {p.relative_to(root).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(root.rglob("*")) if p.is_file() and p.relative_to(root).parts[0] not in skip}


def run(argv, capsys):
    try:
        rc = main([str(a) for a in argv])
    except SystemExit as exc:
        rc = exc.code
    out, err = capsys.readouterr()
    return rc, out, err


def assert_user_error(rc, err, contains=None):
    lines = [line for line in err.splitlines() if line.strip()]
    assert rc == 2 and len(lines) == 1 and lines[0].startswith("error:") and "Traceback" not in err, err
    if contains:
        assert contains in lines[0], lines[0]


# ---------------------------------------------------------------------------------------------- fast tier

def test_npy_codec_reads_only_what_it_can_write_back():
    from aircraftverse._io import npy_bytes

    codec = NpyCodec()
    a = np.arange(30, dtype=np.float32).reshape(10, 3)
    for _ in range(2):  # the second time through the remembered header
        got = codec.array(npy_bytes(a), "float32", 2)
        assert got is not None and np.array_equal(got, a) and got.dtype == np.float32
    assert codec.array(npy_bytes(a.astype(np.float64)), "float32", 2) is None  # another dtype
    assert codec.array(npy_bytes(a[:, 0]), "float32", 2) is None                # another rank
    assert codec.array(npy_bytes(a)[:-4], "float32", 2) is None                 # truncated
    fortran = npy_bytes(np.asfortranarray(a))
    assert codec.array(fortran, "float32", 2) is None  # numpy.save of the array would not give these bytes


@pytest.mark.parametrize("text,value", [("256MB", 256_000_000), ("1GiB", 2**30), ("64 MiB", 64 * 2**20),
                                        ("500000", 500_000), ("1.5GB", 1_500_000_000)])
def test_shard_sizes(text, value):
    from aircraftverse.cli._options import byte_size

    assert byte_size(text) == value


@pytest.mark.skipif(not REFERENCE.is_dir(), reason="needs ../shared/reference")
@pytest.mark.parametrize("fmt", [HF, WEBDATASET])
def test_original_layout_round_trip(fmt, tmp_path):
    """The seven reference designs (the original's files, written by another numpy) come back byte for byte."""
    export_dataset(REFERENCE, tmp_path / "x", fmt)
    import_export(tmp_path / "x", tmp_path / "back")
    want = {k: v for k, v in tree_digests(REFERENCE).items() if k.startswith("design_")}
    assert tree_digests(tmp_path / "back") == want


# ---------------------------------------------------------------------------------------------- a real build

@pytest.fixture(scope="module")
def built(tmp_path_factory):
    from aircraftverse.pipeline.build import BuildSpec, build

    root = tmp_path_factory.mktemp("export") / "ds"
    build(BuildSpec(n=N, seed=3, points=1000, turns=False), root, workers=2, quiet=True)
    return root


@pytest.fixture(scope="module")
def exports(built, tmp_path_factory):
    base = tmp_path_factory.mktemp("exports")
    for fmt in (HF, WEBDATASET):
        export_dataset(built, base / fmt, fmt, shard_bytes=SHARD)
    return {fmt: base / fmt for fmt in (HF, WEBDATASET)}


def _designs(root: Path, split: str | None = None) -> list[str]:
    import pandas as pd

    index = pd.read_parquet(root / "index.parquet")
    index = index[index["folder"].notna() & ~index["status"].str.startswith("failed")]
    return sorted(index["folder"] if split is None else index[index["split"] == split]["folder"])


@pytest.mark.slow
@pytest.mark.parametrize("fmt", [HF, WEBDATASET])
def test_round_trip_is_byte_identical(built, exports, fmt, tmp_path, capsys):
    out = exports[fmt]
    manifest = ExportManifest.read(out / MANIFEST)
    assert manifest.designs == len(_designs(built)) and len(manifest.shards) > 3
    assert sum(1 for p in out.rglob("*") if p.is_file()) == len(manifest.shards) + (4 if fmt == HF else 5)
    rc, _, err = run(["import", out, "--out", tmp_path / "back", "-q"], capsys)
    assert rc == 0, err
    assert tree_digests(tmp_path / "back") == tree_digests(built)


@pytest.mark.slow
@pytest.mark.parametrize("fmt", [HF, WEBDATASET])
def test_an_interrupted_export_resumes_to_the_same_bytes(built, exports, fmt, tmp_path, monkeypatch, capsys):
    calls = {"n": 0}
    real = export_mod._ShardWriter._finish

    def stop_after_two(self):
        real(self)
        calls["n"] += 1
        if calls["n"] == 2:
            raise KeyboardInterrupt

    monkeypatch.setattr(export_mod._ShardWriter, "_finish", stop_after_two)
    with pytest.raises(KeyboardInterrupt):
        export_dataset(built, tmp_path / "x", fmt, shard_bytes=SHARD)
    monkeypatch.setattr(export_mod._ShardWriter, "_finish", real)
    assert not (tmp_path / "x" / MANIFEST).exists()
    rc, _, err = run(["export", built, "--out", tmp_path / "x", "--format", fmt, "--shard-size", SHARD, "-q"], capsys)
    assert_user_error(rc, err, "--resume")
    rc, _, err = run(["export", built, "--out", tmp_path / "x", "--format", fmt, "--shard-size", SHARD, "-q",
                      "--resume"], capsys)
    assert rc == 0, err
    assert tree_digests(tmp_path / "x") == tree_digests(exports[fmt])
    rc, out, err = run(["export", built, "--out", tmp_path / "x", "--format", fmt, "--shard-size", SHARD,
                        "--resume"], capsys)  # a finished export: nothing to do
    assert rc == 0 and "wrote 0 in" in out, err


@pytest.mark.slow
def test_datasets_reads_the_parquet_export(built, exports):
    datasets = pytest.importorskip("datasets")
    out = exports[HF]
    ds = datasets.load_dataset("parquet", data_dir=str(out / "data"))
    train = ds["train"]
    f = train.features
    assert f["point_cloud"] == datasets.List(datasets.List(datasets.Value("float32"), length=3))
    assert f["trims"] == datasets.List(datasets.List(datasets.Value("float64"), length=12), length=51)
    assert f["Hover_Time"] == datasets.Value("float64") and f["geom_stp"] == datasets.Value("binary")
    assert sorted(train["folder"]) == _designs(built, "train")
    row = train.with_format("numpy")[0]
    folder = built / row["folder"]
    assert np.array_equal(row["point_cloud"], np.load(folder / "pointCloud.npy"))
    assert np.array_equal(row["trims"], np.load(folder / "trims.npy"))
    assert row["Hover_Time"] == json.loads((folder / "output.json").read_text())["Hover_Time"]
    assert row["design_tree"] == (folder / "design_tree.json").read_text()
    stream = datasets.load_dataset("parquet", data_dir=str(out / "data"), split="train", streaming=True)
    first = next(iter(stream))
    assert first["folder"] == train[0]["folder"] and len(first["point_cloud"]) == 1000

    # the Hub's way: the card's YAML header names the splits' files and the features
    hub = datasets.load_dataset(str(out))
    manifest = ExportManifest.read(out / MANIFEST)
    assert {s: len(hub[s]) for s in hub} == {s: n for s, n in manifest.splits.items() if n}
    assert hub["val"].features == train.features


@pytest.mark.slow
def test_webdataset_iterates_the_tar_export(built, exports):
    wds = pytest.importorskip("webdataset")
    out = exports[WEBDATASET]
    shards = [str(out / s.name) for s in ExportManifest.read(out / MANIFEST).shards if s.split == "train"]
    seen = []
    for sample in wds.WebDataset(shards, shardshuffle=False).decode():
        folder = built / sample["__key__"]
        assert np.array_equal(sample["pointcloud.npy"], np.load(folder / "pointCloud.npy"))
        assert sample["output.json"] == json.loads((folder / "output.json").read_text())
        assert sample["geom.stp"] == (folder / "Geom.stp").read_bytes()
        seen.append(sample["__key__"])
    assert sorted(seen) == _designs(built, "train")


@pytest.mark.slow
@pytest.mark.parametrize("fmt", [HF, WEBDATASET])
def test_mlcroissant_yields_the_designs(built, exports, fmt):
    mlc = pytest.importorskip("mlcroissant")
    records = list(mlc.Dataset(jsonld=str(exports[fmt] / "croissant.json")).records(record_set="designs"))
    assert sorted(r["designs/folder"].decode() for r in records) == _designs(built)
    by_folder = {r["designs/folder"].decode(): r for r in records}
    some = _designs(built)[0]
    hover = json.loads((built / some / "output.json").read_text())["Hover_Time"]
    assert by_folder[some]["designs/Hover_Time"] == pytest.approx(hover, rel=0, abs=0)


@pytest.mark.slow
@pytest.mark.parametrize("fmt", [HF, WEBDATASET])
def test_torch_dataloader_reads_every_design_once(built, exports, fmt):
    import torch
    from torch.utils.data import DataLoader

    from aircraftverse.learn.torchdata import LABELS, FolderDesigns, ShardDesigns, collate_designs

    shards = ShardDesigns(exports[fmt], "train", points=256, tokens=True)
    loader = DataLoader(shards, batch_size=8, num_workers=2, collate_fn=collate_designs)
    got = {}
    for batch in loader:
        assert batch.tokens.shape[:2] == batch.token_mask.shape and batch.points.shape[1:] == (256, 3)
        for i, name in enumerate(batch.names):
            got[name] = (batch.labels[i], batch.points[i], batch.tokens[i][batch.token_mask[i]])
    assert sorted(got) == _designs(built, "train") and len(shards) == len(got)
    folder = FolderDesigns(built, "train", points=256, tokens=True)
    for sample in (folder[0], folder[len(folder) - 1]):
        labels, points, tokens = got[sample.name]
        assert torch.equal(points, sample.points) and torch.equal(tokens, sample.tokens)
        assert torch.allclose(labels, sample.labels, equal_nan=True)
        out = json.loads((built / sample.name / "output.json").read_text())
        assert labels.tolist() == pytest.approx([out[c] for c in LABELS], rel=1e-6)


@pytest.mark.slow
def test_torch_features_are_the_learning_features(built):
    from aircraftverse.learn.data import read_design_inputs
    from aircraftverse.learn.torchdata import FolderDesigns

    ds = FolderDesigns(built, "val", points=None, features=True)
    want = read_design_inputs([built / ds.folders[0]], tokens=False).features[0]
    assert np.array_equal(ds[0].features.numpy(), want.astype(np.float32))


# ---------------------------------------------------------------------------------------------- bad input

@pytest.mark.slow
def test_bad_input_is_one_line_and_nothing_is_written(built, exports, tmp_path, capsys):
    import shutil

    rc, _, err = run(["export", tmp_path, "--out", tmp_path / "x"], capsys)  # an empty folder is no dataset
    assert_user_error(rc, err)
    assert not (tmp_path / "x").exists()
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("the user's")
    rc, _, err = run(["export", built, "--out", tmp_path / "mine", "-q"], capsys)
    assert_user_error(rc, err, "not empty")
    assert sorted(p.name for p in (tmp_path / "mine").iterdir()) == ["notes.txt"]
    rc, _, err = run(["export", built, "--out", tmp_path / "y", "--shard-size", "12 apples"], capsys)
    assert rc == 2 and "Traceback" not in err
    rc, _, err = run(["import", built, "--out", tmp_path / "z"], capsys)  # a dataset is not an export
    assert_user_error(rc, err, "not an aircraftverse export")

    for fmt in (HF, WEBDATASET):
        damaged = tmp_path / f"damaged-{fmt}"
        shutil.copytree(exports[fmt], damaged)
        shard = damaged / ExportManifest.read(damaged / MANIFEST).shards[1].name
        data = bytearray(shard.read_bytes())
        data[len(data) // 2] ^= 0xFF
        shard.write_bytes(bytes(data))
        rc, _, err = run(["import", damaged, "--out", tmp_path / "back", "-q"], capsys)
        assert_user_error(rc, err, "damaged")
        assert not (tmp_path / "back").exists() and not list(tmp_path.glob(".back.*"))
        shard.unlink()
        rc, _, err = run(["import", damaged, "--out", tmp_path / "back", "-q"], capsys)
        assert_user_error(rc, err, "missing")
        (damaged / MANIFEST).write_text('{"format": "hf"')
        rc, _, err = run(["import", damaged, "--out", tmp_path / "back", "-q"], capsys)
        assert_user_error(rc, err, "damaged export manifest")
        assert not (tmp_path / "back").exists()
