"""PyTorch datasets of designs — over a dataset folder or its ``export`` shards — yielding tokens, point clouds,
tabular features and labels, and the collate function that pads them into batches."""

from __future__ import annotations

import io
import json
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from torch.utils.data import Dataset as _TorchDataset
from torch.utils.data import IterableDataset, get_worker_info

from ..design.load import LOW_LEVEL, SEQ, TREE
from ..errors import AircraftVerseError
from .data import LABEL_COLUMNS, sample_points

POINTS = "pointCloud.npy"
OUTPUT = "output.json"
#: the label of each column of :attr:`DesignSample.labels` (``output.json`` keys)
LABELS = LABEL_COLUMNS


@dataclass
class DesignSample:
    """One design as a model reads it.

    Attributes
    ----------
    name
        The design's folder name (``design_<k>``).
    labels
        (len(LABELS),) float32 ``output.json`` values (:data:`LABELS`), NaN where absent.
    points
        (P, 3) float32 point cloud in metres, ``P`` points drawn with a seed (None when not asked for).
    tokens
        (L, 749) float32 raw sequence tokens (None when not asked for).
    features
        (F,) float32 tabular features (:data:`aircraftverse.learn.feature_columns.FEATURE_NAMES`; None when not
        asked for).
    """

    name: str
    labels: torch.Tensor
    points: torch.Tensor | None = None
    tokens: torch.Tensor | None = None
    features: torch.Tensor | None = None


@dataclass
class DesignBatch:
    """Designs collated by :func:`collate_designs`: tokens padded to the longest sequence, with a mask."""

    names: list[str]
    labels: torch.Tensor                    # (B, len(LABELS))
    points: torch.Tensor | None = None      # (B, P, 3)
    tokens: torch.Tensor | None = None      # (B, L_max, 749), zeros after each sequence
    token_mask: torch.Tensor | None = None  # (B, L_max) bool: True where a token is
    features: torch.Tensor | None = None    # (B, F)

    def __len__(self) -> int:
        return len(self.names)


def collate_designs(samples: list[DesignSample]) -> DesignBatch:
    """Stack samples into a :class:`DesignBatch` (the ``collate_fn`` of a ``DataLoader``)."""
    batch = DesignBatch([s.name for s in samples], torch.stack([s.labels for s in samples]))
    if samples and samples[0].points is not None:
        batch.points = torch.stack([s.points for s in samples])
    if samples and samples[0].features is not None:
        batch.features = torch.stack([s.features for s in samples])
    if samples and samples[0].tokens is not None:
        longest = max(len(s.tokens) for s in samples)
        batch.tokens = torch.zeros(len(samples), longest, samples[0].tokens.shape[1])
        batch.token_mask = torch.zeros(len(samples), longest, dtype=torch.bool)
        for i, s in enumerate(samples):
            batch.tokens[i, :len(s.tokens)] = s.tokens
            batch.token_mask[i, :len(s.tokens)] = True
    return batch


class _Reader:
    """Turns a design's files into a :class:`DesignSample` (the tokenizer and catalog are made on first use, in
    the process that reads: each ``DataLoader`` worker has its own)."""

    def __init__(self, points: int | None, tokens: bool, features: bool, seed: int):
        self.points, self.tokens, self.features, self.seed = points, tokens, features, seed
        self._catalog = self._tokenizer = None

    @property
    def files(self) -> tuple[str, ...]:
        """The design files a sample needs."""
        return ((OUTPUT,) + ((POINTS,) if self.points else ()) + ((SEQ,) if self.tokens else ())
                + ((TREE, LOW_LEVEL) if self.features else ()))

    def catalog(self):
        if self._catalog is None:
            from ..catalog import Catalog

            self._catalog = Catalog.load()
        return self._catalog

    def sample(self, name: str, labels: np.ndarray, cloud: np.ndarray | None, files: Mapping[str, bytes],
               where: str) -> DesignSample:
        """The sample of design ``name`` from its labels, point cloud (mm) and the other files it needs."""
        out = DesignSample(name, torch.from_numpy(np.asarray(labels, dtype=np.float32)))
        if self.points:
            if cloud is None or cloud.ndim != 2 or cloud.shape[1] != 3 or not len(cloud):
                raise AircraftVerseError("has no (N, 3) point cloud", file=f"{where}/{name}/{POINTS}")
            out.points = torch.from_numpy(sample_points(np.asarray(cloud, np.float32), self.points, self.seed, name))
        if self.tokens:
            if self._tokenizer is None:
                from .tokenizer import Tokenizer

                self._tokenizer = Tokenizer(catalog=self.catalog())
            entries = _json(files, SEQ, name, where)
            out.tokens = torch.from_numpy(self._tokenizer.encode(entries, file=f"{where}/{name}/{SEQ}"))
        if self.features:
            from ..design.netlist import Netlist
            from ..design.tree_io import tree_from_dict
            from .features import features

            tree = tree_from_dict(_json(files, TREE, name, where))
            netlist = Netlist.from_dict(_json(files, LOW_LEVEL, name, where)) if LOW_LEVEL in files else None
            out.features = torch.from_numpy(np.asarray(features(tree, netlist, self.catalog()), dtype=np.float32))
        return out


def _json(files: Mapping[str, bytes], name: str, design: str, where: str):
    if name not in files:
        raise AircraftVerseError("is missing", file=f"{where}/{design}/{name}")
    try:
        return json.loads(files[name])
    except ValueError as err:
        raise AircraftVerseError(f"is not JSON ({err})", file=f"{where}/{design}/{name}") from None


def labels_of(output: bytes | None) -> np.ndarray:
    """The :data:`LABELS` values of an ``output.json`` (NaN where absent)."""
    out = json.loads(output) if output else {}
    return np.array([float(out.get(c, np.nan)) for c in LABELS], dtype=np.float32)


