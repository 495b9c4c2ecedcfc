"""Inverse design: search over design trees for objectives under constraints, through the real evaluation chain.

Read in this order: ``metrics`` (what is measured of an evaluated design, metric names),
``objectives`` (objective and constraint texts → typed records; scoring), ``treeops`` (paths,
segment sources, design hashes), ``operators`` (mutations and crossovers that keep trees valid),
``selection`` (NSGA-II survival and tournaments), ``evaluator`` (parallel, cached, stored
evaluations), ``history`` (``history.parquet``), ``search`` (the evolve and random loops),
``surrogate`` (optional pre-screening by the learned predictors), ``report`` (best designs,
figures), ``run`` (:func:`optimize`, the whole run).

>>> from aircraftverse.optimize import OptimizeSpec, optimize
>>> spec = OptimizeSpec(("hover_time",), ("interferences==0",), budget=200, seed=1)
>>> result = optimize(spec, "opt_run", workers=2)        # doctest: +SKIP
>>> result.best[0].objectives                            # doctest: +SKIP
"""

from .metrics import METRICS, DesignMetrics, Metric, find_metric
from .objectives import Constraint, Objective, SearchProblem, parse_constraint, parse_objective
from .report import BestDesign
from .run import OptimizeResult, OptimizeSpec, optimize

__all__ = ["METRICS", "BestDesign", "Constraint", "DesignMetrics", "Metric", "Objective", "OptimizeResult",
           "OptimizeSpec", "SearchProblem", "find_metric", "optimize", "parse_constraint", "parse_objective"]
