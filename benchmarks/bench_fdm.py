"""Benchmark of the flight-dynamics trim sweep: fast solver vs the reference (original) procedure.

For each model (the SwRI 8-propeller example and the AircraftVerse reference designs found in
../shared) it times a full straight sweep (0..50 m/s) with the fast solver (median of several runs),
the full sweep with both turning passes as the dataset builder runs it (``sweep(model, turns=True)``,
median), and once the straight sweep with the reference Nelder–Mead solver, and prints the
speed-up and trimmed-speed counts. With the compiled kernel available (numba, see
``aircraftverse.physics._kernels``) it also times the pure-numpy fallback in the same run
(``--no-numpy`` skips that).
Targets: fast sweep <= 20 ms per design, >= 50x faster than the reference with at least as many
trimmed speeds. No assertion: it only prints (ratios are within this one process).

Usage: python benchmarks/bench_fdm.py [--repeat N] [--no-reference] [--no-numpy] [--designs design_1,design_3]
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
    from aircraftverse.physics import model_from_namelist_file
    from aircraftverse.pipeline.reference import design_model

    inp = SHARED / "reference" / "swri_fdm_example" / "fdm_input_8prop.inp"
    if inp.is_file():
        yield "swri_8prop", model_from_namelist_file(inp)
    for name in names:
        folder = SHARED / "reference" / "aircraftverse" / name
        if folder.is_dir():
            yield name, design_model(folder, fit_reference_drag=True).model


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--no-reference", action="store_true")
    ap.add_argument("--no-numpy", action="store_true", help="do not time the numpy fallback of the compiled kernel")
    ap.add_argument("--designs", default="design_1,design_2,design_3,design_10,design_11,design_12,design_14")
    args = ap.parse_args()
    from aircraftverse.physics import _kernels, sweep
    from aircraftverse.physics.oracle import NumpyTrimProblem

    numpy_too = _kernels.AVAILABLE and not args.no_numpy
    print(f"kernel: {'numba' if _kernels.AVAILABLE else 'numpy only'}")
    print(f"{'model':<12} {'fast ms':>9} {'trimmed':>8} {'turns ms':>9}"
          + (f" {'np ms':>8} {'np turns':>9}" if numpy_too else "")
          + f" {'ref s':>8} {'trimmed':>8} {'speed-up':>9}")
    ratios, fast_all, full_all, np_all, np_full_all = [], [], [], [], []

    def timed(model, repeat, **kw):
        times, rep = [], None
        for _ in range(repeat):
            t0 = time.perf_counter()
            rep = sweep(model, **kw)
            times.append(time.perf_counter() - t0)
        return statistics.median(times) * 1e3, rep

    for name, model in models([d for d in args.designs.split(",") if d]):
        sweep(model, turns=True)  # warm-up (caches the vectorised model, imports the LP solver)
        fast_ms, rep = timed(model, args.repeat)
        n_fast = sum(p.is_valid for p in rep.straight.points)
        full_ms, _ = timed(model, max(1, args.repeat // 2), turns=True)
        fast_all.append(fast_ms)
        full_all.append(full_ms)
        extra = ""
        if numpy_too:
            np_ms, _ = timed(model, max(1, args.repeat // 2), problem_type=NumpyTrimProblem)
            np_full, _ = timed(model, 1, turns=True, problem_type=NumpyTrimProblem)
            np_all.append(np_ms)
            np_full_all.append(np_full)
            extra = f" {np_ms:8.1f} {np_full:9.1f}"
        if args.no_reference:
            print(f"{name:<12} {fast_ms:9.1f} {n_fast:8d} {full_ms:9.1f}{extra}")
            continue
        t0 = time.perf_counter()
        ref = sweep(model, solver="reference")
        ref_s = time.perf_counter() - t0
        n_ref = sum(p.is_valid for p in ref.straight.points)
        ratio = ref_s * 1e3 / fast_ms
        ratios.append(ratio)
        print(f"{name:<12} {fast_ms:9.1f} {n_fast:8d} {full_ms:9.1f}{extra} {ref_s:8.2f} {n_ref:8d} {ratio:8.0f}x")
    if fast_all:
        print(f"median fast straight sweep {statistics.median(fast_all):.1f} ms, "
              f"with turns {statistics.median(full_all):.1f} ms")
    if np_all:
        print(f"numpy fallback: median straight {statistics.median(np_all):.1f} ms, "
              f"with turns {statistics.median(np_full_all):.1f} ms")
    if ratios:
        print(f"median speed-up {statistics.median(ratios):.0f}x over {len(ratios)} models")
    return 0


if __name__ == "__main__":
    sys.exit(main())
