"""Benchmark: end-to-end dataset build rate (designs per hour) on this machine, per-stage breakdown, peak memory.

Builds ``--n`` designs (default 40) with ``--workers`` processes (default 2) into a temporary folder
and prints designs/h, the median seconds of every stage, and the ratio to a design-stage-only
build (generate + compile + the three JSON files) run in the same process as a baseline. With
``--memory`` it samples the resident memory of the build and all its worker processes (psutil)
and prints the peak. Targets (issue 6): ≥ 5,000 designs/h on 2 cores; < 2 GB peak for 2,000 designs.

    python benchmarks/bench_pipeline.py --n 40
    python benchmarks/bench_pipeline.py --n 2000 --memory --no-baseline
"""

from __future__ import annotations

import argparse
import tempfile
import threading
import time
from pathlib import Path

import pandas as pd

from aircraftverse.pipeline.build import BuildSpec, build


def _peak_memory_sampler(stop: threading.Event, peak: list) -> None:
    import os

    import psutil

    me = psutil.Process(os.getpid())
    while not stop.is_set():
        try:
            procs = [me, *me.children(recursive=True)]
            rss = sum(p.memory_info().rss for p in procs if p.is_running())
            peak[0] = max(peak[0], rss)
        except (psutil.NoSuchProcess, psutil.AccessDenied):
            pass
        stop.wait(0.2)


def run(n: int, workers: int, seed: int, turns: bool, memory: bool, root: Path) -> tuple[float, pd.DataFrame, float]:
    peak = [0]
    stop = threading.Event()
    sampler = threading.Thread(target=_peak_memory_sampler, args=(stop, peak), daemon=True) if memory else None
    if sampler:
        sampler.start()
    t0 = time.perf_counter()
    result = build(BuildSpec(n=n, seed=seed, turns=turns), root, workers=workers, quiet=True)
    wall = time.perf_counter() - t0
    stop.set()
    if sampler:
        sampler.join()
    df = pd.read_parquet(root / "index.parquet")
    print(result.summary_line())
    return n / wall * 3600.0, df, peak[0] / 2**30


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=40)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=123)
    ap.add_argument("--no-turns", action="store_true")
    ap.add_argument("--memory", action="store_true", help="sample the peak resident memory (needs psutil)")
    ap.add_argument("--no-baseline", action="store_true")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="av-bench-") as tmp:
        base_rate = None
        if not args.no_baseline:
            t0 = time.perf_counter()
            build(BuildSpec(n=args.n, seed=args.seed, geometry=False), Path(tmp) / "base", workers=1, quiet=True)
            base_rate = args.n / (time.perf_counter() - t0) * 3600.0
        rate, df, peak_gib = run(args.n, args.workers, args.seed, not args.no_turns, args.memory, Path(tmp) / "full")
        size_mib = sum(p.stat().st_size for p in (Path(tmp) / "full").rglob("*") if p.is_file()) / 2**20
    print(f"\nend to end: {rate:,.0f} designs/h with {args.workers} workers (target >= 5,000/h)"
          + (f"; ratio to the design-only baseline ({base_rate:,.0f}/h): {rate / base_rate:.4f}" if base_rate else ""))
    print(f"dataset size: {size_mib / args.n:.2f} MiB per design")
    if args.memory:
        print(f"peak resident memory (build + workers): {peak_gib:.2f} GiB (target < 2 GiB for 2,000 designs)")
    cols = [c for c in df.columns if c.startswith("time_") and c != "time_total_s"]
    stages = df[cols].median().sort_values(ascending=False)
    total = df["time_total_s"].median()
    print(f"median seconds per design and stage (total {total:.3f} s):")
    for col, sec in stages.items():
        print(f"  {col[5:-2]:<26} {sec:8.3f}")
    print("status:", ", ".join(f"{k} {v}" for k, v in df["status"].value_counts().items()))


if __name__ == "__main__":
    main()
