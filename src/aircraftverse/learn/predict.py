"""Predictions for designs from a set of trained models (default: the predictors shipped in the package)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import AircraftVerseError
from .data import read_design_inputs
from .metrics import THRESHOLD
from .models import load_model

#: the predictors shipped with the package (one checkpoint folder per task)
DEFAULT_PREDICTORS = Path(__file__).parent / "predictors"
#: output column → (task, how a prediction becomes the column)
COLUMNS = {
    "hover_probability": "hover",
    "hover": "hover",
    "hover_time_s": "hover_time",
    "mass_kg": "mass",
    "max_distance_m": "max_distance",
    "max_speed_mps": "max_speed",
    "interference_probability": "interference",
}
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


def predict_designs(paths, models: dict | None = None):
    """A DataFrame with one row per design and the :data:`PREDICTION_COLUMNS` (NaN where no model covers it)."""
    import pandas as pd

    models = models if models is not None else load_predictors()
    paths = list(paths)
    inputs = read_design_inputs(paths)
    frame = {"design": [str(p) for p in paths]}
    predicted = {task: models[task].predict(inputs) for task in set(COLUMNS.values()) if task in models}
    for column, task in COLUMNS.items():
        if task not in predicted:
            frame[column] = np.full(len(inputs), np.nan)
            continue
        value = predicted[task]
        if column == "hover":
            value = value > THRESHOLD
        elif column in ("hover_time_s", "max_distance_m", "max_speed_mps", "mass_kg"):
            value = np.maximum(value, 0.0)
        frame[column] = value
    if "hover" in models and "hover_time" in models:  # consistency: no hover time without hover
        frame["hover_time_s"] = np.where(frame["hover"], frame["hover_time_s"], 0.0)
    return pd.DataFrame(frame, columns=list(PREDICTION_COLUMNS))
