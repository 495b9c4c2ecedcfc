"""``aircraftverse tokenize``: write the raw 749-dim AircraftVerse tokens of designs (.npy / .npz)."""

from __future__ import annotations

import io
import json
import sys
import zipfile
from pathlib import Path

import numpy as np

from .._io import npy_bytes, write_atomic
from ..design.load import SEQ, TREE, natural_key, read_checked_tree
from ..errors import AircraftVerseError
from ._output import check_file

_DESIGN_FILES = (SEQ, TREE)
_ZIP_DATE = (1980, 1, 1, 0, 0, 0)  # fixed member time: the same input gives byte-identical archives


def _is_design(path: Path) -> bool:
    """True for a design file or a folder holding a sequence or tree."""
    return path.is_file() or any((path / n).is_file() for n in _DESIGN_FILES)


def _npy_bytes(a: np.ndarray) -> bytes:
    """The ``.npy`` file bytes of an array (C order)."""
    return npy_bytes(np.ascontiguousarray(a))


def _npz_bytes(arrays: dict) -> bytes:
    """A compressed ``.npz`` archive of ``{name: array}`` with fixed member times."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for name, a in arrays.items():
            info = zipfile.ZipInfo(f"{name}.npy", date_time=_ZIP_DATE)
            info.compress_type = zipfile.ZIP_DEFLATED
            zf.writestr(info, _npy_bytes(a))
    return buf.getvalue()


def _npy_header(fh) -> tuple:
    """(shape, dtype) of an open ``.npy`` stream; raises ValueError when it is not one."""
    version = np.lib.format.read_magic(fh)
    if version == (1, 0):
        shape, _fortran, dtype = np.lib.format.read_array_header_1_0(fh)
    else:
        shape, _fortran, dtype = np.lib.format.read_array_header_2_0(fh)
    return shape, dtype


def _is_ours(path: Path, dim: int) -> bool:
    """True when ``path`` is an earlier output of this command (float32 (L, dim) token arrays)."""
    def ok(fh) -> bool:
        shape, dtype = _npy_header(fh)
        return dtype == np.float32 and len(shape) == 2 and shape[1] == dim

    try:
        if path.suffix == ".npz":
            with zipfile.ZipFile(path) as zf:
                names = zf.namelist()
                return bool(names) and all(n.endswith(".npy") and ok(zf.open(n)) for n in names)
        with path.open("rb") as fh:
            return ok(fh)
    except (OSError, ValueError, zipfile.BadZipFile, EOFError):
        return False


def _encode(tok, path: Path):
    """The raw tokens of one design file or folder (its sequence, else its tree), validated first as every command
    validates a design (unless unknown keys and values are to be ignored: then only numbers must be finite)."""
    if path.is_dir():
        path = next((path / n for n in _DESIGN_FILES if (path / n).is_file()), path)
    tokens = tok.encode_file(path)  # first: its messages name the entry of an unknown key or value
    if tok.unknown == "error":
        read_checked_tree(path, tok.catalog)
    return tokens


def _cmd_tokenize(args) -> int:
    from ..learn.tokenizer import Tokenizer

    src, out = Path(args.design), Path(args.out)
    if not src.exists():
        raise AircraftVerseError("no such file or folder", file=str(src))
    tok = Tokenizer(unknown=args.unknown)
    single = _is_design(src)
    folders = [] if single else sorted((p for p in src.iterdir() if p.is_dir() and _is_design(p)), key=natural_key)
    if not single and not folders:
        raise AircraftVerseError(f"no design ({' or '.join(_DESIGN_FILES)}) or design folder found", file=str(src))
    want = ".npy" if single else ".npz"
    if out.suffix != want:
        kind = "one design" if single else "a folder of design folders"
        raise AircraftVerseError(f"the output of {kind} is a {want} file; name it e.g. tokens{want}", file=str(out))
    check_file(out, want[1:], force=args.force)
    if out.exists() and not args.force and not _is_ours(out, tok.dim):
        raise AircraftVerseError(
            f"--out: file exists and is not a {want} token file written by this command (float32 arrays of "
            f"{tok.dim} columns); nothing was changed. Choose another name, or add --force to replace it",
            file=str(out))
    if single:
        X = _encode(tok, src)
        write_atomic(out, _npy_bytes(X))
        print(json.dumps({"out": str(out), "designs": 1, "tokens": int(X.shape[0]), "dim": tok.dim}))
        return 0
    arrays, failed = {}, 0
    for folder in folders:
        try:
            arrays[folder.name] = _encode(tok, folder)
        except AircraftVerseError as err:
            print(f"error: {err}", file=sys.stderr)
            failed += 1
    if failed:
        raise AircraftVerseError(f"{failed} of {len(folders)} designs could not be tokenized; nothing written "
                                 "(--unknown ignore zeroes unknown keys and values)", file=str(src))
    write_atomic(out, _npz_bytes(arrays))
    print(json.dumps({"out": str(out), "designs": len(arrays),
                      "tokens": int(sum(a.shape[0] for a in arrays.values())), "dim": tok.dim}))
    return 0


def register(subparsers) -> None:
    """Add the ``tokenize`` subcommand."""
    p = subparsers.add_parser(
        "tokenize",
        help="write the raw 749-dim AircraftVerse tokens of a design (.npy) or of a folder of designs (.npz)",
        description="Encode design_seq.json (else design_tree.json) as the AircraftVerse token matrix "
                    "X (L-2, 749) float32 (the AircraftVerse 749-dim encoding). "
                    "DESIGN is a sequence or tree file or a design folder "
                    "(-> .npy), or a folder of design folders (-> one .npz, one array per folder name).",
    )
    p.add_argument("design", metavar="DESIGN", help="design_seq.json, design folder, or folder of design folders")
    p.add_argument("--out", required=True, metavar="FILE",
                   help="output .npy (one design) or .npz (a folder of designs)")
    p.add_argument("--unknown", choices=("error", "ignore"), default="error",
                   help="error (default): a design must pass `validate` (grammar, ranges, catalog); ignore: "
                        "tokenize designs this catalog or grammar does not know, unknown keys and values left zero "
                        "(numbers must still be finite)")
    p.add_argument("--force", action="store_true",
                   help="replace an existing output file that this command did not write")
    p.set_defaults(func=_cmd_tokenize)
