"""The benchmark's evaluation protocol: an untouched final set, several training seeds, out-of-distribution splits,
every prediction stored, bootstrap intervals, and cross-validation inside train + validation for development.

A cell is (split, task, model, seed): the model is trained on the split's training side (early stopping and every
other choice on its validation side) and then predicts the split's test side and, on the random split, the final
set: a dataset of another generator seed that no development decision ever looked at. Rows are appended to
``protocol.jsonl`` as cells finish (an interrupted run resumes), each cell's predictions go to
``predictions/<split>/<model>/<task>-seed<k>.parquet`` and the labels once per split to
``predictions/<split>/truth.parquet``, so that any metric can be recomputed; ``protocol.json`` aggregates the
cells (mean ± standard deviation over seeds, bootstrap intervals), and ``benchmark.md`` leads with it.
"""

from __future__ import annotations

import dataclasses
import io
import json
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._io import figure_bytes, write_atomic
from ..errors import AircraftVerseError
from .benchmark import BENCHMARK_TASKS, PARTIAL, _append, _clean, _result_rows, labels_digest, same_features
from .data import LearningSet
from .filter import recall_threshold
from .metrics import bootstrap_intervals, reliability, task_metrics
from .models import MODEL_NAMES, Profile, applies_to, features_digest, make_model
from .splits import DEFAULT_SPLITS, RANDOM, assign
from .tasks import TASKS, Task
from .train import split_indices

PROTOCOL = "protocol.jsonl"
CROSS_VALIDATION = "cv.jsonl"
PREDICTIONS = "predictions"
SUMMARY = "protocol.json"
RELIABILITY_FIGURE = "reliability_hover.png"
#: the prediction sets of a cell: the split's test side and the untouched final set
TEST, FINAL = "test", "final"
#: the metrics with bootstrap intervals (the report's columns), per task
HEADLINE = {
    "hover": ("roc_auc", "balanced_accuracy", "accuracy", "brier", "ece"),
    "hover_time": ("r2", "r2_flying", "mae_flying"),
    "mass": ("r2", "mae"),
    "max_distance": ("r2", "r2_flying", "mae_flying"),
    "max_speed": ("r2", "r2_flying"),
    "interference": ("balanced_accuracy", "roc_auc", "f1_rare", "f1"),
    "interference_count": ("r2", "mae"),
}
#: the issue's targets for ``ours`` on the untouched final set (and on the topology split's test side)
FINAL_TARGETS = (("hover", "roc_auc", 0.999), ("hover_time", "r2", 0.97), ("max_distance", "r2", 0.95),
                 ("max_distance", "r2_flying", 0.92), ("max_speed", "r2", 0.95), ("mass", "r2", 0.99999),
                 ("interference", "balanced_accuracy", 0.98))
TOPOLOGY_TARGETS = (("hover", "roc_auc", 0.99), ("max_distance", "r2", 0.85))
#: the validation recall the generation filter is set for (``build --filter``'s default)
FILTER_RECALL = 0.9


@dataclass(frozen=True)
class Cell:
    """One trained model of the protocol: a split, a task, a model and a training seed."""

    split: str
    task: str
    model: str
    seed: int

    @property
    def predictions(self) -> str:
        """The cell's predictions file, relative to the report folder."""
        return f"{PREDICTIONS}/{split_folder(self.split)}/{self.model}/{self.task}-seed{self.seed}.parquet"

    @property
    def progress(self) -> str:
        """The progress file of the cell's torch fit while it trains, relative to the report folder."""
        return f"{PARTIAL}/{split_folder(self.split)}-{self.model}-{self.task}-seed{self.seed}.pt"


def split_folder(split: str) -> str:
    """A split's folder name under ``predictions/`` (``hub:ConnectedHub6`` -> ``hub-ConnectedHub6``)."""
    return split.replace(":", "-")


def plan(models, tasks, splits=DEFAULT_SPLITS, seeds: int = 3) -> list[Cell]:
    """The cells, seed by seed (a run cut short has every model at one seed before any at the next)."""
    return [Cell(s, t, m, k) for k in range(seeds) for s in splits for m in models for t in tasks
            if applies_to(m, TASKS[t])]


