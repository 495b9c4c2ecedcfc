"""The prediction tasks of the AircraftVerse benchmark: labels from ``output.json``, kinds and metrics."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from ..errors import AircraftVerseError
from ..physics.outputs import HOVER_TIME, INTERFERENCES, MASS, MAX_DISTANCE, MAX_SPEED

#: designs at or above this mass are left out of the mass task (paper §5: "designs < 35 kg")
MAX_MASS_KG = 35.0


@dataclass(frozen=True)
class Task:
    """One prediction target.

    Attributes
    ----------
    name
        ``hover``, ``hover_time``, ``mass``, ``max_distance``, ``max_speed``, ``interference``,
        ``interference_count``.
    kind
        ``classification`` (a probability of the positive class: the ``column`` value > 0) or ``regression``
        (a value in ``unit``).
    column
        The ``output.json`` key the label comes from.
    unit
        Unit of a regression target (original units: s, kg, m, m/s, count).
    metrics
        The metrics reported, the first being the headline one (:mod:`aircraftverse.learn.metrics`): ``*_flying``
        ones are over the designs whose true value is > 0; ``f1_rare`` takes the rarer class as positive (for
        interference: no interference; balanced accuracy and AUC do not depend on which class is positive).
    description
        One line for reports.
    max_label
        Designs whose label is at or above it are left out of the task (the mass task: < 35 kg), or None [unit].
    is_zero_inflated
        The target is 0 unless the design trims (hovers, for the hover time) at some speed.
    gated_by
        The classification task whose "no" makes this target 0 (the hover time is 0 without hover), or None.
    estimate_feature
        A tabular feature that estimates the target in closed form (``ours`` learns the ratio to it), or None.
    scale_feature
        A tabular feature the target grows in proportion to (the battery energy, for an endurance or a range):
        ``ours`` learns the target per unit of it where the target is positive, or None.
    is_point_task
        The point-cloud models are trained for it (as the paper's GCNN: hover and interference).
    """

    name: str
    kind: Literal["classification", "regression"]
    column: str
    unit: str
    metrics: tuple[str, ...]
    description: str
    max_label: float | None = None
    is_zero_inflated: bool = False
    gated_by: str | None = None
    estimate_feature: str | None = None
    scale_feature: str | None = None
    is_point_task: bool = False

    @property
    def is_classification(self) -> bool:
        """True for a yes/no task."""
        return self.kind == "classification"

    def labels(self, outputs: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        """``(y, keep)``: the target of every design and which designs take part (finite labels below ``max_label``)."""
        if self.column not in outputs:
            raise AircraftVerseError(f"the dataset has no {self.column} labels (output.json) for the {self.name} task")
        raw = np.asarray(outputs[self.column], dtype=np.float64)
        keep = np.isfinite(raw)
        if self.max_label is not None:
            keep &= raw < self.max_label
        if self.is_classification:
            y = (np.nan_to_num(raw) > 0).astype(np.float64)
        else:
            y = np.nan_to_num(raw)
        return y, keep


#: the metrics of a target that is 0 unless the design trims: over all designs, and over those that fly (truth > 0)
_ZERO_INFLATED_METRICS = ("r2", "r2_flying", "mae", "mae_flying")

TASKS = {t.name: t for t in (
    Task("hover", "classification", HOVER_TIME, "-", ("accuracy", "balanced_accuracy", "roc_auc", "f1", "brier", "ece"),
         "airworthy: Hover_Time > 0", is_point_task=True),
    Task("hover_time", "regression", HOVER_TIME, "s", _ZERO_INFLATED_METRICS,
         "Hover_Time [s] over all designs (non-hovering ones are 0), as the paper", is_zero_inflated=True,
         gated_by="hover", scale_feature="battery_energy_Wh"),
    Task("mass", "regression", MASS, "kg", ("r2", "mae"), "Mass [kg] of the designs under 35 kg, as the paper",
         max_label=MAX_MASS_KG, estimate_feature="mass_estimate_kg"),
    Task("max_distance", "regression", MAX_DISTANCE, "m", _ZERO_INFLATED_METRICS,
         "Max_Distance [m] (0 when nothing trims)",
         is_zero_inflated=True, scale_feature="battery_energy_Wh"),
    Task("max_speed", "regression", MAX_SPEED, "m/s", _ZERO_INFLATED_METRICS,
         "Max_Speed [m/s] (0 when nothing trims)",
         is_zero_inflated=True),
    Task("interference", "classification", INTERFERENCES, "-",
         ("f1", "balanced_accuracy", "accuracy", "roc_auc", "f1_rare", "brier"),
         "any interference between parts", is_point_task=True),
    Task("interference_count", "regression", INTERFERENCES, "count", ("r2", "mae"), "number of interferences"),
)}
#: the tasks a point-cloud model is trained for (the paper's GCNN: hover and interference only)
POINT_TASKS: tuple[str, ...] = tuple(name for name, t in TASKS.items() if t.is_point_task)


def get_task(name: str) -> Task:
    """The task of a name; an unknown name is a user error listing the known ones."""
    if name not in TASKS:
        raise AircraftVerseError(f"unknown task {name!r}; expected one of: {', '.join(TASKS)}")
    return TASKS[name]
