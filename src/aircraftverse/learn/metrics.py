"""Benchmark metrics, computed globally over a whole split in original units (never batch-averaged).

Every metric is written once, over the last axis of ``(…, n)`` arrays of truth and prediction, so that the
same code gives a split's value (one row) and its bootstrap resamples (one row per resample, through
``scipy.stats.bootstrap``). The classification metrics equal scikit-learn's (tested).
"""

from __future__ import annotations

import numpy as np

from .tasks import Task

#: classification threshold on the predicted probability
THRESHOLD = 0.5
#: equal-width probability bins of the expected calibration error and the reliability plot
CALIBRATION_BINS = 10
#: bootstrap resamples of an interval, and its confidence level
BOOTSTRAP_RESAMPLES = 1000
CONFIDENCE = 0.95


def _weighted_r2(y, p, w):
    n = w.sum(-1)
    mean = (w * y).sum(-1) / np.maximum(n, 1)
    sst = (w * (y - mean[..., None]) ** 2).sum(-1)
    sse = (w * (y - p) ** 2).sum(-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where((n >= 2) & (sst > 0), 1.0 - sse / sst, np.nan)


def _weighted_mae(y, p, w):
    n = w.sum(-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(n >= 1, (w * np.abs(y - p)).sum(-1) / n, np.nan)


def r2(y_true, y_pred):
    """Coefficient of determination over the designs of the last axis (1 − SSE/SST); NaN with fewer than two."""
    y, p = np.asarray(y_true, float), np.asarray(y_pred, float)
    return _weighted_r2(y, p, np.ones_like(y))


def _flying(y):
    """Weights of the designs whose true value is positive (they trim: they fly, hover or reach a range)."""
    return (y > 0).astype(float)


def _roc_auc(y, p):
    """Area under the ROC curve as the Mann-Whitney statistic (ties count half), as scikit-learn's."""
    from scipy.stats import rankdata

    pos = y > 0.5
    n1 = pos.sum(-1)
    n0 = y.shape[-1] - n1
    ranks = rankdata(p, axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where((n1 > 0) & (n0 > 0), ((ranks * pos).sum(-1) - n1 * (n1 + 1) / 2) / (n1 * n0), np.nan)


def _rates(y, p, positive: int = 1):
    """(true positives, false positives, false negatives, true negatives) with ``positive`` as the positive class."""
    truth = (y > 0.5) if positive == 1 else (y < 0.5)
    hard = (p > THRESHOLD) if positive == 1 else (p <= THRESHOLD)
    return ((truth & hard).sum(-1), (~truth & hard).sum(-1), (truth & ~hard).sum(-1), (~truth & ~hard).sum(-1))


def _f1(y, p, positive: int = 1):
    tp, fp, fn, _ = _rates(y, p, positive)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(2 * tp + fp + fn > 0, 2 * tp / (2 * tp + fp + fn), 0.0)


def _balanced_accuracy(y, p):
    tp, fp, fn, tn = _rates(y, p)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where((tp + fn > 0) & (tn + fp > 0), 0.5 * (tp / (tp + fn) + tn / (tn + fp)), np.nan)


def _rare_class(y) -> int:
    """The class with fewer designs in truth (1 on a tie): for interference, 'no interference'."""
    return 0 if float(np.mean(np.asarray(y) > 0.5)) > 0.5 else 1


def _ece(y, p):
    """Expected calibration error: the design-weighted mean |share positive − mean probability| of equal-width bins."""
    bins = np.minimum((p * CALIBRATION_BINS).astype(int), CALIBRATION_BINS - 1)
    total = np.zeros(p.shape[:-1])
    for b in range(CALIBRATION_BINS):
        inside = bins == b  # a bin's count x |share - mean probability| is |sum of y - sum of p| over it
        total = total + np.abs((inside * (y > 0.5)).sum(-1) - (inside * p).sum(-1))
    return total / p.shape[-1]


#: metric name → f(y, p) over the last axis; the classification ones take 0/1 truth and probabilities
_CLASSIFICATION = {
    "accuracy": lambda y, p: ((p > THRESHOLD) == (y > 0.5)).mean(-1),
    "balanced_accuracy": _balanced_accuracy,
    "roc_auc": _roc_auc,
    "f1": _f1,
    "brier": lambda y, p: ((p - y) ** 2).mean(-1),
    "ece": _ece,
}
_REGRESSION = {
    "r2": r2,
    "mae": lambda y, p: _weighted_mae(y, p, np.ones_like(y)),
    "r2_flying": lambda y, p: _weighted_r2(y, p, _flying(y)),
    "mae_flying": lambda y, p: _weighted_mae(y, p, _flying(y)),
}


def metric_function(task: Task, name: str, y_true=None):
    """The vectorised ``f(y, p)`` of one of the task's metrics; ``f1_rare`` takes the class that is rarer in
    ``y_true`` as the positive one (fixed for the split, so its resamples use the same class)."""
    if name == "f1_rare":
        rare = _rare_class(y_true)
        return lambda y, p: _f1(y, p, rare)
    table = _CLASSIFICATION if task.is_classification else _REGRESSION
    if name not in table:
        raise KeyError(f"unknown metric {name!r} of the {task.name} task")
    return table[name]


def task_metrics(task: Task, y_true, prediction) -> dict[str, float]:
    """The task's metrics (see :attr:`Task.metrics`) over all given designs."""
    y, p = np.asarray(y_true, float), np.asarray(prediction, float)
    if not len(y):
        return {k: float("nan") for k in task.metrics}
    return {k: float(metric_function(task, k, y)(y, p)) for k in task.metrics}


def classification_metrics(y_true, probability) -> dict[str, float]:
    """Accuracy, balanced accuracy, ROC AUC, F1 (the positive class), Brier score and ECE of probabilities."""
    y, p = np.asarray(y_true, float), np.asarray(probability, float)
    return {k: float(f(y, p)) for k, f in _CLASSIFICATION.items()}


def bootstrap_intervals(task: Task, y_true, prediction, metrics, *, seed: int = 0,
                        resamples: int = BOOTSTRAP_RESAMPLES) -> dict[str, tuple[float, float] | None]:
    """Percentile bootstrap intervals (level :data:`CONFIDENCE`) of metrics over designs resampled with
    replacement; the same ``seed`` resamples the same designs for every model, so intervals compare. None where
    the metric is undefined on the split."""
    import warnings

    from scipy.stats import DegenerateDataWarning, bootstrap

    y, p = np.asarray(y_true, float), np.asarray(prediction, float)
    out: dict[str, tuple[float, float] | None] = {}
    for name in metrics:
        f = metric_function(task, name, y)
        if len(y) < 2 or not np.isfinite(f(y, p)):
            out[name] = None
            continue
        with warnings.catch_warnings():  # a constant statistic (the trivial model's AUC) is an interval of width 0
            warnings.simplefilter("ignore", DegenerateDataWarning)
            res = bootstrap((y, p), lambda a, b, axis=-1: f(a, b), paired=True, vectorized=True,
                            n_resamples=resamples, confidence_level=CONFIDENCE, method="percentile",
                            rng=np.random.default_rng(seed), batch=100)
        lo, hi = res.confidence_interval
        out[name] = (float(lo), float(hi)) if np.isfinite(lo) and np.isfinite(hi) else None
    return out


def reliability(y_true, probability) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(mean probability, share positive, designs) of each non-empty equal-width probability bin."""
    y, p = np.asarray(y_true, float), np.asarray(probability, float)
    bins = np.minimum((p * CALIBRATION_BINS).astype(int), CALIBRATION_BINS - 1)
    counts = np.bincount(bins, minlength=CALIBRATION_BINS)
    keep = counts > 0
    mean_p = np.bincount(bins, p, CALIBRATION_BINS)[keep] / counts[keep]
    share = np.bincount(bins, y > 0.5, CALIBRATION_BINS)[keep] / counts[keep]
    return mean_p, share, counts[keep]