def _parquet_bytes(columns: dict) -> bytes:
    import pyarrow as pa
    import pyarrow.parquet as pq

    buf = io.BytesIO()
    pq.write_table(pa.table(columns), buf, compression="zstd")
    return buf.getvalue()


def _write_truth(out: Path, split: str, sets: dict[str, tuple[LearningSet, np.ndarray]], tasks) -> None:
    """``predictions/<split>/truth.parquet``: set, design and each task's label (NaN where the design takes no
    part in the task)."""
    path = out / PREDICTIONS / split_folder(split) / "truth.parquet"
    cols: dict = {"set": [], "design": []}
    labels = {t: [] for t in tasks}
    for name, (data, idx) in sets.items():
        cols["set"] += [name] * len(idx)
        cols["design"] += [data.inputs.names[i] for i in idx]
        for t in tasks:
            y, keep = TASKS[t].labels(data.outputs)
            labels[t].append(np.where(keep[idx], y[idx], np.nan))
    cols.update({t: np.concatenate(v) if v else np.zeros(0) for t, v in labels.items()})
    write_atomic(path, _parquet_bytes(cols))


def _key(data: LearningSet, final: LearningSet | None, profile: Profile) -> dict:
    return {"dataset": str(Path(data.root).resolve()), "labels": labels_digest(data), "profile": profile.name,
            "final": str(Path(final.root).resolve()) if final is not None else None,
            "final_labels": labels_digest(final) if final is not None else None}


def _load(path: Path, key: dict, fields: tuple[str, ...]) -> dict:
    """The rows of ``path`` made on ``key``'s data whose model read the columns it reads today, by ``fields``."""
    done = {}
    if path.is_file():
        for row in _result_rows(path):
            if all(row.get(k) == v for k, v in key.items()) and same_features(row):
                done[tuple(row.get(f) for f in fields)] = row
    return done


def run_protocol(data: LearningSet, final: LearningSet | None, out, profile: Profile, *, models, tasks=BENCHMARK_TASKS,
                 splits=DEFAULT_SPLITS, seeds: int = 3, resume: bool = True, progress=None, command: str = "",
                 build_commands: list[str] | None = None) -> dict:
    """Train and score every cell of :func:`plan` not yet in ``protocol.jsonl``; returns ``protocol.json``'s data."""
    out = Path(out)
    key = _key(data, final, profile)
    path = out / PROTOCOL
    if not resume and path.exists():
        path.unlink()
    done = _load(path, key, ("split", "task", "model", "seed"))
    cells = plan(models, tasks, splits, seeds)
    sides, seen, keys = {}, {}, None
    for cell in cells:
        if (cell.split, cell.task, cell.model, cell.seed) in done:
            continue
        if cell.split not in sides:
            sides[cell.split] = dataclasses.replace(data, split=assign(data, cell.split))
            sets = {TEST: (sides[cell.split], sides[cell.split].indices("test"))}
            if cell.split == RANDOM and final is not None:
                sets[FINAL] = (final, np.arange(len(final)))
            _write_truth(out, cell.split, sets, tasks)
            if keys is None:  # read the design trees once for every split
                keys = topology_keys(data)
            seen[cell.split] = topology_seen_share(keys, sides[cell.split].split)
        if progress:
            progress(f"{cell.model} on {cell.task}, {cell.split} split, seed {cell.seed}")
        row = run_cell(cell, sides[cell.split], final if cell.split == RANDOM else None, profile, out)
        row = {**key, **row, "features": features_digest(cell.model), "test_topology_seen": seen[cell.split]}
        _append(path, row)
        done[(cell.split, cell.task, cell.model, cell.seed)] = row
        (out / cell.progress).unlink(missing_ok=True)
    return write_summary(out, command=command, build_commands=build_commands)


def topology_keys(data: LearningSet) -> np.ndarray:
    """Each design's :func:`~aircraftverse.learn.splits.topology_key`."""
    from .splits import _trees, topology_key

    return np.array([topology_key(t) for t in _trees(data)])


def topology_seen_share(keys: np.ndarray, sides: np.ndarray) -> float:
    """The share of the test side's designs whose topology some training design has: what a model could have
    memorised."""
    sides = np.asarray(sides)
    test = keys[sides == "test"]
    return round(float(np.isin(test, keys[sides == "train"]).mean()), 6) if len(test) else 0.0


