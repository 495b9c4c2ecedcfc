"""Benchmark: inverse design against the generator at the same budget of real evaluations (issue 13).

For each seed: ``random`` (``budget`` generator draws; one run serves both objectives, because
the draws do not depend on the objective), ``evolve`` maximising ``Hover_Time`` and ``evolve``
maximising ``Max_Distance``, all with ``interferences==0``; then one two-objective run (hover time
vs mass) whose Pareto front is plotted against the random designs of the same seed. Targets: the
best value found ≥ 1.25 × the random best, and the share of evaluated designs hovering ≥ 200 s
≥ 3 × the random share.

Resumable: every finished run is appended to ``OUT/results.jsonl`` as it ends and skipped by a
rerun; an interrupted run continues from its own folder (``optimize(..., resume=True)``). The tables
are printed at the end; with ``--write-docs`` (or ``--report`` alone, which runs nothing) they go to
``docs/optimize.json``, the results block of ``docs/optimize.md`` and ``docs/figures/optimize_*.png``.
The defaults are a quick check (seed 1, 100 evaluations per run, a temporary folder), so that
``make bench`` stays short; the issue's benchmark is the first command below (hours on 2 cores).

    nohup nice -n 10 python benchmarks/bench_optimize.py --out /work/optbench --seeds 1 2 3 4 5 --budget 2000 \
        --write-docs &
    python benchmarks/bench_optimize.py --out /work/optbench --report      # docs from the results so far
    python benchmarks/bench_optimize.py                                     # quick: seed 1, budget 100
"""

from __future__ import annotations

import argparse
import json
import math
import re
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
CONSTRAINTS = ("interferences==0",)
#: the two single-objective tables: objective text → (output.json key, the share threshold column)
OBJECTIVES = {"hover_time": "Hover_Time", "max_distance": "Max_Distance"}
HOVER_SHARE_S = 200.0
DISTANCE_SHARE_M = 5000.0
TARGET_BEST, TARGET_SHARE = 1.25, 3.0
MARK_START, MARK_END = "<!-- bench:start -->", "<!-- bench:end -->"
#: the method name of a surrogate-assisted evolve run in the results
SURROGATE = "evolve+surrogate"


@dataclass(frozen=True)
class Run:
    """One optimize run of the benchmark."""

    name: str
    method: str
    objectives: tuple[str, ...]
    seed: int
    budget: int


def planned_runs(seeds: list[int], budget: int, pareto_seed: int | None, surrogate: bool = False) -> list[Run]:
    """The runs in the order they are made: per seed random, evolve hover, evolve distance (and, with
    ``surrogate``, surrogate-assisted evolve hover); the Pareto run after the first seed."""
    runs = []
    for i, seed in enumerate(seeds):
        runs.append(Run(f"random_s{seed}_b{budget}", "random", ("hover_time",), seed, budget))
        for obj in OBJECTIVES:
            runs.append(Run(f"evolve_{obj}_s{seed}_b{budget}", "evolve", (obj,), seed, budget))
        if surrogate:
            runs.append(Run(f"surrogate_hover_time_s{seed}_b{budget}", SURROGATE, ("hover_time",), seed, budget))
        if i == 0 and pareto_seed is not None:
            runs.append(Run(f"pareto_s{pareto_seed}_b{budget}", "evolve", ("hover_time", "mass:min"), pareto_seed,
                            budget))
    return runs


def read_results(path: Path) -> list[dict]:
    """The rows of the results file (empty when absent)."""
    if not path.is_file():
        return []
    return [json.loads(line) for line in path.read_text(encoding="utf-8").splitlines() if line.strip()]


def run_rows(run: Run, root: Path) -> list[dict]:
    """The result rows of a finished run, read from its folder (two for a random run: one per objective)."""
    import pandas as pd

    info = json.loads((root / "optimize.json").read_text(encoding="utf-8"))
    df = pd.read_parquet(root / "history.parquet")
    feasible = df[df["feasible"]]
    common = {"method": run.method, "seed": run.seed, "budget": run.budget, "run": run.name,
              "evaluations": int(len(df)), "feasible": int(len(feasible)), "seconds": float(info["wall_s"]),
              "share_hover_ge_200s": float((df["Hover_Time"] >= HOVER_SHARE_S).mean()),
              "share_distance_ge_5km": float((df["Max_Distance"] >= DISTANCE_SHARE_M).mean())}
    if run.method != "random" and len(run.objectives) > 1:
        best = json.loads((root / "best.json").read_text(encoding="utf-8"))
        return [{**common, "objective": " vs ".join(run.objectives), "best": None,
                 "pareto_size": len(best["designs"])}]
    objectives = list(OBJECTIVES) if run.method == "random" else list(run.objectives)
    rows = []
    for obj in objectives:
        key = OBJECTIVES[obj]
        value = float(feasible[key].max()) if len(feasible) else math.nan
        rows.append({**common, "objective": key, "best": value, "shared_run": run.method == "random"})
    return rows


