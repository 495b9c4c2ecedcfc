"""``aircraftverse generate``: draw designs with the AircraftVerse generator and write their files.

Each design ``k`` goes to ``DIR/design_k/`` with ``design_tree.json``, ``design_seq.json`` and
``design_low_level.json``. A folder is written under a temporary name and renamed when complete,
so an interrupted run never leaves a partial folder; a rerun with the same options skips the
folders that are already complete (design ``k`` depends on ``(seed, k)`` only, so the result is
the same as an uninterrupted run). ``DIR/generator.json`` records the options; a rerun with other
options into the same folder is refused.
"""

from __future__ import annotations

import json
from pathlib import Path

from .._io import write_atomic
from .._progress import ProgressBar
from ..design.load import LOW_LEVEL as LOW
from ..design.load import DESIGN_FOLDER as _DESIGN_FOLDER
from ..design.load import SEQ, TREE
from ..errors import AircraftVerseError
from ._options import SEED, positive_int
from ._output import check_folder

MANIFEST = "generator.json"
_PROGRESS_FROM = 50  # show a progress bar from this many designs on


def hub_name(text: str) -> str:
    """Full hub type name from ``4_Sym`` or ``ConnectedHub4_Sym``; unknown names are a user error."""
    from ..design.nodes import HUB_TYPES

    name = text if text.startswith("ConnectedHub") else f"ConnectedHub{text}"
    if name not in HUB_TYPES:
        import difflib

        short = [h.removeprefix("ConnectedHub") for h in HUB_TYPES]
        by_case = [h for h in short if h.lower() == text.removeprefix("ConnectedHub").lower()]
        lower = {h.lower(): h for h in short}
        close = by_case or [lower[c] for c in difflib.get_close_matches(text.removeprefix("ConnectedHub").lower(),
                                                                          list(lower), n=3, cutoff=0.7)]
        hint = f"did you mean {' or '.join(close)}?" if close else f"expected one of the {len(short)} hub types, " \
               f"e.g. {', '.join(short[:4])} (aircraftverse generate --help lists them)"
        raise AircraftVerseError(f"unknown hub type {text!r} in --hubs; {hint}")
    return name


def _config(args):
    import dataclasses

    from ..design.generator import DEFAULT_CONFIG

    try:
        cfg = DEFAULT_CONFIG.with_limits(
            min_props=args.min_props, max_props=args.max_props, min_wings=args.min_wings, max_wings=args.max_wings
        )
        if args.hubs:
            cfg = cfg.with_hub_types(*(hub_name(h) for h in args.hubs))
        return dataclasses.replace(cfg, size_fuselage=not args.no_sizing, mark_sized_name=args.mark_sized_name)
    except ValueError as err:
        raise AircraftVerseError(str(err)) from None


def _manifest(args, cfg) -> dict:
    return {
        "generator": "aircraftverse.design.generator",
        "seed": args.seed,
        "hub_types": list(cfg.hub_types),
        "min_props": cfg.min_props,
        "max_props": cfg.max_props,
        "min_wings": cfg.min_wings,
        "max_wings": cfg.max_wings,
        "size_fuselage": cfg.size_fuselage,
        "mark_sized_name": cfg.mark_sized_name,
    }


def _check_manifest(out: Path, manifest: dict) -> None:
    """Refuse other options than those the folder's designs were drawn with; record the options."""
    path = out / MANIFEST
    has_designs = out.is_dir() and any(_DESIGN_FOLDER.match(p.name) for p in out.iterdir())
    if path.is_file() and has_designs:
        try:
            old = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, json.JSONDecodeError):
            old = None
        if old != manifest:
            diff = sorted(k for k in manifest if not isinstance(old, dict) or old.get(k) != manifest[k])
            raise AircraftVerseError(
                f"was generated with other options ({', '.join(diff) or 'unreadable manifest'} differ); "
                "use another --out folder or the same options",
                file=str(path),
            )
    write_atomic(path, json.dumps(manifest, indent=2) + "\n")


def _is_own(path: Path) -> bool:
    return path.name == MANIFEST or bool(_DESIGN_FOLDER.match(path.name))


def _is_complete(folder: Path) -> bool:
    return all((folder / f).is_file() for f in (TREE, SEQ, LOW))


def _cmd_generate(args) -> int:
    from .._io import write_folder
    from ..design.generator import GenerationError, Generator
    from ..design.load import design_files

    out = check_folder(args.out, _is_own)
    cfg = _config(args)
    manifest = _manifest(args, cfg)
    if (out / MANIFEST).is_file():
        _check_manifest(out, manifest)
    gen = Generator(cfg)
    bar = ProgressBar(args.num_designs, "design", quiet=args.no_progress, min_total=_PROGRESS_FROM)
    written = skipped = draws = 0
    try:
        for k in range(args.start, args.start + args.num_designs):
            if _is_complete(out / f"design_{k}"):
                skipped += 1
            else:
                try:
                    d = gen.draw(args.seed, k, compile=True)
                except GenerationError as err:
                    raise AircraftVerseError(str(err)) from None
                if not written:
                    _check_manifest(out, manifest)  # written with the first design: a failed run leaves none
                write_folder(out / f"design_{k}", design_files(d.tree, d.netlist), replace=True)
                written += 1
                draws += d.attempts
            bar.update(1)
    finally:
        bar.close()
    mean = f"; {draws / written:.3f} draws per accepted design" if written else ""
    print(f"wrote {written} designs to {out} (skipped {skipped} already complete){mean}")
    return 0


def register(subparsers) -> None:
    """Add the ``generate`` subcommand."""
    from ..design.generator import MAX_DESIGNS

    p = subparsers.add_parser(
        "generate",
        help="generate random designs (the AircraftVerse generator)",
        description="Draw designs with the AircraftVerse probabilistic generator and write design_k/"
        f"{{{TREE}, {SEQ}, {LOW}}}. Design k depends on (--seed, k) only; rerunning skips complete folders.",
    )
    p.add_argument("-n", "--n", "--num-designs", dest="num_designs", type=positive_int(MAX_DESIGNS), required=True,
                   metavar="N", help=f"number of designs, 1..{MAX_DESIGNS:,}")
    p.add_argument("--seed", type=SEED, default=0, help="random seed (default 0)")
    p.add_argument("--out", required=True, metavar="DIR",
                   help="output folder (new, empty, or an earlier generate output)")
    p.add_argument("--start", type=positive_int(2**62, minimum=0), default=1, metavar="K",
                   help="index of the first design (default 1)")
    p.add_argument("--min-props", type=int, default=None, help="fewest propellers (default 1)")
    p.add_argument("--max-props", type=int, default=None, help="most propellers (default 16)")
    p.add_argument("--min-wings", type=int, default=None, help="fewest wings (default 0)")
    p.add_argument("--max-wings", type=int, default=None, help="most wings (default 12)")
    from ..design.nodes import HUB_TYPES

    p.add_argument("--hubs", nargs="+", metavar="HUB",
                   help="restrict the hub types, e.g. 4_Sym 6_Sym (default: the 10 generated types; all: "
                        + ", ".join(h.removeprefix("ConnectedHub") for h in HUB_TYPES) + ")")
    p.add_argument("--no-sizing", action="store_true",
                   help="keep the raw generator's fuselage instead of the dataset's battery-driven sizing")
    p.add_argument("--mark-sized-name", action="store_true", help="append _s/_dw to names as the dataset does")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_generate)
