"""The task and model descriptions: each fact about a task or a model is an attribute, stated once."""

from __future__ import annotations

import numpy as np
import pytest

from aircraftverse.errors import AircraftVerseError
from aircraftverse.learn.models import MODEL_CLASSES, MODEL_NAMES, applies_to, is_torch_model
from aircraftverse.learn.predict import COLUMNS, PREDICTIONS
from aircraftverse.learn.tasks import MAX_MASS_KG, POINT_TASKS, TASKS
from aircraftverse.learn.train import check_model_task


def test_labels_follow_the_task_attributes():
    outputs = {"Mass": np.array([1.0, MAX_MASS_KG, np.nan]), "Hover_Time": np.array([0.0, 12.5, np.nan]),
               "Interferences": np.array([0.0, 3.0, 1.0])}
    y, keep = TASKS["mass"].labels(outputs)
    assert keep.tolist() == [True, False, False] and y[0] == 1.0
    y, keep = TASKS["hover"].labels(outputs)
    assert y.tolist() == [0.0, 1.0, 0.0] and keep.tolist() == [True, True, False]
    y, _ = TASKS["interference_count"].labels(outputs)
    assert y.tolist() == [0.0, 3.0, 1.0]
    with pytest.raises(AircraftVerseError, match="no Max_Speed labels"):
        TASKS["max_speed"].labels(outputs)


def test_task_attributes():
    assert POINT_TASKS == ("hover", "interference")
    assert {n for n, t in TASKS.items() if t.is_zero_inflated} == {"hover_time", "max_distance", "max_speed"}
    assert {n: t.gated_by for n, t in TASKS.items() if t.gated_by} == {"hover_time": "hover"}
    assert all(TASKS[t.gated_by].is_classification for t in TASKS.values() if t.gated_by)
    assert {n: t.estimate_feature for n, t in TASKS.items() if t.estimate_feature} == {"mass": "mass_estimate_kg"}


def test_model_registry_attributes():
    assert MODEL_NAMES == tuple(MODEL_CLASSES) == ("trivial", "gbm", "gbm_physics", "transformer", "lstm",
                                                  "pointnet", "dgcnn", "ours")
    assert [m for m in MODEL_NAMES if MODEL_CLASSES[m].needs_points] == ["pointnet", "dgcnn"]
    assert [m for m in MODEL_NAMES if is_torch_model(m)] == ["transformer", "lstm", "pointnet", "dgcnn"]
    assert [m for m in MODEL_NAMES if MODEL_CLASSES[m].is_tabular] == ["gbm", "gbm_physics", "ours"]
    assert not is_torch_model("no-such-model") and applies_to("no-such-model", TASKS["mass"])
    assert applies_to("dgcnn", TASKS["interference"]) and not applies_to("pointnet", TASKS["mass"])
    assert applies_to("transformer", TASKS["mass"])
    with pytest.raises(AircraftVerseError, match="trained for hover, interference only"):
        check_model_task("dgcnn", TASKS["max_speed"])


def test_prediction_columns():
    assert list(COLUMNS) == ["hover_probability", "hover", "hover_time_s", "mass_kg", "max_distance_m",
                             "max_speed_mps", "interference_probability"]
    assert all(c.task in TASKS for c in PREDICTIONS)
    assert all(TASKS[c.task].is_classification for c in PREDICTIONS if c.is_decision)
