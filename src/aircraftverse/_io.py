"""Small file helpers used at the edges: atomic writes so that no half-written file is ever left."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

from .errors import AircraftVerseError


def write_atomic(path, data: bytes | str) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder and a rename."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    mode = "wb" if isinstance(data, bytes) else "w"
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, mode, **({} if mode == "wb" else {"encoding": "utf-8", "newline": ""})) as f:
            f.write(data)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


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
