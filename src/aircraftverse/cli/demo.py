"""``aircraftverse demo``: the main job on built-in defaults (what ``make run`` calls)."""

from __future__ import annotations

import time
from ._options import SEED, positive_int
from ._output import check_folder

DEFAULT_OUT = "demo_out"
DEFAULT_N = 12
DEFAULT_SEED = 2023


def _cmd_demo(args) -> int:
    from ..catalog import Catalog
    from ..design import compile_netlist, count_parts, validate
    from ..design.generator import Generator
    from .._io import write_folder
    from ..design.load import design_files

    out = check_folder(args.out, lambda p: p.name.startswith("design_"))
    catalog = Catalog.load()
    gen = Generator(catalog=catalog)
    t0 = time.perf_counter()
    rows = []
    for k in range(1, args.n + 1):
        tree = gen.design(args.seed, k)
        problems = validate(tree, catalog)
        net = compile_netlist(tree, catalog)
        write_folder(out / f"design_{k}", design_files(tree, net), replace=True)
        counts = count_parts(tree)
        rows.append((f"design_{k}", tree.hub.node_type, counts.propellers, counts.wings,
                     len(net.components), "ok" if not problems else f"{len(problems)} problems"))
    elapsed = time.perf_counter() - t0
    header = ("design", "hub", "props", "wings", "parts", "valid")
    widths = [max(len(str(r[i])) for r in rows + [header]) for i in range(6)]
    header = ("design", "hub", "props", "wings", "parts", "valid")
    for r in (header, *rows):
        print("  ".join(str(v).ljust(w) for v, w in zip(r, widths)))
    print(f"\n{len(rows)} designs generated, validated and compiled in {elapsed:.2f} s (seed {args.seed})")
    print(f"files: {out.resolve()}/design_*/{{design_tree,design_seq,design_low_level}}.json")
    return 0


def register(sub) -> None:
    """Add the ``demo`` subcommand."""
    p = sub.add_parser("demo", help="generate and compile a handful of designs on built-in defaults",
                       description="Generate, validate and compile a few designs and print a table of them "
                                   "(no geometry or physics: a first look in a second).")
    p.add_argument("-n", "--n", type=positive_int(10_000), default=DEFAULT_N,
                   help=f"number of designs (default {DEFAULT_N})")
    p.add_argument("--seed", type=SEED, default=DEFAULT_SEED,
                   help=f"random seed (default {DEFAULT_SEED})")
    p.add_argument("--out", default=DEFAULT_OUT, help=f"output folder (default {DEFAULT_OUT})")
    p.set_defaults(func=_cmd_demo)
