"""Train the shipped generative model (``src/aircraftverse/learn/generative_model/``) on a dataset.

``train --model generative`` in a work folder (resumable: its surrogate-labelled corpus and its epochs are kept
there), then the checkpoint's two files copied into the package (``model.json``, ``weights.npz``):

    python tools/train_generative.py --data av20k --surrogate-designs 100000     # av20k: build --n 20000 --seed 0
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

MAX_BYTES = 20 * 2**20


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", required=True, help="dataset folder")
    ap.add_argument("--surrogate-designs", type=int, default=100000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--work", default=None, help="work folder (default: the user's cache folder)")
    args = ap.parse_args()
    from aircraftverse._cache import cache_folder
    from aircraftverse.cli import main as cli
    from aircraftverse.learn.generative import DEFAULT_MODEL

    work = Path(args.work) if args.work else cache_folder() / "generative-train"
    rc = cli(["train", "--model", "generative", "--data", args.data, "--out", str(work), "--force",
              "--seed", str(args.seed), "--surrogate-designs", str(args.surrogate_designs)])
    if rc:
        return rc
    files = [work / "model.json", work / "weights.npz"]
    size = sum(f.stat().st_size for f in files)
    if size > MAX_BYTES:
        print(f"the model is {size / 2**20:.1f} MB, over the 20 MB the package allows", file=sys.stderr)
        return 1
    DEFAULT_MODEL.mkdir(parents=True, exist_ok=True)
    for f in files:
        shutil.copyfile(f, DEFAULT_MODEL / f.name)
    print(f"shipped {size / 2**20:.2f} MB -> {DEFAULT_MODEL}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
