"""Surrogate-assisted search: the learned predictors rank proposed children before any real evaluation.

With ``surrogate=True`` each generation proposes :attr:`SurrogateScreen.factor` times more valid,
novel children than it will evaluate; the predictors shipped with the package
(:func:`aircraftverse.learn.predict.load_predictors`: hover, hover time, mass, max distance, max speed,
interference) predict their metrics from the tree alone (tokens and tabular features, no geometry
or physics), and NSGA-II survival on the predictions keeps the children that are evaluated. The
budget counts real evaluations only. Constraints on metrics the predictors do not cover (span, speed
range …) are left to the real evaluation; ``interferences`` constraints see 1 where the predicted
probability of an interference exceeds ½, else 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..design.validate import count_parts
from ..errors import AircraftVerseError
from ..pipeline.index import OUTPUT_KEYS
from .metrics import DesignMetrics
from .objectives import SearchProblem
from .selection import survive

#: metric → the prediction column (learn.predict.PREDICTIONS) that gives it
PREDICTED = {"hover_time": "hover_time_s", "mass": "mass_kg", "max_distance": "max_distance_m",
             "max_speed": "max_speed_mps", "interferences": "interference_probability"}
_STRUCTURAL = ("n_propellers", "n_wings", "hub", "battery")


@dataclass
class SurrogateScreen:
    """The predictors and how many proposals per real evaluation they choose from."""

    models: dict
    catalog: object
    factor: int = 4

    @classmethod
    def load(cls, problem: SearchProblem, catalog, factor: int = 4) -> "SurrogateScreen":
        """The shipped predictors, checked to cover every objective of ``problem``."""
        for obj in problem.objectives:
            for term in obj.terms:
                if term.metric.name not in PREDICTED and term.metric.name not in _STRUCTURAL:
                    raise AircraftVerseError(f"--surrogate: no predictor for {term.metric.name}; the predictors "
                                             f"cover {', '.join(PREDICTED)}")
        try:
            from ..learn.predict import load_predictors

            models = load_predictors()
        except ImportError as err:
            raise AircraftVerseError(f"--surrogate needs the learn extra (`pip install 'aircraftverse[learn]'`): "
                                     f"{err}") from None
        return cls(models, catalog, factor)

    def predict(self, trees) -> list[DesignMetrics]:
        """Predicted metrics of design trees (NaN where no predictor covers a metric)."""
        from ..learn.data import inputs_of_trees
        from ..learn.metrics import THRESHOLD
        from ..learn.predict import predict_inputs

        columns = predict_inputs(inputs_of_trees(trees, self.catalog), self.models)
        n = len(trees)
        out_cols = {key: np.full(n, math.nan) for key in OUTPUT_KEYS}
        for metric, column in PREDICTED.items():
            if column in columns:
                key = next(k for k in OUTPUT_KEYS if k.lower() == metric)
                # an interference constraint sees 0 or 1 (P(interference) > ½): a probability as a
                # violation would make every child infeasible and hide the objective
                out_cols[key] = (columns[column] > THRESHOLD).astype(float) if metric == "interferences" \
                    else columns[column]
        metrics = []
        for i, tree in enumerate(trees):
            counts = count_parts(tree)
            metrics.append(DesignMetrics(
                status="ok", output=tuple(float(out_cols[k][i]) for k in OUTPUT_KEYS),
                n_propellers=counts.propellers, n_wings=counts.wings, hub_type=tree.hub.node_type,
                battery=tree.fuselageWithComponents.battery.batteryType))
        return metrics

    def select(self, trees, n: int, problem: SearchProblem) -> list[int]:
        """Positions of the ``n`` trees the predictions rank best (NSGA-II survival on the predictions)."""
        predicted = self.predict(trees)
        covered = [c for c in problem.constraints if c.metric.name in PREDICTED or c.metric.name in _STRUCTURAL]
        losses = np.array([problem.losses(m) for m in predicted])
        violation = np.array([sum(c.violation(m) for c in covered) for m in predicted])
        rank = survive(losses, violation, n, np.random.default_rng(len(trees)))
        return [int(i) for i in rank.indices]
