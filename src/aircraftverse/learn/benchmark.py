"""The AircraftVerse benchmark: every model on every task of a dataset's fixed split, as a report.

Results are appended to ``results.jsonl`` in the output folder as each (task, model) finishes, so
an interrupted run continues where it stopped (``resume``); the report files are written from
them at the end: ``benchmark.json``, ``benchmark.md``, ``roc_pr_<task>.png`` and
``learning_curve.png``.
"""

from __future__ import annotations

import json
import platform
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._io import figure_bytes, write_atomic
from ..errors import AircraftVerseError
from ..pipeline.store import BUILD_INFO
from .data import LearningSet
from .models import MODEL_NAMES, NO_FEATURES, Profile, applies_to, features_digest, is_torch_model
from .tasks import TASKS, Task
from .train import split_indices, train

#: the benchmark's tasks, in the table's column order
BENCHMARK_TASKS = ("hover", "hover_time", "mass", "max_distance", "interference", "max_speed", "interference_count")
#: the paper's Table 1 (test split; R² from the paper's text, accuracy/F1 as printed): task → (model, metric, value)
PAPER = {
    "hover": [("transformer", "accuracy", 0.9004), ("lstm", "accuracy", 0.8838), ("dgcnn", "accuracy", 0.8380)],
    "hover_time": [("transformer", "r2", 0.6778)],
    "mass": [("transformer", "r2", 0.9974)],
    "max_distance": [("transformer", "r2", 0.6900)],
    "interference": [("dgcnn", "f1", 0.9758), ("transformer", "f1", 0.8270), ("lstm", "f1", 0.8184)],
}
#: the targets of the issue for the best model: task → (metric, value)
TARGETS = {"hover": [("accuracy", 0.95), ("roc_auc", 0.98)], "hover_time": [("r2", 0.90)], "mass": [("r2", 0.999)],
           "max_distance": [("r2", 0.90)], "interference": [("f1", 0.98)]}
LEARNING_CURVE_SIZES = (1000, 3000, 10000)
RESULTS = "results.jsonl"
#: the folder of unfinished torch cells' progress files
PARTIAL = "partial"


@dataclass(frozen=True)
class Run:
    """One (task, model) cell of the benchmark."""

    task: str
    model: str


def plan(models=MODEL_NAMES, tasks=BENCHMARK_TASKS) -> list[Run]:
    """The cells to run, model by model (the cheap models first, so that an interrupted run has them):
    every model on every task it applies to (point-cloud models: hover and interference)."""
    return [Run(t, m) for m in models for t in tasks if applies_to(m, TASKS[t])]


def _no_constant(name: str):
    raise ValueError(f"{name} is no number")


def _result_rows(path: Path) -> list[dict]:
    """The rows of ``results.jsonl``; a last line cut by an interruption is skipped, any other damage (binary,
    a line that is not a JSON object with task and model, NaN) is one :class:`AircraftVerseError`."""
    def bad(what: str, where: str = ""):
        return AircraftVerseError(f"damaged {RESULTS}: {what}; repair it or rerun without --report-only",
                                  file=str(path), path=where or None)

    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except UnicodeDecodeError:
        raise bad("not UTF-8 text") from None
    rows = []
    for i, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            row = json.loads(line, parse_constant=_no_constant)
        except ValueError as err:
            if i == len(lines):
                continue  # the line an interruption cut short
            raise bad(str(err).split(":")[0], f"line {i}") from None
        if not isinstance(row, dict) or not isinstance(row.get("task"), str) or not isinstance(row.get("model"), str):
            raise bad("expected a JSON object with task and model", f"line {i}")
        rows.append(row)
    return rows


def _load_results(path: Path, key: dict) -> dict:
    done = {}
    if path.is_file():
        for row in _result_rows(path):
            if all(row.get(k) == v for k, v in key.items()) and same_features(row):
                done[(row["task"], row["model"], row.get("train_size"))] = row
    return done


def same_features(row: dict) -> bool:
    """Whether a results row's model read the tabular columns that model reads today (a row written before
    rows recorded them counts as reading none: right for the torch and trivial models)."""
    return row.get("features", NO_FEATURES) == features_digest(row["model"])