def run_cell(cell: Cell, data: LearningSet, final: LearningSet | None, profile: Profile, out: Path) -> dict:
    """Train one cell on ``data``'s training side and score it on validation, test and (given) the final set;
    writes its predictions file and returns its row."""
    task = TASKS[cell.task]
    y, idx = split_indices(data, task)
    if task.is_classification and len(np.unique(y[idx["train"]])) < 2:
        raise AircraftVerseError(f"the training side of the {cell.split} split has one class for {task.name}",
                                 file=str(data.root))
    model = make_model(cell.model, task, profile, cell.seed)
    if model.is_torch:  # a torch cell can outlast a session: it resumes epoch by epoch (deleted with its row)
        model.progress_file = out / cell.progress
    t0 = time.perf_counter()
    log = model.fit(data.inputs.subset(idx["train"]), y[idx["train"]], data.inputs.subset(idx["val"]), y[idx["val"]])
    seconds = time.perf_counter() - t0
    sets = {"val": (data, idx["val"], y), TEST: (data, idx["test"], y)}
    if final is not None:
        fy, keep = task.labels(final.outputs)
        sets[FINAL] = (final, np.flatnonzero(keep), fy)
    metrics, intervals, stored = {}, {}, {"set": [], "design": [], "prediction": []}
    for name, (d, i, labels) in sets.items():
        # predictions are stored as float32 and scored as stored, so the file reproduces every figure
        pred = model.predict(d.inputs.subset(i)).astype(np.float32).astype(np.float64) if len(i) else np.zeros(0)
        metrics[name] = _clean(task_metrics(task, labels[i], pred))
        if name != "val":
            intervals[name] = {m: (None if v is None else [round(v[0], 6), round(v[1], 6)])
                               for m, v in bootstrap_intervals(task, labels[i], pred, HEADLINE[task.name]).items()}
            stored["set"] += [name] * len(i)
            stored["design"] += [d.inputs.names[j] for j in i]
            stored["prediction"].append(pred.astype(np.float32))
        if task.name == "hover" and name == "val":
            threshold = recall_threshold(model.val_positive_probabilities, FILTER_RECALL)
        if task.name == "hover" and name != "val":
            hover = labels[i] > 0
            passed = pred >= threshold
            metrics[name]["filter_recall"] = round(float(passed[hover].mean()), 6) if hover.any() else None
            metrics[name]["filter_pass_share"] = round(float(passed.mean()), 6) if len(i) else None
    write_atomic(out / cell.predictions, _parquet_bytes(
        {"set": stored["set"], "design": stored["design"],
         "prediction": np.concatenate(stored["prediction"]) if stored["prediction"] else np.zeros(0, np.float32)}))
    return {"split": cell.split, "task": cell.task, "model": cell.model, "seed": cell.seed,
            "counts": {**{s: int(len(i)) for s, i in idx.items()}, **({FINAL: int(len(sets[FINAL][1]))}
                                                                      if FINAL in sets else {})},
            "train_seconds": round(seconds, 3), "note": log.note, "best_step": log.best_step,
            "metrics": metrics, "intervals": intervals, "predictions": cell.predictions}


# ----------------------------------------------------------------------------------------------------------------
# aggregation and report


def _mean_std(values):
    v = [x for x in values if x is not None]
    if not v:
        return None, None
    return float(np.mean(v)), (float(np.std(v, ddof=1)) if len(v) > 1 else 0.0)


def aggregate(rows: list[dict]) -> list[dict]:
    """One entry per (split, task, model, set, metric): mean and standard deviation over the seeds, the seeds'
    mean bootstrap interval."""
    groups: dict = {}
    for r in rows:
        for set_name, values in r["metrics"].items():
            for metric, value in values.items():
                g = groups.setdefault((r["split"], r["task"], r["model"], set_name, metric), {"v": [], "ci": []})
                g["v"].append(value)
                ci = r.get("intervals", {}).get(set_name, {}).get(metric)
                if ci is not None:
                    g["ci"].append(ci)
    out = []
    for (split, task, model, set_name, metric), g in groups.items():
        mean, std = _mean_std(g["v"])
        ci = np.mean(g["ci"], axis=0).round(6).tolist() if g["ci"] else None
        out.append({"split": split, "task": task, "model": model, "set": set_name, "metric": metric,
                    "mean": None if mean is None else round(mean, 6), "std": None if std is None else round(std, 6),
                    "seeds": len([v for v in g["v"] if v is not None]), "interval": ci})
    return out


