"""The end of a run: the best design(s) or Pareto set with all eight files, ``best.json``, figures, index.

* Single objective: the ``keep`` best feasible designs (default 1). Two or more objectives: the
  feasible non-dominated set (all of it in ``best.json``; up to ``keep``, default 20, spread along
  the front, get the eight files).
* The chosen designs are re-evaluated with every file (``Geom.stp``, ``cadfile.stl``,
  ``pointCloud.npy`` …) into their own ``design_<k>/`` folder: same k and seed, so the same
  numbers as during the search.
* ``figures/convergence.png`` (best-so-far against evaluations), ``figures/pareto.png`` (two
  objectives), and the dataset's ``index.parquet``, ``splits.json`` and ``figures/summary.png`` as
  ``build`` writes them, so ``stats`` and ``Dataset`` read the run as a dataset.
"""

from __future__ import annotations

import json
import logging
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._io import figure_bytes, write_atomic
from .history import History, HistoryRow
from .metrics import DesignMetrics
from .objectives import SearchProblem
from .selection import pareto_front
from ..physics.outputs import HOVER_TIME, INTERFERENCES, MASS, MAX_DISTANCE, MAX_SPEED

logger = logging.getLogger(__name__)
logger.addHandler(logging.NullHandler())

BEST = "best.json"
CONVERGENCE = "figures/convergence.png"
PARETO = "figures/pareto.png"
#: designs of a Pareto set that get all eight files unless told otherwise
DEFAULT_FRONT_FILES = 20


@dataclass(frozen=True)
class BestDesign:
    """A reported design: feasible, and best (one objective) or non-dominated (several).

    Attributes
    ----------
    k, design
        Its index (folder ``design_<k>``) and tree name.
    objectives
        Its objective values, in the user's sense.
    metrics
        Everything measured of it.
    has_all_files
        Whether its folder holds all eight files.
    """

    k: int
    design: str
    objectives: tuple[float, ...]
    metrics: DesignMetrics
    has_all_files: bool

    @property
    def folder(self) -> str:
        """Its folder name."""
        return f"design_{self.k}"


def best_rows(history: History, keep: int | None = None) -> tuple[list[HistoryRow], list[HistoryRow]]:
    """The reported rows and, of them, those that get all eight files (best first / along the front)."""
    feasible = [r for r in history.rows if r.feasible and r.result.metrics.is_ok]
    if not feasible:
        return [], []
    if not history.problem.is_multi:
        ranked = sorted(feasible, key=lambda r: (r.losses[0], r.candidate.k))
        chosen = ranked[:max(1, keep or 1)]
        return chosen, chosen
    losses = np.array([r.losses for r in feasible])
    front = [feasible[i] for i in pareto_front(losses)]
    front.sort(key=lambda r: (r.losses, r.candidate.k))
    cap = keep or DEFAULT_FRONT_FILES
    if len(front) <= cap:
        return front, front
    pick = sorted(set(np.linspace(0, len(front) - 1, cap).round().astype(int).tolist()))
    return front, [front[i] for i in pick]


def write_best_designs(root, rows: list[HistoryRow], full: list[HistoryRow], seed: int, turns: bool,
                       catalog=None) -> list[BestDesign]:
    """Give the ``full`` rows all eight files and return the reported designs."""
    from ..pipeline.record import DESIGN_FILES
    from .evaluator import write_full_design

    full_ks = {r.candidate.k for r in full}
    for r in full:
        folder = Path(root) / f"design_{r.candidate.k}"
        if all((folder / name).is_file() for name in DESIGN_FILES):
            continue  # done by an earlier call of a resumed run (folders are written whole or not at all)
        output = write_full_design(root, r.candidate.k, r.candidate.tree, seed, turns, catalog)
        searched = r.result.metrics.output_value(HOVER_TIME)
        if not _same(float(output[HOVER_TIME]), searched):
            logger.warning("design %d: the full evaluation gave Hover_Time %s, the search %s", r.candidate.k,
                           output[HOVER_TIME], searched)
    return [BestDesign(r.candidate.k, r.result.design, r.objectives, r.result.metrics, r.candidate.k in full_ks)
            for r in rows]


def _same(a: float, b: float) -> bool:
    return a == b or (math.isnan(a) and math.isnan(b))


def _metric_dict(m: DesignMetrics) -> dict:
    out = {key: m.output_value(key) for key in (HOVER_TIME, MAX_DISTANCE, MAX_SPEED, MASS, INTERFERENCES)}
    out.update(n_propellers=m.n_propellers, n_wings=m.n_wings, hub_type=m.hub_type, battery=m.battery,
               length_m=m.length_m, span_m=m.span_m, height_m=m.height_m, speed_range_m_s=m.speed_range_m_s,
               trimmed_speeds=m.trimmed_speeds)
    return out


