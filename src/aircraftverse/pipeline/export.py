"""``export`` and ``import``: a dataset folder as a few large shards that the ML ecosystem's loaders read (Hub-ready
Parquet tables or WebDataset tars), and back to the folder layout byte for byte."""

from __future__ import annotations

import hashlib
import io
import json
import os
import shutil
import tarfile
import uuid
from collections.abc import Callable, Iterator, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path

from .. import __version__
from .._io import write_atomic
from .._progress import ProgressBar
from ..errors import AircraftVerseError
from .dataset import Dataset
from .index import SPLIT_FRACTIONS
from .record import DESIGN_FILES, is_failed
from .export_card import card, croissant
from .shards import (CARD, FILE_COLUMNS, HF, MANIFEST, SOURCE_TAR, TAR_INDEX, WEBDATASET, DesignEntry, NpyCodec,
                     member_name, parquet_batch, parquet_designs, parquet_schema, shard_name, tar_designs, tar_header,
                     tar_index, tar_info)
from .store import (BUILD_INFO, CROISSANT, DATACARD, FIGURES_DIR, FILES_KEY, INDEX, RECORDS_DIR, SCREENING, SPLITS,
                    design_folder_name, file_digests)

PROGRESS = ".export-progress.json"  # the finished shards of an export under way (for --resume)
DEFAULT_SHARD_BYTES = 256_000_000
#: a Parquet row group holds at most this many bytes of design files (the Hub advises 100–300 MB)
ROW_GROUP_BYTES = 128 * 2**20
SPLIT_NAMES = tuple(SPLIT_FRACTIONS)
#: the dataset-level entries that travel in source.tar (the learning cache is rebuilt, not exported)
SOURCE_ENTRIES = (RECORDS_DIR, INDEX, SPLITS, BUILD_INFO, DATACARD, CROISSANT, FIGURES_DIR, SCREENING)
MANIFEST_VERSION = 1


@dataclass(frozen=True)
class Shard:
    """One shard file of an export."""

    name: str
    split: str
    designs: int
    first_k: int
    last_k: int
    bytes: int
    sha256: str


@dataclass
class ExportManifest:
    """What an export holds (``export.json``): its format, the design files in it, its shards and the source."""

    format: str
    files: list[str]
    shard_bytes: int
    fingerprint: str
    splits: dict[str, int]
    shards: list[Shard] = field(default_factory=list)
    source_tar: Shard | None = None
    tar_index: Shard | None = None     # a WebDataset export's designs.parquet
    version: int = MANIFEST_VERSION
    aircraftverse_version: str = __version__

    @property
    def designs(self) -> int:
        """Designs in the export."""
        return sum(self.splits.values())

    def to_json(self) -> str:
        """The manifest as JSON text."""
        return json.dumps(asdict(self), indent=1)

    @classmethod
    def read(cls, path: Path) -> "ExportManifest":
        """The manifest at ``path``; a missing or malformed one raises :class:`AircraftVerseError`."""
        try:
            doc = json.loads(path.read_text(encoding="utf-8"))
            shards = [Shard(**s) for s in doc.pop("shards")]
            extra = {key: doc.pop(key, None) for key in ("source_tar", "tar_index")}
            manifest = cls(**doc, shards=shards, **{k: v if v is None else Shard(**v) for k, v in extra.items()})
        except FileNotFoundError:
            raise AircraftVerseError(f"not an aircraftverse export (no {path.name})", file=str(path.parent)) from None
        except (OSError, ValueError, TypeError, KeyError, AttributeError) as err:
            raise AircraftVerseError(f"damaged export manifest ({type(err).__name__}: {err})", file=str(path)) from None
        if manifest.format not in (HF, WEBDATASET) or manifest.version != MANIFEST_VERSION:
            raise AircraftVerseError(f"unknown export format {manifest.format!r} version {manifest.version}",
                                     file=str(path))
        if any(f not in DESIGN_FILES for f in manifest.files):
            raise AircraftVerseError("names files that are not design files", file=str(path))
        return manifest


@dataclass(frozen=True)
class ExportResult:
    """What an export (or an import) did."""

    manifest: ExportManifest
    written: int        # designs written by this run (the rest were in shards of an earlier run)
    wall_s: float


