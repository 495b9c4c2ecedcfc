"""Train the shipped default predictors (``src/aircraftverse/learn/predictors/``) on a dataset's training split.

One ``ours`` checkpoint per prediction column, with the ``ship`` profile (the benchmark's boosting
with fewer, smaller trees, so that all of them stay under 20 MB); prints each model's test metrics.

    python tools/train_predictors.py --data av20k       # av20k = aircraftverse build --n 20000 --seed 0 ...
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

TASKS = ("hover", "hover_time", "mass", "max_distance", "max_speed", "interference")
MAX_BYTES = 20 * 2**20


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", required=True, help="dataset folder")
    ap.add_argument("--out", default=None, help="default: the package's predictors folder")
    args = ap.parse_args()
    from aircraftverse.learn.data import load_learning_set
    from aircraftverse.learn.models import PROFILES
    from aircraftverse.learn.predict import DEFAULT_PREDICTORS
    from aircraftverse.learn.tasks import TASKS as ALL
    from aircraftverse.learn.train import train, write_checkpoint

    out = Path(args.out) if args.out else DEFAULT_PREDICTORS
    data = load_learning_set(args.data, quiet=False)
    tmp = out.with_name(out.name + ".new")
    shutil.rmtree(tmp, ignore_errors=True)
    for name in TASKS:
        outcome = train(data, ALL[name], "ours", PROFILES["ship"], seed=0)
        write_checkpoint(outcome, tmp / name, data, curve=False)  # small package: the curve is in metrics.json
        print(name, {k: round(v, 4) for k, v in outcome.metrics["test"].items()}, f"{outcome.train_seconds:.1f} s",
              flush=True)
    size = sum(p.stat().st_size for p in tmp.rglob("*") if p.is_file())
    print(f"{size / 2**20:.1f} MiB in {tmp}")
    if size > MAX_BYTES:
        print("too large: not installed", file=sys.stderr)
        return 1
    shutil.rmtree(out, ignore_errors=True)
    tmp.rename(out)
    print(f"installed in {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