def best_json(problem: SearchProblem, best: list[BestDesign]) -> str:
    """The text of ``best.json``: the objectives, constraints and every reported design."""
    designs = []
    for b in best:
        designs.append({
            "k": b.k, "design": b.design, "folder": b.folder, "all_files": b.has_all_files,
            "objectives": {o.label: v for o, v in zip(problem.objectives, b.objectives)},
            "constraints": {c.label: c.metric.value(b.metrics) for c in problem.constraints},
            "metrics": _metric_dict(b.metrics),
        })
    doc = {"objectives": [o.label for o in problem.objectives], "constraints": [c.label for c in problem.constraints],
           "kind": "pareto_set" if problem.is_multi else "best", "designs": designs}
    return json.dumps(doc, indent=1, allow_nan=True) + "\n"


# --------------------------------------------------------------------------- figures


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def convergence_figure(history: History, path, baseline: History | None = None, title: str = "") -> Path:
    """Best feasible value so far against evaluations, one panel per objective (PNG)."""
    plt = _plt()
    problem = history.problem
    m = len(problem.objectives)
    fig, axes = plt.subplots(1, m, figsize=(6.5 * m, 4.2), squeeze=False)
    x = np.arange(1, len(history.rows) + 1)
    for i, (ax, obj) in enumerate(zip(axes[0], problem.objectives)):
        ax.plot(x, [r.best[i] for r in history.rows], color="#c44e52", lw=2, label="search")
        if baseline is not None and baseline.rows:
            xb = np.arange(1, len(baseline.rows) + 1)
            ax.plot(xb, [r.best[i] for r in baseline.rows], color="#4c72b0", lw=1.5, ls="--", label="baseline")
            ax.legend()
        ax.set_xlabel("real evaluations")
        ax.set_ylabel(f"best feasible {obj.label}" + (f" [{obj.unit}]" if obj.unit else ""))
        ax.grid(alpha=0.3)
    fig.suptitle(title or f"{len(history.rows)} evaluations; constraints: "
                 + (", ".join(c.label for c in problem.constraints) or "none"))
    fig.tight_layout()
    write_atomic(path, figure_bytes(fig, "png", dpi=90))
    return Path(path)


def pareto_figure(history: History, path, background: History | None = None, title: str = "") -> Path:
    """The first two objectives of every evaluated design, with the feasible front highlighted (PNG)."""
    plt = _plt()
    problem = history.problem
    o1, o2 = problem.objectives[:2]
    fig, ax = plt.subplots(figsize=(7.5, 5.5))
    if background is not None:
        bg = [r for r in background.rows if r.feasible]
        ax.scatter([r.objectives[1] for r in bg], [r.objectives[0] for r in bg], s=8, color="#8c8c8c", alpha=0.5,
                   label=f"baseline, feasible ({len(bg)})", rasterized=True)
    feas = [r for r in history.rows if r.feasible]
    ax.scatter([r.objectives[1] for r in feas], [r.objectives[0] for r in feas], s=8, color="#4c72b0", alpha=0.5,
               label=f"search, feasible ({len(feas)})", rasterized=True)
    if feas:
        front = [feas[i] for i in pareto_front(np.array([r.losses[:2] for r in feas]))]
        front.sort(key=lambda r: r.objectives[1])
        ax.plot([r.objectives[1] for r in front], [r.objectives[0] for r in front], "-o", color="#c44e52", ms=4,
                label=f"front ({len(front)})")
    ax.set_xlabel(o2.label + (f" [{o2.unit}]" if o2.unit else ""))
    ax.set_ylabel(o1.label + (f" [{o1.unit}]" if o1.unit else ""))
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title(title or "feasible designs and the non-dominated front")
    fig.tight_layout()
    write_atomic(path, figure_bytes(fig, "png", dpi=90))
    return Path(path)


def write_dataset_files(root) -> None:
    """``index.parquet``, ``splits.json`` and ``figures/summary.png`` from the run's records (as ``build``)."""
    import pandas as pd

    from ..pipeline.finalize import FIGURE
    from ..pipeline.index import index_rows, write_index, write_splits
    from ..pipeline.stats import summary_figure

    rows = index_rows(root)
    write_index(root, rows)
    write_splits(root, rows)
    if rows:
        summary_figure(pd.DataFrame(rows), Path(root) / FIGURE)