# ---------------------------------------------------------------------------------------------- export

@dataclass(frozen=True)
class _Plan:
    """The designs of a dataset folder to export, in export order (split, then k), and the files to take."""

    root: Path
    designs: list[tuple[int, str, str, str, str]]  # (k, id, folder, split, status)
    files: list[str]
    fingerprint: str


def _plan(root: Path, fmt: str, shard_bytes: int, files: Sequence[str] | None) -> _Plan:
    ds = Dataset(root)
    index = ds.index
    for col in ("k", "folder"):
        if col not in index:
            raise AircraftVerseError(f"the dataset's index has no {col!r} column", file=str(root / INDEX))
    rows = []
    for row in index.itertuples(index=False):
        folder = getattr(row, "folder", None)
        status = str(getattr(row, "status", "ok"))
        if not isinstance(folder, str) or is_failed(status) or not (root / folder).is_dir():
            continue
        split = str(getattr(row, "split", "train"))
        if split not in SPLIT_NAMES:
            raise AircraftVerseError(f"design {folder} has split {split!r}, expected one of {SPLIT_NAMES}",
                                     file=str(root / INDEX))
        rows.append((int(row.k), str(getattr(row, "id", None) or folder), folder, split, status))
    if not rows:
        raise AircraftVerseError("has no evaluated designs to export", file=str(root))
    rows.sort(key=lambda r: (SPLIT_NAMES.index(r[3]), r[0]))
    present = set()
    for r in rows:
        with os.scandir(root / r[2]) as entries:
            present.update(e.name for e in entries if e.name in DESIGN_FILES and e.is_file())
    chosen = [f for f in DESIGN_FILES if f in present and (files is None or f in files)]
    if not chosen:
        raise AircraftVerseError("none of the design files asked for are in the dataset", file=str(root))
    h = hashlib.sha256(json.dumps([fmt, shard_bytes, chosen, rows]).encode())
    if (root / INDEX).is_file():
        h.update((root / INDEX).read_bytes())
    return _Plan(root, rows, chosen, h.hexdigest())


