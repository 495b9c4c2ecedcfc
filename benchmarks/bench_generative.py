"""Benchmark: the generative model (issue 29) — validity, novelty, real-chain outcomes, conditioning, search.

Steps (each kept in ``OUT/results.json`` when it ends; the real evaluations of a step are appended to
``OUT/evals.jsonl`` as they go, so a rerun continues where it stopped):

* ``validity``: ``--n-valid`` unconditioned samples (model only): share that validate and compile, distinct
  share (tree hash without the name), share not among the dataset's designs, total-variation distance of the
  hub / propeller-count / wing-count histograms to the dataset's, samples per second.
* ``semantic``: the real chain (geometry + flight dynamics, as ``build``) on ``--n-real`` unconditioned samples
  and on as many conditioned on hovering (``hover_time>=1`` with the surrogate screen): shares that trim at some
  speed, hover, have no interference — against the generator's designs of the dataset (the same count).
* ``clean``: ``--n-clean`` samples conditioned on hovering with no interference (``interferences=0``, a
  screen-only condition), real chain, against the dataset's share of such designs.
* ``conditioning``: ``--n-cond`` screened samples per target (hover time 100 / 200 / 400 s, range 5 / 10 km),
  real chain: median |achieved − target| / target and share within ±25 %; also the model alone (no screen).
* ``search``: best real hover time among the first N = 200, 400 (… ``--search-n``) samples conditioned on
  ``hover_time>=--search-floor`` (screened), per seed, beside ``docs/optimize.json``'s random / evolve runs.

    python benchmarks/bench_generative.py --data /work/data/av20k --model gen_ckpt --out /work/genbench
    python benchmarks/bench_generative.py ... --steps search --search-n 2000 --seeds 1 2 3 4 5
    python benchmarks/bench_generative.py --out /work/genbench --report      # print the tables only
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TARGETS = (("hover_time", 100.0), ("hover_time", 200.0), ("hover_time", 400.0), ("max_distance", 5000.0),
           ("max_distance", 10000.0))
OUTPUT_KEY = {"hover_time": "Hover_Time", "max_distance": "Max_Distance", "mass": "Mass"}


def _load_json(path: Path) -> dict:
    return json.loads(path.read_text()) if path.is_file() else {}


def _save(out: Path, results: dict) -> None:
    tmp = out / "results.json.tmp"
    tmp.write_text(json.dumps(results, indent=1) + "\n")
    tmp.replace(out / "results.json")


class Evaluations:
    """Real-chain results of sampled designs, appended to ``evals.jsonl`` as they are made (a rerun reuses them)."""

    def __init__(self, out: Path):
        self.path = out / "evals.jsonl"
        self.rows = {}
        if self.path.is_file():
            for line in self.path.read_text().splitlines():
                try:
                    row = json.loads(line)
                except ValueError:
                    continue  # a line cut by an interruption
                self.rows[(row["label"], row["k"])] = row
        self.catalog = None

    def get(self, label: str, k: int, tree) -> dict:
        if (label, k) in self.rows:
            return self.rows[(label, k)]
        from aircraftverse.catalog import Catalog
        from aircraftverse.physics.outputs import HOVER_TIME, INTERFERENCES, MASS, MAX_DISTANCE
        from aircraftverse.pipeline.evaluate import EvaluateOptions, evaluate

        self.catalog = self.catalog or Catalog.load()
        t0 = time.process_time()
        rec = evaluate(tree, self.catalog, EvaluateOptions(artifacts=("output.json", "trims.npy")), k=k, seed=0)
        out = rec.summary.output or {}
        row = {"label": label, "k": k, "status": str(rec.status), "trimmed": rec.summary.trimmed_speed_count or 0,
               "hover_time": float(out.get(HOVER_TIME) or 0.0), "max_distance": float(out.get(MAX_DISTANCE) or 0.0),
               "mass": float(out.get(MASS) or 0.0), "interferences": out.get(INTERFERENCES),
               "cpu_s": round(time.process_time() - t0, 3)}
        self.rows[(label, k)] = row
        with self.path.open("a") as f:
            f.write(json.dumps(row) + "\n")
        return row


def _dataset(root: Path):
    """(index of evaluated designs, seed) of a built dataset."""
    import pandas as pd

    from aircraftverse.learn.generative import dataset_seed
    from aircraftverse.pipeline.record import failed_mask

    index = pd.read_parquet(root / "index.parquet")
    return index[~failed_mask(index["status"])].sort_values("k"), dataset_seed(root)


def _counts(draw) -> tuple[str, int, int]:
    types = [c.type for c in draw.netlist.components]
    return draw.tree.hub.node_type, types.count("Propeller"), types.count("Wing")


def _tv(a: Counter, b: Counter) -> float:
    na, nb = sum(a.values()), sum(b.values())
    return 0.5 * sum(abs(a[x] / na - b[x] / nb) for x in set(a) | set(b))


def step_validity(model, index, seed, n: int) -> dict:
    from aircraftverse.design.generator import Generator
    from aircraftverse.design.validate import validate
    from aircraftverse.learn.generative import sample
    from aircraftverse.optimize.treeops import design_hash

    gen = Generator()
    t0 = time.perf_counter()
    samples = sample(model, n, seed=0, generator=gen)
    seconds = time.perf_counter() - t0
    valid = sum(s.draw.netlist is not None and not validate(s.draw.tree) for s in samples)
    hashes = [design_hash(s.draw.tree) for s in samples]
    known = {design_hash(gen.design(seed, int(k))) for k in index["k"]}
    counts = [_counts(s.draw) for s in samples]
    data = {"hub": Counter(index["hub_type"]), "propellers": Counter(index["n_propellers"].astype(int)),
            "wings": Counter(index["n_wings"].astype(int))}
    drawn = {"hub": Counter(c[0] for c in counts), "propellers": Counter(c[1] for c in counts),
             "wings": Counter(c[2] for c in counts)}
    return {"n": n, "valid": valid / n, "distinct": len(set(hashes)) / n,
            "novel": sum(h not in known for h in hashes) / n,
            "tv": {k: round(_tv(drawn[k], data[k]), 4) for k in data}, "samples_per_s": n / seconds,
            "dataset_designs": len(known)}


def _rates(rows) -> dict:
    n = len(rows)
    return {"n": n, "trim": sum(r["trimmed"] > 0 for r in rows) / n,
            "hover": sum(r["hover_time"] > 0 for r in rows) / n,
            "no_interference": sum(r["interferences"] == 0 for r in rows) / n,
            "hover_and_no_interference": sum(r["hover_time"] > 0 and r["interferences"] == 0 for r in rows) / n}


def _screened(model, n, conditions, seed, evals, label, tries, progress=True):
    """Real-chain rows of ``n`` screened samples (with their screening record)."""
    from aircraftverse.learn.generative import Screen, sample

    screen = Screen(tolerance=0.1, tries=tries)
    t0 = time.perf_counter()
    samples = sample(model, n, conditions=conditions, seed=seed, screen=screen)
    seconds = time.perf_counter() - t0
    rows = []
    for s in samples:
        row = dict(evals.get(label, s.draw.k, s.draw.tree))
        row.update(tries=s.tries, met=s.met, predicted=s.predicted)
        rows.append(row)
    return rows, seconds


def step_semantic(model, index, n: int, evals, tries: int) -> dict:
    from aircraftverse.learn.generative import sample

    free = [evals.get("unconditioned", s.draw.k, s.draw.tree) for s in sample(model, n, seed=0)]
    hovering, seconds = _screened(model, n, ["hover_time>=1"], 0, evals, "hover>=1", tries)
    first = index.head(n)
    generator = {"n": len(first), "trim": float((first["trimmed_speed_count"] > 0).mean()),
                 "hover": float((first["Hover_Time"] > 0).mean()),
                 "no_interference": float((first["Interferences"] == 0).mean()),
                 "hover_and_no_interference": float(((first["Hover_Time"] > 0) & (first["Interferences"] == 0)).mean())}
    out = {"generator": generator, "unconditioned": _rates(free), "hover_conditioned": _rates(hovering),
           "hover_conditioned_tries": statistics.mean(r["tries"] for r in hovering),
           "hover_conditioned_seconds_per_sample": seconds / n}
    out["ratio_unconditioned"] = out["unconditioned"]["hover"] / generator["hover"]
    out["ratio_conditioned"] = out["hover_conditioned"]["hover"] / generator["hover"]
    return out


def step_clean(model, index, n: int, evals, tries: int) -> dict:
    """Samples conditioned on hovering with no interference (a screen-only condition), real chain."""
    rows, seconds = _screened(model, n, ["hover_time>=1", "interferences=0"], 0, evals, "hover+clean", tries)
    both = (index["Hover_Time"] > 0) & (index["Interferences"] == 0)
    out = {"samples": _rates(rows), "tries": statistics.mean(r["tries"] for r in rows),
           "seconds_per_sample": seconds / n, "generator_all": float(both.mean()), "generator_n": len(index)}
    out["ratio"] = out["samples"]["hover_and_no_interference"] / out["generator_all"]
    return out


def _errors(rows, name, target) -> dict:
    err = [abs(r[name] - target) / target for r in rows]
    return {"n": len(rows), "median_rel_error": statistics.median(err),
            "within_25": sum(e <= 0.25 for e in err) / len(err)}


def step_conditioning(model, n: int, evals, tries: int) -> dict:
    from aircraftverse.learn.generative import sample

    out = {}
    for name, target in TARGETS:
        cond = f"{name}={target:g}"
        rows, seconds = _screened(model, n, [cond], 0, evals, cond, tries)
        res = _errors(rows, name, target)
        res.update(tries=statistics.mean(r["tries"] for r in rows), met=sum(bool(r["met"]) for r in rows) / n,
                   seconds_per_sample=seconds / n,
                   predicted=_errors([{name: r["predicted"][name]} for r in rows], name, target))
        alone = [evals.get(f"{cond} (no screen)", s.draw.k, s.draw.tree)
                 for s in sample(model, max(n // 2, 1), conditions=[cond], seed=0)]
        res["model_alone"] = _errors(alone, name, target)
        out[cond] = res
        print(f"  {cond}: {res}", flush=True)
    return out


def step_search(model, seeds, n_max: int, floor: float, evals, tries: int) -> dict:
    out = {}
    for seed in seeds:
        rows, seconds = _screened(model, n_max, [f"hover_time>={floor:g}"], seed, evals, f"search s{seed}", tries)
        best = {}
        for n in (200, 400, 2000):
            if n <= n_max:
                best[n] = max(r["hover_time"] if r["interferences"] == 0 else 0.0 for r in rows[:n])
        out[str(seed)] = {"best": best, "screen_seconds": seconds, "real_cpu_s": sum(r["cpu_s"] for r in rows)}
        print(f"  seed {seed}: {out[str(seed)]}", flush=True)
    opt = _load_json(ROOT / "docs" / "optimize.json")
    runs = opt.get("runs", []) + opt.get("surrogate_runs", [])
    out["optimize"] = [{k: r[k] for k in ("method", "seed", "budget", "best")} for r in runs
                       if r.get("objective") == "Hover_Time"]
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", type=Path, help="the dataset the model was trained on (av20k)")
    ap.add_argument("--model", type=Path, help="generative checkpoint folder (default: the shipped model)")
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--steps", nargs="+", default=["validity", "semantic", "clean", "conditioning", "search"])
    ap.add_argument("--n-valid", type=int, default=10000)
    ap.add_argument("--n-real", type=int, default=1000)
    ap.add_argument("--n-cond", type=int, default=100)
    ap.add_argument("--n-clean", type=int, default=200)
    ap.add_argument("--search-n", type=int, default=400)
    ap.add_argument("--search-floor", type=float, default=300.0)
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5])
    ap.add_argument("--tries", type=int, default=500)
    ap.add_argument("--report", action="store_true", help="print the results so far and stop")
    ap.add_argument("--write-docs", action="store_true",
                    help="also write docs/generative.json and the training-curve figure docs/figures/generative_*.png")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    results = _load_json(args.out / "results.json")
    from aircraftverse.learn import generative as gm

    model = gm.load(args.model) if args.model else gm.load_default()
    if args.report:
        print(json.dumps(results, indent=1))
        if args.write_docs:
            write_docs(results, model)
        return 0
    index, seed = _dataset(args.data)
    evals = Evaluations(args.out)
    for step in args.steps:
        t0 = time.perf_counter()
        print(f"{step} …", flush=True)
        if step == "validity":
            res = step_validity(model, index, seed, args.n_valid)
        elif step == "semantic":
            res = step_semantic(model, index, args.n_real, evals, args.tries)
        elif step == "clean":
            res = step_clean(model, index, args.n_clean, evals, args.tries)
        elif step == "conditioning":
            res = step_conditioning(model, args.n_cond, evals, args.tries)
        elif step == "search":
            res = step_search(model, args.seeds, args.search_n, args.search_floor, evals, args.tries)
        else:
            raise SystemExit(f"unknown step {step!r}")
        res["wall_s"] = round(time.perf_counter() - t0, 1)
        results[step] = res
        _save(args.out, results)
        print(f"{step}: {json.dumps(res)[:2000]}", flush=True)
    if args.write_docs:
        write_docs(results, model)
    return 0


def write_docs(results: dict, model) -> None:
    """docs/generative.json (the results) and the model's training curves as docs/figures/generative_training.png."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from aircraftverse.learn.generative import UNIFORM_LOSS

    (ROOT / "docs" / "generative.json").write_text(json.dumps(results, indent=1) + "\n")
    fig, ax = plt.subplots(figsize=(6, 3.6))
    epochs = range(1, len(model.train_loss) + 1)
    ax.plot(epochs, model.train_loss, "o-", label="training designs")
    ax.plot(epochs, model.val_loss, "s-", label="validation designs")
    ax.axhline(UNIFORM_LOSS, color="k", ls="--", lw=1, label="the generator's uniform draws")
    ax.set_xlabel("epoch")
    ax.set_ylabel("loss [nats per decision]")
    ax.set_title(f"generative policy ({model.n_train:,} training designs)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(ROOT / "docs" / "figures" / "generative_training.png", dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    raise SystemExit(main())
