"""Benchmark: ``predict`` per design with the shipped predictors (issue 11 target ≤ 10 ms per design, one core).

Generates designs, writes their files, and times reading + features + tokens + all six shipped
models (batched), against the real evaluation chain (geometry without STEP + flight dynamics) on
the same designs in the same run; prints ms per design and the ratio.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--n", type=int, default=200, help="designs to predict (default 200)")
    ap.add_argument("--baseline", type=int, default=10, help="designs to evaluate for the baseline (default 10)")
    ap.add_argument("--seed", type=int, default=11)
    args = ap.parse_args()
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    import torch

    torch.set_num_threads(1)
    from aircraftverse.catalog import Catalog
    from aircraftverse.cli import main as cli
    from aircraftverse.design.load import design_paths
    from aircraftverse.learn.predict import load_predictors, predict_designs
    from aircraftverse.pipeline.evaluate import EvaluateOptions, evaluate
    from aircraftverse.design.generator import Generator

    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp) / "designs"
        assert cli(["generate", "-n", str(args.n), "--seed", str(args.seed), "--out", str(root), "--no-progress"]) == 0
        folders = design_paths(root)
        models = load_predictors()
        predict_designs(folders[:5], models)  # warm caches (catalog, tokenizer, placement specs)
        runs = []
        for _ in range(3):
            t0 = time.perf_counter()
            frame = predict_designs(folders, models)
            runs.append((time.perf_counter() - t0) / len(folders))
        per_design = statistics.median(runs)
        catalog = Catalog.load()
        gen = Generator(catalog=catalog)
        opts = EvaluateOptions(artifacts=("output.json", "trims.npy"))
        evaluate(gen.design(args.seed, 1), catalog, opts)  # warm the kernels
        t0 = time.perf_counter()
        for k in range(1, args.baseline + 1):
            evaluate(gen.design(args.seed, k), catalog, opts)
        chain = (time.perf_counter() - t0) / args.baseline
    print(f"predict (6 models, {len(frame)} designs, one thread): {per_design * 1e3:.2f} ms per design "
          f"(runs {', '.join(f'{r * 1e3:.2f}' for r in runs)}); target <= 10 ms")
    print(f"evaluation chain (geometry without STEP + trim sweep with turns), same run: "
          f"{chain * 1e3:.0f} ms per design")
    print(f"ratio chain / predict: {chain / per_design:.0f}x")


if __name__ == "__main__":
    main()
