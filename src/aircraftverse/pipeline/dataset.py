"""``Dataset``: open a dataset folder — this project's or the original AircraftVerse layout — lazily."""

from __future__ import annotations

import hashlib
import json
import os
from functools import cached_property
from pathlib import Path

import numpy as np

from .._cache import cache_folder
from ..errors import AircraftVerseError
from ..physics.outputs import FlightMetrics
from ..design.load import DESIGN_FOLDER as _FOLDER
from ..design.load import LOW_LEVEL, SEQ, TREE
from .index import OUTPUT_KEYS, split_of
from .record import STATUS_MISSING_OUTPUT, STATUS_NO_TRIM, STATUS_OK
from .store import INDEX


class DesignFiles:
    """Lazy access to one design folder's files."""

    def __init__(self, folder: Path):
        self.folder = Path(folder)

    def __repr__(self) -> str:
        return f"DesignFiles({str(self.folder)!r})"

    def path(self, name: str) -> Path:
        """Path of one of the design's files."""
        return self.folder / name

    @cached_property
    def tree(self):
        """The design tree (:class:`~aircraftverse.design.DesignTree`)."""
        from ..design import load_tree

        return load_tree(self.folder / TREE)

    @cached_property
    def sequence(self) -> list[dict]:
        """The ``design_seq.json`` entries."""
        return json.loads((self.folder / SEQ).read_text())

    @cached_property
    def netlist(self):
        """The low-level netlist (:class:`~aircraftverse.design.Netlist`)."""
        from ..design import load_netlist

        return load_netlist(self.folder / LOW_LEVEL)

    @cached_property
    def output(self) -> dict | None:
        """The ``output.json`` metrics, or None when absent."""
        p = self.folder / "output.json"
        return json.loads(p.read_text()) if p.exists() else None

    @property
    def trims(self) -> np.ndarray | None:
        """``trims.npy`` (51 × 12), or None."""
        p = self.folder / "trims.npy"
        return np.load(p) if p.exists() else None

    @property
    def point_cloud(self) -> np.ndarray | None:
        """``pointCloud.npy`` (N × 3 float32, mm), or None."""
        p = self.folder / "pointCloud.npy"
        return np.load(p) if p.exists() else None


class Dataset:
    """A folder of ``design_<k>/`` folders with an index as a pandas DataFrame.

    Opens both this project's datasets (``index.parquet`` at the root) and the original AircraftVerse
    layout (design folders only: the index is then built by reading each folder's low-level netlist,
    tree and ``output.json``).

    Examples
    --------
    >>> ds = Dataset("dataset")                       # doctest: +SKIP
    >>> ds.index.groupby("hub_type").Hover_Time.mean()  # doctest: +SKIP
    >>> ds["design_3"].trims[0]                       # doctest: +SKIP
    """

    def __init__(self, root, *, confined: bool = False):
        self.root = Path(root)
        if not self.root.is_dir():
            raise AircraftVerseError("not a dataset folder", file=str(self.root))
        #: only what resolves inside ``root`` is read: design folders and files that are links out of
        #: it are left out (the viewer's setting: nothing outside the served folder may be shown)
        self.confined = confined
        inside = self.root.resolve()
        found = []
        with os.scandir(self.root) as entries:
            for entry in entries:
                m = _FOLDER.match(entry.name)
                if not m or not entry.is_dir():
                    continue
                path = self.root / entry.name
                # a folder that is not a link is inside by construction; only links are resolved
                if confined and entry.is_symlink() and not resolves_inside(path, inside):
                    continue
                found.append((int(m.group(1)), path))
        self.folders = [p for _, p in sorted(found, key=lambda kp: kp[0])]
        self.is_native = (self.root / INDEX).exists()
        if not self.folders and not self.is_native:
            raise AircraftVerseError("no design_<k> folders and no index.parquet", file=str(self.root))

    def __len__(self) -> int:
        return len(self.folders)

    def __iter__(self):
        return (DesignFiles(p) for p in self.folders)

    def __getitem__(self, key) -> DesignFiles:
        name = key if isinstance(key, str) else f"design_{int(key)}"
        path = self.root / name
        if not path.is_dir():
            raise KeyError(f"no design folder {name!r} in {self.root}")
        return DesignFiles(path)

    @cached_property
    def index(self):
        """One row per design (pandas DataFrame)."""
        import pandas as pd

        if self.is_native:
            path = self.root / INDEX
            try:
                return pd.read_parquet(path)
            except Exception as err:  # pyarrow raises several types for a damaged file
                raise AircraftVerseError(f"cannot read the index ({type(err).__name__}: {_first_line(err)}); "
                                         "rebuild it with `aircraftverse build --resume`", file=str(path)) from None
        return scanned_index(self.folders, self.root.resolve(), self.confined)


#: bump when :func:`scan_folder`'s rows change, so that cached scans made by older code are not used
SCAN_VERSION = 2
#: the files a scan reads; a design is scanned again when one of them changes (size, mtime, inode)
_SCANNED_FILES = (TREE, LOW_LEVEL, "output.json", "trims.npy")
_STAMP = "_stamp"


def scan_cache_path(root: Path, confined: bool, kind: str = "scans", version: int = SCAN_VERSION) -> Path:
    """Where rows read from the design folders of ``root`` are cached (:func:`cached_folder_rows`)."""
    key = hashlib.sha256(f"{root}\0{int(confined)}\0{version}".encode()).hexdigest()[:24]
    return cache_folder() / kind / f"{key}.parquet"


def _stamp(folder: Path, files) -> int:
    """A fingerprint of some files of ``folder`` (size, mtime and inode of each; absent ones too)."""
    parts, base = [], os.fspath(folder)
    for name in files:
        try:
            st = os.stat(os.path.join(base, name))
            parts.append(f"{st.st_size}:{st.st_mtime_ns}:{st.st_ino}")
        except OSError:
            parts.append("-")
    return int.from_bytes(hashlib.blake2b("|".join(parts).encode(), digest_size=8).digest(), "little", signed=True)


