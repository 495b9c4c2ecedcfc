"""``aircraftverse evaluate``, ``build`` and ``stats``: the dataset pipeline from the command line."""

from __future__ import annotations

import sys
from pathlib import Path

from ..design.load import DESIGN_FOLDER as _DESIGN_FOLDER
from ..errors import AircraftVerseError
from ._options import MAX_POINTS, SEED, finite_float, positive_int
from ._output import check_folder, check_image
from ..physics.outputs import HEADLINE_KEYS, HOVER_TIME



def _add_no_cache(p) -> None:
    p.add_argument("--no-cache", action="store_true",
                   help="do not read or write the per-machine cache of part shapes (same files either way)")


def _no_cache(args) -> None:
    """``--no-cache``: the shape cache off for this process and the workers it spawns (they inherit it)."""
    if args.no_cache:
        import os

        from .._cache import NO_CACHE_ENV

        os.environ[NO_CACHE_ENV] = "1"


def _cmd_evaluate(args) -> int:
    from .._io import write_folder
    from ..catalog import Catalog
    from ..design.load import read_checked_tree
    from ..pipeline.evaluate import EvaluateOptions, evaluate
    from ..pipeline.record import DESIGN_FILES

    out = check_folder(args.out, DESIGN_FILES, force=args.force)
    _no_cache(args)
    catalog = Catalog.load()
    tree = read_checked_tree(args.design, catalog)
    options = EvaluateOptions(points=args.points, turns=not args.no_turns, stl_ascii=args.ascii_stl)
    rec = evaluate(tree, catalog, options)
    if not rec.is_ok:
        raise AircraftVerseError(f"evaluation failed in stage {rec.failed_stage}: {rec.error}", file=str(args.design))
    write_folder(out, {name: rec.files[name] for name in DESIGN_FILES if name in rec.files})
    timings = ", ".join(f"{k} {v:.2f} s" for k, v in rec.timings_s.items())
    print(f"{rec.name}: {rec.status}; wrote {len(rec.files)} files to {out} ({timings})")
    output = rec.summary.output
    if output:
        print("  " + ", ".join(f"{k}={output[k]:.4g}" for k in HEADLINE_KEYS if k in output))
    return 0


def is_dataset_entry(path: Path) -> bool:
    """True for the entries ``build`` writes in a dataset folder."""
    from ..pipeline.store import DATASET_ENTRIES

    return path.name in DATASET_ENTRIES or bool(_DESIGN_FOLDER.match(path.name))


def check_dataset_folder(root: Path) -> Path:
    """A build's output folder: absent, empty, or a dataset that ``build`` wrote (records/ or build.json)."""
    from ..pipeline.store import BUILD_INFO, RECORDS_DIR

    root = Path(root)
    if root.is_dir() and any(root.iterdir()) and not ((root / RECORDS_DIR).is_dir() or (root / BUILD_INFO).is_file()):
        raise AircraftVerseError("--out: folder is not empty and is not a dataset written by build; nothing was "
                                 "changed. Choose a new or empty folder", file=str(root))
    return check_folder(root, is_dataset_entry)


#: short names of the design files for --artifacts
ARTIFACT_ALIASES = {"tree": "design_tree.json", "seq": "design_seq.json", "lowlevel": "design_low_level.json",
                    "step": "Geom.stp", "stl": "cadfile.stl", "points": "pointCloud.npy", "output": "output.json",
                    "trims": "trims.npy"}


