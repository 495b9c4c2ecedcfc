"""``Dataset``: open a dataset folder — this project's or the original AircraftVerse layout — lazily."""

from __future__ import annotations

import json
from functools import cached_property
from pathlib import Path

import numpy as np

from ..errors import AircraftVerseError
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
        self.folders = sorted((p for p in self.root.iterdir() if p.is_dir() and _FOLDER.match(p.name)
                               and (not confined or resolves_inside(p, inside))),
                              key=lambda p: int(_FOLDER.match(p.name).group(1)))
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
        return pd.DataFrame([scan_folder(p, self.root.resolve() if self.confined else None) for p in self.folders])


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
    flies = any(float(out.get(key) or 0.0) != 0.0 for key in ("Hover_Time", "Max_Speed", "Max_Distance"))
    return STATUS_OK if flies else STATUS_NO_TRIM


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
