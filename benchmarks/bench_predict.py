"""Benchmark: ``predict`` per design with the shipped predictors (issue 11 target ≤ 10 ms per design, one core).

Generates designs, writes their files, and times reading + features + tokens + all six shipped
models (batched), against the real evaluation chain (geometry without STEP + flight dynamics) on
the same designs in the same run; prints ms per design and the ratio. With ``--before REV`` the
predict timing also runs on the package as it was at that git revision (a temporary worktree),
alternating with the current code in fresh processes, so both see the same machine load::

    python benchmarks/bench_predict.py --n 200 --before 89a1df3
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def _timed_runs(n: int, seed: int) -> list:
    """Seconds per design of three ``predict_designs`` passes over ``n`` generated designs (caches warmed)."""
    import torch

    torch.set_num_threads(1)
    from aircraftverse.cli import main as cli
    from aircraftverse.design.load import design_paths
    from aircraftverse.learn.predict import load_predictors, predict_designs

    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp) / "designs"
        assert cli(["generate", "-n", str(n), "--seed", str(seed), "--out", str(root), "--no-progress"]) == 0
        folders = design_paths(root)
        models = load_predictors()
        predict_designs(folders[:5], models)  # warm caches (catalog, tokenizer, placement specs)
        runs = []
        for _ in range(3):
            t0 = time.perf_counter()
            predict_designs(folders, models)
            runs.append((time.perf_counter() - t0) / len(folders))
    return runs


def _compare(args) -> None:
    """Alternate fresh processes of the current package and the one at ``args.before``; print both and the ratio."""
    env_now = {**os.environ, "OMP_NUM_THREADS": "1"}
    cmd = [sys.executable, __file__, "--json", "--n", str(args.n), "--seed", str(args.seed)]
    runs = {"now": [], "before": []}
    with tempfile.TemporaryDirectory(prefix="av-before-") as tmp:
        tree = Path(tmp) / "tree"
        subprocess.run(["git", "-C", str(REPO), "worktree", "add", "--detach", str(tree), args.before],
                       check=True, capture_output=True)
        try:
            env_before = {**env_now, "PYTHONPATH": str(tree / "src")}
            for _ in range(args.rounds):
                for key, env in (("before", env_before), ("now", env_now)):
                    done = subprocess.run(cmd, env=env, check=True, capture_output=True, text=True)
                    runs[key] += json.loads(done.stdout.strip().splitlines()[-1])
        finally:
            subprocess.run(["git", "-C", str(REPO), "worktree", "remove", "--force", str(tree)], capture_output=True)
    now, before = statistics.median(runs["now"]), statistics.median(runs["before"])
    for key, med in (("now", now), (f"at {args.before}", before)):
        src = runs["now" if key == "now" else "before"]
        print(f"predict {key:>12}: {med * 1e3:.2f} ms per design (median of {len(src)} passes: "
              f"{', '.join(f'{r * 1e3:.2f}' for r in src)})")
    print(f"ratio now / before: {now / before:.3f}; target <= 10 ms")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--n", type=int, default=200, help="designs to predict (default 200)")
    ap.add_argument("--baseline", type=int, default=10, help="designs to evaluate for the baseline (default 10)")
    ap.add_argument("--seed", type=int, default=11)
    ap.add_argument("--before", metavar="REV", help="also time the package at this git revision, same run")
    ap.add_argument("--rounds", type=int, default=3, help="with --before: alternations of the two (default 3)")
    ap.add_argument("--json", action="store_true", help=argparse.SUPPRESS)  # one timing, as JSON (for --before)
    args = ap.parse_args()
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    if args.json:
        print(json.dumps(_timed_runs(args.n, args.seed)))
        return
    if args.before:
        _compare(args)
        return
    from aircraftverse.catalog import Catalog
    from aircraftverse.design.generator import Generator
    from aircraftverse.pipeline.evaluate import EvaluateOptions, evaluate

    runs = _timed_runs(args.n, args.seed)
    per_design = statistics.median(runs)
    catalog = Catalog.load()
    gen = Generator(catalog=catalog)
    opts = EvaluateOptions(artifacts=("output.json", "trims.npy"))
    evaluate(gen.design(args.seed, 1), catalog, opts)  # warm the kernels
    t0 = time.perf_counter()
    for k in range(1, args.baseline + 1):
        evaluate(gen.design(args.seed, k), catalog, opts)
    chain = (time.perf_counter() - t0) / args.baseline
    print(f"predict (6 models, {args.n} designs, one thread): {per_design * 1e3:.2f} ms per design "
          f"(runs {', '.join(f'{r * 1e3:.2f}' for r in runs)}); target <= 10 ms")
    print(f"evaluation chain (geometry without STEP + trim sweep with turns), same run: "
          f"{chain * 1e3:.0f} ms per design")
    print(f"ratio chain / predict: {chain / per_design:.0f}x")


if __name__ == "__main__":
    main()
