"""``aircraftverse fly``: trim a design (tree, folder or SwRI namelist) and write its flight labels."""

from __future__ import annotations

import io
import json
from pathlib import Path

from ..errors import PhysicsError


def register(subparsers) -> None:
    """Add the ``fly`` subcommand."""
    p = subparsers.add_parser(
        "fly",
        help="trim a design over 0-50 m/s and write trims.npy, output.json and flight.json",
        description=(
            "Trim a design over the speed sweep with the open SwRI-compatible flight-dynamics model. "
            "DESIGN is a design_tree.json, a design_low_level.json, a design folder, or an SwRI FDM "
            "namelist (*.inp). Writes trims.npy, output.json and flight.json (the full record) to DIR."
        ),
    )
    p.add_argument("design", metavar="DESIGN_OR_INP")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument("--turns", action="store_true", help="also run the two turning passes (output.json then follows the last one)")
    p.add_argument("--solver", choices=("fast", "reference"), default="fast", help="trim solver (default fast)")
    p.add_argument("--radii", nargs=2, type=float, metavar=("R1", "R2"), help="turn radii in m (default 500 -300)")
    p.add_argument("--plot", metavar="PNG", help="also draw the trims table to this PNG file")
    p.add_argument("--family", type=float, action="append", metavar="SPEED",
                   help="also print the range of current and power over all valid straight trims at SPEED m/s "
                        "(over-actuated designs have a family of trims; repeatable)")
    p.add_argument("--quiet", action="store_true", help="do not print the trims table")
    p.set_defaults(func=run)


def _load(path: Path):
    from ..physics.designs import model_from_design
    from ..physics.model import AircraftModel

    if not path.exists():
        raise PhysicsError("no such file or folder", file=str(path))
    if path.is_file() and path.suffix.lower() in (".inp", ".nml", ".namelist"):
        return AircraftModel.from_namelist(path), {"interferences": 0}
    if path.is_file() and path.suffix.lower() != ".json":
        text = path.read_text(encoding="utf-8", errors="replace").lstrip()
        if text.startswith("&"):
            return AircraftModel.from_namelist(path), {"interferences": 0}
        raise PhysicsError("expected a design JSON, a design folder or an SwRI namelist (*.inp)", file=str(path))
    return model_from_design(path)


def _plot(report, png: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from ..physics.sweep import TRIMS_COLUMNS

    t = report.trims_array()
    v = np.arange(t.shape[0])
    ok = t.any(axis=1)
    fig, axes = plt.subplots(3, 4, figsize=(14, 8), sharex=True)
    for k, ax in enumerate(axes.flat):
        ax.plot(v[ok], t[ok, k], "o-", ms=3)
        ax.set_title(TRIMS_COLUMNS[k], fontsize=9)
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("speed [m/s]")
    fig.suptitle(f"{report.model_name}: straight-flight trims")
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    plt.close(fig)
    from .._io import write_atomic

    write_atomic(png, buf.getvalue())


def run(args) -> int:
    """Run ``fly``; returns the exit code."""
    import numpy as np

    from .._io import write_atomic
    from ..physics.sweep import sweep

    for v in args.family or ():
        if not 0.0 <= v <= 100.0:
            raise PhysicsError(f"--family: expected a speed in 0..100 m/s, got {v:g}")
    args.family = [v + 0.0 for v in args.family or ()]   # -0 → 0
    model, extras = _load(Path(args.design))
    report = sweep(model, turns=args.turns, solver=args.solver, radii=args.radii,
                   interferences=int(extras.get("interferences") or 0))
    out = Path(args.out)
    buf = io.BytesIO()
    np.save(buf, report.trims_array())
    write_atomic(out / "trims.npy", buf.getvalue())
    write_atomic(out / "output.json", json.dumps(report.output_json(), indent=1) + "\n")
    write_atomic(out / "flight.json", json.dumps(report.record(), indent=1, allow_nan=False) + "\n")
    if args.plot:
        _plot(report, Path(args.plot))
    if not args.quiet:
        for k in range(len(report.passes)):
            print(report.table_text(k))
            print()
        o = report.output_json()
        print(f"Hover_Time {o['Hover_Time']:.2f} s, Max_Speed {o['Max_Speed']:g} m/s, "
              f"Max_Distance {o['Max_Distance']:.1f} m at {o['Speed_MFD']:g} m/s; wrote {out}/trims.npy, output.json, flight.json")
    if args.family:
        from ..physics.family import trim_ranges

        for v in args.family:
            ranges = trim_ranges(model, v)
            cur, pw = ranges["current"], ranges["power"]
            if cur.low is None:
                print(f"trim family at {v:g} m/s: no valid trim found")
            else:
                print(f"trim family at {v:g} m/s: current {cur.low:.2f}..{cur.high:.2f} A, "
                      f"total power {pw.low:.1f}..{pw.high:.1f} W over the valid trims found")
    return 0