def _append(path: Path, row: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "a", encoding="utf-8") as f:
        f.write(json.dumps(row, allow_nan=False) + "\n")
        f.flush()


def _clean(metrics: dict) -> dict:
    return {k: (None if v is None or not np.isfinite(v) else round(float(v), 6)) for k, v in metrics.items()}


def labels_digest(data: LearningSet) -> str:
    """A short hash of a learning set's labels and split: a resumed benchmark reuses a cell only when the labels
    it was trained on are these (a dataset rebuilt in the same folder with other labels is benchmarked again)."""
    import hashlib

    h = hashlib.sha256()
    for name in sorted(data.outputs):
        h.update(name.encode())
        h.update(np.ascontiguousarray(data.outputs[name], dtype=np.float64).tobytes())
    h.update(np.asarray(data.split).astype(str).tobytes())
    return h.hexdigest()[:16]


def run_benchmark(data: LearningSet, out, profile: Profile, *, models=MODEL_NAMES, tasks=BENCHMARK_TASKS,
                  seed: int = 0, resume: bool = True, learning_curve_model: str = "ours", progress=None,
                  command: str = "", save_models=None) -> dict:
    """Run the benchmark and write its report into ``out``; returns the ``benchmark.json`` data.

    ``save_models`` (a folder) keeps the checkpoint of every trained cell as ``<folder>/<model>/<task>/``.
    """
    out = Path(out)
    key = {"dataset": str(Path(data.root).resolve()), "profile": profile.name, "seed": seed, "n_designs": len(data),
           "labels": labels_digest(data)}
    results_path = out / RESULTS
    done = _load_results(results_path, key) if resume else {}
    if not resume and results_path.exists():
        results_path.unlink()
    curves = {}
    fast = [m for m in models if not is_torch_model(m)]
    slow = [m for m in models if m not in fast]
    for run in plan(fast, tasks):
        _run_cell(run, data, profile, seed, done, key, results_path, progress, save_models)
    if learning_curve_model in models:
        for t in tasks:
            curves[t] = _learning_curve(data, TASKS[t], learning_curve_model, profile, seed, done, key, results_path,
                                        progress)
    _write_report(data, profile, done, key, command, seed, out, curves, learning_curve_model)
    for run in plan(slow, tasks):
        _run_cell(run, data, profile, seed, done, key, results_path, progress, save_models)
        _write_report(data, profile, done, key, command, seed, out, curves, learning_curve_model)
    return _write_report(data, profile, done, key, command, seed, out, curves, learning_curve_model)


def _run_cell(run: Run, data, profile, seed, done, key, results_path, progress, save_models) -> None:
    """Train and test one (task, model) cell unless done; append its row to the results file."""
    if (run.task, run.model, None) in done:
        return
    task = TASKS[run.task]
    if progress:
        progress(f"{run.model} on {run.task}")
    # a torch cell can outlast a session: it keeps its progress epoch by epoch and resumes from it
    partial = results_path.parent / PARTIAL / f"{run.model}-{run.task}-seed{seed}.pt" if is_torch_model(run.model) \
        else None
    outcome = train(data, task, run.model, profile, seed=seed, progress_file=partial)
    if save_models is not None:
        from .train import write_checkpoint

        write_checkpoint(outcome, Path(save_models) / run.model / run.task, data)
    row = {**key, "task": run.task, "model": run.model, "features": features_digest(run.model), "train_size": None,
           "metrics": _clean(outcome.metrics.get("test", {})), "val_metrics": _clean(outcome.metrics.get("val", {})),
           "train_seconds": round(outcome.train_seconds, 3), "counts": outcome.counts, "note": outcome.log.note,
           "best_step": outcome.log.best_step}
    if task.is_classification and outcome.test_prediction is not None:
        row["test_truth"] = outcome.test_truth.astype(int).tolist()
        row["test_probability"] = [round(float(p), 5) for p in outcome.test_prediction]
    _append(results_path, row)
    done[(run.task, run.model, None)] = row
    if partial is not None:
        partial.unlink(missing_ok=True)


