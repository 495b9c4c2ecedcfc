"""``aircraftverse validate`` and ``aircraftverse convert``: check and translate design files."""

from __future__ import annotations

import sys
from pathlib import Path

from ..errors import AircraftVerseError
from ..design import (
    compile_netlist,
    dumps_sequence,
    dumps_tree,
    validate,
)
from .._io import write_atomic
from ._output import check_file, check_folder, check_not_input
from ..design.load import LOW_LEVEL, SEQ, SEQ_BF, TREE, design_paths, natural_key, read_checked_tree, read_tree

CONVERSIONS = {
    # name: (input file name in a design folder, output file name)
    "tree2seq": (TREE, SEQ),
    "seq2tree": (SEQ, TREE),
    "tree2lowlevel": (TREE, LOW_LEVEL),
}


def _cmd_validate(args) -> int:
    status = 0
    from ..catalog import Catalog

    catalog = Catalog.load()
    for arg in args.files:
        for target in design_paths(arg):
            file = str(target)
            try:
                tree = read_tree(file, args.bf)
            except AircraftVerseError as err:
                print(f"error: {err}", file=sys.stderr)
                status = 2
                continue
            problems = validate(tree, catalog)
            for p in problems:
                print(f"{file}: {p}")
            if problems:
                status = max(status, 1)
            elif not args.quiet:
                print(f"{file}: ok")
    return status


def _converted(kind: str, src: Path, breadth_first: bool, catalog) -> str:
    """The converted text of one design file (nothing written)."""
    tree = read_checked_tree(src, catalog, breadth_first if kind == "seq2tree" else False)
    if kind == "tree2seq":
        text = dumps_sequence(tree, breadth_first)
    elif kind == "seq2tree":
        text = dumps_tree(tree)
    else:
        try:
            text = compile_netlist(tree, catalog).dumps()
        except AircraftVerseError as err:
            raise err.with_file(src)
    return text


def _design_folders(root: Path, input_name: str) -> list[Path]:
    if (root / input_name).is_file():
        return [root]
    return sorted((p for p in root.iterdir() if (p / input_name).is_file()), key=natural_key)


def _is_design_json(output_name: str):
    """A predicate: the file is a design document of the kind ``output_name`` names (what convert writes)."""
    import json

    def own(path: Path) -> bool:
        try:
            doc = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return False
        if output_name in (SEQ, SEQ_BF):
            return isinstance(doc, list) and bool(doc) and isinstance(doc[0], dict) and "generator_version" in doc[0]
        if output_name == TREE:
            return isinstance(doc, dict) and {"generator_version", "hub"} <= doc.keys()
        return isinstance(doc, dict) and {"components", "connections"} <= doc.keys()

    return own


def _cmd_convert(args) -> int:
    from ..catalog import Catalog

    src, dst = Path(args.input), Path(args.output)
    input_name, output_name = CONVERSIONS[args.kind]
    if args.bf:
        input_name = SEQ_BF if args.kind == "seq2tree" else input_name
        output_name = SEQ_BF if args.kind == "tree2seq" else output_name
    if not src.exists():
        raise AircraftVerseError("no such file or folder", file=str(src))
    own = _is_design_json(output_name)
    if not src.is_dir():
        check_not_input(dst, [src], option="OUT")
        targets = [(src, check_file(dst, "json", force=args.force, option="OUT", own=own))]
    else:
        folders = _design_folders(src, input_name)
        if not folders:
            raise AircraftVerseError(f"no design folder with {input_name} found", file=str(src))
        if folders == [src]:  # one design folder: OUT is a file name (*.json) or a folder for output_name
            out = dst if dst.suffix.lower() == ".json" else dst / output_name
            targets = [(src / input_name, out)]
        else:
            names = {f.name for f in folders}
            check_folder(dst, lambda p: p.is_dir() and p.name in names, force=args.force, option="OUT")
            targets = [(f / input_name, dst / f.name / output_name) for f in folders]
        for inp, out in targets:
            check_not_input(out, [inp], option="OUT")
            check_file(out, "json", force=args.force, option="OUT", own=own)
    catalog = Catalog.load()
    # all or nothing: every design is converted before anything is written; the first bad one is the
    # command's one-line error (with how many others are bad)
    texts, errors = [], []
    for inp, _ in targets:
        try:
            texts.append(_converted(args.kind, inp, args.bf, catalog))
        except AircraftVerseError as err:
            errors.append(err)
    if errors:
        if len(targets) > 1:
            others = f" ({len(errors) - 1} other designs are bad too)" if len(errors) > 1 else ""
            errors[0].message += f"; nothing was written{others}"
            errors[0].args = (str(errors[0]),)
        raise errors[0]
    for (_, out), text in zip(targets, texts):
        write_atomic(out, text)
    if len(targets) > 1:
        print(f"converted {len(targets)} designs", file=sys.stderr)
    return 0


def register(sub) -> None:
    """Add the ``validate`` and ``convert`` subcommands."""
    p = sub.add_parser("validate", help="check design trees or sequences (exit 1 if any problem)",
                       description="Check designs against the grammar, the catalog and the parameter ranges; one "
                                   "line per problem, exit 1 if any problem, 2 if a file cannot be read.")
    p.add_argument("files", nargs="+", metavar="FILE",
                   help="design_tree.json, design_seq.json, a design folder or a folder of design folders")
    p.add_argument("--bf", action="store_true", help="sequences are breadth-first")
    p.add_argument("-q", "--quiet", action="store_true", help="print problems only")
    p.set_defaults(func=_cmd_validate)

    p = sub.add_parser("convert", help="translate between tree, sequence and low-level netlist",
                       description="Translate a design between its representations: tree2seq (design_tree.json → "
                                   "design_seq.json), seq2tree, tree2lowlevel (→ design_low_level.json).")
    p.add_argument("kind", choices=sorted(CONVERSIONS), help="which translation: " + ", ".join(sorted(CONVERSIONS)))
    p.add_argument("input", metavar="IN", help="input file, design folder, or folder of design folders")
    p.add_argument("output", metavar="OUT", help="output file (*.json), or a folder when IN is a folder")
    p.add_argument("--bf", action="store_true", help="read/write the breadth-first sequence (design_seq_bf.json)")
    p.add_argument("--force", action="store_true", help="replace existing files that are not JSON, or write into "
                                                        "a folder that holds other files")
    p.set_defaults(func=_cmd_convert)
