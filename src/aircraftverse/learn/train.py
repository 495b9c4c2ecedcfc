"""Train one model on one task of a dataset's fixed split, evaluate it, and write its checkpoint folder."""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._io import figure_bytes
from ..errors import AircraftVerseError
from .data import LearningSet
from .metrics import task_metrics
from .models import Profile, Surrogate, TrainLog, applies_to, make_model, save_model
from .tasks import POINT_TASKS, Task

#: fewest labelled training designs a fit accepts
MIN_TRAIN = 10


@dataclass
class TrainOutcome:
    """A trained model with its log and its metrics on the validation and test splits."""

    model: Surrogate
    log: TrainLog
    metrics: dict[str, dict[str, float]] = field(default_factory=dict)
    train_seconds: float = 0.0
    counts: dict[str, int] = field(default_factory=dict)
    test_truth: np.ndarray | None = None
    test_prediction: np.ndarray | None = None

    def to_json(self) -> dict:
        """The metrics and counts as JSON data (NaN → None)."""
        clean = {s: {k: (None if not np.isfinite(v) else round(float(v), 6)) for k, v in m.items()}
                 for s, m in self.metrics.items()}
        return {"metrics": clean, "train_seconds": round(self.train_seconds, 3), "counts": self.counts,
                "log": {"train_loss": self.log.train_loss, "val_loss": [None if not np.isfinite(v) else v
                                                                         for v in self.log.val_loss],
                        "best_step": self.log.best_step, "step": self.log.step_name, "note": self.log.note}}


def check_model_task(model_name: str, task: Task) -> None:
    """Refuse a model that is not trained for a task (the point-cloud models: hover and interference only)."""
    if not applies_to(model_name, task):
        raise AircraftVerseError(f"the point-cloud models are trained for {', '.join(POINT_TASKS)} only "
                                 f"(as the paper's GCNN), not {task.name}")


def split_indices(data: LearningSet, task: Task, train_idx=None) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """The labels of ``task`` and the train/val/test positions of the designs that take part in it."""
    y, keep = task.labels(data.outputs)
    splits = {s: data.indices(s) for s in ("train", "val", "test")}
    if train_idx is not None:
        splits["train"] = np.asarray(train_idx, dtype=int)
    splits = {s: idx[keep[idx]] for s, idx in splits.items()}
    if len(splits["train"]) < MIN_TRAIN:
        raise AircraftVerseError(f"only {len(splits['train'])} labelled training designs for the {task.name} task "
                                 f"(at least {MIN_TRAIN} needed)", file=str(data.root))
    return y, splits


def train(data: LearningSet, task: Task, model_name: str, profile: Profile, *, seed: int = 0, train_idx=None,
          on_epoch=None, progress_file=None) -> TrainOutcome:
    """Fit ``model_name`` for ``task`` on the training split (selecting on validation) and score val and test;
    a torch model saves its progress to ``progress_file`` after every epoch and resumes from it."""
    check_model_task(model_name, task)
    y, idx = split_indices(data, task, train_idx)
    if task.is_classification and len(np.unique(y[idx["train"]])) < 2:
        raise AircraftVerseError(f"the training split has only one class for the {task.name} task",
                                 file=str(data.root))
    model = make_model(model_name, task, profile, seed)
    if on_epoch is not None:
        model.on_epoch = on_epoch
    if progress_file is not None:
        model.progress_file = Path(progress_file)
    inputs = {s: data.inputs.subset(i) for s, i in idx.items()}
    t0 = time.perf_counter()
    log = model.fit(inputs["train"], y[idx["train"]], inputs["val"], y[idx["val"]])
    seconds = time.perf_counter() - t0
    out = TrainOutcome(model, log, train_seconds=seconds, counts={s: int(len(i)) for s, i in idx.items()})
    for s in ("val", "test"):
        if len(idx[s]):
            pred = model.predict(inputs[s])
            out.metrics[s] = task_metrics(task, y[idx[s]], pred)
            if s == "test":
                out.test_truth, out.test_prediction = y[idx[s]], pred
    return out


def curve_png(outcome: TrainOutcome, title: str) -> bytes:
    """PNG of the training and validation loss against the training step."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    log = outcome.log
    fig, ax = plt.subplots(figsize=(6, 4))
    if log.train_loss:
        ax.plot(range(len(log.train_loss)), log.train_loss, label="train")
    if log.val_loss and np.isfinite(log.val_loss).any():
        ax.plot(range(len(log.val_loss)), log.val_loss, label="validation")
    if log.best_step >= 0 and log.step_name == "epoch":
        ax.axvline(log.best_step, color="grey", ls=":", label=f"best ({log.best_step})")
    if not log.train_loss:
        ax.text(0.5, 0.5, "no iterative training (constant model)", ha="center", va="center", transform=ax.transAxes)
    ax.set_xlabel(log.step_name)
    ax.set_ylabel("loss")
    ax.set_title(title, fontsize=10)
    if ax.get_legend_handles_labels()[0]:
        ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return figure_bytes(fig)


def write_checkpoint(outcome: TrainOutcome, folder, data: LearningSet, *, curve: bool = True) -> Path:
    """Write the checkpoint (``model.json`` + weights), ``metrics.json`` and (with ``curve``) ``curve.png``
    into ``folder``."""
    from .._io import write_atomic

    folder = Path(folder)
    m = outcome.model
    save_model(m, folder, extra={"trained_on": {"dataset": str(data.root), "designs": outcome.counts},
                                 "metrics": outcome.to_json()["metrics"], "train_seconds": outcome.train_seconds})
    write_atomic(folder / "metrics.json", json.dumps(outcome.to_json(), indent=1, allow_nan=False) + "\n")
    if curve:
        write_atomic(folder / "curve.png", curve_png(outcome, f"{m.name} on {m.task.name} ({m.profile.name})"))
    return folder
