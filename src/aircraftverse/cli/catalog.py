"""``aircraftverse catalog``: list motors, batteries, propellers, airfoils, servos or sensors."""

from __future__ import annotations

import argparse
import sys

from ._options import positive_int

KINDS = ("motors", "batteries", "propellers", "airfoils", "servos", "sensors")


def _f(value, fmt: str) -> str:
    """Format a number (or pass a string through)."""
    return value if isinstance(value, str) else format(value, fmt)


def _columns(kind: str):
    """Return ``[(header, getter), ...]`` of the table for ``kind``."""
    if kind == "motors":
        return [
            ("name", lambda m: m.name),
            ("KV [rpm/V]", lambda m: _f(m.kv_rpm_per_V, ".0f")),
            ("Kt [N*m/A]", lambda m: _f(m.kt_Nm_per_A, ".4f")),
            ("R [ohm]", lambda m: _f(m.resistance_ohm, ".3f")),
            ("I0 [A]", lambda m: _f(m.idle_current_A, ".2f")),
            ("Imax [A]", lambda m: _f(m.max_current_A, ".0f")),
            ("Pmax [W]", lambda m: _f(m.max_power_W, ".0f")),
            ("cells [-]", lambda m: f"{m.min_cells}-{m.max_cells}"),
            ("mass [kg]", lambda m: _f(m.mass_kg, ".3f")),
        ]
    if kind == "batteries":
        return [
            ("name", lambda b: b.name),
            ("capacity [mAh]", lambda b: _f(b.capacity_mAh, ".0f")),
            ("voltage [V]", lambda b: _f(b.voltage_V, ".1f")),
            ("cells [-]", lambda b: f"{b.cells_series}S{b.cells_parallel}P"),
            ("C cont [1/h]", lambda b: _f(b.cont_discharge_rate_C, ".0f")),
            ("I cont [A]", lambda b: _f(b.continuous_current_A, ".0f")),
            ("L x W x T [mm]", lambda b: f"{b.length_m * 1e3:.0f} x {b.width_m * 1e3:.0f} x {b.thickness_m * 1e3:.0f}"),
            ("mass [kg]", lambda b: _f(b.mass_kg, ".3f")),
        ]
    if kind == "propellers":
        return [
            ("name", lambda p: p.name),
            ("diameter [mm]", lambda p: _f(p.diameter_m * 1e3, ".1f")),
            ("pitch [mm]", lambda p: _f(p.pitch_m * 1e3, ".1f")),
            ("hub [mm]", lambda p: _f(p.hub_thickness_m * 1e3, ".2f")),
            ("mass [kg]", lambda p: _f(p.mass_kg, ".4f")),
            ("PER3 file", lambda p: p.performance_file),
        ]
    if kind == "airfoils":
        return [
            ("profile", lambda a: a.profile),
            ("CL max [-]", lambda a: _f(a.cl_max, ".2f")),
            ("AoA@CLmax [deg]", lambda a: _f(a.alpha_cl_max_deg, ".1f")),
            ("AoA@L0 [deg]", lambda a: _f(a.alpha_zero_lift_deg, ".1f")),
            ("dCl/dAoA [1/deg]", lambda a: _f(a.cl_alpha_per_deg, ".3f")),
            ("CD0 min [-]", lambda a: _f(a.cd0_min, ".4f")),
            ("CM0 [-]", lambda a: _f(a.cm0, ".3f")),
            ("(L/D) max [-]", lambda a: _f(a.ld_max, ".1f")),
        ]
    if kind == "servos":
        return [
            ("name", lambda s: s.name),
            ("class", lambda s: s.servo_class),
            ("mass [kg]", lambda s: _f(s.mass_kg, ".4f")),
            ("A x B x C [mm]", lambda s: f"{s.len_a_m * 1e3:.1f} x {s.len_b_m * 1e3:.1f} x {s.len_c_m * 1e3:.1f}"),
        ]
    return [  # sensors
        ("name", lambda s: s.name),
        ("product", lambda s: f"{s.manufacturer} {s.model}"),
        ("mass [kg]", lambda s: _f(s.mass_kg, ".4f")),
        ("L x W x H [mm]", lambda s: f"{s.length_m * 1e3:.1f} x {s.width_m * 1e3:.1f} x {s.height_m * 1e3:.1f}"),
    ]


def _is_numeric(cell: str) -> bool:
    """True for a cell that starts like a number (such columns are right-aligned)."""
    c = cell.lstrip()
    return bool(c) and (c[0].isdigit() or (c[0] in "+-." and c[1:2].isdigit()))


def format_table(headers, rows) -> str:
    """Render rows as an aligned text table (numeric columns right-aligned, text left-aligned)."""
    n = len(headers)
    widths = [max([len(headers[i])] + [len(r[i]) for r in rows]) for i in range(n)]
    right = [i > 0 and bool(rows) and all(_is_numeric(r[i]) for r in rows) for i in range(n)]

    def line(cells):
        out = [c.rjust(w) if r else c.ljust(w) for c, w, r in zip(cells, widths, right)]
        return "  ".join(out).rstrip()

    sep = "  ".join("-" * w for w in widths)
    return "\n".join([line(headers), sep] + [line(r) for r in rows])


def run(args: argparse.Namespace) -> int:
    """List the records of one collection; return the exit code (0)."""
    from ..catalog import Catalog

    collection = getattr(Catalog.load(), args.kind)
    records = collection.find(args.query)
    total = len(records)
    if args.limit is not None and args.limit >= 0:
        records = records[: args.limit]
    cols = _columns(args.kind)
    out = sys.stdout
    if not records:
        what = f" matching {args.query!r}" if args.query else ""
        print(f"no {args.kind}{what} (of {len(collection)})", file=out)
        return 0
    print(format_table([h for h, _ in cols], [[g(r) for _, g in cols] for r in records]), file=out)
    what = f" matching {args.query!r}" if args.query else ""
    print(f"({len(records)} of {total} {args.kind}{what}; {len(collection)} in the catalog)", file=out)
    return 0


def register(subparsers) -> None:
    """Add the ``catalog`` subcommand to the ``aircraftverse`` parser."""
    p = subparsers.add_parser(
        "catalog",
        help="list catalog components (motors, batteries, propellers, airfoils, servos, sensors)",
        description="List the components of the built-in catalog as an aligned table.",
    )
    p.add_argument("kind", choices=KINDS, help="which collection to list")
    p.add_argument("--query", "-q", default=None, metavar="TEXT",
                   help="only names containing TEXT (case-insensitive)")
    p.add_argument("--limit", "-n", type=positive_int(10**9, minimum=0), default=None, metavar="N",
                   help="show at most N rows")
    p.set_defaults(func=run)