#: the fields of a protocol row that name its data (a resumed run reuses a row only when all agree)
_PROTOCOL_KEY = ("dataset", "labels", "profile", "final", "final_labels")
_CV_KEY = ("dataset", "labels", "profile", "folds", "seed")


def _newest(path: Path, fields: tuple[str, ...], cell: tuple[str, ...]) -> list[dict]:
    """The rows of a results file that share the newest row's data (an earlier dataset's rows are not reported)
    and whose model read the columns it reads today (a cell not yet rerun after its columns changed is left out
    until it is), the last of each ``cell``."""
    if not path.is_file():
        return []
    rows = _result_rows(path)
    if not rows:
        return []
    key = {f: rows[-1].get(f) for f in fields}
    last = {tuple(r.get(f) for f in cell): r for r in rows
            if all(r.get(f) == v for f, v in key.items()) and same_features(r)}
    return list(last.values())


def _ordered(names, order) -> list[str]:
    """The distinct names, in ``order`` first and then as met."""
    seen = list(dict.fromkeys(names))
    return [n for n in order if n in seen] + [n for n in seen if n not in order]


def write_summary(out, *, command: str | None = None, build_commands: list[str] | None = None,
                  cv_command: str | None = None) -> dict:
    """Write ``protocol.json``, the reliability figure and ``benchmark.md`` from the newest data's rows of
    ``protocol.jsonl`` and ``cv.jsonl``; returns ``protocol.json``'s data. ``command``/``build_commands`` None
    (and ``cv_command``, the cross-validation's) keep those of the previous ``protocol.json``."""
    from .benchmark import write_markdown

    out = Path(out)
    old = json.loads((out / SUMMARY).read_text(encoding="utf-8")) if (out / SUMMARY).is_file() else {}
    rows = _newest(out / PROTOCOL, _PROTOCOL_KEY, ("split", "task", "model", "seed"))
    rows.sort(key=lambda r: (r["split"], r["task"], r["model"], r["seed"]))
    counts = {}
    seen = {}
    for r in rows:
        counts.setdefault(r["split"], {})[r["task"]] = r["counts"]
        seen[r["split"]] = r.get("test_topology_seen")
    summary = {"dataset": rows[0]["dataset"] if rows else None, "labels": rows[0]["labels"] if rows else None,
               "final": rows[0].get("final") if rows else None,
               "profile": rows[0]["profile"] if rows else None,
               "command": old.get("command", "") if command is None else command,
               "build_commands": old.get("build_commands", []) if build_commands is None else build_commands,
               "cv_command": old.get("cv_command", "") if cv_command is None else cv_command,
               "cells": len(rows), "train_seconds": round(sum(r["train_seconds"] for r in rows), 1),
               "seeds": sorted({r["seed"] for r in rows}),
               "splits": _ordered((r["split"] for r in rows), DEFAULT_SPLITS),
               "models": _ordered((r["model"] for r in rows), MODEL_NAMES), "counts": counts,
               "test_topology_seen": seen,
               "results": aggregate(rows), "cross_validation": aggregate_cv(_newest(out / CROSS_VALIDATION, _CV_KEY,
                                                                              ("task", "model", "fold"))),
               "date": time.strftime("%Y-%m-%d")}
    write_atomic(out / SUMMARY, json.dumps(summary, indent=1, allow_nan=False) + "\n")
    figure = reliability_png(out, rows)
    if figure is not None:
        write_atomic(out / RELIABILITY_FIGURE, figure)
    write_markdown(out)
    return summary


