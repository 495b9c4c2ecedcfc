"""The two shard layouts of an export — Hub-ready Parquet tables and WebDataset tars — and how each design is
written into and read back out of them, byte for byte."""

from __future__ import annotations

import io
import json
import tarfile
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from .._io import npy_bytes
from ..design.load import DESIGN_FOLDER as _DESIGN_FOLDER
from ..design.load import LOW_LEVEL, SEQ, TREE
from ..errors import AircraftVerseError
from ..physics.outputs import OUTPUT_KEYS, OUTPUT_UNITS, TRIMS_COLUMNS, TRIMS_UNITS
from .record import DESIGN_FILES

HF, WEBDATASET = "hf", "webdataset"
FORMATS = (HF, WEBDATASET)
# the files of an export besides its shards
MANIFEST = "export.json"    # written last: its presence means the export is complete
SOURCE_TAR = "source.tar"   # the dataset folder's own files: records, index, splits, build info, data card, figures
CARD = "README.md"          # the Hub's dataset card (YAML header + text)
TAR_INDEX = "designs.parquet"  # a WebDataset export's index: one row per design (shard, offset, labels)
#: the Parquet column of each design file (``output.json`` also gives one typed column per key)
FILE_COLUMNS = {TREE: "design_tree", SEQ: "design_seq", LOW_LEVEL: "design_low_level", "Geom.stp": "geom_stp",
                "cadfile.stl": "cadfile_stl", "pointCloud.npy": "point_cloud", "output.json": "output_json",
                "trims.npy": "trims"}
TEXT_FILES = (TREE, SEQ, LOW_LEVEL, "output.json")
BINARY_FILES = ("Geom.stp", "cadfile.stl")
#: a ``.npy`` file whose bytes are not what ``numpy.save`` writes of its array (another numpy's header, another
#: dtype or shape) goes into this column as it is, its typed column null: every file comes back byte for byte
RAW_NPY_COLUMNS = {"pointCloud.npy": "point_cloud_npy", "trims.npy": "trims_npy"}
#: the design facts every row carries (from the dataset's index)
KEY_COLUMNS = ("k", "id", "folder", "split", "status")
#: the Parquet schema metadata key of what the columns hold (units, trims column names, format version)
SCHEMA_KEY = b"aircraftverse.export"
TRIMS_SHAPE = (51, len(TRIMS_COLUMNS))


@dataclass(frozen=True)
class DesignEntry:
    """One design of an export: its index facts and its files (name → bytes)."""

    k: int
    id: str
    folder: str
    split: str
    status: str
    files: Mapping[str, bytes]


def shard_name(fmt: str, split: str, i: int) -> str:
    """The path of shard ``i`` of ``split`` inside an export (``data/train-00000.parquet``, ``train-000000.tar``)."""
    return f"data/{split}-{i:05d}.parquet" if fmt == HF else f"{split}-{i:06d}.tar"


def member_name(folder: str, file: str) -> str:
    """A design file's member name in a WebDataset tar: ``design_<k>.<file>`` (key ``design_<k>``)."""
    return f"{folder}.{file}"


def tar_info(name: str, size: int) -> tarfile.TarInfo:
    """A tar member header with fixed owner, mode and time, so that the same files give the same tar bytes."""
    info = tarfile.TarInfo(name)
    info.size, info.mtime, info.mode, info.uid, info.gid, info.uname, info.gname = size, 0, 0o644, 0, 0, "", ""
    return info


_HEADER_TEMPLATE = bytearray(tar_info("x", 0).tobuf())


def tar_header(name: str, size: int) -> bytes:
    """The 512 bytes ``tar_info(name, size).tobuf()`` gives, written directly (tarfile takes ~50 µs a header):
    the template's name, size and checksum fields replaced."""
    raw = name.encode("ascii", "strict") if name.isascii() else b""
    if not raw or len(raw) > 100 or size >= 8**11:  # long or non-ASCII names, huge files: tarfile's way
        return tar_info(name, size).tobuf()
    header = _HEADER_TEMPLATE.copy()
    header[0:100] = raw.ljust(100, b"\0")
    header[124:136] = b"%011o\0" % size
    header[148:156] = b" " * 8
    header[148:155] = b"%06o\0" % sum(header)
    return bytes(header)


# ---------------------------------------------------------------------------------------------- .npy handling

