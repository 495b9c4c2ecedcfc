"""Benchmark: end-to-end dataset build rate (designs per hour) on this machine, per-stage breakdown, size, peak memory.

Builds ``--n`` designs (default 40) with ``--workers`` processes (default 2) into a temporary folder
and prints designs/h, the median and p95 seconds per design (all eight files), the median of every
stage, MiB per design, the projected time of the full AircraftVerse scale (27,714 designs), and the
ratio to a design-stage-only build (generate + compile + the three JSON files) run in the same
process as a baseline. With ``--before REV`` the same build also runs on the package as it was at
git revision REV (a temporary worktree), in the same run, and both columns are printed. With
``--memory`` it samples the resident memory of the build and all its worker processes (psutil).
The projection is given twice: from the wall-clock rate (what this machine did, other jobs included)
and from the CPU time of the build and its workers divided over the workers (what an otherwise idle
machine needs; the CPU time hardly depends on what else runs).
With ``--cold`` it builds the same designs three times, each in a fresh process with the kernels compiled
(as after ``make setup``): with an empty shape cache (cold: the first build after the install), with the
cache that a 200-design build of other designs left (warm), and again with its own shapes cached (repeat), and prints
the three columns; ``--compile`` also times ``aircraftverse compile`` with an empty numba cache.
Targets (issue 15): median <= 0.2 s and p95 <= 0.6 s per design; <= 1 MiB per design; 27,714
designs with 2 workers in <= 60 min. Issue 31: a 40-design build median <= 0.2 s, p95 <= 0.6 s; a
200-design build median <= 0.15 s.

    python benchmarks/bench_pipeline.py --n 200 --before 399c4d2
    python benchmarks/bench_pipeline.py --n 2000 --memory --no-baseline
    python benchmarks/bench_pipeline.py --n 40 --cold --compile
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

FULL_SCALE = 27_714
REPO = Path(__file__).resolve().parents[1]


def _peak_memory_sampler(stop: threading.Event, peak: list) -> None:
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


def _cpu_s() -> float:
    """CPU seconds of this process and of its finished children (the build's worker processes)."""
    import resource

    me, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def measure(n: int, workers: int, seed: int, turns: bool, memory: bool, baseline: bool) -> dict:
    """Build ``n`` designs and return the figures (JSON-ready)."""
    import pandas as pd

    from aircraftverse.pipeline.build import BuildSpec, build

    out: dict = {"n": n, "workers": workers, "seed": seed}
    with tempfile.TemporaryDirectory(prefix="av-bench-") as tmp:
        if baseline:
            t0 = time.perf_counter()
            build(BuildSpec(n=n, seed=seed, geometry=False), Path(tmp) / "base", workers=1, quiet=True)
            out["baseline_designs_per_h"] = n / (time.perf_counter() - t0) * 3600.0
        peak = [0]
        stop = threading.Event()
        sampler = threading.Thread(target=_peak_memory_sampler, args=(stop, peak), daemon=True) if memory else None
        if sampler:
            sampler.start()
        root = Path(tmp) / "full"
        cpu0 = _cpu_s()
        t0 = time.perf_counter()
        result = build(BuildSpec(n=n, seed=seed, turns=turns), root, workers=workers, quiet=True)
        wall = time.perf_counter() - t0
        out["cpu_s_per_design"] = (_cpu_s() - cpu0) / n
        stop.set()
        if sampler:
            sampler.join()
        out["summary"] = result.summary_line()
        df = pd.read_parquet(root / "index.parquet")
        out["mib_per_design"] = sum(p.stat().st_size for p in root.rglob("*") if p.is_file()) / 2**20 / n
    out["designs_per_h"] = n / wall * 3600.0
    out["full_scale_min"] = FULL_SCALE / out["designs_per_h"] * 60.0
    # what an otherwise idle machine needs: the CPU time of the build and its workers spread over the workers
    # (wall-clock rates on a shared machine measure the other jobs too)
    out["full_scale_cpu_min"] = FULL_SCALE * out["cpu_s_per_design"] / min(workers, os.cpu_count() or 1) / 60.0
    out["median_s"] = float(df["time_total_s"].median())
    out["p95_s"] = float(df["time_total_s"].quantile(0.95))
    if "time_cpu_s" in df:
        out["cpu_median_s"] = float(df["time_cpu_s"].median())
        out["cpu_p95_s"] = float(df["time_cpu_s"].quantile(0.95))
    cols = [c for c in df.columns if c.startswith("time_") and c not in ("time_total_s", "time_cpu_s")]
    out["stages_median_s"] = {c[5:-2]: float(v) for c, v in df[cols].median().sort_values(ascending=False).items()}
    out["status"] = {str(k): int(v) for k, v in df["status"].value_counts().items()}
    if memory:
        out["peak_gib"] = peak[0] / 2**30
    return out


def _run_json(args, env: dict, seed: int, n: int | None = None) -> dict:
    """:func:`measure` in a fresh process (``--json``) with ``env`` added to this one's environment."""
    cmd = [sys.executable, __file__, "--json", "--n", str(n or args.n), "--workers", str(args.workers),
           "--seed", str(seed), "--no-baseline"] + (["--no-turns"] if args.no_turns else []) \
        + (["--memory"] if args.memory else [])
    done = subprocess.run(cmd, env={**os.environ, **env}, check=True, capture_output=True, text=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def measure_at(rev: str, args) -> dict:
    """The same measurement on the package as it was at git revision ``rev`` (temporary worktree)."""
    with tempfile.TemporaryDirectory(prefix="av-before-") as tmp:
        tree = Path(tmp) / "tree"
        subprocess.run(["git", "-C", str(REPO), "worktree", "add", "--detach", str(tree), rev],
                       check=True, capture_output=True)
        try:
            return _run_json(args, {"PYTHONPATH": str(tree / "src")}, args.seed)
        finally:
            subprocess.run(["git", "-C", str(REPO), "worktree", "remove", "--force", str(tree)], capture_output=True)


#: designs of the build that fills the shape cache before the warm column (the size of ``make run``'s)
PREFILL_DESIGNS = 200


def measure_cold_warm(args) -> list[tuple[str, dict]]:
    """The same build three times, each in a fresh process, kernels compiled (as after ``make setup``): with an
    empty shape cache (cold: the first build after the install), with the cache that a build of
    ``PREFILL_DESIGNS`` other designs (seed + 1, the size of ``make run``'s) left (warm), and again with its
    own shapes cached (repeat)."""
    from aircraftverse.physics.warmup import compile_kernels

    compile_kernels()
    with tempfile.TemporaryDirectory(prefix="av-cache-") as tmp:
        first, other = {"AIRCRAFTVERSE_CACHE": f"{tmp}/a"}, {"AIRCRAFTVERSE_CACHE": f"{tmp}/b"}
        cold = _run_json(args, first, args.seed)
        _run_json(args, other, args.seed + 1, max(args.n, PREFILL_DESIGNS))
        warm = _run_json(args, other, args.seed)
        repeat = _run_json(args, first, args.seed)
    return [("cold", cold), ("warm", warm), ("repeat", repeat)]


def compile_seconds() -> float:
    """Seconds ``aircraftverse compile`` takes with an empty numba cache (a fresh process)."""
    with tempfile.TemporaryDirectory(prefix="av-numba-") as tmp:
        code = "from aircraftverse.physics.warmup import compile_kernels\nif __name__ == '__main__':\n" \
               "    print(compile_kernels())"
        done = subprocess.run([sys.executable, "-c", code], env={**os.environ, "NUMBA_CACHE_DIR": tmp}, check=True,
                              capture_output=True, text=True)
        return float(done.stdout.strip().splitlines()[-1])


def _report(now: dict, before: dict | None, columns: list[tuple[str, dict]] | None = None) -> None:
    cols = columns or [("now", now)] + ([(f"at {before['rev']}", before)] if before else [])
    print(now["summary"])
    print(f"\n{'':34}" + "".join(f"{name:>16}" for name, _ in cols) + ("  ratio now/before" if before else ""))
    rows = [("designs/h (2 workers)", "designs_per_h", "{:,.0f}"), ("median s per design", "median_s", "{:.3f}"),
            ("p95 s per design", "p95_s", "{:.3f}"),
            ("median CPU s per design", "cpu_median_s", "{:.3f}"), ("p95 CPU s per design", "cpu_p95_s", "{:.3f}"),
            ("MiB per design", "mib_per_design", "{:.3f}"),
            ("CPU s per design (build + workers)", "cpu_s_per_design", "{:.3f}"),
            (f"{FULL_SCALE:,} designs [min], wall rate", "full_scale_min", "{:.1f}"),
            (f"{FULL_SCALE:,} designs [min], CPU time", "full_scale_cpu_min", "{:.1f}")]
    for label, key, fmt in rows:
        if any(key not in c for _, c in cols):
            continue
        line = f"{label:34}" + "".join(f"{fmt.format(c[key]):>16}" for _, c in cols)
        if before:
            line += f"  {now[key] / before[key]:.3f}"
        print(line)
    if "baseline_designs_per_h" in now:
        print(f"ratio to the design-only baseline ({now['baseline_designs_per_h']:,.0f}/h): "
              f"{now['designs_per_h'] / now['baseline_designs_per_h']:.4f}")
    if "peak_gib" in now:
        print(f"peak resident memory (build + workers): {now['peak_gib']:.2f} GiB"
              + (f" (before {before['peak_gib']:.2f} GiB)" if before and "peak_gib" in before else ""))
    print("median seconds per design and stage:")
    for stage, sec in now["stages_median_s"].items():
        old = before["stages_median_s"].get(stage) if before else None
        others = "".join(f"   ({name} {c['stages_median_s'].get(stage, float('nan')):.3f})" for name, c in cols[1:]) \
            if columns else ""
        print(f"  {stage:<26} {sec:8.3f}" + (f"   (before {old:.3f})" if old is not None else "") + others)
    print("status:", ", ".join(f"{k} {v}" for k, v in now["status"].items()))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=40)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=123)
    ap.add_argument("--no-turns", action="store_true")
    ap.add_argument("--memory", action="store_true", help="sample the peak resident memory (needs psutil)")
    ap.add_argument("--no-baseline", action="store_true")
    ap.add_argument("--before", metavar="REV", help="also measure the package at this git revision, same run")
    ap.add_argument("--json", action="store_true", help="print the figures as one JSON line (no report)")
    ap.add_argument("--cold", action="store_true",
                    help="cold and warm side by side: the build with an empty shape cache, with the cache of a build "
                         "of other designs, and again with its own (each in a fresh process, kernels compiled)")
    ap.add_argument("--compile", action="store_true", help="also time `aircraftverse compile`, empty numba cache")
    args = ap.parse_args()
    if args.compile:
        print(f"aircraftverse compile, empty numba cache: {compile_seconds():.1f} s")
    if args.cold:
        columns = measure_cold_warm(args)
        _report(columns[0][1], None, columns)
        return
    before = None
    if args.before:
        before = measure_at(args.before, args)
        before["rev"] = args.before
    now = measure(args.n, args.workers, args.seed, not args.no_turns, args.memory, not args.no_baseline)
    if args.json:
        print(json.dumps(now))
        return
    _report(now, before)


if __name__ == "__main__":
    main()
