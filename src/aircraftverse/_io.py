"""Small file helpers used at the edges: atomic writes so that no half-written file or folder is ever left."""

from __future__ import annotations

import json
import os
import shutil
import tempfile
import uuid
from collections.abc import Mapping
from pathlib import Path

from .errors import AircraftVerseError


def default_workers() -> int:
    """Worker processes by default: one per CPU core."""
    return max(1, os.cpu_count() or 1)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def default_mode(folder: bool = False) -> int:
    """Permission bits a new file (or folder) gets from the process umask, as ``open`` would give."""
    return (0o777 if folder else 0o666) & ~_umask()


def write_atomic(path, data: bytes | str, *, fsync: bool = False) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder and a rename.

    The file gets the permission bits of the umask (``mkstemp`` alone would give 0600).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    mode = "wb" if isinstance(data, bytes) else "w"
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.fchmod(fd, default_mode())
        with os.fdopen(fd, mode, **({} if mode == "wb" else {"encoding": "utf-8", "newline": ""})) as f:
            f.write(data)
            if fsync:
                f.flush()
                os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def fsync_dir(path: Path) -> None:
    """Flush a folder's entries to disk (best effort)."""
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def write_folder(folder, files: Mapping[str, bytes | str], *, replace: bool = False, fsync: bool = False) -> Path:
    """Write ``files`` (name → content) into ``folder`` so that no reader sees a half-written set.

    A new folder is written under a temporary name and renamed when complete. An existing folder
    is swapped whole for the new one with ``replace`` (for folders this project owns, e.g. a dataset's
    ``design_<k>``); otherwise only the named files in it are replaced, each atomically, and every
    other file in it is left alone.
    """
    folder = Path(folder)
    folder.parent.mkdir(parents=True, exist_ok=True)
    if folder.is_dir() and not replace:
        for name, data in files.items():
            write_atomic(folder / name, data, fsync=fsync)
        return folder
    tmp = folder.parent / f".{folder.name}.tmp-{uuid.uuid4().hex[:8]}"
    tmp.mkdir()
    try:
        os.chmod(tmp, default_mode(folder=True))
        for name, data in files.items():
            write_atomic(tmp / name, data, fsync=fsync)
        if folder.exists():
            trash = folder.parent / f".{folder.name}.old-{uuid.uuid4().hex[:8]}"
            os.replace(folder, trash)
            shutil.rmtree(trash, ignore_errors=True)
        os.replace(tmp, folder)
        if fsync:
            fsync_dir(folder.parent)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return folder


def npy_bytes(array) -> bytes:
    """The ``.npy`` file bytes of an array (``numpy.save``, no pickled objects)."""
    import io

    import numpy as np

    buf = io.BytesIO()
    np.save(buf, array, allow_pickle=False)
    return buf.getvalue()


#: who writes the files of this process: "aircraftverse" and, run from the command line, the command
#: ("aircraftverse render"); pictures and tables carry it, so that a command replaces a file only when
#: it is provably its own earlier output (:func:`writer_mark`, :func:`set_writer`)
_WRITER = ["aircraftverse"]


def set_writer(command: str | None) -> None:
    """Name the command that writes this process's files (``None``: the library)."""
    _WRITER[0] = "aircraftverse" if not command else f"aircraftverse {command}"


def writer_mark() -> str:
    """The mark the files written now carry, e.g. ``aircraftverse render``."""
    return _WRITER[0]


def _figure_metadata(fmt: str) -> dict:
    mark = writer_mark()
    if fmt == "png":
        return {"metadata": {"Software": mark}}
    if fmt in ("svg", "pdf"):
        return {"metadata": {"Creator": mark}}
    if fmt in ("jpeg", "jpg"):
        return {"pil_kwargs": {"comment": mark.encode()}}
    return {}


def figure_bytes(fig, fmt: str = "png", dpi: int | None = 90) -> bytes:
    """The bytes of a matplotlib figure in a format (``png``, ``jpeg``, ``svg``, ``pdf``), marked with
    :func:`writer_mark` (PNG text chunk, SVG/PDF creator, JPEG comment); the figure is closed."""
    import io

    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, **({} if dpi is None else {"dpi": dpi}), **_figure_metadata(fmt))
    plt.close(fig)
    return buf.getvalue()


def read_json(path):
    """Read a JSON file; a missing file or malformed JSON raises :class:`AircraftVerseError`."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise AircraftVerseError("file not found", file=str(path)) from None
    except IsADirectoryError:
        raise AircraftVerseError("is a folder, expected a JSON file", file=str(path)) from None
    except UnicodeDecodeError as err:
        raise AircraftVerseError(f"not UTF-8 text ({err.reason})", file=str(path)) from None
    except OSError as err:
        raise AircraftVerseError(f"cannot read: {err.strerror}", file=str(path)) from None
    return parse_json_text(text, file=str(path))


def parse_json_text(text: str, file: str | None = None):
    """Parse JSON text, turning a syntax error into :class:`AircraftVerseError` with line and column."""
    try:
        return json.loads(text)
    except json.JSONDecodeError as err:
        raise AircraftVerseError(
            f"malformed JSON: {err.msg}", file=file, path=f"line {err.lineno} column {err.colno}"
        ) from None
    except RecursionError:
        raise AircraftVerseError("JSON nested too deeply", file=file) from None
    except ValueError as err:  # e.g. an integer of more than 4,300 digits (Python's conversion limit)
        raise AircraftVerseError(f"malformed JSON: {str(err).split(';')[0]}", file=file) from None
