"""Benchmark the geometry stage on generated designs (one core): median seconds per design and where it goes.

    .venv/bin/python benchmarks/bench_geometry.py --n 100            # place → solids → mass/interf/drag → points
    .venv/bin/python benchmarks/bench_geometry.py --n 100 --files    # + B-rep, Geom.stp, cadfile.stl, pointCloud.npy

Prints per-step medians and the share of the total time per step. No assertions.
"""

from __future__ import annotations

import argparse
import collections
import os
import statistics
import tempfile
import time


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=100, help="number of generated designs (default 100)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--points", type=int, default=10_000)
    ap.add_argument("--files", action="store_true", help="also build B-rep solids and write all files")
    args = ap.parse_args(argv)
    try:
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})  # one core
    except (AttributeError, OSError):
        pass

    from aircraftverse.design.generator import Generator
    from aircraftverse.geometry.stage import build_geometry, write_cad

    gen = Generator()
    draws = [gen.draw(args.seed, k, compile=True) for k in range(1, args.n + 1)]
    build_geometry(draws[0].netlist, n_points=args.points)  # warm-up (imports, caches)
    if args.files:
        with tempfile.TemporaryDirectory() as tmp:
            write_cad(build_geometry(draws[0].netlist, n_points=args.points), tmp)

    totals, steps = [], collections.defaultdict(list)
    parts = []
    with tempfile.TemporaryDirectory() as tmp:
        for d in draws:
            t0 = time.perf_counter()
            res = build_geometry(d.netlist, n_points=args.points)
            t = dict(res.timings_s)
            if args.files:
                t.update(write_cad(res, tmp))
            totals.append(time.perf_counter() - t0)
            for k, v in t.items():
                steps[k].append(v)
            parts.append(len(res.assembly.parts))
    grand = sum(totals)
    print(f"designs: {len(draws)}  parts/design: median {statistics.median(parts)}, max {max(parts)}")
    print(f"whole stage: median {statistics.median(totals):.3f} s/design, mean {grand / len(totals):.3f}, "
          f"max {max(totals):.3f}  ({'with' if args.files else 'without'} B-rep/STEP/files)")
    print(f"{'step':15s} {'median s':>9s} {'mean s':>8s} {'share':>6s}")
    for k, v in sorted(steps.items(), key=lambda kv: -sum(kv[1])):
        print(f"{k:15s} {statistics.median(v):9.4f} {sum(v) / len(v):8.4f} {sum(v) / grand:6.1%}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