class NpyCodec:
    """Reads ``.npy`` bytes as arrays when ``numpy.save`` of the array gives the same bytes back (so that the
    array alone reproduces the file); the headers seen are remembered, so that each file costs one lookup."""

    def __init__(self):
        self._headers: dict[bytes, tuple[np.dtype, tuple[int, ...]]] = {}

    def array(self, data: bytes, dtype: str, ndim: int) -> np.ndarray | None:
        """The array of ``data`` if it is a ``dtype`` array of ``ndim`` dimensions that round-trips, else None."""
        for size in (128, 64, 192, 256):  # numpy pads its header to a multiple of 64 bytes
            known = self._headers.get(data[:size])
            if known is not None:
                dt, shape = known
                if len(data) == size + dt.itemsize * int(np.prod(shape)):
                    return np.frombuffer(data, dtype=dt, offset=size).reshape(shape)
        try:
            arr = np.load(io.BytesIO(data), allow_pickle=False)
        except (ValueError, OSError, EOFError):
            return None
        # the typed column keeps the values only (C order): they must give these very bytes back
        if arr.dtype != np.dtype(dtype) or arr.ndim != ndim or npy_bytes(np.ascontiguousarray(arr)) != data:
            return None
        self._headers[data[:len(data) - arr.nbytes]] = (arr.dtype, arr.shape)
        return arr


# ---------------------------------------------------------------------------------------------- Parquet tables

def parquet_schema(files: Sequence[str]):
    """The Arrow schema of an ``hf`` export's tables holding ``files``."""
    import pyarrow as pa

    cols = [pa.field("k", pa.int64()), pa.field("id", pa.string()), pa.field("folder", pa.string()),
            pa.field("split", pa.string()), pa.field("status", pa.string())]
    for name in DESIGN_FILES:
        if name not in files:
            continue
        col = FILE_COLUMNS[name]
        if name in TEXT_FILES:
            cols.append(pa.field(col, pa.string()))
        elif name in BINARY_FILES:
            cols.append(pa.field(col, pa.binary()))
        elif name == "pointCloud.npy":
            cols += [pa.field(col, pa.list_(pa.list_(pa.float32(), 3))), pa.field(RAW_NPY_COLUMNS[name], pa.binary())]
        elif name == "trims.npy":
            cols += [pa.field(col, pa.list_(pa.list_(pa.float64(), TRIMS_SHAPE[1]), TRIMS_SHAPE[0])),
                     pa.field(RAW_NPY_COLUMNS[name], pa.binary())]
        if name == "output.json":
            cols += [pa.field(key, pa.float64()) for key in OUTPUT_KEYS]
    meta = {"format": HF, "version": 1, "files": {n: FILE_COLUMNS[n] for n in DESIGN_FILES if n in files},
            "raw_npy_columns": {n: c for n, c in RAW_NPY_COLUMNS.items() if n in files},
            "output_units": dict(OUTPUT_UNITS), "trims_columns": list(TRIMS_COLUMNS), "trims_units": list(TRIMS_UNITS),
            "point_cloud": "float32 (x, y, z) triples in mm, the frame of pointCloud.npy"}
    return pa.schema(cols, metadata={SCHEMA_KEY: json.dumps(meta).encode()})


def _output_values(text: str | None) -> list:
    """The typed ``output.json`` columns of one design (None where absent or not a number)."""
    if text is None:
        return [None] * len(OUTPUT_KEYS)
    try:
        out = json.loads(text)
    except ValueError:
        out = {}
    out = out if isinstance(out, dict) else {}
    values = []
    for key in OUTPUT_KEYS:
        v = out.get(key)
        values.append(float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else None)
    return values


def parquet_batch(designs: Sequence[DesignEntry], schema, codec: NpyCodec):
    """One Arrow record batch (a row group) of ``designs``."""
    import pyarrow as pa

    columns = {"k": pa.array([d.k for d in designs], pa.int64())}
    for key in KEY_COLUMNS[1:]:
        columns[key] = pa.array([getattr(d, key) for d in designs], pa.string())
    for name in DESIGN_FILES:
        col = FILE_COLUMNS[name]
        if col not in schema.names:
            continue
        raw = [d.files.get(name) for d in designs]
        if name in TEXT_FILES:
            texts = [None if b is None else _text(b, d, name) for b, d in zip(raw, designs)]
            columns[col] = pa.array(texts, pa.string())
            if name == "output.json":
                values = list(zip(*[_output_values(t) for t in texts])) if designs else [()] * len(OUTPUT_KEYS)
                for key, vals in zip(OUTPUT_KEYS, values):
                    columns[key] = pa.array(vals, pa.float64())
        elif name in BINARY_FILES:
            columns[col] = pa.array(raw, pa.binary())
        else:
            columns[col], columns[RAW_NPY_COLUMNS[name]] = _npy_columns(name, raw, schema.field(col).type, codec)
    return pa.RecordBatch.from_arrays([columns[n] for n in schema.names], schema=schema)


