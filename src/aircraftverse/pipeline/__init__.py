"""Evaluating designs and building datasets: ``evaluate`` → ``DesignRecord``, ``build``, ``Dataset``.

Read in this order: ``record`` (the evaluated design), ``evaluate`` (the stages), ``stages``
(geometry and physics adapters), ``store`` (atomic folders, per-design records), ``build``
(parallel, resumable builds; local pool or Dask), ``index`` (``index.parquet``, splits),
``finalize`` (data card, Croissant, figure), ``stats``, ``dataset`` (reading datasets).
"""

from .build import BuildResult, BuildSpec, build
from .evaluate import EvaluateOptions, evaluate
from .record import DESIGN_FILES, DesignRecord

__all__ = ["BuildResult", "BuildSpec", "DESIGN_FILES", "Dataset", "DesignFiles", "DesignRecord",
           "EvaluateOptions", "build", "evaluate"]


def __getattr__(name: str):
    # Dataset is loaded on first use: a command that only builds its parser should not pay for its readers
    if name in ("Dataset", "DesignFiles"):
        from . import dataset

        return getattr(dataset, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