def do_runs(runs: list[Run], out: Path, workers: int) -> None:
    """Make every run not yet in the results file, appending its rows when it ends."""
    from aircraftverse.optimize import OptimizeSpec, optimize

    results_path = out / "results.jsonl"
    done = {r["run"] for r in read_results(results_path)}
    for run in runs:
        if run.name in done:
            continue
        folder = out / "runs" / run.name
        spec = OptimizeSpec(run.objectives, CONSTRAINTS, budget=run.budget, seed=run.seed,
                            method="random" if run.method == "random" else "evolve", surrogate=run.method == SURROGATE)
        t0 = time.perf_counter()
        print(f"{run.name}: started", flush=True)
        result = optimize(spec, folder, workers=workers, resume=folder.exists(), quiet=True)
        rows = run_rows(run, folder)
        with results_path.open("a", encoding="utf-8") as f:
            for row in rows:
                f.write(json.dumps(row) + "\n")
        print(f"{run.name}: {result.summary_line()} ({time.perf_counter() - t0:.0f} s this session)", flush=True)


# --------------------------------------------------------------------------- the report


#: the share each table's target is measured on: objective key → (result field, label)
SHARES = {"Hover_Time": ("share_hover_ge_200s", "share ≥ 200 s hover"),
          "Max_Distance": ("share_distance_ge_5km", "share ≥ 5 km")}


def _value(key: str, x) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "–"
    return f"{x:,.0f} m" if key == "Max_Distance" else f"{x:,.1f} s"


def tables(results: list[dict]) -> tuple[str, list[dict]]:
    """Markdown tables (one per objective) and the per-seed comparison rows.

    Each table compares the evolve run of a seed with the random run of the same seed: the best
    feasible value and the share of all evaluated designs above a threshold (200 s of hover for
    ``Hover_Time``, 5 km for ``Max_Distance``; the other share is shown too).
    """
    lines, summary = [], []
    for obj, key in OBJECTIVES.items():
        share, share_label = SHARES[key]
        other, other_label = next(v for k, v in SHARES.items() if k != key)
        lines += [f"### max `{key}` with `interferences==0`", "",
                  f"| seed | budget | evolve best | random best | ratio | evolve {share_label} | random {share_label} "
                  f"| ratio | evolve {other_label} | random {other_label} | evolve s | random s |",
                  "|---|---|---|---|---|---|---|---|---|---|---|---|"]
        by = {(r["method"], r["seed"], r["budget"]): r for r in results if r["objective"] == key}
        for (method, seed, budget), ev in sorted(by.items(), key=lambda kv: (-kv[0][2], kv[0][1])):
            if method != "evolve":
                continue
            rnd = by.get(("random", seed, budget))
            if rnd is None:
                continue
            ratio_best = ev["best"] / rnd["best"] if rnd["best"] else math.inf
            ratio_share = ev[share] / rnd[share] if rnd[share] else math.inf
            summary.append({"objective": key, "seed": seed, "budget": budget, "ratio_best": ratio_best,
                            f"ratio_{share}": ratio_share,
                            "passes": bool(ratio_best >= TARGET_BEST and ratio_share >= TARGET_SHARE)})
            lines.append(f"| {seed} | {budget:,} | {_value(key, ev['best'])} | {_value(key, rnd['best'])} | "
                         f"**{ratio_best:.2f}×** | {ev[share]:.1%} | {rnd[share]:.1%} | **{ratio_share:.1f}×** | "
                         f"{ev[other]:.1%} | {rnd[other]:.1%} | {ev['seconds']:.0f} | {rnd['seconds']:.0f} |")
        lines.append("")
        for budget in sorted({s["budget"] for s in summary if s["objective"] == key}, reverse=True):
            rows = [s for s in summary if s["objective"] == key and s["budget"] == budget]
            mean = sum(s["ratio_best"] for s in rows) / len(rows)
            lines.append(f"At {budget:,} evaluations, over {len(rows)} seed(s): best ratio min "
                         f"{min(s['ratio_best'] for s in rows):.2f}×, mean {mean:.2f}× "
                         f"(target ≥ {TARGET_BEST}×); {share_label} ratio min "
                         f"{min(s[f'ratio_{share}'] for s in rows):.1f}× (target ≥ {TARGET_SHARE:g}×); "
                         f"{sum(s['passes'] for s in rows)} of {len(rows)} seeds meet both targets.")
            lines.append("")
    return "\n".join(lines), summary


