"""``aircraftverse cad`` (Geom.stp, cadfile.stl, pointCloud.npy, massprops.json) and ``aircraftverse render``."""

from __future__ import annotations

import argparse
import json


def register(subparsers) -> None:
    p = subparsers.add_parser("cad", help="build the CAD geometry of a design and write its files",
                              description="Place every part, build solids and write Geom.stp, cadfile.stl, "
                                          "pointCloud.npy and massprops.json (mass, CG, inertia, drag areas, "
                                          "interferences).")
    p.add_argument("design", help="design folder, design_low_level.json or design_tree.json")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--points", type=int, default=10_000, help="point-cloud size (default 10000)")
    p.add_argument("--seed", type=int, default=0, help="point-cloud seed (default 0)")
    p.add_argument("--ascii", action="store_true", help="write an ASCII STL (default binary)")
    p.add_argument("--no-step", action="store_true", help="skip the OpenCascade B-rep and Geom.stp")
    p.add_argument("--prop-blades", action="store_true", help="two-blade propellers instead of Creo's solid discs")
    p.set_defaults(func=_cad)

    r = subparsers.add_parser("render", help="draw a design from a few angles (PNG)")
    r.add_argument("design", help="design folder, design_low_level.json or design_tree.json")
    r.add_argument("--out", required=True, help="PNG file to write")
    r.add_argument("--prop-blades", action="store_true", help="draw two-blade propellers instead of discs")
    r.set_defaults(func=_render)


def _cad(args: argparse.Namespace) -> int:
    from ..design.load import read_netlist
    from ..geometry.stage import build_geometry, write_cad

    res = build_geometry(read_netlist(args.design), n_points=args.points, seed=args.seed, prop_blades=args.prop_blades)
    write_cad(res, args.out, ascii_stl=args.ascii, step=not args.no_step, prop_blades=args.prop_blades)
    s = res.summary()
    print(json.dumps({"name": s["name"], "mass_kg": round(s["mass_kg"], 4),
                      "interferences": len(s["interferences"]), "drag_areas_m2": s["drag_areas_m2"],
                      "out": str(args.out)}))
    return 0


def _render(args: argparse.Namespace) -> int:
    from ..geometry.placement import place
    from ..geometry.render import write_render
    from ..geometry.shapes import to_meshes
    from ..design.load import read_netlist

    asm = place(read_netlist(args.design))
    write_render(to_meshes(asm, args.prop_blades), args.out, title=asm.name)
    print(args.out)
    return 0
