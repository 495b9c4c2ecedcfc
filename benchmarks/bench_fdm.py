"""Benchmark of the flight-dynamics trim sweep: fast solver vs the reference (original) procedure.

For each model (the SwRI 8-propeller example and the AircraftVerse reference designs found in
../shared) it times a full straight sweep (0..50 m/s) with the fast solver (median of several runs),
the full sweep with both turning passes as the dataset builder runs it (``sweep(model, turns=True)``,
median), and once the straight sweep with the reference Nelder–Mead solver, and prints the
speed-up and trimmed-speed counts.
Targets: fast sweep <= 20 ms per design, >= 50x faster than the reference with at least as many
trimmed speeds. No assertion: it only prints (ratios are within this one process).

Usage: python benchmarks/bench_fdm.py [--repeat N] [--no-reference] [--designs design_1,design_3]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

SHARED = ROOT / ".." / "shared"


def models(names):
    from aircraftverse.physics import AircraftModel, model_from_design

    inp = SHARED / "reference" / "swri_fdm_example" / "fdm_input_8prop.inp"
    if inp.is_file():
        yield "swri_8prop", AircraftModel.from_namelist(inp)
    for name in names:
        folder = SHARED / "reference" / "aircraftverse" / name
        if folder.is_dir():
            yield name, model_from_design(folder, fit_reference_drag=True)[0]


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--no-reference", action="store_true")
    ap.add_argument("--designs", default="design_1,design_2,design_3,design_10,design_11,design_12,design_14")
    args = ap.parse_args()
    from aircraftverse.physics import sweep

    print(f"{'model':<12} {'fast ms':>9} {'trimmed':>8} {'turns ms':>9} {'ref s':>8} {'trimmed':>8} {'speed-up':>9}")
    ratios, fast_all, full_all = [], [], []
    for name, model in models([d for d in args.designs.split(",") if d]):
        sweep(model)  # warm-up (caches the vectorised model)
        times = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            rep = sweep(model)
            times.append(time.perf_counter() - t0)
        fast_ms = statistics.median(times) * 1e3
        n_fast = sum(p.is_valid for p in rep.straight.points)
        full = []
        for _ in range(max(1, args.repeat // 2)):
            t0 = time.perf_counter()
            sweep(model, turns=True)
            full.append(time.perf_counter() - t0)
        full_ms = statistics.median(full) * 1e3
        fast_all.append(fast_ms)
        full_all.append(full_ms)
        if args.no_reference:
            print(f"{name:<12} {fast_ms:9.1f} {n_fast:8d} {full_ms:9.1f}")
            continue
        t0 = time.perf_counter()
        ref = sweep(model, solver="reference")
        ref_s = time.perf_counter() - t0
        n_ref = sum(p.is_valid for p in ref.straight.points)
        ratio = ref_s * 1e3 / fast_ms
        ratios.append(ratio)
        print(f"{name:<12} {fast_ms:9.1f} {n_fast:8d} {full_ms:9.1f} {ref_s:8.2f} {n_ref:8d} {ratio:8.0f}x")
    if fast_all:
        print(f"median fast straight sweep {statistics.median(fast_all):.1f} ms, with turns {statistics.median(full_all):.1f} ms")
    if ratios:
        print(f"median speed-up {statistics.median(ratios):.0f}x over {len(ratios)} models")
    return 0


if __name__ == "__main__":
    sys.exit(main())
