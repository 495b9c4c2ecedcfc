"""The learned generation filter (paper App. E): a hover classifier screens drawn designs before evaluation.

The threshold is set for a target recall on the classifier's validation split (kept in its
checkpoint): at recall 0.9, nine in ten designs that would hover pass, and most that would not
are never evaluated.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import AircraftVerseError
from .models import Surrogate, load_model


def recall_threshold(positive_probabilities, recall: float) -> float:
    """The largest threshold that keeps at least ``recall`` of the given positive-class probabilities."""
    p = np.sort(np.asarray(positive_probabilities, dtype=float))
    if not len(p):
        raise AircraftVerseError("the checkpoint has no validation designs that hover: cannot set a recall threshold")
    keep_from = int(np.floor((1.0 - recall) * len(p) + 1e-9))
    return float(p[min(keep_from, len(p) - 1)])


@dataclass
class HoverFilter:
    """A hover classifier with a threshold: designs with P(hover) ≥ threshold are evaluated."""

    model: Surrogate
    threshold: float
    recall: float
    source: str
    #: sha256 of the checkpoint's files (a resumed build refuses a retrained checkpoint at the same path)
    fingerprint: str = ""

    def probabilities(self, trees) -> np.ndarray:
        """P(hover) of design trees (features and tokens only; no geometry or physics)."""
        from .data import inputs_of_trees

        return self.model.predict(inputs_of_trees(trees))

    def describe(self) -> dict:
        """JSON data naming the filter (checkpoint, model, recall target, threshold)."""
        return {"checkpoint": self.source, "model": self.model.name, "task": self.model.task.name,
                "recall_target": self.recall, "threshold": round(self.threshold, 6), "sha256": self.fingerprint}


def checkpoint_fingerprint(checkpoint) -> str:
    """sha256 over what defines a checkpoint's predictions: its files by name, without the metrics, the
    figures and the training time (so retraining the same model on the same data gives the same value)."""
    import hashlib
    import json

    folder = Path(checkpoint)
    h = hashlib.sha256()
    for path in sorted(p for p in folder.rglob("*") if p.is_file()):
        if path.name == "metrics.json" or path.suffix == ".png":
            continue
        data = path.read_bytes()
        if path.name == "model.json":
            meta = {k: v for k, v in json.loads(data).items() if k not in ("train_seconds", "metrics")}
            data = json.dumps(meta, sort_keys=True).encode()
        h.update(path.relative_to(folder).as_posix().encode() + b"\0" + data)
    return h.hexdigest()


def load_filter(checkpoint, recall: float = 0.9) -> HoverFilter:
    """The filter of a hover checkpoint at a validation recall; another task's checkpoint is a user error."""
    if not 0.0 < recall <= 1.0:
        raise AircraftVerseError(f"--recall must be in (0, 1], got {recall:g}")
    model = load_model(checkpoint, task="hover")
    positives = getattr(model, "val_positive_probabilities", None)
    if positives is None:
        raise AircraftVerseError("the checkpoint keeps no validation probabilities (retrain it with this version)",
                                 file=str(Path(checkpoint) / "model.json"))
    return HoverFilter(model, recall_threshold(positives, recall), recall, str(checkpoint),
                       checkpoint_fingerprint(checkpoint))
