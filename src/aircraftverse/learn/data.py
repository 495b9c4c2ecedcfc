"""What the surrogates read of designs (tokens, tabular features, point clouds) and of a dataset (labels, splits).

Nothing here runs the geometry solids/mass or physics stages: a design's inputs come from its tree,
sequence and netlist files, the catalog and the placement of its parts (and ``pointCloud.npy``
for the point-cloud models).
"""

from __future__ import annotations

import pickle
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._progress import ProgressBar
from ..errors import AircraftVerseError
from ..design.load import LOW_LEVEL, SEQ, TREE
from ..pipeline.record import failed_mask
from ..pipeline.store import LEARN_CACHE
from .tasks import TASKS
from ..physics.outputs import HOVER_TIME

#: ``output.json`` keys kept as labels: the columns of the tasks
LABEL_COLUMNS = tuple(dict.fromkeys(t.column for t in TASKS.values()))
#: point-cloud coordinates are divided by this (mm → m), so that a model still sees the size
POINT_SCALE_MM = 1000.0


@dataclass
class DesignInputs:
    """The model inputs of ``n`` designs.

    Attributes
    ----------
    names
        Design (folder) names.
    sequences
        The ``design_seq.json`` entries of each design (for the token normaliser).
    token_rows, token_offsets
        All raw tokens ``X`` stacked as a sparse (Σ L_i, 749) matrix; design i is rows
        ``token_offsets[i]:token_offsets[i+1]``.
    features
        (n, F) tabular features (:data:`aircraftverse.learn.features.FEATURE_NAMES`).
    folders
        Design folders (for ``pointCloud.npy``), or None where a design came from a file.
    """

    names: list[str]
    sequences: list[list]
    token_rows: object
    token_offsets: np.ndarray
    features: np.ndarray
    folders: list[Path | None] = field(default_factory=list)

    def __len__(self) -> int:
        return len(self.names)

    def tokens(self, i: int) -> np.ndarray:
        """Raw tokens ``X`` (L_i, 749) float32 of design ``i``."""
        a, b = self.token_offsets[i], self.token_offsets[i + 1]
        return self.token_rows[a:b].toarray().astype(np.float32)

    def subset(self, idx) -> "DesignInputs":
        """The designs at positions ``idx``."""
        import scipy.sparse as sp

        idx = np.asarray(idx, dtype=int)
        blocks = [self.token_rows[self.token_offsets[i]:self.token_offsets[i + 1]] for i in idx]
        lengths = np.array([self.token_offsets[i + 1] - self.token_offsets[i] for i in idx], dtype=np.int64)
        rows = sp.vstack(blocks, format="csr") if blocks else sp.csr_matrix((0, self.token_rows.shape[1]))
        return DesignInputs([self.names[i] for i in idx], [self.sequences[i] for i in idx], rows,
                            np.concatenate([[0], np.cumsum(lengths)]), self.features[idx],
                            [self.folders[i] for i in idx] if self.folders else [])

    def lengths(self) -> np.ndarray:
        """Number of tokens of each design."""
        return np.diff(self.token_offsets)

    def point_clouds(self, n_points: int, seed: int = 0) -> np.ndarray:
        """(n, n_points, 3) float32 point clouds in metres (``pointCloud.npy`` / 1000), sub-sampled with a seed."""
        out = np.zeros((len(self), n_points, 3), dtype=np.float32)
        for i, folder in enumerate(self.folders or [None] * len(self)):
            path = None if folder is None else Path(folder) / "pointCloud.npy"
            if path is None or not path.is_file():
                raise AircraftVerseError("no pointCloud.npy: the point-cloud models need it",
                                         file=str(path or self.names[i]))
            try:
                pts = np.load(path, allow_pickle=False)
            except (ValueError, OSError, EOFError, pickle.UnpicklingError) as err:  # damaged, or pickled objects
                raise AircraftVerseError(f"not a readable .npy point cloud ({_first_line(err)})",
                                         file=str(path)) from None
            if pts.ndim != 2 or pts.shape[1] != 3 or not len(pts) or pts.dtype.kind not in "fiu":
                raise AircraftVerseError(f"expected an (N, 3) array of numbers, got {pts.dtype} of shape {pts.shape}",
                                         file=str(path))
            pts = pts.astype(np.float32)
            if not np.isfinite(pts).all():
                raise AircraftVerseError("the point cloud holds non-finite coordinates", file=str(path))
            out[i] = sample_points(pts, n_points, seed, self.names[i])
        return out


def sample_points(points: np.ndarray, n_points: int, seed: int, name: str) -> np.ndarray:
    """``n_points`` of a design's (N, 3) point cloud in mm, drawn with a seed, in metres (float32).

    Seeded by the design's name, not its position: a design's cloud (and so its prediction) must not depend
    on which other designs share the batch.
    """
    rng = np.random.default_rng([seed, _name_key(name)])
    pick = rng.choice(len(points), n_points, replace=len(points) < n_points)
    return (points[pick] / POINT_SCALE_MM).astype(np.float32, copy=False)


