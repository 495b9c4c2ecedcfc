"""Output paths of the CLI, checked before any work: nothing a command did not write is ever overwritten.

Every command that writes calls :func:`check_folder` or :func:`check_file` on each output path
before it reads its input, so that a bad path fails at once and leaves nothing behind. A folder
may hold only what the command itself writes (its earlier output) unless ``--force`` is given,
and then only the command's own files in it are replaced. A file is replaced only when it is
provably the command's earlier output — pictures and Parquet tables carry the writing command's
mark (:func:`aircraftverse._io.writer_mark`: a PNG text chunk, the SVG/PDF creator, a JPEG comment,
Parquet key-value metadata), JSON design files must parse as the kind the command writes — or with
``--force``; an output path that is one of the command's inputs is refused even then
(:func:`check_not_input`).
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable, Collection
from pathlib import Path

from ..errors import AircraftVerseError

#: image formats the picture-writing commands can write, by file suffix → (matplotlib format, signature)
IMAGE_FORMATS = {".png": ("png", b"\x89PNG\r\n\x1a\n"), ".jpg": ("jpeg", b"\xff\xd8\xff"),
                 ".jpeg": ("jpeg", b"\xff\xd8\xff"), ".svg": ("svg", b""), ".pdf": ("pdf", b"%PDF")}


def _nearest_existing(path: Path) -> Path:
    p = path.absolute()
    while not p.exists() and not p.is_symlink() and p != p.parent:
        p = p.parent
    return p


def check_creatable(path, option: str) -> None:
    """Check that ``path`` (which need not exist) can be created: its nearest existing ancestor is a
    writable folder."""
    path = Path(path)
    base = _nearest_existing(path if path.is_dir() else path.parent)
    if not base.is_dir():
        raise AircraftVerseError(f"{option}: cannot create {path}: {base} is a file, not a folder", file=str(path))
    try:
        fd, probe = tempfile.mkstemp(dir=base, prefix=".aircraftverse-write-test.")
        os.close(fd)
        os.unlink(probe)
    except OSError as err:
        raise AircraftVerseError(f"{option}: cannot write in {base}: {err.strerror}", file=str(path)) from None


def _is_temporary(name: str) -> bool:
    return name.startswith(".") and (".tmp" in name or ".old-" in name)


def check_folder(path, own: Collection[str] | Callable[[Path], bool], *, force: bool | None = None,
                 option: str = "--out") -> Path:
    """Check an output folder: absent (creatable), empty, or holding only what this command writes.

    ``own`` is the set of names the command writes (or a predicate on an entry). Anything else in
    an existing folder is refused unless ``force``; a path that is a file is always refused.
    ``force`` None: the command has no ``--force`` (its message does not suggest one).
    """
    path = Path(path)
    if path.exists() or path.is_symlink():
        if not path.is_dir():
            raise AircraftVerseError(f"{option}: exists and is not a folder (a folder is written here)", file=str(path))
        is_own = own if callable(own) else (lambda p: p.name in own)
        foreign = sorted(p.name for p in path.iterdir() if not _is_temporary(p.name) and not is_own(p))
        if foreign and not force:
            shown = ", ".join(foreign[:3]) + (f" and {len(foreign) - 3} more" if len(foreign) > 3 else "")
            hint = ("Choose a new or empty folder" if force is None else
                    "Choose a new or empty folder, or add --force to replace only this command's files")
            raise AircraftVerseError(f"{option}: folder holds files this command did not write ({shown}); nothing "
                                     f"was changed. {hint}", file=str(path))
    check_creatable(path, option)
    return path


#: the Parquet key-value metadata key of the writer mark
PARQUET_MARK_KEY = b"aircraftverse"


def _has_writer_mark(path: Path, kind: str) -> bool:
    """Whether a picture or Parquet file carries this command's writer mark."""
    from .._io import writer_mark

    mark = writer_mark().encode()
    if kind == "parquet":
        try:
            import pyarrow.parquet as pq

            meta = pq.read_metadata(path).metadata or {}
        except Exception:  # not a Parquet file pyarrow can read
            return False
        return meta.get(PARQUET_MARK_KEY) == mark
    try:
        size = path.stat().st_size
        with path.open("rb") as f:
            head = f.read(8192)
            f.seek(max(0, size - 8192))
            tail = f.read()
    except OSError:
        return False
    if kind == "png":
        return b"tEXtSoftware\x00" + mark in head
    return mark in head or mark in tail


