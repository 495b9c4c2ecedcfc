"""``aircraftverse cad`` (Geom.stp, cadfile.stl, pointCloud.npy, massprops.json) and ``aircraftverse render``."""

from __future__ import annotations

import argparse
import json

from ._options import MAX_POINTS, SEED, positive_int
from ._output import check_folder, check_image

CAD_FILES = ("Geom.stp", "cadfile.stl", "pointCloud.npy", "massprops.json")


def register(subparsers) -> None:
    """Add the ``cad`` and ``render`` subcommands."""
    p = subparsers.add_parser("cad", help="build the CAD geometry of a design and write its files",
                              description="Place every part, build solids and write Geom.stp, cadfile.stl, "
                                          "pointCloud.npy and massprops.json (mass, CG, inertia, drag areas, "
                                          "interferences) into a folder.")
    p.add_argument("design", help="design folder, design_low_level.json, design_tree.json or design_seq.json")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (new, empty, or an earlier cad output)")
    p.add_argument("--points", type=positive_int(MAX_POINTS), default=10_000,
                   help=f"point-cloud size, 1..{MAX_POINTS:,} (default 10000)")
    p.add_argument("--seed", type=SEED, default=0, help="point-cloud seed (default 0)")
    p.add_argument("--ascii", action="store_true", help="write an ASCII STL (default binary)")
    p.add_argument("--no-step", action="store_true", help="skip the OpenCascade B-rep and Geom.stp")
    p.add_argument("--prop-blades", action="store_true", help="two-blade propellers instead of Creo's solid discs")
    p.add_argument("--force", action="store_true", help="write into a folder that holds other files (only the "
                                                        "four files above are replaced)")
    p.set_defaults(func=_cad)

    r = subparsers.add_parser("render", help="draw a design from four angles (PNG, JPEG, SVG or PDF)",
                              description="Draw a design in isometric, front, side and top views, parts coloured "
                                          "by kind, with a legend and a scale bar.")
    r.add_argument("design", help="design folder, design_low_level.json, design_tree.json or design_seq.json")
    r.add_argument("--out", required=True, metavar="FILE", help="picture file (.png, .jpg, .svg or .pdf)")
    r.add_argument("--prop-blades", action="store_true", help="draw two-blade propellers instead of discs")
    r.add_argument("--force", action="store_true", help="replace an existing file that is not an earlier picture")
    r.set_defaults(func=_render)


def _cad(args: argparse.Namespace) -> int:
    from .._io import write_folder
    from ..design.load import read_checked_netlist
    from ..geometry.stage import build_geometry, cad_files

    out = check_folder(args.out, CAD_FILES, force=args.force)
    netlist = read_checked_netlist(args.design)
    res = build_geometry(netlist, n_points=args.points, seed=args.seed, prop_blades=args.prop_blades)
    files, _ = cad_files(res, ascii_stl=args.ascii, step=not args.no_step, prop_blades=args.prop_blades)
    write_folder(out, files)
    s = res.summary()
    print(json.dumps({"name": s["name"], "mass_kg": round(s["mass_kg"], 4),
                      "interferences": len(s["interferences"]), "drag_areas_m2": s["drag_areas_m2"],
                      "out": str(args.out)}))
    return 0


def _render(args: argparse.Namespace) -> int:
    from .._io import write_atomic
    from ..design.load import read_checked_netlist
    from ..geometry.placement import place
    from ..geometry.render import render_image
    from ..geometry.shapes import to_meshes

    fmt = check_image(args.out, force=args.force)
    asm = place(read_checked_netlist(args.design))
    write_atomic(args.out, render_image(to_meshes(asm, args.prop_blades), title=asm.name, fmt=fmt))
    print(args.out)
    return 0
