"""Validation of the flight-dynamics model where one trim cannot be matched: trim families.

An over-actuated design has a family of trims at each speed and the original FDM's simplex stops
at an arbitrary member, so its rows scatter (design_12: 187–220 A over 0–3 m/s). For every
trimmed row of the AircraftVerse reference designs this prints whether the reference's battery
current lies inside the range of currents over our model's valid trims at that speed
(:func:`aircraftverse.physics.trim_range`: 128 unpolished samples first, then 512 samples with
SLSQP polishing for the rows outside), and how far outside it is otherwise. It also counts the
rows within 1 % of the fast solver's own pick, for comparison. No assertion; it only prints.

Usage: python benchmarks/bench_fdm_families.py [--designs design_1,design_3]
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

SHARED = ROOT / ".." / "shared"

#: the reference tables are printed with two decimals
ROUNDING = 5e-4


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--designs", default="design_1,design_2,design_3,design_10,design_11,design_12,design_14")
    args = ap.parse_args()

    from aircraftverse.physics import sweep, trim_range
    from aircraftverse.pipeline.reference import design_model

    warnings.simplefilter("ignore")   # SLSQP's finite-difference warnings near bounds
    total = inside_total = pick_total = 0
    print(f"{'design':<10} {'rows':>5} {'in family':>10} {'pick ±1 %':>10}  outside (ref A: our range)")
    for name in [d for d in args.designs.split(",") if d]:
        folder = SHARED / "reference" / "aircraftverse" / name
        if not folder.is_dir():
            continue
        t0 = time.perf_counter()
        dm = design_model(folder, fit_reference_drag=True)
        model, ref = dm.model, dm.reference.trims
        ours = sweep(model).trims_array()
        rows = [v for v in range(ref.shape[0]) if ref[v].any()]
        inside, outside = 0, []
        pick = sum(bool(ours[v].any()) and abs(ours[v, 7] / ref[v, 7] - 1) <= 0.01 for v in rows)
        for v in rows:
            r = trim_range(model, float(v), samples=128, polish=False)
            if not r.contains(ref[v, 7], ROUNDING):
                r = trim_range(model, float(v), samples=512, polish=True)
            if r.contains(ref[v, 7], ROUNDING):
                inside += 1
            elif r.low is None:
                outside.append(f"{v} m/s {ref[v, 7]:.1f}: no valid trim")
            else:
                gap = min(abs(ref[v, 7] / r.low - 1), abs(ref[v, 7] / r.high - 1))
                outside.append(f"{v} m/s {ref[v, 7]:.1f}: {r.low:.1f}–{r.high:.1f} ({100 * gap:.1f} %)")
        total += len(rows)
        inside_total += inside
        pick_total += pick
        print(f"{name:<10} {len(rows):>5} {inside:>10} {pick:>10}  {'; '.join(outside)}  "
              f"[{time.perf_counter() - t0:.0f} s]")
    if total:
        print(f"all: {inside_total}/{total} reference rows inside our trim family "
              f"({100 * inside_total / total:.0f} %); "
              f"{pick_total}/{total} within 1 % of the fast solver's pick")
    return 0


if __name__ == "__main__":
    sys.exit(main())
