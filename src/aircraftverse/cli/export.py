"""``aircraftverse export`` and ``import``: a dataset folder as Hub-ready Parquet or WebDataset shards, and back."""

from __future__ import annotations

from ._options import byte_size


def _cmd_export(args) -> int:
    from ..pipeline.export import export_dataset
    from ..pipeline.shards import HF
    from .pipeline import parse_artifacts

    files = None if args.files is None else parse_artifacts(args.files, "--files")
    result = export_dataset(args.dir, args.out, args.format, shard_bytes=args.shard_size, files=files,
                            resume=args.resume, quiet=args.quiet)
    m = result.manifest
    total = sum(s.bytes for s in m.shards)
    rate = f", {result.written / result.wall_s:,.0f} designs/s" if result.written and result.wall_s > 0 else ""
    print(f"{args.out}: {m.designs:,} designs ({', '.join(f'{s} {n:,}' for s, n in m.splits.items())}) in "
          f"{len(m.shards)} {'Parquet' if m.format == HF else 'tar'} shards, {total / 1e6:,.1f} MB; this run wrote "
          f"{result.written:,} in {result.wall_s:.1f} s{rate}")
    print(f"card: {args.out}/README.md   Croissant: {args.out}/croissant.json   "
          f"back to a folder: aircraftverse import {args.out} --out DIR")
    return 0


def _cmd_import(args) -> int:
    from ..pipeline.export import import_export

    result = import_export(args.dir, args.out, quiet=args.quiet)
    print(f"{args.out}: {result.written:,} designs rebuilt from {len(result.manifest.shards)} shards in "
          f"{result.wall_s:.1f} s")
    return 0


def register(sub) -> None:
    """Add the ``export`` and ``import`` subcommands."""
    from ..pipeline.export import DEFAULT_SHARD_BYTES
    from ..pipeline.shards import FORMATS, HF

    p = sub.add_parser("export", help="export a dataset as Hub-ready Parquet tables or WebDataset tar shards",
                       description="Write a dataset folder as a few large shards that the ML ecosystem's loaders "
                                   "read: hf (one Parquet table per split, with a Hub dataset card and Croissant) "
                                   "or webdataset (tar shards of whole designs). Resumable with --resume; "
                                   "`aircraftverse import` rebuilds the folder byte for byte.")
    p.add_argument("dir", help="dataset folder (this project's or the original AircraftVerse layout)")
    p.add_argument("--out", required=True, metavar="OUT", help="export folder (new or empty, or an earlier "
                                                               "export with --resume)")
    p.add_argument("--format", choices=FORMATS, default=HF, help="hf (Parquet, default) or webdataset (tar)")
    p.add_argument("--shard-size", type=byte_size, default=DEFAULT_SHARD_BYTES, metavar="SIZE",
                   help=f"close a shard when it reaches this size, e.g. 64MB, 1GB (default "
                        f"{DEFAULT_SHARD_BYTES // 10**6}MB)")
    p.add_argument("--files", metavar="LIST", default=None,
                   help="the design files to export: all (default), learning (all but Geom.stp and cadfile.stl) or "
                        "a comma-separated list such as tree,seq,points,output,trims")
    p.add_argument("--resume", action="store_true", help="continue an interrupted export (same options)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress output")
    p.set_defaults(func=_cmd_export)

    p = sub.add_parser("import", help="rebuild a dataset folder from an export",
                       description="Rebuild the dataset folder of an `aircraftverse export` (either format) byte "
                                   "for byte: design folders, records, index, splits and data card. Every shard is "
                                   "checked against the export's manifest first; nothing is written if one is "
                                   "damaged.")
    p.add_argument("dir", help="export folder")
    p.add_argument("--out", required=True, metavar="DIR", help="dataset folder to write (new or empty)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress output")
    p.set_defaults(func=_cmd_import)
