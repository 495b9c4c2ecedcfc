"""The protocol's part of ``benchmark.md``: the untouched final set first, then the ablation, calibration, the
generation filter, the out-of-distribution splits and the cross-validation of development."""

from __future__ import annotations

from pathlib import Path

from .metrics import BOOTSTRAP_RESAMPLES, CONFIDENCE
from .protocol import FILTER_RECALL, FINAL, FINAL_TARGETS, HEADLINE, RELIABILITY_FIGURE, TEST, TOPOLOGY_TARGETS
from .splits import RANDOM, TOPOLOGY

#: how the report names the models
MODEL_NOTES = {"trivial": "majority class / training mean", "gbm": "LightGBM, basic features, plain targets",
               "gbm_physics": "LightGBM, all features (physics screen included), plain targets",
               "ours": "all features, hurdle / ratio targets"}
#: the metrics whose smaller value is better
LOWER_IS_BETTER = {"brier", "ece", "mae", "mae_flying"}


def _digits(metric: str, value: float) -> str:
    if metric.startswith("mae"):
        return f"{value:,.3g}" if abs(value) < 100 else f"{value:,.0f}"
    return f"{value:.6f}" if 0.9999 <= abs(value) <= 1.0 else f"{value:.4f}"  # stored to 6 decimals


def _cell(entry: dict | None, interval: bool = True) -> str:
    """``mean ± std [lo, hi]`` of an aggregate entry, or a dash."""
    if entry is None or entry["mean"] is None:
        return "–"
    m = entry["metric"]
    text = _digits(m, entry["mean"])
    if entry["seeds"] > 1:
        std = entry["std"]
        text += " ± " + (_digits(m, std) if m.startswith("mae") else f"{std:.4f}")
    if interval and entry.get("interval"):
        lo, hi = entry["interval"]
        text += f" [{_digits(m, lo)}, {_digits(m, hi)}]"
    return text


def _index(summary: dict) -> dict:
    return {(r["split"], r["task"], r["model"], r["set"], r["metric"]): r for r in summary["results"]}


def markdown(summary: dict, *, final_name: str, data_name: str) -> str:
    """The protocol's report section (Markdown, starting with a level-2 heading)."""
    if not summary.get("cells"):
        return "\n".join(_cross_validation(summary)).lstrip("\n") + "\n"
    idx = _index(summary)
    models = summary["models"]
    seeds = len(summary["seeds"])
    counts = summary["counts"]
    random_counts = next(iter(counts.get(RANDOM, {}).values()), {})
    lines = [f"## Untouched final set ({final_name}, {random_counts.get(FINAL, 0):,} designs)", "",
             f"Every model is trained on the random split's training side of `{data_name}` "
             f"({random_counts.get('train', 0):,} designs; the number of trees / the epoch picked on its "
             f"{random_counts.get('val', 0):,} validation designs), once per training seed ({seeds} seeds), and "
             f"then predicts `{final_name}`: a dataset of another generator seed, built after every feature and model "
             "choice was frozen and read by nothing else. Cells: mean ± standard deviation over the seeds "
             f"[{CONFIDENCE:.0%} bootstrap interval over designs, {BOOTSTRAP_RESAMPLES:,} resamples, the seeds' "
             "mean]. The in-dataset test and validation columns are the same models on the dataset's own split; "
             "the in-dataset test split is reported, not used for any choice (docs/learn.md).", "",
             "Metrics: `*_flying` over the designs whose true value is > 0 (they hover / fly); `f1_rare` with the "
             "rarer class (no interference) as positive; balanced accuracy and AUC do not depend on which class is "
             "positive; Brier and ECE (10 equal-width bins) lower is better; MAE in the task's unit.", "",
             "| task | metric | model | final set | in-dataset test | validation |", "|---|---|---|---|---|---|"]
    for task, metrics in HEADLINE.items():
        for metric in metrics:
            for m in models:
                final = idx.get((RANDOM, task, m, FINAL, metric))
                if final is None and idx.get((RANDOM, task, m, TEST, metric)) is None:
                    continue
                lines.append(f"| {task} | {metric} | {m} | {_cell(final)} | "
                             f"{_cell(idx.get((RANDOM, task, m, TEST, metric)))} | "
                             f"{_cell(idx.get((RANDOM, task, m, 'val', metric)), interval=False)} |")
    lines += ["", "### Targets for `ours` on the untouched final set", "",
              "| task | metric | target | ours (mean over seeds) | met |", "|---|---|---|---|---|"]
    for task, metric, target in FINAL_TARGETS:
        e = idx.get((RANDOM, task, "ours", FINAL, metric))
        lines.append(_target_line(task, metric, target, e))
    lines += _ablation(idx, models)
    lines += _calibration(idx, models)
    lines += _filter(idx, models)
    lines += _ood(summary, idx, models)
    lines += _cross_validation(summary)
    return "\n".join(lines) + "\n"


def _target_line(task, metric, target, e) -> str:
    if e is None or e["mean"] is None:
        return f"| {task} | {metric} | {target} | – | not run |"
    ok = "yes" if e["mean"] >= target else f"no ({e['mean'] - target:+.4f})"
    return f"| {task} | {metric} | {target} | {_digits(metric, e['mean'])} | {ok} |"


