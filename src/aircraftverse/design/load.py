"""Read a design from whatever a user has: a design folder, a tree, a sequence or a netlist JSON.

One loader for every command (``validate``, ``convert``, ``cad``, ``render``, ``fly``,
``evaluate``): :func:`read_tree` wants the symbolic tree, :func:`read_netlist` the low-level
netlist (compiled from the tree when the input has none). Errors are
:class:`~aircraftverse.errors.AircraftVerseError` subclasses naming the file.
"""

from __future__ import annotations

import re
from pathlib import Path

from .._io import read_json
from ..errors import AircraftVerseError, NetlistError

__all__ = ["TREE", "SEQ", "SEQ_BF", "LOW_LEVEL", "DESIGN_FOLDER",
           "read_tree", "read_checked_tree", "read_netlist", "read_checked_netlist", "design_paths", "natural_key"]

TREE, SEQ, SEQ_BF, LOW_LEVEL = "design_tree.json", "design_seq.json", "design_seq_bf.json", "design_low_level.json"


def design_files(tree, netlist) -> dict[str, bytes]:
    """The three design files of a design folder, ``{TREE, SEQ, LOW_LEVEL: bytes}``: tree, sequence, netlist."""
    from .sequence import dumps_sequence
    from .tree_io import dumps_tree

    return {TREE: dumps_tree(tree).encode(), SEQ: dumps_sequence(tree).encode(), LOW_LEVEL: netlist.dumps().encode()}
#: the name of a dataset's design folder, ``design_<k>`` (group 1 is k)
DESIGN_FOLDER = re.compile(r"design_(\d+)$")


def _is_netlist(obj) -> bool:
    return isinstance(obj, dict) and "components" in obj and "connections" in obj


def read_tree(path, breadth_first: bool = False):
    """The :class:`~aircraftverse.design.nodes.DesignTree` of a tree JSON, a sequence JSON (a list)
    or a design folder (``design_tree.json``, else ``design_seq.json``, else ``design_seq_bf.json``;
    the breadth-first sequence first with ``breadth_first``)."""
    from .sequence import from_sequence
    from .tree_io import tree_from_dict

    path = Path(path)
    if path.is_dir():
        for name in (TREE, SEQ_BF, SEQ) if breadth_first else (TREE, SEQ, SEQ_BF):
            if (path / name).is_file():
                return read_tree(path / name, name == SEQ_BF)
        raise AircraftVerseError(f"folder has none of {TREE}, {SEQ}, {SEQ_BF}", file=str(path))
    data = read_json(path)
    try:
        if isinstance(data, list):
            return from_sequence(data, breadth_first=breadth_first or path.name == SEQ_BF, file=str(path))
        if _is_netlist(data):
            raise AircraftVerseError("this is a low-level netlist; a design tree or sequence is needed here",
                                     file=str(path))
        return tree_from_dict(data)
    except AircraftVerseError as err:
        raise err.with_file(path)


def read_netlist(path):
    """The :class:`~aircraftverse.design.netlist.Netlist` of a design folder (``design_low_level.json``
    preferred, else its tree or sequence, compiled) or of a netlist, tree or sequence JSON file."""
    from .compile import compile_netlist
    from .netlist import Netlist

    path = Path(path)
    if path.is_dir():
        if (path / LOW_LEVEL).is_file():
            return read_netlist(path / LOW_LEVEL)
        if not any((path / n).is_file() for n in (TREE, SEQ, SEQ_BF)):
            raise AircraftVerseError(f"folder has none of {LOW_LEVEL}, {TREE}, {SEQ}", file=str(path))
        return compile_netlist(read_tree(path))
    obj = read_json(path)
    if _is_netlist(obj):
        try:
            return Netlist.from_dict(obj, file=str(path))
        except AircraftVerseError as err:
            raise err.with_file(path)
        except (KeyError, TypeError, ValueError) as err:
            raise NetlistError(f"not a valid netlist: {err}", file=str(path)) from None
    try:
        return compile_netlist(read_tree(path))
    except AircraftVerseError as err:
        raise err.with_file(path)


def tree_source(path, breadth_first: bool = False) -> Path:
    """The file :func:`read_tree` reads for ``path`` (a design folder's tree or sequence file, else ``path``)."""
    path = Path(path)
    if path.is_dir():
        for name in (TREE, SEQ_BF, SEQ) if breadth_first else (TREE, SEQ, SEQ_BF):
            if (path / name).is_file():
                return path / name
    return path


def read_checked_tree(path, catalog=None, breadth_first: bool = False):
    """:func:`read_tree`, validated by the grammar's ranges and rules and (unless ``catalog`` is False) the
    catalog's component names: every command that reads a design accepts and refuses the same files.
    Problems raise :class:`~aircraftverse.errors.DesignValidationError` naming the file read."""
    from .validate import check

    tree = read_tree(path, breadth_first)
    check(tree, catalog, file=str(tree_source(path, breadth_first)))
    return tree


def read_checked_netlist(path, catalog=None):
    """:func:`read_netlist`, after validating the design: its tree (when the input has one) by
    :func:`read_checked_tree`, and the netlist's component names and parameter values; problems raise
    :class:`~aircraftverse.errors.DesignValidationError` naming the file."""
    from ..catalog import Catalog
    from ..errors import DesignValidationError

    from .compile import compile_netlist

    catalog = catalog or Catalog.load()
    path = Path(path)
    tree_file = path
    if path.is_dir():
        tree_file = next((path / n for n in (TREE, SEQ, SEQ_BF) if (path / n).is_file()), None)
    tree = None
    if tree_file is not None and not (tree_file.is_file() and _is_netlist(read_json(tree_file))):
        tree = read_checked_tree(tree_file, catalog)
    if tree is None or (path.is_dir() and (path / LOW_LEVEL).is_file()):
        netlist = read_netlist(path)
    else:  # compile the tree already read and checked (read_netlist would read it again)
        try:
            netlist = compile_netlist(tree)
        except AircraftVerseError as err:
            raise err if path.is_dir() else err.with_file(path)
    problems = netlist.check(catalog)
    if problems:
        source = path / LOW_LEVEL if path.is_dir() and (path / LOW_LEVEL).is_file() else path
        raise DesignValidationError(problems, file=str(source))
    return netlist


def natural_key(path: Path):
    """Sort key that puts design_2 before design_10 (every run of digits compares as a number)."""
    parts = re.split(r"(\d+)", Path(path).name)
    return tuple(int(p) if i % 2 else p for i, p in enumerate(parts))


def design_paths(path) -> list[Path]:
    """The design inputs behind one path: the file or design folder itself, or each design folder in it."""
    path = Path(path)
    names = (TREE, SEQ, SEQ_BF)
    if path.is_dir() and not any((path / n).is_file() for n in names):
        inner = sorted((p for p in path.iterdir() if p.is_dir() and any((p / n).is_file() for n in names)),
                       key=natural_key)
        if inner:
            return inner
    return [path]