def reliability_png(out: Path, rows: list[dict]) -> bytes | None:
    """Reliability diagram of P(hover) on the final set (the random split's test side without one), seed 0."""
    import pandas as pd

    cells = [r for r in rows if r["task"] == "hover" and r["split"] == RANDOM and r["seed"] == 0
             and r["model"] != "trivial"]
    if not cells:
        return None
    truth = pd.read_parquet(out / PREDICTIONS / split_folder(RANDOM) / "truth.parquet")
    set_name = FINAL if (truth["set"] == FINAL).any() else TEST
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 5))
    ax.plot([0, 1], [0, 1], color="grey", ls=":", label="calibrated")
    for r in cells:
        pred = pd.read_parquet(out / r["predictions"])
        both = pred[pred["set"] == set_name].merge(truth[truth["set"] == set_name], on=["set", "design"])
        mean_p, share, _ = reliability(both["hover"].to_numpy(), both["prediction"].to_numpy())
        ece = r["metrics"].get(set_name, {}).get("ece")
        ax.plot(mean_p, share, "o-", label=f"{r['model']} (ECE {ece:.4f})" if ece is not None else r["model"])
    ax.set(xlabel="predicted P(hover)", ylabel="share that hover", title=f"reliability of P(hover), {set_name} set")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return figure_bytes(fig)


# ----------------------------------------------------------------------------------------------------------------
# cross-validation inside train + validation


def folds(data: LearningSet, k: int, seed: int = 0) -> np.ndarray:
    """A fold number 0..k-1 for each design of the random split's train and validation sides (-1 for test)."""
    pool = np.flatnonzero(np.isin(np.asarray(data.split), ("train", "val")))
    order = np.random.default_rng(seed).permutation(len(pool))
    fold = np.full(len(data), -1)
    fold[pool[order]] = np.arange(len(pool)) % k
    return fold


def cross_validate(data: LearningSet, out, profile: Profile, *, models, tasks=BENCHMARK_TASKS, k: int = 5,
                   seed: int = 0, progress=None) -> list[dict]:
    """K-fold cross-validation on train + validation only (the test split is never read): fold i is scored, fold
    i+1 picks the number of trees / the epoch, the rest trains. Rows go to ``cv.jsonl`` as folds finish."""
    if k < 3:
        raise AircraftVerseError(f"--cv needs at least 3 folds (one scored, one for early stopping), got {k}")
    out = Path(out)
    key = {"dataset": str(Path(data.root).resolve()), "labels": labels_digest(data), "profile": profile.name,
           "folds": k, "seed": seed}
    path = out / CROSS_VALIDATION
    done = _load(path, key, ("task", "model", "fold"))
    fold = folds(data, k, seed)
    for model_name in models:
        for t in tasks:
            task = TASKS[t]
            if not applies_to(model_name, task):
                continue
            for i in range(k):
                if (t, model_name, i) in done:
                    continue
                if progress:
                    progress(f"cross-validation: {model_name} on {t}, fold {i + 1} of {k}")
                sides = np.where(fold == i, "test", np.where(fold == (i + 1) % k, "val",
                                                             np.where(fold >= 0, "train", ""))).astype(object)
                row = run_cv_fold(task, model_name, dataclasses.replace(data, split=sides), profile, seed)
                row = {**key, "task": t, "model": model_name, "fold": i, "features": features_digest(model_name), **row}
                _append(path, row)
                done[(t, model_name, i)] = row
    return list(done.values())


def run_cv_fold(task: Task, model_name: str, data: LearningSet, profile: Profile, seed: int) -> dict:
    """Train on a fold's training side, stop early on its validation fold, score its held-out fold."""
    y, idx = split_indices(data, task)
    model = make_model(model_name, task, profile, seed)
    t0 = time.perf_counter()
    model.fit(data.inputs.subset(idx["train"]), y[idx["train"]], data.inputs.subset(idx["val"]), y[idx["val"]])
    seconds = time.perf_counter() - t0
    pred = model.predict(data.inputs.subset(idx["test"]))
    return {"metrics": _clean(task_metrics(task, y[idx["test"]], pred)), "train_seconds": round(seconds, 3),
            "counts": {s: int(len(i)) for s, i in idx.items()}}


def aggregate_cv(rows: list[dict]) -> list[dict]:
    """Mean and standard deviation over the folds, per (task, model, metric)."""
    groups: dict = {}
    for r in rows:
        for metric, value in r["metrics"].items():
            groups.setdefault((r["task"], r["model"], metric), []).append(value)
    out = []
    for (task, model, metric), values in groups.items():
        mean, std = _mean_std(values)
        out.append({"task": task, "model": model, "metric": metric, "folds": len(values),
                    "mean": None if mean is None else round(mean, 6), "std": None if std is None else round(std, 6)})
    return out
