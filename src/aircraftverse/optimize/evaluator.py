"""Real evaluations for the search: the pipeline's ``evaluate`` in a spawn pool or on Dask, cached and stored.

Each candidate is evaluated with the search's files only (tree, sequence, netlist, ``output.json``,
``trims.npy``: no STEP, STL or point-cloud file; the point cloud is still sampled, for the extent
metrics) and stored as a ``build`` would store design ``k`` (``design_<k>/`` + ``records/``), with the
design's hash and the extra measurements in its record. Results are keyed by design hash, so a
design the search proposes again costs nothing, and by ``k``, so that a resumed search reads back
what an interrupted one finished. :func:`write_full_design` gives a design all eight files.
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

from ..design.nodes import DesignTree
from ..errors import AircraftVerseError
from ..pipeline.evaluate import EvaluateOptions, evaluate
from ..pipeline.record import DESIGN_FILES, is_failed
from ..pipeline.pause import pause_point
from ..pipeline.store import (FILES_KEY, RECORDS_DIR, design_damage, design_folder_name, rewrite_design_folder,
                              store_record)
from ..pipeline.workers import Workers
from .metrics import HASH_KEY, DesignMetrics, measurements

#: the files each searched design gets (all eight for the reported best designs)
SEARCH_FILES = ("design_tree.json", "design_seq.json", "design_low_level.json", "output.json", "trims.npy")
_MEASURED = ("pointCloud.npy", "trims.npy")
_WORKER: dict = {}


@dataclass(frozen=True)
class Candidate:
    """A design the search wants evaluated as design ``k``.

    Attributes
    ----------
    k
        Its index in the run (``design_<k>``), 1, 2, … in proposal order.
    tree
        The design (already named).
    design_hash
        :func:`~aircraftverse.optimize.treeops.design_hash` of the tree.
    origin
        How it was made: ``generator:<draw>`` or the operators (``xsub+pair``).
    parents
        The ``k`` of its parents (empty for a generator draw).
    generation
        The generation (evolve) or batch (random) it belongs to.
    """

    k: int
    tree: DesignTree
    design_hash: str
    origin: str
    parents: tuple[int, ...] = ()
    generation: int = 0


@dataclass(frozen=True)
class Evaluation:
    """The result of evaluating (or reading back) one design.

    Attributes
    ----------
    k, design, design_hash
        Index, tree name and hash.
    metrics
        The measured :class:`~aircraftverse.optimize.metrics.DesignMetrics`.
    error
        The failing stage's message, or None.
    reused
        True when read back from an earlier, interrupted run (no evaluation was spent now).
    """

    k: int
    design: str
    design_hash: str
    metrics: DesignMetrics
    error: str | None = None
    reused: bool = False

    @classmethod
    def from_meta(cls, meta: dict, reused: bool = False) -> "Evaluation":
        """The evaluation of a stored record (``records/design_<k>.json`` data)."""
        return cls(int(meta["k"]), str(meta.get("name")), str(meta.get(HASH_KEY)), DesignMetrics.from_meta(meta),
                   meta.get("error"), reused)


def search_options(turns: bool = True) -> EvaluateOptions:
    """The evaluation options of the search (the search files only)."""
    return EvaluateOptions(turns=turns, artifacts=SEARCH_FILES)


def _catalog():
    if "catalog" not in _WORKER:
        from ..catalog import Catalog

        _WORKER["catalog"] = Catalog.load()
    return _WORKER["catalog"]


def evaluate_candidates(batch: list[tuple[int, DesignTree, str]], root: str, seed: int,
                        options: EvaluateOptions) -> list[dict]:
    """Worker task: evaluate and store designs ``(k, tree, hash)``; return their records (JSON data)."""
    catalog = _catalog()
    wanted = tuple(name for name in DESIGN_FILES if name in options.artifacts or name in _MEASURED)
    opts = dataclasses.replace(options, artifacts=wanted)
    out = []
    for k, tree, digest in batch:
        rec = evaluate(tree, catalog, opts, k=k, seed=seed)
        rec.summary.extra.update(measurements(rec.files))
        rec.summary.extra[HASH_KEY] = digest
        rec.files = {name: data for name, data in rec.files.items() if name in options.artifacts}
        meta = store_record(rec, Path(root), seed)
        pause_point(root)
        out.append(json.loads(json.dumps(meta)))  # exactly what a resumed run reads back
    return out


def write_full_design(root, k: int, tree: DesignTree, seed: int, turns: bool = True, catalog=None) -> dict:
    """Re-evaluate design ``k`` with all eight files and replace its folder; returns its ``output.json`` data."""
    catalog = catalog or _catalog()
    rec = evaluate(tree, catalog, EvaluateOptions(turns=turns), k=k, seed=seed)
    if not rec.is_ok:
        raise AircraftVerseError(f"re-evaluating design {k} failed in stage {rec.failed_stage}: {rec.error}")
    rewrite_design_folder(rec, Path(root))
    return json.loads(rec.files["output.json"])


def stored_records(root) -> dict[int, dict]:
    """The records of designs a search stored under ``root`` (with a hash), by ``k``; complete ones only."""
    root = Path(root)
    out: dict[int, dict] = {}
    rec_dir = root / RECORDS_DIR
    if not rec_dir.is_dir():
        return out
    for path in rec_dir.glob("design_*.json"):
        try:
            meta = json.loads(path.read_text(encoding="utf-8"))
            k = int(meta["k"])
        except (ValueError, KeyError, TypeError, OSError):
            continue
        if HASH_KEY not in meta:
            continue
        failed = is_failed(meta.get("status", ""))
        folder = root / design_folder_name(k)
        if FILES_KEY in meta:  # a damaged design is evaluated again
            intact = folder.is_dir() and design_damage(folder, meta) is None
        else:
            intact = all((folder / f).is_file() for f in SEARCH_FILES)
        if failed or intact:
            out[k] = meta
    return out


class Evaluator:
    """Evaluates candidates in parallel, stores them, and remembers every result by hash and by ``k``.

    Parameters
    ----------
    root
        The run's folder (``design_<k>/`` and ``records/`` are written there).
    seed
        The run's seed (the point-cloud sampling of design k is seeded from it, as in ``build``).
    options
        Evaluation options (default :func:`search_options`).
    workers
        Worker processes (``local``: a spawn pool; ``processes``: a Dask LocalCluster).
    scheduler
        ``local``, ``processes`` or a Dask scheduler address ``tcp://HOST:PORT``.
    resume
        Read back the designs an earlier run stored under ``root``.
    """

    def __init__(self, root, seed: int, options: EvaluateOptions | None = None, *, workers: int = 1,
                 scheduler: str = "local", resume: bool = False):
        self.root = Path(root)
        self.seed = int(seed)
        self.options = options or search_options()
        self.workers = max(1, int(workers))
        self.scheduler = scheduler
        self.stored = stored_records(self.root) if resume else {}
        self.by_hash: dict[str, Evaluation] = {}
        self.evaluated = 0  # real evaluations in this session
        self._workers = Workers(self.workers, scheduler)
        self._warm = False

    def __enter__(self) -> "Evaluator":
        return self

    def __exit__(self, exc_type, *exc) -> None:
        self.close(abort=exc_type is not None)

    def run(self, candidates: list[Candidate],
            on_result: Callable[[Evaluation], None] | None = None) -> list[Evaluation]:
        """Evaluate the candidates (each at most once per design); results in candidate order."""
        results: dict[int, Evaluation] = {}
        todo: list[Candidate] = []
        for c in candidates:
            if c.design_hash in self.by_hash:  # the same design again: free
                results[c.k] = dataclasses.replace(self.by_hash[c.design_hash], reused=True)
                continue
            meta = self.stored.get(c.k)
            if meta is not None and meta.get(HASH_KEY) == c.design_hash:
                results[c.k] = Evaluation.from_meta(meta, reused=True)
                if on_result:
                    on_result(results[c.k])
                continue
            todo.append(c)
        for metas in self._execute(todo):
            for meta in metas:
                ev = Evaluation.from_meta(meta)
                results[ev.k] = ev
                self.evaluated += 1
                if on_result:
                    on_result(ev)
        out = [results[c.k] for c in candidates]
        for ev in out:
            self.by_hash.setdefault(ev.design_hash, ev)
        return out

    # ------------------------------------------------------------------ execution

    def _task(self, cands: list[Candidate]) -> list[tuple[int, DesignTree, str]]:
        return [(c.k, c.tree, c.design_hash) for c in cands]

    def _execute(self, todo: list[Candidate]) -> Iterator[list[dict]]:
        if not todo:
            return
        root = str(self.root)
        if self.workers == 1 and self.scheduler == "local":
            chunks = [[c] for c in todo]
        else:
            if not self._warm:
                # the first design runs here: it fills the on-disk kernel caches before the workers start
                self._warm = True
                yield evaluate_candidates(self._task(todo[:1]), root, self.seed, self.options)
                todo = todo[1:]
            size = max(1, math.ceil(len(todo) / (self.workers * 4)))
            chunks = [todo[i:i + size] for i in range(0, len(todo), size)]
        yield from self._workers.map_unordered(
            evaluate_candidates, [(self._task(chunk), root, self.seed, self.options) for chunk in chunks])

    def close(self, abort: bool = False) -> None:
        """Shut the worker pool or the Dask client down (``abort``: stop running evaluations at once)."""
        self._workers.close(abort=abort)
