"""Design files on disk: paths resolved and confined to the dataset folder, and a cheap check of each file."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np

from ..design.load import DESIGN_FOLDER
from ..pipeline.dataset import resolves_inside
from ..pipeline.record import DESIGN_FILES

FileStatus = Literal["ok", "missing", "damaged"]

#: media types of the eight design files
MEDIA_TYPES = {
    "design_tree.json": "application/json", "design_seq.json": "application/json",
    "design_low_level.json": "application/json", "output.json": "application/json",
    "Geom.stp": "model/step", "cadfile.stl": "model/stl",
    "pointCloud.npy": "application/octet-stream", "trims.npy": "application/octet-stream",
}


@dataclass(frozen=True)
class FileEntry:
    """One of the eight files of a design: its size [bytes] and whether it is there and readable."""

    name: str
    status: FileStatus
    size: int | None = None
    reason: str = ""


def without_root(message: str, root: Path) -> str:
    """An error message with the dataset folder's absolute path taken out (pages show paths relative to it)."""
    return message.replace(f"{root}/", "").replace(str(root), ".")


def confined(root: Path, *parts: str) -> Path | None:
    """``root/parts...`` resolved (symlinks followed) if it stays inside ``root``, else None.

    ``root`` must itself be resolved. Every part must be one plain path component (no separator,
    no ``.`` or ``..``); anything else, and any path that resolves outside ``root``, gives None.
    """
    for part in parts:
        if not part or part in (".", "..") or "/" in part or "\\" in part or "\x00" in part:
            return None
    path = root.joinpath(*parts)
    return path.resolve() if resolves_inside(path, root) else None


def design_file(root: Path, folder: str | None, name: str) -> Path | None:
    """The path of one of the eight design files of ``folder`` (a regular file inside ``root``), or None."""
    if folder is None or name not in DESIGN_FILES or not DESIGN_FOLDER.fullmatch(folder):
        return None
    base = confined(root, folder)
    if base is None or not base.is_dir():
        return None
    path = confined(root, folder, name)
    return path if path is not None and path.is_file() else None


def _check_json(path: Path) -> str:
    json.loads(path.read_bytes())
    return ""


def _check_npy(path: Path, columns: int | None) -> str:
    with path.open("rb") as fh:
        version = np.lib.format.read_magic(fh)
        if version == (1, 0):
            shape, _, dtype = np.lib.format.read_array_header_1_0(fh)
        elif version == (2, 0):
            shape, _, dtype = np.lib.format.read_array_header_2_0(fh)
        else:
            return f"unsupported .npy version {version}"
        offset = fh.tell()
    if dtype.hasobject:
        return "holds Python objects"
    if len(shape) != 2 or (columns is not None and shape[1] != columns):
        return f"shape {shape}, expected (n, {columns or 3})"
    if offset + int(np.prod(shape)) * dtype.itemsize > path.stat().st_size:
        return "truncated"
    return ""


def stl_triangles(path: Path) -> int | None:
    """Triangles of a binary STL whose size matches its count (None for ASCII or a damaged file)."""
    size = path.stat().st_size
    with path.open("rb") as fh:
        head = fh.read(84)
    if len(head) < 84:
        return None
    n = int.from_bytes(head[80:84], "little")
    return n if size == 84 + 50 * n else None


def _check_stl(path: Path) -> str:
    if stl_triangles(path) is not None:
        return ""
    with path.open("rb") as fh:
        head = fh.read(512)
    if head.lstrip().startswith(b"solid") and b"facet" in head:
        return ""
    return "neither a binary STL of consistent size nor an ASCII STL"


def _check_step(path: Path) -> str:
    with path.open("rb") as fh:
        head = fh.read(64)
    return "" if head.lstrip().startswith(b"ISO-10303-21") else "not a STEP (ISO-10303-21) file"


_CHECKS = {
    "design_tree.json": _check_json, "design_seq.json": _check_json, "design_low_level.json": _check_json,
    "output.json": _check_json, "cadfile.stl": _check_stl, "Geom.stp": _check_step,
    "pointCloud.npy": lambda p: _check_npy(p, 3), "trims.npy": lambda p: _check_npy(p, None),
}


def check_file(root: Path, folder: str | None, name: str, *, deep: bool = True) -> FileEntry:
    """The state of one design file; ``deep`` also reads enough of it to see that it is not damaged."""
    path = design_file(root, folder, name)
    if path is None:
        return FileEntry(name, "missing")
    try:
        size = path.stat().st_size
        problem = _CHECKS[name](path) if deep else ""
    except (OSError, ValueError, UnicodeDecodeError) as err:
        return FileEntry(name, "damaged", reason=f"cannot be read ({type(err).__name__}: "
                                                 f"{without_root(str(err), root)[:120]})")
    if problem:
        return FileEntry(name, "damaged", size, problem)
    return FileEntry(name, "ok", size)