def _sha256_of(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        while chunk := f.read(1 << 22):
            h.update(chunk)
    return h.hexdigest()


class _Background:
    """One job at a time on a thread (file writes, Parquet encoding and hashing release the GIL), so that reading
    the next designs overlaps writing the last ones; a job's exception comes out of the next :meth:`wait`."""

    def __init__(self):
        from concurrent.futures import ThreadPoolExecutor

        self.pool = ThreadPoolExecutor(1, thread_name_prefix="export-writer")
        self.pending = None

    def submit(self, fn, *args) -> None:
        self.wait()
        self.pending = self.pool.submit(fn, *args)

    def wait(self) -> None:
        if self.pending is not None:
            pending, self.pending = self.pending, None
            pending.result()

    def close(self) -> None:
        try:
            self.wait()
        finally:
            self.pool.shutdown(wait=True)


class _ShardWriter:
    """Shards of one split, each written under a temporary name and renamed when full (or at the end).

    Designs are written in blocks (a Parquet row group, or ~8 MB of tar members) on a background thread.
    """

    TAR_BLOCK_BYTES = 8 * 2**20

    def __init__(self, out: Path, fmt: str, split: str, first: int, shard_bytes: int, files: list[str],
                 on_shard: Callable[[Shard, list], None]):
        self.out, self.fmt, self.split, self.next, self.shard_bytes = out, fmt, split, first, shard_bytes
        self.files, self.on_shard = files, on_shard
        self.background = _Background()
        self.tmp: Path | None = None
        self.sink = None                      # the open shard: a ParquetWriter, or (file, sha256) for a tar
        self.size = 0                         # bytes written to (Parquet) or queued for (tar) the open shard
        self.count, self.first_k, self.last_k = 0, -1, -1
        self.buffer: list = []                # designs (Parquet) or byte strings (tar) not yet written
        self.buffered = 0
        self.placements: list = []            # tar: (folder, offset, size, output.json) of the open shard's designs
        self.block_bytes = max(1, min(ROW_GROUP_BYTES, shard_bytes // 2)) if fmt == HF else self.TAR_BLOCK_BYTES
        if fmt == HF:
            self.schema = parquet_schema(files)
            self.codec = NpyCodec()

    def add(self, entry: DesignEntry) -> None:
        """Append one design; a shard that reaches the shard size is closed."""
        if self.fmt == HF:
            self.buffer.append(entry)
            self.buffered += sum(len(b) for b in entry.files.values())
            if self.buffered >= self.block_bytes:
                self._write_row_group()
            return
        self._count(entry)
        offset = self.size + self.buffered
        for name in self.files:
            data = entry.files.get(name)
            if data is not None:
                pad = -len(data) % tarfile.BLOCKSIZE
                self.buffer += [tar_header(member_name(entry.folder, name), len(data)), data, b"\0" * pad]
                self.buffered += tarfile.BLOCKSIZE + len(data) + pad
        size = self.size + self.buffered - offset
        self.placements.append((entry.folder, offset, size, entry.files.get("output.json")))
        if self.size + self.buffered >= self.shard_bytes:
            self._write_tar_block()
            self._finish()
        elif self.buffered >= self.block_bytes:
            self._write_tar_block()

    def close(self) -> None:
        """Write what is left as the split's last shard."""
        try:
            if self.buffer:
                self._write_row_group() if self.fmt == HF else self._write_tar_block()
            if self.sink is not None:
                self._finish()
        finally:
            self.background.close()

    def abort(self) -> None:
        """Stop after an error or an interrupt: the open shard stays a temporary file (removed by the next run)."""
        try:
            self.background.close()
        except BaseException:
            pass
        if self.sink is not None:
            (self.file if self.fmt == HF else self.sink[0]).close()
            self.sink = None

    def _count(self, entry: DesignEntry) -> None:
        self.first_k = entry.k if self.count == 0 else self.first_k
        self.last_k, self.count = entry.k, self.count + 1

    def _open(self) -> None:
        if self.sink is not None:
            return
        final = self.out / shard_name(self.fmt, self.split, self.next)
        final.parent.mkdir(parents=True, exist_ok=True)
        self.tmp = final.parent / f".{final.name}.tmp-{uuid.uuid4().hex[:8]}"
        if self.fmt == HF:
            import pyarrow as pa
            import pyarrow.parquet as pq

            # dictionaries only where values repeat; zstd-1 shrinks the JSON, STEP and STL 4-20x, but the point
            # cloud only by 10 % while halving its read rate: it is stored uncompressed
            zstd = [name for name in self.schema.names if name != FILE_COLUMNS["pointCloud.npy"]]
            compression = {name: "zstd" if name in zstd else "none" for name in self.schema.names}
            self.file = pa.OSFile(str(self.tmp), "wb")
            self.sink = pq.ParquetWriter(self.file, self.schema, compression=compression,
                                         compression_level={name: 1 for name in zstd},
                                         use_dictionary=["split", "status"], write_statistics=["k", "split"],
                                         # v2 pages of 8 MiB read the nested point clouds ~1.5x faster than v1's 1 MiB
                                         data_page_version="2.0", data_page_size=8 * 2**20)
        else:
            self.sink = (open(self.tmp, "wb"), hashlib.sha256())

    def _write_row_group(self) -> None:
        batch = parquet_batch(self.buffer, self.schema, self.codec)  # built while the last one is written
        designs, self.buffer, self.buffered = self.buffer, [], 0
        self.background.wait()
        if self.sink is not None and self.file.tell() >= self.shard_bytes:
            self._finish()
        self._open()
        for entry in designs:
            self._count(entry)
        self.background.submit(self.sink.write_batch, batch, len(batch))

    def _write_tar_block(self) -> None:
        pieces, self.buffer = self.buffer, []
        self.size, self.buffered = self.size + self.buffered, 0
        self._open()
        file, sha = self.sink

        def write() -> None:
            for piece in pieces:
                sha.update(piece)
                file.write(piece)

        self.background.submit(write)

    def _finish(self) -> None:
        self.background.wait()
        if self.fmt == HF:
            self.sink.close()
            self.file.close()
            sha256 = _sha256_of(self.tmp)
        else:
            file, sha = self.sink
            end = b"\0" * (2 * tarfile.BLOCKSIZE)
            end += b"\0" * (-(self.size + len(end)) % tarfile.RECORDSIZE)
            file.write(end)
            sha.update(end)
            file.close()
            self.size += len(end)
            sha256 = sha.hexdigest()
        name = shard_name(self.fmt, self.split, self.next)
        os.replace(self.tmp, self.out / name)
        shard = Shard(name, self.split, self.count, self.first_k, self.last_k, (self.out / name).stat().st_size,
                      sha256)
        self.on_shard(shard, self.placements)
        self.placements = []
        self.sink, self.tmp, self.next, self.count, self.size = None, None, self.next + 1, 0, 0


def _read_files(folder: Path, files: list[str]) -> dict[str, bytes]:
    """The design files of a folder that exist (os-level reads: the io stack costs more than the read itself)."""
    out, base = {}, os.fspath(folder)
    for name in files:
        try:
            fd = os.open(os.path.join(base, name), os.O_RDONLY)
        except FileNotFoundError:
            continue
        except OSError as err:
            raise AircraftVerseError(f"cannot read: {err.strerror}", file=os.path.join(base, name)) from None
        try:
            size = os.fstat(fd).st_size
            parts = [os.read(fd, size)]
            while parts[-1]:  # a file that grew or a short read: read to the end
                parts.append(os.read(fd, 1 << 20))
            out[name] = parts[0] if len(parts) == 2 else b"".join(parts)
        finally:
            os.close(fd)
    return out


def _clean_temporaries(out: Path) -> None:
    for folder in (out, out / "data"):
        if folder.is_dir():
            for p in folder.glob(".*.tmp-*"):
                p.unlink(missing_ok=True)


def _start(out: Path, plan: _Plan, fmt: str, shard_bytes: int, resume: bool) -> ExportManifest:
    """The manifest to continue: a fresh one, or (``resume``) the finished shards of an interrupted export."""
    fresh = ExportManifest(fmt, plan.files, shard_bytes, plan.fingerprint,
                           {s: sum(1 for d in plan.designs if d[3] == s) for s in SPLIT_NAMES})
    progress, done = out / PROGRESS, out / MANIFEST
    earlier = done if done.is_file() else progress if progress.is_file() else None
    if earlier is None:
        if out.is_dir() and any(out.iterdir()):
            raise AircraftVerseError("--out: folder is not empty and holds no export; nothing was changed. Choose a "
                                     "new or empty folder", file=str(out))
        return fresh
    if not resume:
        what = "a finished export" if earlier is done else "an interrupted export"
        raise AircraftVerseError(f"--out: holds {what}; add --resume to continue it (or check it), or choose a new "
                                 "folder", file=str(out))
    manifest = ExportManifest.read(earlier)
    if (manifest.format, manifest.files, manifest.shard_bytes, manifest.fingerprint) != \
            (fmt, plan.files, shard_bytes, plan.fingerprint):
        raise AircraftVerseError("--resume: the export was made from another state of the dataset or with other "
                                 "options (format, --files, --shard-size); export into a new folder", file=str(out))
    for shard in manifest.shards:
        problem = _shard_problem(out, shard)
        if problem:
            raise AircraftVerseError(f"--resume: shard {shard.name} {problem}; export into a new folder", file=str(out))
    return manifest


def export_dataset(root, out, fmt: str = HF, *, shard_bytes: int = DEFAULT_SHARD_BYTES,
                   files: Sequence[str] | None = None, resume: bool = False, quiet: bool = True) -> ExportResult:
    """Export the dataset folder ``root`` into ``out`` as ``hf`` Parquet tables or ``webdataset`` tar shards.

    Shards are written as they fill and listed in a progress file, so that ``resume`` continues an interrupted
    export where it stopped (giving the same bytes as an uninterrupted one). ``files`` picks design files (default
    all the dataset has). The card, Croissant metadata, ``source.tar`` and the manifest come last.
    """
    import time

    if fmt not in (HF, WEBDATASET):
        raise AircraftVerseError(f"unknown export format {fmt!r}; expected {HF} or {WEBDATASET}")
    t0 = time.perf_counter()
    root, out = Path(root), Path(out)
    plan = _plan(root, fmt, shard_bytes, files)
    manifest = _start(out, plan, fmt, shard_bytes, resume)
    out.mkdir(parents=True, exist_ok=True)
    _clean_temporaries(out)
    written = 0
    if not (out / MANIFEST).is_file():
        placements: dict[str, list] = {}  # the tar shards written by this run: where each design is

        def on_shard(shard: Shard, where: list) -> None:
            manifest.shards.append(shard)
            placements[shard.name] = where
            write_atomic(out / PROGRESS, manifest.to_json(), fsync=True)

        done = {s: sum(sh.designs for sh in manifest.shards if sh.split == s) for s in SPLIT_NAMES}
        todo = [d for s in SPLIT_NAMES for d in [d for d in plan.designs if d[3] == s][done[s]:]]
        with ProgressBar(len(todo), "design", quiet=quiet, desc=f"export {fmt}",
                         line=lambda n, total, s: f"exported {n}/{total} designs ({s:.0f} s)") as bar:
            for split in SPLIT_NAMES:
                writer = _ShardWriter(out, fmt, split, sum(1 for sh in manifest.shards if sh.split == split),
                                      shard_bytes, plan.files, on_shard)
                try:
                    for k, name, folder, s, status in (d for d in todo if d[3] == split):
                        writer.add(DesignEntry(k, name, folder, s, status, _read_files(root / folder, plan.files)))
                        written += 1
                        bar.update()
                    writer.close()
                except BaseException:
                    writer.abort()
                    raise
        manifest.source_tar = _write_source_tar(root, out)
        if fmt == WEBDATASET:
            facts = {folder: (k, name, split, status) for k, name, folder, split, status in plan.designs}
            data = tar_index(out, [s.name for s in manifest.shards], facts, placements)
            write_atomic(out / TAR_INDEX, data)
            manifest.tar_index = Shard(TAR_INDEX, "", manifest.designs, -1, -1, len(data),
                                       hashlib.sha256(data).hexdigest())
        write_atomic(out / CARD, card(manifest, root))
        write_atomic(out / CROISSANT, json.dumps(croissant(manifest, root), indent=1))
        write_atomic(out / MANIFEST, manifest.to_json(), fsync=True)
        (out / PROGRESS).unlink(missing_ok=True)
    return ExportResult(manifest, written, time.perf_counter() - t0)


def _source_files(root: Path) -> Iterator[tuple[str, Path]]:
    """(member name, path) of the dataset-level files of ``root`` that travel in ``source.tar``, sorted."""
    found = []
    for entry in SOURCE_ENTRIES:
        path = root / entry
        if path.is_file():
            found.append((entry, path))
        elif path.is_dir():
            found += [(p.relative_to(root).as_posix(), p) for p in path.rglob("*")
                      if p.is_file() and not p.name.startswith(".")]
    return iter(sorted(found))


def _write_source_tar(root: Path, out: Path) -> Shard:
    buf = io.BytesIO()  # records, index, card and figures: a few MB even for the paper's 27,714 designs
    with tarfile.open(fileobj=buf, mode="w", format=tarfile.PAX_FORMAT) as tar:
        for name, path in _source_files(root):
            data = path.read_bytes()
            tar.addfile(tar_info(name, len(data)), io.BytesIO(data))
    data = buf.getvalue()
    write_atomic(out / SOURCE_TAR, data)
    return Shard(SOURCE_TAR, "", 0, -1, -1, len(data), hashlib.sha256(data).hexdigest())


# ---------------------------------------------------------------------------------------------- import

def _shard_problem(root: Path, shard: Shard) -> str | None:
    """What is wrong with a shard file (missing, or another size or sha256 than its manifest entry), or None."""
    path = root / shard.name
    if not path.is_file():
        return "is missing"
    if path.stat().st_size != shard.bytes or _sha256_of(path) != shard.sha256:
        return f"is damaged ({path.stat().st_size} bytes, sha256 differs from {MANIFEST})"
    return None


def export_designs(src: Path, manifest: ExportManifest, shard: Shard) -> Iterator[DesignEntry]:
    """The designs of one shard of an export, with their files."""
    path = src / shard.name
    if manifest.format == WEBDATASET:
        with open(path, "rb") as f:
            yield from tar_designs(f, str(path))
        return
    import pyarrow.parquet as pq

    try:
        pf = pq.ParquetFile(path)
        for batch in pf.iter_batches(batch_size=64):
            yield from parquet_designs(batch, manifest.files)
    except (OSError, ValueError) as err:  # pyarrow's errors for a damaged file
        raise AircraftVerseError(f"not a readable Parquet shard ({type(err).__name__}: {err})", file=str(path)) \
            from None


def _safe_member(name: str) -> bool:
    parts = name.split("/")
    return bool(name) and not name.startswith("/") and ".." not in parts and parts[0] in SOURCE_ENTRIES


def import_export(src, out, *, quiet: bool = True) -> ExportResult:
    """Rebuild the dataset folder of the export ``src`` at ``out`` (new or empty): every design folder and the
    dataset's own files, byte for byte. Shards are checked against the manifest first; the folder appears
    whole (a temporary folder renamed at the end) or not at all."""
    import time

    t0 = time.perf_counter()
    src, out = Path(src), Path(out)
    if not src.is_dir():
        raise AircraftVerseError("not an aircraftverse export (not a folder)", file=str(src))
    manifest = ExportManifest.read(src / MANIFEST)
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise AircraftVerseError("--out: exists and is not an empty folder; nothing was changed", file=str(out))
    for shard in manifest.shards + ([manifest.source_tar] if manifest.source_tar else []):
        problem = _shard_problem(src, shard)
        if problem:
            raise AircraftVerseError(f"shard {problem}; nothing was written", file=str(src / shard.name))
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.parent / f".{out.name}.import-tmp-{uuid.uuid4().hex[:8]}"
    tmp.mkdir()
    written = 0
    try:
        records = _extract_source(src / SOURCE_TAR, tmp) if manifest.source_tar else {}
        with ProgressBar(manifest.designs, "design", quiet=quiet, desc="import",
                         line=lambda n, total, s: f"imported {n}/{total} designs ({s:.0f} s)") as bar:
            for shard in manifest.shards:
                for entry in export_designs(src, manifest, shard):
                    _write_design(tmp, entry, records.get(entry.folder), src / shard.name)
                    written += 1
                    bar.update()
        if written != manifest.designs:
            raise AircraftVerseError(f"holds {written} designs, its manifest {manifest.designs}", file=str(src))
        if out.is_dir():
            out.rmdir()
        os.replace(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return ExportResult(manifest, written, time.perf_counter() - t0)


def _extract_source(path: Path, dest: Path) -> dict[str, dict]:
    """Unpack ``source.tar`` into ``dest``; return the design records' file lists by folder name."""
    records = {}
    try:
        with tarfile.open(path, mode="r:") as tar:
            for member in tar:
                if not member.isfile() or not _safe_member(member.name):
                    raise AircraftVerseError(f"member {member.name!r} is not a dataset file", file=str(path))
                data = tar.extractfile(member).read()
                target = dest / member.name
                target.parent.mkdir(parents=True, exist_ok=True)
                target.write_bytes(data)
                if member.name.startswith(f"{RECORDS_DIR}/"):
                    try:
                        meta = json.loads(data)
                        records[design_folder_name(int(meta["k"]))] = meta.get(FILES_KEY)
                    except (ValueError, KeyError, TypeError):
                        pass
    except tarfile.TarError as err:
        raise AircraftVerseError(f"not a readable tar ({err})", file=str(path)) from None
    return records


def _write_design(root: Path, entry: DesignEntry, listed: dict | None, shard: Path) -> None:
    """Write one design's folder; with its record's file list, check every file against it first."""
    if listed is not None:
        for name, digest in file_digests(entry.files).items():
            if digest != listed.get(name):
                raise AircraftVerseError(f"{entry.folder}/{name} differs from its record ({digest['bytes']} bytes); "
                                         "nothing was written", file=str(shard))
    folder = root / entry.folder
    folder.mkdir()
    for name, data in entry.files.items():
        (folder / name).write_bytes(data)

