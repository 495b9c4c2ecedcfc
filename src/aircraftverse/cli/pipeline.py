"""``aircraftverse evaluate``, ``build`` and ``stats``: the dataset pipeline from the command line."""

from __future__ import annotations

import sys
from pathlib import Path

from ..errors import AircraftVerseError


def _cmd_evaluate(args) -> int:
    from ..catalog import Catalog
    from ..design import check
    from ..pipeline.evaluate import EvaluateOptions, evaluate
    from ..pipeline.store import write_design_folder
    from ..design.load import read_tree

    catalog = Catalog.load()
    tree = read_tree(args.design)
    check(tree, catalog, file=str(args.design))
    rec = evaluate(tree, catalog, EvaluateOptions(points=args.points, turns=not args.no_turns, stl_ascii=args.ascii_stl))
    if not rec.is_ok:
        raise AircraftVerseError(f"evaluation failed in stage {rec.failed_stage}: {rec.error}", file=str(args.design))
    write_design_folder(rec, Path(args.out))
    timings = ", ".join(f"{k} {v:.2f} s" for k, v in rec.timings_s.items())
    print(f"{rec.name}: {rec.status}; wrote {len(rec.files)} files to {args.out} ({timings})")
    out = rec.summary.get("output")
    if out:
        print("  " + ", ".join(f"{k}={out[k]:.4g}" for k in ("Mass", "Hover_Time", "Max_Speed", "Max_Distance", "Interferences") if k in out))
    return 0


def _cmd_build(args) -> int:
    from ..pipeline.build import BuildSpec, build
    from .generate import hub_name

    spec = BuildSpec(n=args.n, seed=args.seed, points=args.points, turns=not args.no_turns,
                     min_props=args.min_props, max_props=args.max_props, max_wings=args.max_wings,
                     hubs=tuple(hub_name(h) for h in args.hubs or ()))
    result = build(spec, args.out, workers=args.workers, scheduler=args.scheduler, resume=args.resume, quiet=args.quiet)
    print(result.summary_line())
    root = Path(args.out).resolve()
    print(f"data: {root}/design_*/   index: {root}/index.parquet   data card: {root}/DATACARD.md   "
          f"figure: {root}/figures/summary.png")
    return 0 if result.failed == 0 or result.built > 0 else 1


def _cmd_stats(args) -> int:
    from ..pipeline.dataset import Dataset
    from ..pipeline.stats import summary_figure, summary_table

    ds = Dataset(args.dir)
    df = ds.index
    print(summary_table(df))
    fig = Path(args.figure) if args.figure else Path(args.dir) / "figures" / "summary.png"
    if not ds.is_native and not args.figure:
        fig = Path("summary.png")
    summary_figure(df, fig)
    print(f"figure: {fig}", file=sys.stderr)
    return 0


def register(sub) -> None:
    """Add the ``evaluate``, ``build`` and ``stats`` subcommands."""
    from ..design.generator import DEFAULT_CONFIG
    from ..pipeline.build import default_workers
    from ..pipeline.evaluate import DEFAULT_POINTS

    p = sub.add_parser("evaluate", help="evaluate one design and write its eight AircraftVerse files")
    p.add_argument("design", help="design_tree.json, design_seq.json or a design folder")
    p.add_argument("--out", required=True, help="output design folder")
    p.add_argument("--points", type=int, default=DEFAULT_POINTS, help=f"point-cloud size (default {DEFAULT_POINTS})")
    p.add_argument("--no-turns", action="store_true", help="skip the two turning trim passes")
    p.add_argument("--ascii-stl", action="store_true", help="write cadfile.stl as ASCII (as the original)")
    p.set_defaults(func=_cmd_evaluate)

    p = sub.add_parser("build", help="build an AircraftVerse-format dataset")
    p.add_argument("--n", type=int, default=300, help="number of designs (default 300)")
    p.add_argument("--seed", type=int, default=0, help="dataset seed (default 0)")
    p.add_argument("--out", default="dataset", help="dataset folder (default ./dataset)")
    p.add_argument("--workers", type=int, default=default_workers(), help="worker processes (default: CPU cores)")
    p.add_argument("--scheduler", default="local", help="local (spawn pool), processes (Dask LocalCluster) or tcp://HOST:PORT")
    p.add_argument("--points", type=int, default=DEFAULT_POINTS, help=f"point-cloud size (default {DEFAULT_POINTS})")
    p.add_argument("--resume", action="store_true", help="skip finished designs, redo the rest")
    p.add_argument("--no-turns", action="store_true", help="skip the turning trim passes (faster)")
    p.add_argument("--min-props", type=int, default=DEFAULT_CONFIG.min_props,
                   help=f"fewest propellers (default {DEFAULT_CONFIG.min_props})")
    p.add_argument("--max-props", type=int, default=DEFAULT_CONFIG.max_props,
                   help=f"most propellers (default {DEFAULT_CONFIG.max_props})")
    p.add_argument("--max-wings", type=int, default=DEFAULT_CONFIG.max_wings,
                   help=f"most wings (default {DEFAULT_CONFIG.max_wings})")
    p.add_argument("--hubs", nargs="+", metavar="HUB", help="restrict the hub types, e.g. 4_Sym 6_Sym")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_build)

    p = sub.add_parser("stats", help="summarise a dataset (ours or the original layout) and plot Figure 4")
    p.add_argument("dir", help="dataset folder")
    p.add_argument("--figure", help="PNG path (default DIR/figures/summary.png)")
    p.set_defaults(func=_cmd_stats)