def _npy(data: bytes | None):
    return None if data is None else np.load(io.BytesIO(data), allow_pickle=False)


class FolderDesigns(_TorchDataset):
    """A map-style dataset over a dataset folder (this project's or the original layout): the evaluated designs of
    one split (or all), in the order of k.

    Parameters
    ----------
    root
        The dataset folder.
    split
        ``train``, ``val``, ``test`` or None (every split).
    points
        Points drawn from each cloud (None: no point clouds).
    tokens, features
        Whether samples carry the sequence tokens and the tabular features (the features solve each design's
        physics screen: ~20 ms a design).
    seed
        Seed of the point sampling.
    """

    def __init__(self, root, split: str | None = "train", *, points: int | None = 2048, tokens: bool = False,
                 features: bool = False, seed: int = 0):
        from ..pipeline.dataset import Dataset
        from ..pipeline.record import failed_mask

        self.root = Path(root)
        index = Dataset(self.root).index
        if "status" in index:
            index = index[~failed_mask(index["status"])]
        if split is not None:
            index = index[index["split"] == split]
        index = index[index["folder"].notna()].sort_values("k")
        self.folders = [str(f) for f in index["folder"]]
        self.reader = _Reader(points, tokens, features, seed)

    def __len__(self) -> int:
        return len(self.folders)

    def __getitem__(self, i: int) -> DesignSample:
        name = self.folders[i]
        folder = self.root / name
        files = {}
        for file in self.reader.files:
            try:
                files[file] = (folder / file).read_bytes()
            except FileNotFoundError:
                pass
        return self.reader.sample(name, labels_of(files.get(OUTPUT)), _npy(files.get(POINTS)), files, str(self.root))


class ShardDesigns(IterableDataset):
    """An iterable dataset over an ``aircraftverse export`` (Parquet or WebDataset): the designs of one split in
    shard order. With ``DataLoader(num_workers=n)`` each worker reads its own share of the shards (of the row
    groups, for Parquet), so that every design comes once.

    Takes the same ``points``, ``tokens``, ``features`` and ``seed`` as :class:`FolderDesigns`.
    """

    def __init__(self, export, split: str = "train", *, points: int | None = 2048, tokens: bool = False,
                 features: bool = False, seed: int = 0):
        from ..pipeline.export import ExportManifest
        from ..pipeline.shards import MANIFEST

        self.root = Path(export)
        self.manifest = ExportManifest.read(self.root / MANIFEST)
        self.split = split
        self.shards = [s for s in self.manifest.shards if s.split == split]
        self.reader = _Reader(points, tokens, features, seed)
        missing = [f for f in self.reader.files if f not in self.manifest.files]
        if missing and self.shards:
            raise AircraftVerseError(f"the export has no {', '.join(missing)} (exported with --files "
                                     f"{','.join(self.manifest.files)})", file=str(self.root))

    def __len__(self) -> int:
        return self.manifest.splits.get(self.split, 0)

    def _units(self) -> list[tuple[str, int | None]]:
        """(shard, row group or None) pieces of work, in order."""
        if self.manifest.format != "hf":
            return [(s.name, None) for s in self.shards]
        import pyarrow.parquet as pq

        return [(s.name, g) for s in self.shards for g in range(pq.ParquetFile(self.root / s.name).num_row_groups)]

    def __iter__(self) -> Iterator[DesignSample]:
        info = get_worker_info()
        units = self._units()
        if info is not None:
            units = units[info.id::info.num_workers]
        for shard, group in units:
            yield from (self._parquet(shard, group) if group is not None else self._tar(shard))

    def _parquet(self, shard: str, group: int) -> Iterator[DesignSample]:
        import pyarrow.parquet as pq

        from ..pipeline.shards import FILE_COLUMNS, RAW_NPY_COLUMNS

        r = self.reader
        columns = ["folder", *LABELS]
        if r.points:
            columns += [FILE_COLUMNS[POINTS], RAW_NPY_COLUMNS[POINTS]]
        columns += [FILE_COLUMNS[f] for f in r.files if f not in (OUTPUT, POINTS)]
        table = pq.ParquetFile(self.root / shard).read_row_group(group, columns=columns)
        labels = np.stack([table.column(c).to_numpy(zero_copy_only=False) for c in LABELS], axis=1)
        names = table.column("folder").to_pylist()
        clouds = _clouds(table, FILE_COLUMNS[POINTS], RAW_NPY_COLUMNS[POINTS]) if r.points else [None] * len(names)
        texts = {f: table.column(FILE_COLUMNS[f]).to_pylist() for f in r.files if f not in (OUTPUT, POINTS)}
        where = str(self.root / shard)
        for i, name in enumerate(names):
            files = {f: v[i].encode("utf-8") for f, v in texts.items() if v[i] is not None}
            yield r.sample(name, labels[i], clouds[i], files, where)

    def _tar(self, shard: str) -> Iterator[DesignSample]:
        from ..pipeline.shards import tar_designs

        with open(self.root / shard, "rb") as f:
            for entry in tar_designs(f, str(self.root / shard)):
                yield self.reader.sample(entry.folder, labels_of(entry.files.get(OUTPUT)),
                                         _npy(entry.files.get(POINTS)), entry.files, str(self.root / shard))



def _clouds(table, column: str, raw_column: str) -> list:
    """The (N, 3) point clouds of a Parquet row group (a raw ``.npy`` where one is set)."""
    from ..pipeline.shards import cloud_arrays

    raw = table.column(raw_column).to_pylist()
    return [_npy(r) if r is not None else c for c, r in zip(cloud_arrays(table.column(column)), raw)]
