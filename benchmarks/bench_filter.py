"""Benchmark: the learned generation filter (paper App. E) — share of hovering designs at a fixed budget.

Builds ``--n`` designs of ``--seed`` twice with the same options, without and with ``--filter CKPT``,
and reports the share of hovering designs in each, the draws the filter screened, and the recall it
reached on a held-back check set: the unfiltered designs (a seed never trained on), of which the
hovering ones the filter would have passed. Writes ``--out``/filter.json and filter_enrichment.png.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np


def _hover(root: Path) -> dict[int, float]:
    import pandas as pd

    idx = pd.read_parquet(root / "index.parquet")
    return dict(zip(idx["k"].astype(int), idx["Hover_Time"].fillna(0.0)))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--checkpoint", required=True, help="a hover checkpoint folder")
    ap.add_argument("--n", type=int, default=500)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--recall", type=float, default=0.9)
    ap.add_argument("--work", default="/tmp/av-filter-bench", help="where the two builds go (resumable)")
    ap.add_argument("--out", default="docs/filter", help="folder for filter.json and the figure")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    from aircraftverse.cli import main as cli
    from aircraftverse.learn.filter import load_filter

    work = Path(args.work)
    common = ["--n", str(args.n), "--seed", str(args.seed), "--workers", str(args.workers), "-q", "--no-turns",
              "--artifacts", "learning", "--points", "1000", "--resume"]
    seconds = {}
    for name, extra in (("random", []), ("filtered", ["--filter", args.checkpoint, "--recall", str(args.recall)])):
        t0 = time.perf_counter()
        assert cli(["build", *common, "--out", str(work / name), *extra]) == 0
        seconds[name] = time.perf_counter() - t0
    plain, filtered = _hover(work / "random"), _hover(work / "filtered")
    filt = load_filter(args.checkpoint, args.recall)
    screening = [json.loads(line) for line in (work / "filtered" / "screening.jsonl").read_text().splitlines()]
    # the filtered build screened every draw k <= n (it needs at least n draws); for those, accepted is
    # exactly P(hover) >= threshold, so the screening table is the filter's verdict on the unfiltered designs
    verdict = {row["k"]: row["accepted"] for row in screening}
    ks = sorted(plain)
    hov = np.array([plain[k] > 0 for k in ks])
    passed = np.array([verdict[k] for k in ks])
    result = {
        "checkpoint": str(args.checkpoint), "seed": args.seed, "budget": args.n, "recall_target": args.recall,
        "threshold": filt.threshold,
        "random": {"designs": len(plain), "hovering": int(hov.sum()), "share_hovering": float(hov.mean()),
                   "seconds": round(seconds["random"], 1)},
        "filtered": {"designs": len(filtered), "hovering": int(sum(v > 0 for v in filtered.values())),
                     "share_hovering": float(np.mean([v > 0 for v in filtered.values()])),
                     "draws_screened": len(screening), "seconds": round(seconds["filtered"], 1)},
        "check_set": {"what": f"the {len(ks)} unfiltered designs of seed {args.seed} (never trained on)",
                      "hovering": int(hov.sum()), "passed_of_hovering": int((passed & hov).sum()),
                      "measured_recall": float((passed & hov).sum() / max(hov.sum(), 1)),
                      "pass_rate": float(passed.mean())},
    }
    result["enrichment"] = result["filtered"]["share_hovering"] / max(result["random"]["share_hovering"], 1e-9)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "filter.json").write_text(json.dumps(result, indent=1) + "\n")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 4))
    shares = [result["random"]["share_hovering"], result["filtered"]["share_hovering"]]
    bars = ax.bar(["generator only", f"with filter\n(recall target {args.recall:g})"], shares,
                  color=["#9ecae1", "#3182bd"])
    ax.bar_label(bars, labels=[f"{s:.1%}" for s in shares])
    ax.set_ylabel(f"share of hovering designs (budget {args.n} evaluated)")
    ax.set_title(f"learned generation filter: x{result['enrichment']:.2f}, measured recall "
                 f"{result['check_set']['measured_recall']:.2f}", fontsize=10)
    fig.tight_layout()
    fig.savefig(out / "filter_enrichment.png", dpi=90)
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
