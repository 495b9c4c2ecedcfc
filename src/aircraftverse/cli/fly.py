"""``aircraftverse fly``: trim a design (tree, folder or SwRI namelist) and write its flight labels."""

from __future__ import annotations

import json
from pathlib import Path

from ..errors import PhysicsError
from ..physics.outputs import HOVER_TIME, INTERFERENCES, MAX_DISTANCE, MAX_SPEED, FlightMetrics
from ._options import finite_float
from ._output import check_folder, check_image

FLY_FILES = ("trims.npy", "output.json", "flight.json")


def register(subparsers) -> None:
    """Add the ``fly`` subcommand."""
    p = subparsers.add_parser(
        "fly",
        help="trim a design over 0-50 m/s and write trims.npy, output.json and flight.json",
        description=(
            "Trim a design over the speed sweep with the open SwRI-compatible flight-dynamics model "
            "and write trims.npy, output.json and flight.json (the full record) to DIR."
        ),
    )
    p.add_argument("design", metavar="DESIGN_OR_INP",
                   help="a design folder, design_tree.json, design_seq.json, design_low_level.json, "
                        "or an SwRI FDM namelist (*.inp)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (new, empty, or an earlier fly output)")
    p.add_argument("--turns", action="store_true",
                   help="also run the two turning passes (output.json then follows the last one)")
    p.add_argument("--solver", choices=("fast", "reference"), default="fast", help="trim solver (default fast)")
    p.add_argument("--radii", nargs=2, type=finite_float(-1e6, 1e6, nonzero_below=1.0), metavar=("R1", "R2"),
                   help="turn radii in m, |R| >= 1 (default 500 -300)")
    p.add_argument("--plot", metavar="PNG", help="also draw the trims table to this picture file")
    p.add_argument("--family", type=finite_float(0.0, 100.0), action="append", metavar="SPEED",
                   help="also print the range of current and power over all valid straight trims at SPEED m/s "
                        "(0..100; over-actuated designs have a family of trims; repeatable)")
    p.add_argument("--quiet", action="store_true", help="do not print the trims table")
    p.add_argument("--force", action="store_true", help="write into a folder (or over a --plot file) that holds "
                                                        "other files (only this command's files are replaced)")
    p.set_defaults(func=run)


def _load(path: Path):
    from ..physics import model_from_namelist_file
    from ..pipeline.reference import design_model

    if not path.exists():
        raise PhysicsError("no such file or folder", file=str(path))
    if path.is_file() and path.suffix.lower() in (".inp", ".nml", ".namelist"):
        return model_from_namelist_file(path), {"interferences": 0}
    if path.is_file() and path.suffix.lower() != ".json":
        text = path.read_text(encoding="utf-8", errors="replace").lstrip()
        if text.startswith("&"):
            return model_from_namelist_file(path), {"interferences": 0}
        raise PhysicsError("expected a design JSON, a design folder or an SwRI namelist (*.inp)", file=str(path))
    dm = design_model(path, count_interferences=True, checked=True)
    return dm.model, {"interferences": dm.interferences}


def plot_trims(report, fmt: str = "png") -> bytes:
    """Picture of the straight-flight trims table against speed; excluded speeds that converged are marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from ..physics.outputs import TRIMS_COLUMNS, TRIMS_UNITS

    t = report.trims_array()
    v = np.arange(t.shape[0])
    ok = t.any(axis=1)
    excluded = [p for p in report.passes[0].points if p.converged and not p.is_valid]
    fig, axes = plt.subplots(3, 4, figsize=(14, 8), sharex=True)
    for k, ax in enumerate(axes.flat):
        ax.plot(v[ok], t[ok, k], "o-", ms=3, label="trimmed")
        if excluded:
            ax.plot([p.speed_m_s for p in excluded], [p.summary_row()[k] for p in excluded], "x", color="#d62728",
                    ms=5, label="converged, excluded by a limit")
        ax.set_title(f"{TRIMS_COLUMNS[k]} [{TRIMS_UNITS[k]}]", fontsize=9)
        ax.set_xlim(0, t.shape[0] - 1)
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("speed [m/s]")
    if not ok.any():
        fig.text(0.5, 0.5, "no trimmed speed: this design cannot hold any speed of the sweep",
                 ha="center", va="center", fontsize=14, color="#d62728",
                 bbox=dict(facecolor="white", edgecolor="#d62728"))
    elif excluded:
        axes.flat[0].legend(fontsize=8, loc="best")
    n_ok = int(ok.sum())
    fig.suptitle(f"{report.model_name}: straight-flight trims ({n_ok} of {t.shape[0]} speeds trimmed)")
    fig.tight_layout()
    from .._io import figure_bytes

    return figure_bytes(fig, fmt)


def run(args) -> int:
    """Run ``fly``; returns the exit code."""
    from .._io import npy_bytes, write_atomic, write_folder
    from ..physics.sweep import sweep

    out = check_folder(args.out, FLY_FILES, force=args.force)
    plot_format = check_image(args.plot, force=args.force, option="--plot") if args.plot else None
    model, extras = _load(Path(args.design))
    report = sweep(model, turns=args.turns, solver=args.solver, radii=args.radii,
                   interferences=int(extras.get("interferences") or 0))
    picture = plot_trims(report, plot_format) if plot_format else None
    write_folder(out, {"trims.npy": npy_bytes(report.trims_array()),
                       "output.json": json.dumps(report.output_json(), indent=1) + "\n",
                       "flight.json": json.dumps(report.record(), indent=1, allow_nan=False) + "\n"})
    if picture is not None:
        write_atomic(args.plot, picture)
    if not args.quiet:
        for k in range(len(report.passes)):
            print(report.table_text(k))
            print()
        o = report.output_json()
        m = FlightMetrics.from_output(o)
        # without --turns the metrics are the straight pass's; evaluate and build run the turns, and
        # the last turn's metrics win there (fdm-spec §1.11), so they can differ for one design
        which = "" if args.turns else " (straight flight only; evaluate and build add the turns: --turns)"
        print(f"{HOVER_TIME} {m.hover_time_s:.2f} s, {MAX_SPEED} {m.max_speed_m_s:g} m/s, "
              f"{MAX_DISTANCE} {m.max_distance_m:.1f} m at {o['Speed_MFD']:g} m/s{which}, {INTERFERENCES} "
              f"{int(m.interferences)}; wrote {out}/trims.npy, output.json, flight.json")
    for v in args.family or ():
        from ..physics.family import trim_ranges

        ranges = trim_ranges(model, v)
        cur, pw = ranges["current"], ranges["power"]
        if cur.low is None:
            print(f"trim family at {v:g} m/s: no valid trim found")
        else:
            print(f"trim family at {v:g} m/s: current {cur.low:.2f}..{cur.high:.2f} A, "
                  f"total power {pw.low:.1f}..{pw.high:.1f} W over the valid trims found")
    return 0