def parse_artifacts(text: str | None, option: str = "--artifacts") -> tuple[str, ...]:
    """The design files named by ``--artifacts`` (or ``option``): ``all``, ``learning`` (all but Geom.stp and
    cadfile.stl), or file names / short names, comma-separated (``-step,-stl`` leaves those out of all eight)."""
    from ..pipeline.record import DESIGN_FILES

    if text is None or text.strip() == "all":
        return DESIGN_FILES
    if text.strip() == "learning":  # what the surrogates read: no Geom.stp, no cadfile.stl
        return tuple(n for n in DESIGN_FILES if n not in ("Geom.stp", "cadfile.stl"))
    items = [t.strip() for t in text.replace(" ", ",").split(",") if t.strip()]
    if not items:  # '' or ',,,' used to mean all eight: say what is expected instead
        raise AircraftVerseError(f"{option}: names no file ({text!r}); give all, learning or a comma-separated "
                                 f"list of {', '.join(ARTIFACT_ALIASES)}")
    names = []
    for item in items:
        name = ARTIFACT_ALIASES.get(item.lstrip("-"), item.lstrip("-"))
        if name not in DESIGN_FILES:
            raise AircraftVerseError(f"{option}: unknown file {item!r}; expected names from: "
                                     f"{', '.join(DESIGN_FILES)} (or {', '.join(ARTIFACT_ALIASES)})")
        names.append((item.startswith("-"), name))
    if all(minus for minus, _ in names):
        left_out = {n for _, n in names}
        return tuple(n for n in DESIGN_FILES if n not in left_out)
    if any(minus for minus, _ in names):
        raise AircraftVerseError(f"{option}: either name the files to write or the ones to leave out (-step), "
                                 "not both")
    chosen = {n for _, n in names}
    return tuple(n for n in DESIGN_FILES if n in chosen)


def _cmd_build(args) -> int:
    from ..pipeline.build import BuildSpec, build
    from ..pipeline.dataset import Dataset
    from .generate import hub_name

    root = check_dataset_folder(args.out)
    _no_cache(args)
    screen = None
    if args.filter:
        from ..learn.filter import load_filter

        screen = load_filter(args.filter, args.recall)
    spec = BuildSpec(n=args.n, seed=args.seed, points=args.points, turns=not args.no_turns,
                     min_props=args.min_props, max_props=args.max_props, max_wings=args.max_wings,
                     hubs=tuple(hub_name(h) for h in args.hubs or ()), artifacts=parse_artifacts(args.artifacts),
                     filter=str(Path(args.filter).resolve()) if args.filter else "", recall=args.recall,
                     filter_sha256=screen.fingerprint if screen else "")
    result = build(spec, root, workers=args.workers, scheduler=args.scheduler, resume=args.resume, quiet=args.quiet,
                   screen=screen)
    print(result.summary_line())
    if result.screening:
        s = result.screening
        print(f"filter: {s['accepted']} of {s['draws']} draws passed (P(hover) >= {s['threshold']:.4g}, validation "
              f"recall {s['recall_target']:g}); every screened draw is in {root}/screening.jsonl")
    index = Dataset(root).index
    if len(index):
        trimmed = int((index["status"] == "ok").sum())
        hover = int((index[HOVER_TIME].fillna(0) > 0).sum())
        print(f"of {len(index)} designs in the dataset: {trimmed} trim at some speed, {hover} hover")
    where = root.resolve()
    print(f"data: {where}/design_*/   index: {where}/index.parquet   data card: {where}/DATACARD.md   "
          f"figure: {where}/figures/summary.png")
    return 0 if result.failed == 0 or result.built > 0 else 1


def _cmd_stats(args) -> int:
    from ..pipeline.dataset import Dataset
    from ..pipeline.stats import summary_figure, summary_table

    from ..pipeline.store import FIGURES_DIR

    fig = Path(args.figure) if args.figure else Path(args.dir) / FIGURES_DIR / "summary.png"
    ds = Dataset(args.dir)
    fmt = check_image(fig, force=args.force, option="--figure")
    df = ds.index
    print(summary_table(df))
    summary_figure(df, fig, fmt=fmt)
    print(f"figure: {fig}", file=sys.stderr)
    return 0