def _write_report(data, profile, done, key, command, seed, out, curves, learning_curve_model) -> dict:
    """Write benchmark.json, benchmark.md and the figures from the cells done so far."""
    report = _report(data, profile, done, key, command, seed)
    report["curve_model"] = learning_curve_model
    report["curves"] = {t: [[s, v] for s, v in c] for t, c in curves.items() if c}
    write_atomic(out / "benchmark.json", json.dumps(report, indent=1, allow_nan=False) + "\n")
    write_markdown(out)
    for t in (name for name, spec in TASKS.items() if spec.is_classification):
        rows = [r for (task, _, size), r in done.items() if task == t and size is None and "test_probability" in r]
        if rows:
            write_atomic(out / f"roc_pr_{t}.png", roc_pr_png(rows, TASKS[t]))
    if any(curves.values()):
        write_atomic(out / "learning_curve.png", learning_curve_png(curves, learning_curve_model))
    return report


def write_markdown(out) -> None:
    """Write ``benchmark.md`` from ``protocol.json`` (the untouched final set, the out-of-distribution splits: it
    leads) and ``benchmark.json`` (the in-dataset run in the paper's Table 1 layout), whichever exist."""
    from .protocol import SUMMARY
    from .protocol_report import final_name, markdown as protocol_markdown

    out = Path(out)
    report = json.loads((out / "benchmark.json").read_text(encoding="utf-8")) if (out / "benchmark.json").is_file() \
        else None
    summary = json.loads((out / SUMMARY).read_text(encoding="utf-8")) if (out / SUMMARY).is_file() else None
    in_dataset = ""
    if report is not None:
        curves = {t: [tuple(p) for p in c] for t, c in report.get("curves", {}).items()}
        in_dataset = markdown(report, curves, report.get("curve_model", "ours"))
    if summary is None:
        write_atomic(out / "benchmark.md", in_dataset)
        return
    commands = [c for c in [*summary.get("build_commands", []), summary.get("command"), summary.get("cv_command")]
                if c]
    lines = ["# AircraftVerse benchmark", ""]
    if commands:
        lines += ["Produced by:", "", "```", *commands, "```", ""]
    lines.append(protocol_markdown(summary, final_name=final_name(summary),
                                   data_name=Path(summary["dataset"]).name if summary.get("dataset") else ""))
    if in_dataset:
        body = [("#" + line) if line.startswith("##") else line for line in in_dataset.splitlines()]
        body[0] = "## In-dataset benchmark, the paper's Table 1 layout" + body[0][len("# AircraftVerse benchmark"):]
        if report.get("labels") and summary.get("labels") and report["labels"] != summary["labels"]:
            body[1:1] = ["", f"**Stale:** this section was trained on other labels than the section above "
                             f"(labels {report['labels']}, {report.get('date', '')}; the dataset was rebuilt since, "
                             f"labels {summary['labels']}); its cells have not been rerun."]
        stale = stale_models(report)
        if stale:
            body[1:1] = ["", f"**Stale for {', '.join(f'`{m}`' for m in stale)}:** these rows were trained on other "
                             f"tabular columns than the models read today (before the part-overlap columns, issue "
                             f"#32; {report.get('date', '')}); the section above is current. Rerun: "
                             f"`{report.get('command', 'aircraftverse benchmark')}`."]
        lines += ["\n".join(body)]
    write_atomic(out / "benchmark.md", "\n".join(lines).rstrip("\n") + "\n")


def rewrite_report(out, dataset_root, profile: Profile, *, seed: int = 0, command: str = "",
                   learning_curve_model: str = "ours") -> dict:
    """Write the report files from ``results.jsonl`` alone (no training, no data loading)."""
    out, dataset_root = Path(out), Path(dataset_root).resolve()
    if not (out / RESULTS).is_file():
        raise AircraftVerseError(f"no {RESULTS} here: run the benchmark first (without --report-only)", file=str(out))
    rows = [r for r in _result_rows(out / RESULTS)
            if r.get("dataset") == str(dataset_root) and r.get("profile") == profile.name]
    if not rows:
        raise AircraftVerseError(f"no results of this dataset and profile {profile.name!r} in {out / RESULTS}")
    n = rows[-1]["n_designs"]
    labels = rows[-1].get("labels")  # the report of the newest run's labels
    rows = [r for r in rows if r.get("labels") == labels]
    key = {"dataset": str(dataset_root), "profile": profile.name, "seed": seed, "n_designs": n, "labels": labels}
    done = {(r["task"], r["model"], r.get("train_size")): r for r in rows if r.get("seed") == seed}

    class _Root:
        root = Path(dataset_root)

        def __len__(self):
            return n

    curves = {}
    for t in BENCHMARK_TASKS:
        pts = sorted((size, r["metrics"].get(TASKS[t].metrics[0])) for (task, m, size), r in done.items()
                     if task == t and m == learning_curve_model and size is not None)
        full = done.get((t, learning_curve_model, None))
        if pts and full:
            pts.append((full["counts"]["train"], full["metrics"].get(TASKS[t].metrics[0])))
        if pts:
            curves[t] = pts
    return _write_report(_Root(), profile, done, key, command, seed, out, curves, learning_curve_model)


