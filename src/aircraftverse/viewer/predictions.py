"""Optional surrogate predictions for a design page (``aircraftverse.learn``); absent models are no error."""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass, field
from pathlib import Path

from .columns import DesignRow
from .files import without_root


@dataclass(frozen=True)
class Prediction:
    """A predicted value next to the evaluated one (probabilities against 0/1 outcomes)."""

    label: str
    unit: str
    predicted: float | None
    evaluated: float | None


@dataclass(frozen=True)
class Predictions:
    """The surrogates' predictions for one design, or why there are none (``available`` False)."""

    available: bool
    reason: str = ""
    values: list[Prediction] = field(default_factory=list)


def _flag(value: float | None) -> float | None:
    return None if value is None else float(value > 0)


#: prediction column → (label, unit, the evaluated value of a row)
_TARGETS = (
    ("hover_probability", "P(hover)", "-", lambda r: _flag(r.Hover_Time)),
    ("hover_time_s", "hover time", "s", lambda r: r.Hover_Time),
    ("mass_kg", "mass", "kg", lambda r: r.Mass),
    ("max_distance_m", "max distance", "m", lambda r: r.Max_Distance),
    ("max_speed_mps", "max speed", "m/s", lambda r: r.Max_Speed),
    ("interference_probability", "P(interference)", "-", lambda r: _flag(r.Interferences)),
)


class Predictor:
    """Loads the shipped surrogate models on first use (thread-safe) and predicts one design folder."""

    def __init__(self, enabled: bool = True):
        self.enabled = enabled
        self._lock = threading.Lock()
        self._models = None
        self._problem = "" if enabled else "predictions are switched off (serve --no-predictions)"

    def _load(self):
        with self._lock:
            if self._models is None and not self._problem:
                try:
                    from ..learn.predict import load_predictors

                    self._models = load_predictors()
                except ImportError as err:
                    self._problem = f"surrogate models are not installed ({err.name} is missing: the learn extra)"
                except Exception as err:  # a damaged checkpoint must not break the page
                    self._problem = f"the surrogate models cannot be loaded ({type(err).__name__})"
        return self._models

    def predict(self, folder: Path | None, row: DesignRow, root: Path) -> Predictions:
        """Predictions for the design in ``folder`` (None: its tree is missing) next to its evaluated values;
        messages name files relative to the dataset folder ``root``."""
        models = self._load()
        if models is None:
            return Predictions(False, self._problem)
        if folder is None:
            return Predictions(False, "no prediction: design_tree.json is missing")
        from ..learn.predict import predict_designs

        try:
            frame = predict_designs([folder], models)
        except Exception as err:  # missing or damaged design files: no prediction, page keeps working
            return Predictions(False, f"no prediction for this design ({type(err).__name__}: "
                                      f"{without_root(str(err), root)[:120]})")
        values = []
        for column, label, unit, evaluated in _TARGETS:
            v = float(frame[column].iloc[0])
            values.append(Prediction(label, unit, v if math.isfinite(v) else None, evaluated(row)))
        return Predictions(True, "", values)