def surrogate_table(results: list[dict]) -> str:
    """A markdown table of the surrogate-assisted hover runs against evolve and random at their budget ('' if none)."""
    by = {(r["method"], r["seed"], r["budget"]): r for r in results if r["objective"] == "Hover_Time"}
    keys = sorted((k for k in by if k[0] == SURROGATE), key=lambda k: (k[2], k[1]))
    if not keys:
        return ""

    def cells(r: dict | None) -> tuple[str, str, str]:
        if r is None:
            return "–", "–", "–"
        return _value("Hover_Time", r["best"]), f"{r['share_hover_ge_200s']:.1%}", f"{r['seconds']:.0f}"

    lines = ["### max `Hover_Time` with `interferences==0`, surrogate-assisted (`--surrogate`)", "",
             "| seed | budget | surrogate best | evolve best | random best | surrogate share ≥ 200 s hover "
             "| evolve share | random share | surrogate s | evolve s | random s |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for _, seed, budget in keys:
        sur, ev, rnd = (cells(by.get((m, seed, budget))) for m in (SURROGATE, "evolve", "random"))
        lines.append(f"| {seed} | {budget:,} | " + " | ".join(c[i] for i in range(3) for c in (sur, ev, rnd)) + " |")
    return "\n".join(lines) + "\n"


def _history(out: Path, name: str):
    import pandas as pd

    path = out / "runs" / name / "history.parquet"
    return pd.read_parquet(path) if path.is_file() else None


def _best_so_far(values, feasible, sense=max):
    best, out = math.nan, []
    for v, f in zip(values, feasible):
        if f and (math.isnan(best) or sense(v, best) == v):
            best = v
        out.append(best)
    return out


def figures(results: list[dict], out: Path, docs: Path) -> list[str]:
    """Convergence figures (evolve vs random per seed) and the Pareto figure; returns their paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    written = []
    fig_dir = docs / "figures"
    fig_dir.mkdir(parents=True, exist_ok=True)
    main_budget = max(r["budget"] for r in results)
    runs = {r["run"]: r for r in results if r["budget"] == main_budget and r["method"] in ("evolve", "random")}
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.5))
    for ax, (obj, key) in zip(axes, OBJECTIVES.items()):
        seeds: dict[str, set] = {}
        for name, r in sorted(runs.items()):
            if r["objective"] != key and not (r["method"] == "random" and r.get("shared_run")):
                continue
            if r["method"] == "evolve" and not name.startswith(f"evolve_{obj}_"):
                continue
            df = _history(out, name)
            if df is None:
                continue
            curve = _best_so_far(df[key].tolist(), df["feasible"].tolist())
            style = dict(color="#c44e52", lw=1.8) if r["method"] == "evolve" else dict(color="#4c72b0", lw=1.2, ls="--")
            first = r["method"] not in seeds
            seeds.setdefault(r["method"], set()).add(r["seed"])
            ax.plot(df["evaluation"], curve, **style, label=r["method"] if first else None)
        ax.set_xlabel("real evaluations")
        ax.set_ylabel(f"best feasible {key}" + (" [s]" if key == "Hover_Time" else " [m]"))
        ax.set_title(f"max {key}, interferences==0")
        ax.grid(alpha=0.3)
        handles, labels = ax.get_legend_handles_labels()
        ax.legend(handles, [f"{m} ({len(seeds[m])} seeds)" for m in labels], fontsize=8)
    fig.tight_layout()
    path = fig_dir / "optimize_convergence.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    written.append(str(path.relative_to(docs)))
    pareto = [r for r in results if " vs " in r["objective"]]
    if pareto:
        p = pareto[0]
        front_df = _history(out, p["run"])
        rnd = _history(out, f"random_s{p['seed']}_b{p['budget']}")
        fig, ax = plt.subplots(figsize=(7.5, 5.5))
        if rnd is not None:
            f = rnd[rnd["feasible"]]
            ax.scatter(f["Mass"], f["Hover_Time"], s=7, color="#8c8c8c", alpha=0.5,
                       label=f"random designs, feasible ({len(f)} of {len(rnd)})", rasterized=True)
        if front_df is not None:
            f = front_df[front_df["feasible"]]
            ax.scatter(f["Mass"], f["Hover_Time"], s=7, color="#4c72b0", alpha=0.4,
                       label=f"evolve designs, feasible ({len(f)} of {len(front_df)})", rasterized=True)
            best = json.loads((out / "runs" / p["run"] / "best.json").read_text(encoding="utf-8"))["designs"]
            pts = sorted((d["metrics"]["Mass"], d["metrics"]["Hover_Time"]) for d in best)
            ax.plot([x for x, _ in pts], [y for _, y in pts], "-o", color="#c44e52", ms=4,
                    label=f"Pareto front ({len(pts)})")
        ax.set_xlabel("Mass [kg]")
        ax.set_ylabel("Hover_Time [s]")
        ax.set_title(f"hover time vs mass, interferences==0, seed {p['seed']}, {p['budget']:,} evaluations each")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        path = fig_dir / "optimize_pareto.png"
        fig.savefig(path, dpi=90)
        plt.close(fig)
        written.append(str(path.relative_to(docs)))
    return written


def report(out: Path, docs: Path = DOCS) -> None:
    """Write docs/optimize.json, the results block of docs/optimize.md and the figures from the results."""
    import os

    results = read_results(out / "results.jsonl")
    if not results:
        print("no results yet")
        return
    text, summary = tables(results)
    written = figures(results, out, docs)
    keep = ("objective", "method", "seed", "budget", "best", "share_hover_ge_200s", "seconds",
            "share_distance_ge_5km", "evaluations", "feasible", "shared_run", "pareto_size", "run")
    doc = {"runs": [{k: r[k] for k in keep if k in r} for r in results if r["method"] in ("evolve", "random")],
           "surrogate_runs": [{k: r[k] for k in keep if k in r} for r in results if r["method"] == SURROGATE],
           "comparison": summary,
           "targets": {"best_ratio": TARGET_BEST, "share_ratio": TARGET_SHARE,
                       "share": {k: v[0] for k, v in SHARES.items()}},
           "constraints": list(CONSTRAINTS),
           "machine": f"{os.cpu_count()} cores, shared with other jobs; 2 evaluation workers",
           "notes": "one random run per seed serves both objectives (the generator's draws do not depend on "
                    "the objective); seconds = wall time of the whole run (search + final full evaluation)"}
    (docs / "optimize.json").write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
    pareto = [r for r in results if " vs " in r["objective"]]
    block = [MARK_START, "", "## Results (written by `benchmarks/bench_optimize.py`)", "", text]
    sur = surrogate_table(results)
    if sur:
        block += [sur]
    if pareto:
        p = pareto[0]
        block += [f"Two objectives (`hover_time`, `mass:min`, `interferences==0`, seed {p['seed']}, "
                  f"{p['budget']:,} evaluations, {p['seconds']:.0f} s): a Pareto set of {p['pareto_size']} designs, "
                  f"{p['feasible']} feasible designs evaluated.", ""]
    block += ["Figures: " + ", ".join(f"[{Path(w).name}]({w})" for w in written), "",
              MARK_END]
    md = docs / "optimize.md"
    old = md.read_text(encoding="utf-8") if md.is_file() else "# Inverse design\n\n"
    pattern = re.compile(re.escape(MARK_START) + ".*?" + re.escape(MARK_END), re.S)
    text_block = "\n".join(block)
    new = pattern.sub(lambda _m: text_block, old) if pattern.search(old) else old.rstrip() + "\n\n" + text_block + "\n"
    md.write_text(new, encoding="utf-8")
    print(f"wrote {docs / 'optimize.json'}, {md} and {', '.join(written)}")


def main() -> None:
    """Run the benchmark (or only the report) from the command line."""
    import tempfile

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=None,
                    help="runs and results.jsonl, outside the repo (default: a temporary folder)")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1])
    ap.add_argument("--budget", type=int, default=100)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--pareto-seed", type=int, default=None, help="seed of the two-objective run (default: the first)")
    ap.add_argument("--no-pareto", action="store_true")
    ap.add_argument("--surrogate", action="store_true", help="also a surrogate-assisted evolve hover run per seed")
    ap.add_argument("--write-docs", action="store_true", help="write docs/optimize.json, .md and figures at the end")
    ap.add_argument("--report", action="store_true", help="run nothing; write the docs from --out's results")
    ap.add_argument("--docs", type=Path, default=DOCS, help="where optimize.json, optimize.md and figures/ go")
    args = ap.parse_args()
    if args.report and args.out is None:
        ap.error("--report needs --out (the folder with results.jsonl)")
    with tempfile.TemporaryDirectory(prefix="av-bench-opt-") as tmp:
        out = args.out or Path(tmp)
        out.mkdir(parents=True, exist_ok=True)
        if not args.report:
            first = args.seeds[0]
            pareto_seed = None if args.no_pareto else (args.pareto_seed if args.pareto_seed is not None else first)
            do_runs(planned_runs(args.seeds, args.budget, pareto_seed, args.surrogate), out, args.workers)
        results = read_results(out / "results.jsonl")
        print(tables(results)[0])
        print(surrogate_table(results))
        if args.report or args.write_docs:
            report(out, args.docs)


if __name__ == "__main__":
    main()
