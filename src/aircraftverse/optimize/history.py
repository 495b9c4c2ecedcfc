"""The search history: one row per real evaluation with objective values, feasibility and best-so-far.

``history.parquet`` columns: ``evaluation`` (1…budget), ``k`` (the design folder), ``generation``,
``design`` (tree name), ``design_hash``, ``origin`` (``generator:<draw>`` or the operators),
``parents`` (their ``k``, space-separated), ``status``, ``feasible``, ``violation``,
``objective_<i>`` (in the user's sense), ``best_<i>`` (best feasible value so far), ``front_size``
(feasible non-dominated designs so far; two or more objectives), and the main metrics of each
design (``Hover_Time``, ``Max_Distance``, ``Max_Speed``, ``Mass``, ``Interferences``,
``n_propellers``, ``n_wings``, ``span_m``, ``hub_type``, ``battery``). The objective labels are
in the file's key-value metadata (``objectives``) and in ``optimize.json``. No timings: the
same seed gives the same bytes.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .evaluator import Candidate, Evaluation
from .objectives import SearchProblem
from .selection import dominates
from ..physics.outputs import HOVER_TIME, INTERFERENCES, MASS, MAX_DISTANCE, MAX_SPEED

HISTORY = "history.parquet"
_METRIC_COLUMNS = (HOVER_TIME, MAX_DISTANCE, MAX_SPEED, MASS, INTERFERENCES)


@dataclass(frozen=True)
class HistoryRow:
    """One real evaluation of the search (see the module docstring for the columns)."""

    evaluation: int
    candidate: Candidate
    result: Evaluation
    objectives: tuple[float, ...]
    losses: tuple[float, ...]
    violation: float
    best: tuple[float, ...]
    front_size: int

    @property
    def feasible(self) -> bool:
        """Whether the design met every constraint (and its evaluation ran)."""
        return self.violation == 0.0

    def to_dict(self) -> dict:
        """The row as flat column data."""
        m = self.result.metrics
        row = {"evaluation": self.evaluation, "k": self.candidate.k, "generation": self.candidate.generation,
               "design": self.result.design, "design_hash": self.candidate.design_hash,
               "origin": self.candidate.origin, "parents": " ".join(str(p) for p in self.candidate.parents),
               "status": m.status, "feasible": self.feasible, "violation": self.violation}
        for i, v in enumerate(self.objectives, 1):
            row[f"objective_{i}"] = v
        for i, v in enumerate(self.best, 1):
            row[f"best_{i}"] = v
        if len(self.objectives) > 1:
            row["front_size"] = self.front_size
        for key in _METRIC_COLUMNS:
            row[key] = m.output_value(key)
        row.update(n_propellers=m.n_propellers, n_wings=m.n_wings, span_m=m.span_m, hub_type=m.hub_type,
                   battery=m.battery)
        return row


class History:
    """The rows of a run, with the running best values and the running Pareto front."""

    def __init__(self, problem: SearchProblem):
        self.problem = problem
        self.rows: list[HistoryRow] = []
        self._best = tuple(math.nan for _ in problem.objectives)
        self._front: list[np.ndarray] = []

    def add(self, candidate: Candidate, result: Evaluation) -> HistoryRow:
        """Append the row of one evaluation and return it."""
        p, m = self.problem, result.metrics
        values = p.values(m) if m.is_ok else tuple(math.nan for _ in p.objectives)
        losses = p.losses(m)
        violation = p.violation(m)
        if violation == 0.0:
            self._best = tuple(v if o.is_better(v, b) else b for o, v, b in zip(p.objectives, values, self._best))
            if not any(dominates(f, losses) or np.array_equal(f, losses) for f in self._front):
                self._front = [f for f in self._front if not dominates(losses, f)] + [losses]
        row = HistoryRow(len(self.rows) + 1, candidate, result, tuple(float(v) for v in values),
                         tuple(float(x) for x in losses), violation, self._best, len(self._front))
        self.rows.append(row)
        return row

    @property
    def best(self) -> tuple[float, ...]:
        """The best feasible value of each objective so far (NaN before the first feasible design)."""
        return self._best

    @property
    def front_size(self) -> int:
        """Feasible non-dominated designs so far."""
        return len(self._front)

    def frame(self):
        """The history as a pandas DataFrame."""
        import pandas as pd

        return pd.DataFrame([r.to_dict() for r in self.rows])

    def write(self, root) -> Path:
        """Write ``history.parquet`` atomically (objective labels in the file metadata)."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        path = Path(root) / HISTORY
        table = pa.Table.from_pandas(self.frame(), preserve_index=False)
        meta = dict(table.schema.metadata or {})
        meta[b"objectives"] = json.dumps([o.label for o in self.problem.objectives]).encode()
        meta[b"constraints"] = json.dumps([c.label for c in self.problem.constraints]).encode()
        table = table.replace_schema_metadata(meta)
        tmp = path.with_name(f".{HISTORY}.tmp")
        pq.write_table(table, tmp)
        tmp.replace(path)
        return path