def _learning_curve(data, task: Task, model: str, profile, seed, done, key, results_path, progress) -> list:
    """(training designs, test headline metric) of ``model`` on growing prefixes of the training split."""
    train_all = data.indices("train")
    points = []
    for size in [s for s in LEARNING_CURVE_SIZES if s < len(train_all)]:
        cell = (task.name, model, size)
        if cell not in done:
            if progress:
                progress(f"learning curve: {model} on {task.name} with {size} designs")
            rng = np.random.default_rng(seed)
            subset = np.sort(rng.permutation(train_all)[:size])
            try:
                split_indices(data, task, subset)
            except AircraftVerseError:
                continue
            outcome = train(data, task, model, profile, seed=seed, train_idx=subset)
            row = {**key, "task": task.name, "model": model, "features": features_digest(model), "train_size": size,
                   "metrics": _clean(outcome.metrics.get("test", {})), "train_seconds": round(outcome.train_seconds, 3)}
            _append(results_path, row)
            done[cell] = row
        points.append((size, done[cell]["metrics"].get(task.metrics[0])))
    full = done.get((task.name, model, None))
    if full:
        points.append((full["counts"]["train"], full["metrics"].get(task.metrics[0])))
    return points


def _report(data, profile, done, key, command, seed) -> dict:
    results = []
    for (task, model, size), row in sorted(done.items(), key=lambda kv: (BENCHMARK_TASKS.index(kv[0][0])
                                                                         if kv[0][0] in BENCHMARK_TASKS else 99,
                                                                         kv[0][1], kv[0][2] or 0)):
        if size is not None:
            continue
        for metric, value in row["metrics"].items():
            results.append({"task": task, "model": model, "metric": metric, "value": value,
                            "train_seconds": row["train_seconds"]})
    counts = next((r["counts"] for r in done.values() if r.get("counts")), {})
    build = _build_command(Path(data.root))
    rule = "aircraftverse.pipeline.index.split_of (sha256 of seed 0 and the design id; 70/10/20)"
    return {"dataset": str(Path(data.root).resolve()), "labels": key.get("labels"), "split": {"rule": rule, **counts},
            "profile": profile.name, "seed": seed, "n_designs": len(data), "command": command,
            "build_command": build,
            "machine": f"{platform.machine()}, {__import__('os').cpu_count()} cores, CPU only",
            "date": time.strftime("%Y-%m-%d"), "results": results,
            "learning_curves": [{"task": t, "model": m, "train_size": s, "metrics": r["metrics"]}
                                for (t, m, s), r in done.items() if s is not None],
            "training": [{"task": t, "model": m, "note": r.get("note", ""), "best_step": r.get("best_step"),
                          "train_seconds": r["train_seconds"]} for (t, m, s), r in done.items() if s is None],
            "total_train_seconds": round(sum(r.get("train_seconds", 0.0) for r in done.values()), 1),
            "features": dict(sorted({m: r.get("features", NO_FEATURES) for (_t, m, s), r in done.items()
                                     if s is None}.items()))}


def stale_models(report: dict) -> list[str]:
    """The models of a report whose cells read other tabular columns than the model reads today."""
    return sorted(m for m, digest in report.get("features", {}).items()
                  if m in MODEL_NAMES and digest != features_digest(m))


