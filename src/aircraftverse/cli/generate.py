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
import os
import shutil
import sys
import tempfile
from pathlib import Path

from .._io import write_atomic
from ..errors import AircraftVerseError

TREE, SEQ, LOW = "design_tree.json", "design_seq.json", "design_low_level.json"
MANIFEST = "generator.json"
_PROGRESS_FROM = 50  # show a progress bar from this many designs on


def hub_name(text: str) -> str:
    """Full hub type name from ``4_Sym`` or ``ConnectedHub4_Sym``; unknown names are a user error."""
    from ..design.nodes import HUB_TYPES

    name = text if text.startswith("ConnectedHub") else f"ConnectedHub{text}"
    if name not in HUB_TYPES:
        raise AircraftVerseError(
            f"unknown hub type {text!r} in --hubs; expected one of: "
            + ", ".join(h.removeprefix("ConnectedHub") for h in HUB_TYPES)
        )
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
    path = out / MANIFEST
    if path.is_file():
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
    else:
        write_atomic(path, json.dumps(manifest, indent=2) + "\n")


def _is_complete(folder: Path) -> bool:
    return all((folder / f).is_file() for f in (TREE, SEQ, LOW))


def write_design_folder(out: Path, k: int, files: dict[str, str]) -> Path:
    """Write ``files`` into ``out/design_k`` through a temporary folder and a rename."""
    final = out / f"design_{k}"
    tmp = Path(tempfile.mkdtemp(dir=out, prefix=f".design_{k}.", suffix=".tmp"))
    try:
        for name, text in files.items():
            write_atomic(tmp / name, text)
        if final.exists():  # an incomplete folder left by someone else: replace it
            trash = Path(tempfile.mkdtemp(dir=out, prefix=f".design_{k}.", suffix=".old"))
            os.replace(final, trash / final.name)
            os.replace(tmp, final)
            shutil.rmtree(trash, ignore_errors=True)
        else:
            os.replace(tmp, final)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return final


def _progress(total: int, enabled: bool):
    if enabled and total >= _PROGRESS_FROM and sys.stderr.isatty():
        try:
            from tqdm import tqdm

            return tqdm(total=total, unit="design", file=sys.stderr, dynamic_ncols=True)
        except ImportError:  # pragma: no cover - tqdm is in the pipeline extra
            pass
    return None


def _cmd_generate(args) -> int:
    from ..design.generator import GenerationError, Generator
    from ..design.sequence import dumps_sequence
    from ..design.tree_io import dumps_tree

    if args.num_designs < 0:
        raise AircraftVerseError(f"-n must be >= 0, got {args.num_designs}")
    if args.seed < 0 or args.start < 0:
        raise AircraftVerseError("--seed and --start must be non-negative integers")
    cfg = _config(args)
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise AircraftVerseError("exists and is not a folder", file=str(out))
    out.mkdir(parents=True, exist_ok=True)
    _check_manifest(out, _manifest(args, cfg))
    gen = Generator(cfg)
    bar = _progress(args.num_designs, not args.no_progress)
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
                write_design_folder(out, k, {TREE: dumps_tree(d.tree), SEQ: dumps_sequence(d.tree), LOW: d.netlist.dumps()})
                written += 1
                draws += d.attempts
            if bar is not None:
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    mean = f"; {draws / written:.3f} draws per accepted design" if written else ""
    print(f"wrote {written} designs to {out} (skipped {skipped} already complete){mean}")
    return 0


def register(subparsers) -> None:
    """Add the ``generate`` subcommand."""
    p = subparsers.add_parser(
        "generate",
        help="generate random designs (the AircraftVerse generator)",
        description="Draw designs with the AircraftVerse generator (spec §2.7) and write design_k/"
        f"{{{TREE}, {SEQ}, {LOW}}}. Design k depends on (--seed, k) only; rerunning skips complete folders.",
    )
    p.add_argument("-n", "--num-designs", type=int, required=True, metavar="N", help="number of designs")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument("--start", type=int, default=1, metavar="K", help="index of the first design (default 1)")
    p.add_argument("--min-props", type=int, default=None, help="fewest propellers (default 1)")
    p.add_argument("--max-props", type=int, default=None, help="most propellers (default 16)")
    p.add_argument("--min-wings", type=int, default=None, help="fewest wings (default 0)")
    p.add_argument("--max-wings", type=int, default=None, help="most wings (default 12)")
    p.add_argument("--hubs", nargs="+", metavar="HUB",
                   help="restrict the hub types, e.g. 4_Sym 6_Sym (default: the 10 generated types)")
    p.add_argument("--no-sizing", action="store_true",
                   help="keep the raw generator's fuselage instead of the dataset's battery-driven sizing")
    p.add_argument("--mark-sized-name", action="store_true", help="append _s/_dw to names as the dataset does")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_generate)