def _name_key(name: str) -> int:
    """A stable 64-bit number of a design's name (a seed component)."""
    import hashlib

    return int.from_bytes(hashlib.sha256(str(name).encode()).digest()[:8], "little")


def _first_line(err: Exception) -> str:
    return (str(err).splitlines() or [type(err).__name__])[0][:200]


def _read_design(path: Path, tokenizer, catalog=None):
    """(sequence entries, raw tokens, tree, stored netlist or None) of one design file or folder; without a
    tokenizer no sequence is read (no entries, tokens None). With a ``catalog`` the design is validated as every
    command validates one (:func:`~aircraftverse.design.load.read_checked_tree`)."""
    from .._io import read_json
    from ..design.load import SEQ, read_checked_tree, read_tree
    from .features import stored_netlist

    path = Path(path)
    tree = read_tree(path) if catalog is None else read_checked_tree(path, catalog)
    netlist = stored_netlist(path)  # None: feature_matrix compiles the tree already read
    if tokenizer is None:
        return [], None, tree, netlist
    seq_file = path / SEQ if path.is_dir() and (path / SEQ).is_file() else None
    if seq_file is not None:
        entries = read_json(seq_file)
    else:
        from ..design.sequence import to_sequence

        entries = to_sequence(tree)
    x = tokenizer.encode(entries, file=str(seq_file or path))
    return entries, x, tree, netlist


def inputs_of_trees(trees, catalog=None, tokenizer=None) -> DesignInputs:
    """The inputs of design trees in memory (netlists compiled, sequences flattened)."""
    import scipy.sparse as sp

    from ..catalog import Catalog
    from ..design.sequence import to_sequence
    from .features import FEATURE_NAMES, feature_matrix

    catalog = catalog or Catalog.load()
    tokenizer = tokenizer or _tokenizer(catalog)
    seqs = [to_sequence(t) for t in trees]
    blocks = [sp.csr_matrix(tokenizer.encode(s)) for s in seqs]
    feats = feature_matrix([(t, None) for t in trees], catalog)
    lengths = np.array([b.shape[0] for b in blocks], dtype=np.int64)
    rows = sp.vstack(blocks, format="csr") if blocks else sp.csr_matrix((0, tokenizer.dim))
    return DesignInputs([t.name for t in trees], seqs, rows, np.concatenate([[0], np.cumsum(lengths)]),
                        np.array(feats, dtype=np.float64).reshape(len(feats), len(FEATURE_NAMES)), [None] * len(trees))


_TOKENIZERS: dict = {}


def _tokenizer(catalog):
    """One tokenizer per catalog object (building one reads the corpus attributes)."""
    from .tokenizer import Tokenizer

    key = id(catalog)
    if key not in _TOKENIZERS:
        _TOKENIZERS[key] = Tokenizer(catalog=catalog)
    return _TOKENIZERS[key]


def read_design_inputs(paths, catalog=None, tokenizer=None, progress=None, *, tokens: bool = True,
                       check: bool = False) -> DesignInputs:
    """The inputs of design folders or ``design_tree.json`` / ``design_seq.json`` files, in order; with
    ``tokens=False`` the sequences are not read (no tokens: for models that read only the tabular features);
    with ``check`` each design is validated first (grammar ranges and catalog, as ``validate``)."""
    import scipy.sparse as sp

    from ..catalog import Catalog
    from .features import FEATURE_NAMES, feature_matrix

    catalog = catalog or Catalog.load()
    tokenizer = (tokenizer or _tokenizer(catalog)) if tokens else None
    names, seqs, blocks, designs, folders = [], [], [], [], []
    for path in paths:
        path = Path(path)
        entries, x, tree, netlist = _read_design(path, tokenizer, catalog if check else None)
        names.append(path.name if path.is_dir() else path.parent.name if path.parent.name else path.stem)
        seqs.append(entries)
        if x is not None:
            blocks.append(sp.csr_matrix(x))
        designs.append((tree, netlist))
        folders.append(path if path.is_dir() else path.parent)
    feats = feature_matrix(designs, catalog, progress)
    # without tokens every design has none, in a matrix without columns
    lengths = np.array([b.shape[0] for b in blocks] if tokenizer else [0] * len(names), dtype=np.int64)
    rows = sp.vstack(blocks, format="csr") if blocks else sp.csr_matrix((0, tokenizer.dim if tokenizer else 0))
    return DesignInputs(names, seqs, rows, np.concatenate([[0], np.cumsum(lengths)]),
                        np.array(feats, dtype=np.float64).reshape(len(feats), len(FEATURE_NAMES)), folders)


@dataclass
class LearningSet:
    """A dataset's designs with their inputs, labels (``output.json`` values) and fixed split."""

    root: Path
    inputs: DesignInputs
    outputs: dict[str, np.ndarray]
    split: np.ndarray

    def __len__(self) -> int:
        return len(self.inputs)

    def indices(self, split: str) -> np.ndarray:
        """Positions of the designs of one split (``train``, ``val``, ``test``)."""
        return np.flatnonzero(self.split == split)