def _build_command(root: Path) -> str:
    """The ``aircraftverse build`` command of a dataset written by build (from its ``build.json``), or ''."""
    try:
        spec = json.loads((root / BUILD_INFO).read_text(encoding="utf-8"))["spec"]
    except (OSError, ValueError, KeyError, TypeError):
        return ""
    words = ["aircraftverse build", f"--n {spec['n']}", f"--seed {spec['seed']}", f"--out {root.name}"]
    arts = spec.get("artifacts")
    if arts and len(arts) == 6 and "Geom.stp" not in arts and "cadfile.stl" not in arts:
        words.append("--artifacts learning")
    elif arts and len(arts) < 8:
        words.append("--artifacts " + ",".join(arts))
    if not spec.get("turns", True):
        words.append("--no-turns")
    return " ".join(words)


def _value(report, task, model, metric):
    return next((r["value"] for r in report["results"] if r["task"] == task and r["model"] == model
                 and r["metric"] == metric), None)


def _fmt(v, digits=4):
    if v is None:
        return "–"
    if v == 1.0:
        return "> 0.999999"  # metrics are stored to 6 decimals: an R² of 1.0 is one that rounds to it
    return f"{v:.{digits + 1}f}" if 0.999 <= v < 1.0 else f"{v:.{digits}f}"


def markdown(report: dict, curves: dict, curve_model: str) -> str:
    """The report as Markdown: the paper's Table 1 layout with our rows, the paper's figures, the targets."""
    cols = [("hover", "accuracy", "hover acc"), ("hover", "roc_auc", "hover AUC"),
            ("hover_time", "r2", "hover time R²"), ("mass", "r2", "mass R²"), ("max_distance", "r2", "distance R²"),
            ("interference", "f1", "interf. F1"), ("max_speed", "r2", "max speed R²"),
            ("interference_count", "r2", "interf. count R²")]
    models = [m for m in MODEL_NAMES if any(r["model"] == m for r in report["results"])]
    seconds = {}
    for r in report["results"]:
        seconds.setdefault(r["model"], {})[r["task"]] = r["train_seconds"]
    lines = [f"# AircraftVerse benchmark ({report['n_designs']:,} designs, profile {report['profile']})", "",
             "Produced by:", "", "```", *([report["build_command"]] if report.get("build_command") else []),
             report["command"] or "aircraftverse benchmark ...", "```", "",
             f"Dataset `{report['dataset']}`; split {report['split']}; {report['machine']}; {report['date']}.",
             "Metrics on the test split, global over the split, in original units. `trivial` is the majority "
             "class / training mean.", "",
             "| model | " + " | ".join(c[2] for c in cols) + " | train s (all tasks) |",
             "|---|" + "---|" * (len(cols) + 1)]
    for m in models:
        cells = [_fmt(_value(report, t, m, k)) for t, k, _ in cols]
        lines.append(f"| {m} | " + " | ".join(cells) + f" | {sum(seconds.get(m, {}).values()):,.0f} |")
    paper = {(t, k): max(v for _, mk, v in PAPER.get(t, []) if mk == k) for t, k, _ in cols
             if any(mk == k for _, mk, _ in PAPER.get(t, []))}
    lines.append("| paper (best of Table 1) | " + " | ".join(_fmt(paper.get((t, k))) for t, k, _ in cols) + " | |")
    if report.get("total_train_seconds") is not None:
        n_cells = len(report.get("training", [])) + len(report.get("learning_curves", []))
        lines += ["", f"Whole benchmark: {n_cells} trained cells (every model on every task it applies to, and the "
                  f"learning curve), {report['total_train_seconds'] / 60:,.1f} min of training in all "
                  "(target ≤ 2 h on this machine)."]
    from .models import PROFILES

    prof = PROFILES.get(report["profile"])
    if prof is not None:
        lines += ["", f"Budget (profile `{prof.name}`, this machine): boosting up to {prof.gbm_rounds:,} trees with "
                  f"early stopping on the validation split; each torch model {prof.torch_seconds:.0f} s per task at "
                  f"{prof.threads} threads unless `--threads` set others (transformer {prof.transformer}, "
                  f"LSTM {prof.lstm}, point models on {prof.point_points} points), keeping the epoch with the best "
                  "validation loss"
                  + (f", stopping after {prof.patience} epochs without a better one" if prof.patience else "")
                  + (" (the paper's optimisers, batch sizes and target scalings; length-bucketed batches; centred "
                     "point clouds)" if prof.paper else "")
                  + ". The paper trained its baselines for 200-2,000 epochs on a GPU."]
        torch_rows = [r for r in report.get("training", []) if is_torch_model(r["model"])]
        if torch_rows:
            lines += ["", "| torch model | task | training | best epoch |", "|---|---|---|---|"]
            lines += [f"| {r['model']} | {r['task']} | {r['note']} | {r['best_step']} |" for r in torch_rows]
    lines += ["", "Paper Table 1 rows for reference: "
              + "; ".join(f"{t}: " + ", ".join(f"{m} {k} {v}" for m, k, v in rows) for t, rows in PAPER.items())
              + ". The paper's figures are on another dataset (its 27,714 designs of the original generator) with "
              "another labeller (Creo and SwRI's flight dynamics), so the row compares architectures' reach, not "
              "the same test designs.", ""]
    lines += ["## Targets (best model on the test split)", "", "| task | metric | target | best | model | met |",
              "|---|---|---|---|---|---|"]
    missed = False
    for t, items in TARGETS.items():
        for k, target in items:
            vals = [(v, m) for m in models if m != "trivial" and (v := _value(report, t, m, k)) is not None]
            if not vals:
                lines.append(f"| {t} | {k} | {target} | – | – | not run |")
                continue
            best, bm = max(vals)
            missed |= best < target
            ok = "yes" if best >= target else f"no ({best - target:+.4f})"
            lines.append(f"| {t} | {k} | {target} | {_fmt(best)} | {bm} | {ok} |")
    if missed:
        lines += ["", "A missed target: what was tried, with each step's gain, and where the rest of the error is "
                  "are in `docs/learn.md` (Results)."]
    if any(curves.values()):
        sizes = [s for s in LEARNING_CURVE_SIZES if any(s == p for c in curves.values() for p, _ in c)]
        lines += ["", f"## Learning curve ({curve_model})", "",
                  "| task | " + " | ".join(f"{s:,}" for s in sizes) + " | full training split |",
                  "|---|" + "---|" * (len(sizes) + 1)]
        for t, c in curves.items():
            d = dict(c)
            full = c[-1] if c and c[-1][0] not in sizes else (None, None)
            last = f" | {_fmt(full[1])} ({full[0]:,} designs) |" if full[0] else " | – |"
            lines.append(f"| {t} ({TASKS[t].metrics[0]}) | " + " | ".join(_fmt(d.get(s)) for s in sizes) + last)
        lines += ["", "![learning curve](learning_curve.png)"]
    lines += ["", "![hover ROC/PR](roc_pr_hover.png) ![interference ROC/PR](roc_pr_interference.png)", ""]
    return "\n".join(lines) + "\n"