def _text(data: bytes, design: DesignEntry, name: str) -> str:
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise AircraftVerseError("is not UTF-8 text (a JSON file must be)", file=f"{design.folder}/{name}") from None


def _npy_columns(name: str, raw: list, typed, codec: NpyCodec):
    """The typed column of a ``.npy`` file (point cloud or trims) and its raw column (bytes where the typed one
    cannot reproduce the file, else null)."""
    import pyarrow as pa

    is_cloud = name == "pointCloud.npy"
    arrays, fallback = [], []
    for data in raw:
        arr = None if data is None else codec.array(data, "float32" if is_cloud else "float64", 2)
        if arr is not None and (arr.shape[1] != 3 if is_cloud else arr.shape != TRIMS_SHAPE):
            arr = None
        arrays.append(arr)
        fallback.append(data if arr is None else None)
    valid = np.array([a is not None for a in arrays], dtype=bool)
    mask = pa.array(~valid)
    if is_cloud:
        counts = np.array([0 if a is None else len(a) for a in arrays], dtype=np.int32)
        offsets = pa.array(np.concatenate([[0], np.cumsum(counts)]).astype(np.int32))
        flat = np.concatenate([a.reshape(-1) for a in arrays if a is not None] or [np.zeros(0, np.float32)])
        points = pa.FixedSizeListArray.from_arrays(pa.array(flat, pa.float32()), 3)
        column = pa.ListArray.from_arrays(offsets, points, type=typed, mask=mask)
    else:
        rows, cols = TRIMS_SHAPE
        flat = np.concatenate([np.zeros(rows * cols) if a is None else a.reshape(-1) for a in arrays]
                              or [np.zeros(0)])
        inner = pa.FixedSizeListArray.from_arrays(pa.array(flat, pa.float64()), cols)
        column = pa.FixedSizeListArray.from_arrays(inner, rows, mask=mask)
    return column, pa.array(fallback, pa.binary())


def parquet_designs(table, files: Sequence[str]) -> Iterator[DesignEntry]:
    """The designs of an ``hf`` table (or record batch), each with its files as they were exported."""
    cols = set(table.schema.names)
    keys = {key: table.column(key).to_pylist() for key in KEY_COLUMNS}
    per_file: dict[str, list] = {}
    for name in files:
        col = FILE_COLUMNS[name]
        if col not in cols:
            raise AircraftVerseError(f"the table has no {col!r} column (expected one for {name})")
        if name in TEXT_FILES:
            per_file[name] = [None if t is None else t.encode("utf-8") for t in table.column(col).to_pylist()]
        elif name in BINARY_FILES:
            per_file[name] = table.column(col).to_pylist()
        else:
            per_file[name] = _npy_files(name, table.column(col), table.column(RAW_NPY_COLUMNS[name]))
    for i in range(table.num_rows):
        files_i = {name: per_file[name][i] for name in files if per_file[name][i] is not None}
        yield DesignEntry(keys["k"][i], keys["id"][i], keys["folder"][i], keys["split"][i], keys["status"][i], files_i)


def _npy_files(name: str, typed, raw) -> list:
    """The ``.npy`` bytes of each row: its raw column where set, else ``numpy.save`` of its typed array."""
    import pyarrow as pa

    typed = typed.combine_chunks() if isinstance(typed, pa.ChunkedArray) else typed
    raw = raw.to_pylist()
    valid = typed.is_valid().to_numpy(zero_copy_only=False)
    if name == "pointCloud.npy":
        clouds = cloud_arrays(typed)
        return [raw[i] if raw[i] is not None or clouds[i] is None else npy_bytes(clouds[i]) for i in range(len(typed))]
    grid = _fixed_grid(typed)
    return [raw[i] if raw[i] is not None or not valid[i] else npy_bytes(grid[i]) for i in range(len(typed))]


def cloud_arrays(typed) -> list:
    """The (N, 3) float32 arrays of a point-cloud column (views into one array; None where a row is null)."""
    import pyarrow as pa

    typed = typed.combine_chunks() if isinstance(typed, pa.ChunkedArray) else typed
    offsets = typed.offsets.to_numpy()  # positions in typed.values, which ignores slicing
    triples = typed.values
    flat = triples.values.to_numpy(zero_copy_only=False)[triples.offset * 3:].reshape(-1, 3)
    valid = typed.is_valid().to_numpy(zero_copy_only=False)
    return [flat[offsets[i]:offsets[i + 1]] if valid[i] else None for i in range(len(typed))]


