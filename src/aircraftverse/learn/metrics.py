"""Benchmark metrics, computed globally over a whole split in original units (never batch-averaged)."""

from __future__ import annotations

import numpy as np

from .tasks import Task

#: classification threshold on the predicted probability
THRESHOLD = 0.5


def r2(y_true, y_pred) -> float:
    """Coefficient of determination over all given designs (1 − SSE/SST); NaN with fewer than two."""
    y, p = np.asarray(y_true, float), np.asarray(y_pred, float)
    if len(y) < 2:
        return float("nan")
    sst = float(((y - y.mean()) ** 2).sum())
    sse = float(((y - p) ** 2).sum())
    return 1.0 - sse / sst if sst > 0 else float("nan")


def classification_metrics(y_true, probability, threshold: float = THRESHOLD) -> dict[str, float]:
    """Accuracy, balanced accuracy, ROC AUC and F1 of probabilities against 0/1 labels."""
    from sklearn.metrics import balanced_accuracy_score, f1_score, roc_auc_score

    y = np.asarray(y_true).astype(int)
    p = np.asarray(probability, float)
    hard = (p > threshold).astype(int)
    both = len(np.unique(y)) == 2
    return {
        "accuracy": float((hard == y).mean()) if len(y) else float("nan"),
        "balanced_accuracy": float(balanced_accuracy_score(y, hard)) if both else float("nan"),
        "roc_auc": float(roc_auc_score(y, p)) if both else float("nan"),
        "f1": float(f1_score(y, hard, zero_division=0.0)),
    }


def task_metrics(task: Task, y_true, prediction) -> dict[str, float]:
    """The task's metrics (see :attr:`Task.metrics`)."""
    if task.is_classification:
        m = classification_metrics(y_true, prediction)
        return {k: m[k] for k in task.metrics}
    y, p = np.asarray(y_true, float), np.asarray(prediction, float)
    out = {"r2": r2(y, p)}
    if "r2_hovering" in task.metrics:
        out["r2_hovering"] = r2(y[y > 0], p[y > 0])
    return out