def roc_pr_png(rows: list, task: Task) -> bytes:
    """ROC and precision-recall curves of every model's test probabilities for a classification task."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from sklearn.metrics import precision_recall_curve, roc_curve

    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.5))
    for r in rows:
        y, p = np.asarray(r["test_truth"]), np.asarray(r["test_probability"])
        if len(np.unique(y)) < 2:
            continue
        fpr, tpr, _ = roc_curve(y, p)
        prec, rec, _ = precision_recall_curve(y, p)
        auc = r["metrics"].get("roc_auc")
        a.plot(fpr, tpr, label=f"{r['model']} (AUC {auc:.3f})" if auc is not None else r["model"])
        b.plot(rec, prec, label=r["model"])
    a.plot([0, 1], [0, 1], color="grey", ls=":")
    a.set(xlabel="false positive rate", ylabel="true positive rate", title=f"ROC: {task.description}")
    b.set(xlabel="recall", ylabel="precision", title=f"precision-recall: {task.name}")
    for ax in (a, b):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    return figure_bytes(fig)


def learning_curve_png(curves: dict, model: str) -> bytes:
    """Test headline metric against the number of training designs, one line per task."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for t, pts in curves.items():
        pts = [(s, v) for s, v in pts if v is not None]
        if pts:
            ax.plot(*zip(*pts), "o-", label=f"{t} ({TASKS[t].metrics[0]})")
    ax.set_xscale("log")
    ax.set(xlabel="training designs", ylabel="test metric", title=f"learning curve: {model}")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return figure_bytes(fig)
