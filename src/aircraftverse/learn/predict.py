"""Predictions for designs from a set of trained models (default: the predictors shipped in the package)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import AircraftVerseError
from .data import read_design_inputs
from .metrics import THRESHOLD
from .models import load_model
from .tasks import TASKS

#: the predictors shipped with the package (one checkpoint folder per task)
DEFAULT_PREDICTORS = Path(__file__).parent / "predictors"


@dataclass(frozen=True)
class PredictionColumn:
    """One column of :func:`predict_designs`: a task's prediction as the model gives it (a probability for a
    classification, a value clipped at 0 for a regression: every regression target is non-negative) or, with
    ``is_decision``, the probability thresholded at :data:`~aircraftverse.learn.metrics.THRESHOLD`."""

    name: str
    task: str
    is_decision: bool = False


#: the prediction columns, in order (a column of a task with ``Task.gated_by`` is 0 where the gate says no)
PREDICTIONS = (
    PredictionColumn("hover_probability", "hover"),
    PredictionColumn("hover", "hover", is_decision=True),
    PredictionColumn("hover_time_s", "hover_time"),
    PredictionColumn("mass_kg", "mass"),
    PredictionColumn("max_distance_m", "max_distance"),
    PredictionColumn("max_speed_mps", "max_speed"),
    PredictionColumn("interference_probability", "interference"),
)
#: output column → task
COLUMNS = {c.name: c.task for c in PREDICTIONS}
PREDICTION_COLUMNS = ("design", *COLUMNS)


def load_predictors(folder=None) -> dict:
    """The models of a predictor folder: ``{task: model}`` from its task sub-folders, or one checkpoint folder."""
    folder = Path(folder) if folder is not None else DEFAULT_PREDICTORS
    if (folder / "model.json").is_file():
        model = load_model(folder)
        return {model.task.name: model}
    if not folder.is_dir():
        raise AircraftVerseError("no such model folder", file=str(folder))
    models = {}
    for sub in sorted(p for p in folder.iterdir() if (p / "model.json").is_file()):
        model = load_model(sub)
        models[model.task.name] = model
    if not models:
        raise AircraftVerseError("no model checkpoints (sub-folders with model.json) in this folder", file=str(folder))
    return models


def predict_inputs(inputs, models: dict) -> dict[str, np.ndarray]:
    """The prediction columns (:data:`PREDICTIONS`, by name) of design inputs, for the tasks ``models`` cover.

    Regressions are clipped at 0 and a task with ``Task.gated_by`` is 0 where its gate says no (no hover
    time without hover); a column without a model is left out.
    """
    predicted = {task: np.asarray(models[task].predict(inputs), dtype=float)
                 for task in set(COLUMNS.values()) if task in models}
    out = {}
    for col in PREDICTIONS:
        if col.task not in predicted:
            continue
        value = predicted[col.task]
        if col.is_decision:
            value = value > THRESHOLD
        elif not TASKS[col.task].is_classification:
            value = np.maximum(value, 0.0)
        gate = TASKS[col.task].gated_by
        if gate in predicted:
            value = np.where(predicted[gate] > THRESHOLD, value, 0.0)
        out[col.name] = value
    return out


def predict_designs(paths, models: dict | None = None):
    """A DataFrame with one row per design and the :data:`PREDICTION_COLUMNS` (NaN where no model covers it)."""
    import pandas as pd

    models = models if models is not None else load_predictors()
    paths = list(paths)
    inputs = read_design_inputs(paths, tokens=any(m.needs_tokens for m in models.values()), check=True)
    columns = predict_inputs(inputs, models)
    frame = {"design": [str(p) for p in paths]}
    for name in COLUMNS:
        frame[name] = columns.get(name, np.full(len(inputs), np.nan))
    return pd.DataFrame(frame, columns=list(PREDICTION_COLUMNS))