def register(sub) -> None:
    """Add the ``evaluate``, ``build`` and ``stats`` subcommands."""
    from ..design.generator import DEFAULT_CONFIG
    from ..design.generator import MAX_DESIGNS
    from .._io import default_workers
    from ..pipeline.evaluate import DEFAULT_POINTS

    p = sub.add_parser("evaluate", help="evaluate one design and write its eight AircraftVerse files",
                       description="Run the whole chain on one design (netlist, geometry, mass, drag, flight "
                                   "dynamics) and write the eight AircraftVerse files into a folder.")
    p.add_argument("design", help="design_tree.json, design_seq.json or a design folder")
    p.add_argument("--out", required=True, metavar="DIR", help="output design folder (new, empty, or an earlier "
                                                               "evaluate output)")
    p.add_argument("--points", type=positive_int(MAX_POINTS), default=DEFAULT_POINTS,
                   help=f"point-cloud size, 1..{MAX_POINTS:,} (default {DEFAULT_POINTS})")
    p.add_argument("--no-turns", action="store_true", help="skip the two turning trim passes")
    p.add_argument("--ascii-stl", action="store_true", help="write cadfile.stl as ASCII (as the original)")
    p.add_argument("--force", action="store_true", help="write into a folder that holds other files (only the "
                                                        "eight design files are replaced)")
    _add_no_cache(p)
    p.set_defaults(func=_cmd_evaluate)

    p = sub.add_parser("build", help="build an AircraftVerse-format dataset",
                       description="Generate and evaluate designs 1..N of a seed in parallel and write a dataset "
                                   "folder: design_<k>/ with the eight files, index.parquet, splits.json, "
                                   "DATACARD.md, croissant.json and figures/. Resumable with --resume.")
    p.add_argument("-n", "--n", type=positive_int(MAX_DESIGNS), default=300, metavar="N",
                   help=f"number of designs, 1..{MAX_DESIGNS:,} (default 300)")
    p.add_argument("--seed", type=SEED, default=0, help="dataset seed (default 0)")
    p.add_argument("--out", default="dataset", metavar="DIR", help="dataset folder (default ./dataset)")
    p.add_argument("--workers", type=positive_int(1024), default=default_workers(),
                   help="worker processes (default: CPU cores)")
    p.add_argument("--scheduler", default="local", help="local (spawn pool), processes (Dask LocalCluster) or tcp://HOST:PORT")
    p.add_argument("--points", type=positive_int(MAX_POINTS), default=DEFAULT_POINTS,
                   help=f"point-cloud size (default {DEFAULT_POINTS})")
    p.add_argument("--resume", action="store_true", help="skip finished designs, redo the rest")
    p.add_argument("--no-turns", action="store_true", help="skip the turning trim passes (faster)")
    p.add_argument("--min-props", type=int, default=DEFAULT_CONFIG.min_props,
                   help=f"fewest propellers (default {DEFAULT_CONFIG.min_props})")
    p.add_argument("--max-props", type=int, default=DEFAULT_CONFIG.max_props,
                   help=f"most propellers (default {DEFAULT_CONFIG.max_props})")
    p.add_argument("--max-wings", type=int, default=DEFAULT_CONFIG.max_wings,
                   help=f"most wings (default {DEFAULT_CONFIG.max_wings})")
    p.add_argument("--hubs", nargs="+", metavar="HUB", help="restrict the hub types, e.g. 4_Sym 6_Sym")
    p.add_argument("--artifacts", metavar="LIST", default=None,
                   help="the design files to write: all (default), learning (all but Geom.stp and cadfile.stl: "
                        "a dataset for the surrogates, ~3x faster), or a comma-separated list such as "
                        "tree,seq,points,output,trims; the files written are identical to a full build's")
    p.add_argument("--filter", metavar="CKPT", default=None,
                   help="a hover checkpoint (aircraftverse train --task hover): drawn designs are screened and only "
                        "those it passes are evaluated (the paper's learned generation filter)")
    p.add_argument("--recall", type=finite_float(1e-6, 1.0), default=0.9,
                   help="with --filter: the threshold keeps this share of hovering designs of the checkpoint's "
                        "validation split (default 0.9)")
    _add_no_cache(p)
    p.add_argument("-q", "--quiet", action="store_true", help="no progress output")
    p.set_defaults(func=_cmd_build)

    p = sub.add_parser("stats", help="summarise a dataset (ours or the original layout) and plot Figure 4",
                       description="Print a summary table of a dataset folder (this project's, a generate output "
                                   "or the original AircraftVerse layout) and draw the paper's Figure 4 analogue.")
    p.add_argument("dir", help="dataset folder")
    p.add_argument("--figure", help="picture path (.png, .jpg, .svg, .pdf; default DIR/figures/summary.png)")
    p.add_argument("--force", action="store_true", help="replace a --figure file that is not an earlier picture")
    p.set_defaults(func=_cmd_stats)