def cached_folder_rows(folders: list[Path], read, files, cache: Path):
    """A DataFrame of ``read(folder)`` (a dict) for each design folder, reusing the rows of the cached table at
    ``cache`` whose ``files`` have not changed since (size, mtime, inode), and caching the result; a cache that
    cannot be read or written costs a fresh read, nothing else."""
    import io

    import pandas as pd

    from .._io import write_atomic

    old = None
    try:
        old = pd.read_parquet(cache)
        where = {(f, int(st)): i for i, (f, st) in enumerate(zip(old["folder"].tolist(), old[_STAMP].tolist()))}
    except Exception:  # no cache yet, or one that cannot be read: read everything
        where = {}
    hits, fresh = [], []  # (position in folders, row of the cache) and (position, row read now)
    for j, folder in enumerate(folders):
        stamp = _stamp(folder, files)
        i = where.get((folder.name, stamp))
        if i is None:
            fresh.append((j, {**read(folder), "folder": folder.name, _STAMP: stamp}))
        else:
            hits.append((j, i))
    parts = []
    if hits:
        parts.append(old.iloc[[i for _, i in hits]].set_axis([j for j, _ in hits]))
    if fresh:
        parts.append(pd.DataFrame([r for _, r in fresh], index=[j for j, _ in fresh]))
    frame = (pd.concat(parts) if len(parts) > 1 else parts[0] if parts else pd.DataFrame()).sort_index()
    frame = frame.reset_index(drop=True)
    if fresh or len(where) != len(folders):
        try:
            buf = io.BytesIO()
            frame.to_parquet(buf, index=False)
            cache.parent.mkdir(parents=True, exist_ok=True)
            write_atomic(cache, buf.getvalue())
        except (OSError, ValueError):  # a read-only cache folder: reading again next time is all it costs
            pass
    return frame.drop(columns=[_STAMP]) if _STAMP in frame else frame


def scanned_index(folders: list[Path], root: Path, confined: bool):
    """The index of an original-layout folder: :func:`scan_folder` of each design, cached between opens
    (:func:`cached_folder_rows`)."""
    return cached_folder_rows(folders, lambda folder: scan_folder(folder, root if confined else None),
                              _SCANNED_FILES, scan_cache_path(root, confined))


def _first_line(err: Exception) -> str:
    return (str(err).strip().splitlines() or [""])[0][:200]


def resolves_inside(path: Path, root: Path) -> bool:
    """Whether ``path`` exists and (symlinks followed) lies inside the resolved folder ``root``."""
    try:
        return path.resolve(strict=True).is_relative_to(root)
    except (OSError, RuntimeError):  # absent, or a symlink loop
        return False


def _status(out: dict, folder: Path, root: Path | None) -> str:
    """The status a build gives (``evaluate``): ``no_trim`` when no speed trimmed (``trims.npy`` all zero; without
    a readable one, when hover time, max speed and max distance are all zero), else ``ok``."""
    if not out:
        return STATUS_MISSING_OUTPUT
    trims = folder / "trims.npy"
    if root is None or resolves_inside(trims, root):
        try:
            array = np.load(trims, allow_pickle=False)
            if array.ndim == 2 and array.size:
                return STATUS_OK if np.any(array != 0) else STATUS_NO_TRIM
        except (OSError, ValueError, EOFError):
            pass
    return STATUS_OK if FlightMetrics.from_output(out).flies else STATUS_NO_TRIM


def scan_folder(folder: Path, root: Path | None = None) -> dict:
    """An index row read from a design folder's files (for datasets without ``index.parquet``).

    With ``root`` (resolved), a file that resolves outside it is read as absent.
    """
    folder = Path(folder)
    row: dict = {"folder": folder.name, "k": int(_FOLDER.match(folder.name).group(1))}

    def read_text(name: str) -> str:
        path = folder / name
        if root is not None and not resolves_inside(path, root):
            raise FileNotFoundError(name)
        return path.read_text()

    try:
        tree = json.loads(read_text(TREE))
        row["id"] = tree.get("name")
        row["hub_type"] = tree.get("hub", {}).get("node_type")
        row["n_batteries"] = 2 if "Dual" in tree.get("fuselageWithComponents", {}).get("node_type", "") else 1
    except (OSError, ValueError):
        row["id"] = folder.name
    try:
        low = json.loads(read_text(LOW_LEVEL))
        types = [c["component_type"] for c in low["components"]]
        row.update(n_propellers=types.count("Propeller"), n_wings=types.count("Wing"), n_components=len(types))
    except (OSError, ValueError, KeyError):
        pass
    try:
        out = json.loads(read_text("output.json"))
    except FileNotFoundError:
        out = {}
    except (OSError, ValueError) as err:  # truncated, empty, not UTF-8, an integer past Python's limit
        raise AircraftVerseError(f"damaged output.json ({type(err).__name__}: {_first_line(err)[:120]}); repair or "
                                 "remove it", file=str(folder / "output.json")) from None
    if not isinstance(out, dict):
        raise AircraftVerseError(f"output.json holds a JSON {type(out).__name__}, expected an object",
                                 file=str(folder / "output.json"))
    for key in OUTPUT_KEYS:
        try:
            row[key] = float(out[key]) if key in out else None
        except (TypeError, ValueError):
            raise AircraftVerseError(f"{key} is {str(out[key])[:40]!r}, expected a number",
                                     file=str(folder / "output.json")) from None
    row["status"] = _status(out, folder, root)
    row["split"] = split_of(row["id"])
    return row