def _fixed_grid(arr) -> np.ndarray:
    """A fixed-size list of fixed-size lists of numbers as an (n, rows, cols) array (null rows hold zeros)."""
    inner = arr.values  # both .values ignore the slicing offset: it is applied here
    rows, cols = arr.type.list_size, inner.type.list_size
    leaf = inner.values.to_numpy(zero_copy_only=False)
    start = (inner.offset + arr.offset * rows) * cols
    return leaf[start:start + len(arr) * rows * cols].reshape(len(arr), rows, cols)


# ---------------------------------------------------------------------------------------------- WebDataset tars

def tar_designs(fileobj, where: str) -> Iterator[DesignEntry]:
    """The designs of a WebDataset shard (members ``design_<k>.<file>``, each design's members together); the
    entries carry the folder and files only (k from the name; id, split and status are the index's)."""
    current, files = None, {}
    try:
        with tarfile.open(fileobj=fileobj, mode="r|") as tar:
            for member in tar:
                folder, dot, file = member.name.partition(".")
                if not member.isfile() or not dot or file not in DESIGN_FILES or not _DESIGN_FOLDER.fullmatch(folder):
                    raise AircraftVerseError(f"member {member.name!r} is not a design file", file=where)
                if folder != current:
                    if current is not None:
                        yield _entry(current, files)
                    current, files = folder, {}
                files[file] = tar.extractfile(member).read()
    except (tarfile.TarError, EOFError, OSError) as err:
        raise AircraftVerseError(f"not a readable tar shard ({type(err).__name__}: {err})", file=where) from None
    if current is not None:
        yield _entry(current, files)


def _entry(folder: str, files: dict) -> DesignEntry:
    return DesignEntry(int(folder.split("_", 1)[1]), "", folder, "", "", files)


#: the columns of a WebDataset export's index (Croissant data types)
TAR_INDEX_COLUMNS = (("k", "sc:Integer"), ("id", "sc:Text"), ("folder", "sc:Text"), ("split", "sc:Text"),
                     ("status", "sc:Text"), ("shard", "sc:Text"), ("offset", "sc:Integer"), ("size", "sc:Integer"),
                     *((key, "sc:Float") for key in OUTPUT_KEYS))


def tar_index(out, shards: Sequence[str], facts: Mapping[str, tuple], placements: Mapping[str, list]) -> bytes:
    """The Parquet bytes of a WebDataset export's index: for each design (in shard order) its key facts
    (``facts[folder]`` = (k, id, split, status)), its shard, the byte offset of its first member header and the
    size of its members there, and its ``output.json`` values. ``placements[shard]`` lists (folder, offset, size,
    output.json bytes) of a shard written by this run; the other shards are read."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    rows: dict[str, list] = {name: [] for name, _ in TAR_INDEX_COLUMNS}
    for shard in shards:
        where = placements.get(shard)
        for folder, offset, size, output in (where if where is not None else _placements(f"{out}/{shard}")):
            k, name, split, status = facts[folder]
            for col, value in zip(("k", "id", "folder", "split", "status", "shard", "offset", "size"),
                                  (k, name, folder, split, status, shard, offset, size)):
                rows[col].append(value)
            values = _output_values(None if output is None else output.decode("utf-8", "replace"))
            for key, value in zip(OUTPUT_KEYS, values):
                rows[key].append(value)
    types = {"sc:Integer": pa.int64(), "sc:Text": pa.string(), "sc:Float": pa.float64()}
    table = pa.table({name: pa.array(rows[name], types[kind]) for name, kind in TAR_INDEX_COLUMNS})
    sink = pa.BufferOutputStream()
    pq.write_table(table, sink, compression="zstd")
    return sink.getvalue().to_pybytes()


def _placements(path: str) -> list:
    """(folder, offset, size, output.json bytes) of each design of a tar shard, read from it."""
    out: list = []
    with tarfile.open(path, mode="r:") as tar:
        for member in tar:
            folder = member.name.partition(".")[0]
            end = member.offset_data + member.size + (-member.size % tarfile.BLOCKSIZE)
            if not out or out[-1][0] != folder:
                out.append([folder, member.offset, 0, None])
            out[-1][2] = end - out[-1][1]
            if member.name.endswith(".output.json"):
                out[-1][3] = tar.extractfile(member).read()
    return out