def load_learning_set(root, limit: int | None = None, quiet: bool = True) -> LearningSet:
    """The evaluated designs of a dataset folder (this project's or the original layout) with labels and split.

    Designs whose evaluation failed, or that have no ``output.json``, are left out. ``limit`` keeps
    the first designs only (by k).
    """
    from ..pipeline.dataset import Dataset

    root = Path(root)
    ds = Dataset(root)
    index = ds.index
    if "status" in index:
        index = index[~failed_mask(index["status"])]
    if HOVER_TIME not in index or not len(index):
        raise AircraftVerseError("the dataset has no evaluated designs (no output.json labels)", file=str(root))
    index = index[index[HOVER_TIME].notna()]
    if "k" in index:
        index = index.sort_values("k")
    if limit is not None:
        index = index.head(limit)
    if not len(index):
        raise AircraftVerseError("the dataset has no designs with labels (output.json)", file=str(root))
    folders = [root / str(f) for f in index["folder"]]
    missing = [f for f in folders if not f.is_dir()]
    if missing:
        raise AircraftVerseError(f"{len(missing)} indexed design folders are missing (first {missing[0].name})",
                                 file=str(root))
    inputs = _cached_inputs(root, folders, quiet)
    outputs = {c: index[c].to_numpy(dtype=np.float64) for c in LABEL_COLUMNS if c in index}
    split = index["split"].astype(str).to_numpy() if "split" in index else np.array(["train"] * len(index))
    return LearningSet(root, inputs, outputs, split)


#: the inputs cache of a dataset folder (one file per set of designs and code version)
CACHE_DIR = LEARN_CACHE
_INPUT_FILES = (TREE, SEQ, LOW_LEVEL)


#: the code the cached inputs depend on: these subpackages' sources, and learn's input modules
_CODE_PACKAGES = ("catalog", "design", "geometry", "physics")
_CODE_MODULES = ("learn/features.py", "learn/feature_columns.py", "learn/tokenizer.py", "learn/data.py")


def _cache_key(folders) -> str:
    """A digest of what the inputs depend on: code version and source, feature columns, vocabulary, and each
    design file's size and modification time."""
    import hashlib

    from .. import __version__
    from .features import FEATURE_NAMES
    from .tokenizer import ENCODING_FILE

    h = hashlib.sha256(f"{__version__}|{','.join(FEATURE_NAMES)}".encode())
    h.update(Path(ENCODING_FILE).read_bytes())
    package = Path(__file__).resolve().parents[1]
    sources = [p for d in _CODE_PACKAGES for p in sorted((package / d).rglob("*.py"))]
    for path in sources + [package / m for m in _CODE_MODULES]:  # a code change invalidates the cache
        h.update(path.relative_to(package).as_posix().encode())
        h.update(path.read_bytes())
    for folder in folders:
        h.update(folder.name.encode())
        for name in _INPUT_FILES:
            try:
                st = (folder / name).stat()
                h.update(f"{name}:{st.st_size}:{st.st_mtime_ns}".encode())
            except OSError:
                h.update(f"{name}:-".encode())
    return h.hexdigest()[:20]


def _cached_inputs(root: Path, folders: list[Path], quiet: bool) -> DesignInputs:
    """The inputs of a dataset's designs, from ``learn_cache/`` when it matches, else computed and cached
    (a folder that cannot be written is simply not cached)."""
    import json

    import scipy.sparse as sp

    path = root / CACHE_DIR / f"inputs-{_cache_key(folders)}.npz"
    if path.is_file():
        try:
            z = np.load(path, allow_pickle=False)
            rows = sp.csr_matrix((z["data"], z["indices"], z["indptr"]), shape=tuple(z["shape"]))
            seqs = json.loads(bytes(z["sequences"]).decode("utf-8"))
            return DesignInputs([str(n) for n in z["names"]], seqs, rows, z["offsets"], z["features"], folders)
        except (OSError, ValueError, KeyError):
            pass  # a damaged cache is recomputed
    with ProgressBar(len(folders), "design", quiet=quiet, desc="reading designs", leave=False) as bar:
        inputs = read_design_inputs(folders, progress=bar.update)
    try:
        import io

        from .._io import write_atomic

        buf = io.BytesIO()
        r = inputs.token_rows
        np.savez(buf, names=np.array(inputs.names), features=inputs.features, offsets=inputs.token_offsets,
                 data=r.data, indices=r.indices, indptr=r.indptr, shape=np.array(r.shape),
                 sequences=np.frombuffer(json.dumps(inputs.sequences).encode("utf-8"), dtype=np.uint8))
        for old in (root / CACHE_DIR).glob("inputs-*.npz") if (root / CACHE_DIR).is_dir() else ():
            old.unlink()
        write_atomic(path, buf.getvalue())
    except OSError:
        pass
    return inputs