def _ablation(idx, models) -> list[str]:
    trio = [m for m in ("gbm", "gbm_physics", "ours") if m in models]
    if len(trio) < 3:
        return []
    lines = ["", "### What the physics features add, and what the target shaping adds (final set)", "",
             "`gbm`: " + MODEL_NOTES["gbm"] + "; `gbm_physics`: " + MODEL_NOTES["gbm_physics"] + "; `ours`: "
             + MODEL_NOTES["ours"] + " (more trees and leaves than the other two).", "",
             "| task | metric | gbm | gbm_physics | ours | physics features | target shaping |",
             "|---|---|---|---|---|---|---|"]
    for task, metrics in HEADLINE.items():
        for metric in metrics[:2]:
            e = [idx.get((RANDOM, task, m, FINAL, metric)) for m in trio]
            if any(x is None or x["mean"] is None for x in e):
                continue
            a, b, c = (x["mean"] for x in e)
            lines.append(f"| {task} | {metric} | {_digits(metric, a)} | {_digits(metric, b)} | {_digits(metric, c)} "
                         f"| {b - a:+.4f} | {c - b:+.4f} |")
    return lines


def _calibration(idx, models) -> list[str]:
    rows = [(m, idx.get((RANDOM, "hover", m, FINAL, "brier")), idx.get((RANDOM, "hover", m, FINAL, "ece")))
            for m in models]
    rows = [r for r in rows if r[1] is not None]
    if not rows:
        return []
    lines = ["", "### Calibration of P(hover) (final set)", "", "| model | Brier | ECE |", "|---|---|---|"]
    lines += [f"| {m} | {_cell(b)} | {_cell(e)} |" for m, b, e in rows]
    return lines + ["", f"![reliability of P(hover)]({RELIABILITY_FIGURE})"]


def _filter(idx, models) -> list[str]:
    rows = [(m, idx.get((RANDOM, "hover", m, FINAL, "filter_recall")),
             idx.get((RANDOM, "hover", m, FINAL, "filter_pass_share"))) for m in models if m != "trivial"]
    rows = [r for r in rows if r[1] is not None]
    if not rows:
        return []
    lines = ["", "### The generation filter on the final set", "",
             f"`build --filter` sets its threshold for a recall of {FILTER_RECALL:.0%} on the validation designs that "
             "hover. Measured on the final set: the share of its hovering designs that pass, and the share of all "
             "designs that pass (what the build still evaluates).", "",
             "| hover model | recall on the final set | designs passed |", "|---|---|---|"]
    lines += [f"| {m} | {_cell(r, interval=False)} | {_cell(p, interval=False)} |" for m, r, p in rows]
    return lines


def _ood(summary, idx, models) -> list[str]:
    splits = summary["splits"]
    if len(splits) < 2:
        return []
    counts = summary["counts"]
    lines = ["", "## Out-of-distribution splits (test side of each split)", "",
             "`topology`: designs grouped by their tree without numbers, names and catalog choices; whole groups go "
             "to train (70 % of the groups' hash range), validation (10 %) or test (20 %). `hub:<family>`: every "
             "design of the hub family is the test side; the rest keep their random train / validation sides (their "
             "random test side is not used). Designs per side (hover task):", ""]
    seen = summary.get("test_topology_seen", {})
    for s in splits:
        c = counts.get(s, {}).get("hover", {})
        share = seen.get(s)
        trained = sorted({r["seeds"] for r in summary["results"] if r["split"] == s and r["set"] == TEST})
        lines.append(f"- `{s}`: train {c.get('train', 0):,}, validation {c.get('val', 0):,}, "
                     f"test {c.get('test', 0):,}" + (f"; {share:.1%} of the test designs have a training design of "
                                                    "their topology" if share is not None else "")
                     + f"; seeds per cell: {_span(trained)}")
    lines += ["", "| task | metric | model | " + " | ".join(f"{s}" for s in splits) + " |",
              "|---|---|---|" + "---|" * len(splits)]
    for task, metrics in HEADLINE.items():
        for metric in metrics[:2]:
            for m in models:
                cells = [idx.get((s, task, m, TEST, metric)) for s in splits]
                if all(c is None for c in cells):
                    continue
                lines.append(f"| {task} | {metric} | {m} | " + " | ".join(_cell(c) for c in cells) + " |")
    if TOPOLOGY in splits:
        lines += ["", "Targets for `ours` on the topology split's test side:", "",
                  "| task | metric | target | ours (mean over seeds) | met |", "|---|---|---|---|---|"]
        lines += [_target_line(t, k, v, idx.get((TOPOLOGY, t, "ours", TEST, k))) for t, k, v in TOPOLOGY_TARGETS]
    return lines


def _span(values: list[int]) -> str:
    """``3``, or ``1-3`` where cells have different counts (a run still going)."""
    if not values:
        return "0"
    return str(values[0]) if values[0] == values[-1] else f"{values[0]}-{values[-1]}"


def _cross_validation(summary) -> list[str]:
    cv = summary.get("cross_validation") or []
    if not cv:
        return []
    folds = max(r["folds"] for r in cv)
    lines = ["", f"## Cross-validation inside train + validation ({folds} folds; what development may use)", "",
             "Fold i is scored, fold i+1 picks the number of trees, the rest trains; the test split and the final set "
             "are never read (`aircraftverse benchmark --cv K`).", "",
             "| task | metric | model | mean ± std over folds |", "|---|---|---|---|"]
    for r in cv:
        if r["metric"] in HEADLINE.get(r["task"], ())[:2] and r["mean"] is not None:
            lines.append(f"| {r['task']} | {r['metric']} | {r['model']} | {_digits(r['metric'], r['mean'])} ± "
                         f"{r['std']:.4f} |")
    return lines


def final_name(summary: dict) -> str:
    """The final set's folder name, for the report."""
    return Path(summary["final"]).name if summary.get("final") else "no final set"