def _looks_like(path: Path, kind: str) -> bool:
    if kind in ("png", "jpg", "jpeg", "svg", "pdf", "parquet"):
        return _looks_like_format(path, kind) and _has_writer_mark(path, kind)
    return _looks_like_format(path, kind)


def _looks_like_format(path: Path, kind: str) -> bool:
    if kind == "json":
        try:
            json.loads(path.read_text(encoding="utf-8"))
            return True
        except (ValueError, OSError):
            return False
    try:
        with path.open("rb") as f:
            head = f.read(4096)
    except OSError:
        return False
    if kind == "npy":
        return head.startswith(b"\x93NUMPY")
    if kind == "npz":
        return head.startswith(b"PK\x03\x04")
    if kind == "parquet":
        return head.startswith(b"PAR1")
    if kind == "csv":
        return head[:6] == b"design"
    if kind == "svg":
        return b"<svg" in head or head.startswith(b"<?xml")
    signature = IMAGE_FORMATS.get(f".{kind}", (None, None))[1]
    return bool(signature) and head.startswith(signature)


def check_not_input(path, inputs, option: str = "--out") -> None:
    """Refuse an output path that is one of the command's input files (even with ``--force``)."""
    path = Path(path)
    for item in inputs:
        item = Path(item)
        try:
            same = path.exists() and item.exists() and path.samefile(item)
        except OSError:
            same = False
        if same or path.absolute() == item.absolute():
            raise AircraftVerseError(f"{option}: is the input file {item}; nothing was changed. Write the output "
                                     "to another name", file=str(path))


def check_file(path, kind: str, *, force: bool = False, option: str = "--out", own=None) -> Path:
    """Check an output file path: absent (creatable), or an earlier output of the same ``kind``
    (``png``, ``jpg``, ``svg``, ``pdf``, ``json``, ``npy``, ``npz``, ``csv``, ``parquet``; pictures and
    Parquet files must carry this command's writer mark) or one that ``own(path)`` accepts; else
    refused unless ``force``. A folder at ``path`` is always refused."""
    path = Path(path)
    if path.is_dir():
        raise AircraftVerseError(f"{option}: is a folder, expected a file name", file=str(path))
    is_own = own if own is not None else (lambda p: _looks_like(p, kind.lstrip(".")))
    if path.exists() and not force and not is_own(path):
        raise AircraftVerseError(
            f"{option}: file exists and is not a {kind} file written by this command; nothing was changed. "
            "Choose another name, or add --force to replace it", file=str(path))
    check_creatable(path, option)
    return path


def image_format(path, option: str = "--out") -> str:
    """The matplotlib format for an image path by its suffix; other suffixes are a user error."""
    suffix = Path(path).suffix.lower()
    if suffix not in IMAGE_FORMATS:
        raise AircraftVerseError(f"{option}: expected a picture file name ending in "
                                 f"{', '.join(sorted(IMAGE_FORMATS))}, got {suffix or 'no suffix'}", file=str(path))
    return IMAGE_FORMATS[suffix][0]


def check_image(path, *, force: bool = False, option: str = "--out") -> str:
    """Check a picture output path (suffix and existing file); return its matplotlib format."""
    fmt = image_format(path, option)
    check_file(path, Path(path).suffix.lower().lstrip("."), force=force, option=option)
    return fmt
