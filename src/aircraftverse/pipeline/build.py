"""Build an AircraftVerse-format dataset: generate, evaluate and write designs in parallel, resumably.

Design ``k`` depends only on ``(seed, k)``, every design folder is written whole or not at all,
and the index is made from the per-design records at the end, so any split of the work — one
process, a spawn-based process pool, a Dask cluster, an interrupted run resumed — gives the same
design files.
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import asdict, dataclass, field
from functools import partial
from pathlib import Path

from ..design.generator import DEFAULT_CONFIG, MAX_DESIGNS
from .._progress import ProgressBar
from ..errors import AircraftVerseError
from .evaluate import DEFAULT_POINTS, EvaluateOptions, evaluate
from .record import DESIGN_FILES, DesignRecord, Status, is_failed
from .lock import writer_lock
from .provenance import Environment, resume_note
from .store import BUILD_INFO, SCREENING, clean_temporaries, finished_designs, read_build_info, store_record
from .workers import Workers, check_scheduler, check_workers

_WORKER_STATE: dict = {}


@dataclass(frozen=True)
class BuildSpec:
    """What to build: ``n`` designs of ``seed`` (k = 1…n) with generator limits and evaluation options."""

    n: int
    seed: int = 0
    points: int = DEFAULT_POINTS
    turns: bool = True
    geometry: bool = True
    physics: bool = True
    # the generator's own limits unless given
    min_props: int = DEFAULT_CONFIG.min_props
    max_props: int = DEFAULT_CONFIG.max_props
    min_wings: int = DEFAULT_CONFIG.min_wings
    max_wings: int = DEFAULT_CONFIG.max_wings
    hubs: tuple[str, ...] = ()
    artifacts: tuple[str, ...] = DESIGN_FILES
    #: a generation filter screens drawn designs (``build --filter``): its checkpoint and recall target
    filter: str = ""
    recall: float = 0.9
    #: sha256 of the filter checkpoint's files (``learn.filter.checkpoint_fingerprint``), "" without one
    filter_sha256: str = ""

    def to_dict(self) -> dict:
        """The specification as plain JSON data (``build.json``)."""
        d = asdict(self)
        d["hubs"] = list(self.hubs)
        d["artifacts"] = list(self.artifacts)
        return d

    def options(self) -> EvaluateOptions:
        """The per-design evaluation options."""
        return EvaluateOptions(points=self.points, geometry=self.geometry, physics=self.physics, turns=self.turns,
                               artifacts=self.artifacts)


@dataclass
class BuildResult:
    """Counts and timing of one build call."""

    root: Path
    built: int = 0
    failed: int = 0
    skipped: int = 0
    wall_s: float = 0.0
    failures: dict[int, str] = field(default_factory=dict)
    screening: dict | None = None

    def summary_line(self) -> str:
        """One line for the terminal."""
        rate = self.built / self.wall_s * 3600 if self.wall_s > 0 else 0.0
        return (f"built {self.built}, failed {self.failed}, skipped {self.skipped} in {self.wall_s:.1f} s "
                f"({rate:,.0f} designs/h) -> {self.root}")


def _generator(spec: BuildSpec, catalog):
    from ..design.generator import DEFAULT_CONFIG, Generator

    cfg = DEFAULT_CONFIG.with_limits(min_props=spec.min_props, max_props=spec.max_props,
                                     min_wings=spec.min_wings, max_wings=spec.max_wings)
    if spec.hubs:
        cfg = cfg.with_hub_types(*spec.hubs)
    return Generator(cfg, catalog)


def _state(spec: BuildSpec):
    key = (spec.min_props, spec.max_props, spec.min_wings, spec.max_wings, spec.hubs)
    if _WORKER_STATE.get("key") != key:
        from ..catalog import Catalog

        catalog = Catalog.load()
        _WORKER_STATE.update(key=key, catalog=catalog, generator=_generator(spec, catalog))
    return _WORKER_STATE["catalog"], _WORKER_STATE["generator"]


def evaluate_design(spec: BuildSpec, k: int) -> DesignRecord:
    """Generate and evaluate design ``k`` of the build (no file I/O)."""
    catalog, gen = _state(spec)
    t0, cpu0 = time.perf_counter(), time.process_time()
    try:
        tree = gen.design(spec.seed, k)
    except Exception as err:
        rec = DesignRecord(name=f"design_{k}", k=k, status=Status.failed("generate"),
                           error=f"{type(err).__name__}: {err}")
        rec.timings_s["generate"] = time.perf_counter() - t0
        return rec
    t_gen = time.perf_counter() - t0
    rec = evaluate(tree, catalog, spec.options(), k=k, seed=spec.seed)
    rec.timings_s = {"generate": t_gen, **rec.timings_s}
    rec.timings_s["total"] = rec.timings_s.get("total", 0.0) + t_gen
    rec.timings_s["cpu"] = time.process_time() - cpu0  # this worker's CPU time: what the design costs on an idle core
    return rec


#: the generator draw (default configuration) a pool worker evaluates when it starts: it trims, with turns
WARM_DRAW = (0, 175)


def warm_worker(options: EvaluateOptions) -> None:
    """A build worker's start: evaluate one fixed design with the build's options and drop the result, so that
    what a process pays once (imports, OpenCascade's set-up, loading the compiled kernels: ~6 s of CPU) is not
    counted in the first design it builds. The process caches it fills hold exactly what a fresh
    evaluation computes, so no file depends on it."""
    from ..catalog import Catalog
    from ..design.generator import Generator

    catalog = Catalog.load()
    seed, k = WARM_DRAW
    try:
        evaluate(Generator(DEFAULT_CONFIG, catalog).design(seed, k), catalog, options)
    except Exception:  # noqa: BLE001 - a missing extra is reported by the designs themselves
        pass


def run_batch(spec: BuildSpec, ks: list[int], root: str) -> list[tuple[int, str]]:
    """Worker task: evaluate and store designs ``ks``; return (k, status) for each."""
    out = []
    from .pause import pause_point

    for k in ks:
        rec = evaluate_design(spec, k)
        store_record(rec, Path(root), spec.seed)
        pause_point(root)
        out.append((k, str(rec.status) if rec.error is None else f"{rec.status}: {rec.error}"))
    return out


def _batches(ks: list[int], workers: int) -> list[list[int]]:
    size = max(1, min(25, math.ceil(len(ks) / max(1, workers * 4))))
    return [ks[i:i + size] for i in range(0, len(ks), size)]


class Progress:
    """Build progress on stderr (:class:`~aircraftverse._progress.ProgressBar`): designs, failures, rate, time left."""

    def __init__(self, total: int, quiet: bool, every: int | None = None):
        self.failed = 0
        self.bar = ProgressBar(total, "design", quiet=quiet, every=every or max(1, min(500, total // 20 or 1)),
                               line=self._line)

    def _line(self, done: int, total: int, elapsed_s: float) -> str:
        rate = done / elapsed_s if elapsed_s > 0 else 0.0
        eta = (total - done) / rate if rate > 0 else float("nan")
        return (f"{done}/{total} designs ({self.failed} failed), {elapsed_s:.0f} s, "
                f"{rate * 3600:,.0f} designs/h, about {eta:.0f} s left")

    def update(self, n: int, failed: int) -> None:
        """Count ``n`` more finished designs (``failed`` failures in all so far)."""
        self.failed = failed
        self.bar.update(n, postfix=f"failed={failed}")

    def close(self) -> None:
        """Close the bar (if any)."""
        self.bar.close()


def _check_same_spec(root: Path, spec: BuildSpec, info: dict) -> None:
    """A resumed build must have the spec of the dataset's earlier runs (the number of designs may grow);
    ``info`` is the dataset's ``build.json`` (:func:`~.store.read_build_info`)."""
    old = info.get("spec")
    if not isinstance(old, dict):
        return
    path = root / BUILD_INFO
    new = spec.to_dict()
    diff = sorted(k for k in new if k != "n" and k in old and old[k] != new[k])
    if diff:
        raise AircraftVerseError(f"the dataset was built with other options ({', '.join(diff)} differ); use the "
                                 "same options to resume, or another --out folder", file=str(path))


#: a filtered build gives up when fewer designs than n pass in this many draws per design
MAX_DRAWS_PER_DESIGN = 200


def screen_draws(spec: BuildSpec, screen, chunk: int = 256) -> tuple[list[int], list[dict]]:
    """Draw designs k = 1, 2, … of the spec's seed and keep those the ``screen`` passes until ``spec.n`` pass.

    ``screen.probabilities(trees)`` gives P(hover) and ``screen.threshold`` the cut. Returns the accepted
    k (in order) and one row per screened draw (k, probability, accepted), the side table of the build.
    """
    catalog, gen = _state(spec)
    accepted, rows, k = [], [], 0
    while len(accepted) < spec.n:
        if k >= spec.n * MAX_DRAWS_PER_DESIGN:
            raise AircraftVerseError(f"the filter passed only {len(accepted)} of {k} draws; lower --recall's "
                                     "threshold or use another checkpoint")
        ks = list(range(k + 1, k + 1 + chunk))
        trees = [gen.design(spec.seed, j) for j in ks]
        for j, p in zip(ks, screen.probabilities(trees)):
            ok = bool(p >= screen.threshold) and len(accepted) < spec.n
            rows.append({"k": j, "hover_probability": round(float(p), 6), "accepted": ok})
            if ok:
                accepted.append(j)
        k += chunk
    last = accepted[-1]
    return accepted, [r for r in rows if r["k"] <= last]


def build(spec: BuildSpec, root, *, workers: int = 1, scheduler: str = "local", resume: bool = False,
          quiet: bool = False, finalize: bool = True, screen=None) -> BuildResult:
    """Build designs 1…``spec.n`` under ``root``.

    Parameters
    ----------
    spec
        What to build (:class:`BuildSpec`).
    root
        Dataset folder; ``design_<k>/`` folders, ``records/``, ``index.parquet``, ``splits.json``,
        ``DATACARD.md``, ``croissant.json`` and ``figures/`` are written there.
    workers
        Worker processes (``local``: spawn-based pool; ``processes``: a Dask LocalCluster).
    scheduler
        ``local``, ``processes`` or a Dask scheduler address ``tcp://HOST:PORT``.
    resume
        Skip designs already finished under ``root`` (redo failed and missing ones). Without it,
        a non-empty ``root`` holding designs is refused.
    finalize
        Write the index, splits, data card, Croissant metadata and figures at the end.
    screen
        A generation filter (``aircraftverse.learn.filter.HoverFilter``): designs are drawn until
        ``spec.n`` of them pass it, only those are evaluated (design_<k> keeps the draw's k, so its
        files are those of an unfiltered build), and every screened draw is recorded in
        ``screening.jsonl``.
    """
    if not 1 <= spec.n <= MAX_DESIGNS:
        raise AircraftVerseError(f"--n must be in 1..{MAX_DESIGNS:,}, got {spec.n:,}")
    check_workers(workers, scheduler)
    try:  # a bad limit or hub type is the user's error: say so before any work starts
        _generator(spec, None)
    except ValueError as err:
        raise AircraftVerseError(str(err)) from None
    if scheduler.startswith("tcp://"):
        check_scheduler(scheduler)  # before any work: a scheduler that does not answer is the user's error
    with writer_lock(Path(root), "build") as root:  # one build per folder: a second is refused
        return _build_into(root, spec, workers=workers, scheduler=scheduler, resume=resume, quiet=quiet,
                           finalize=finalize, screen=screen)


def _compile_kernels_once(quiet: bool) -> None:
    """The flight-dynamics kernels compiled ahead (once per machine; `make setup` does it): two processes at
    once. If that fails (no process may be started here, a cache that cannot be written), the designs
    compile them as they need them, as before."""
    from ..physics.warmup import compile_kernels, kernels_compiled

    if kernels_compiled():
        return
    try:
        compile_kernels(processes=2, quiet=quiet)
    except Exception as err:  # noqa: BLE001 - only a cost: each worker then compiles on its first design
        if not quiet:
            print(f"note: the flight-dynamics kernels were not compiled ahead ({type(err).__name__}: {err}); "
                  "the first designs compile them", file=sys.stderr, flush=True)


def _build_into(root: Path, spec: BuildSpec, *, workers: int, scheduler: str, resume: bool, quiet: bool,
                finalize: bool, screen) -> BuildResult:
    """The body of :func:`build`, with the folder locked and the options checked."""
    damaged: list[str] = []  # a resumed build checks each finished design's files against its record
    report = (lambda k, what: damaged.append(f"design_{k}: {what}")) if resume else None
    done = finished_designs(root, on_damaged=report) if root.is_dir() else {}
    if done and not resume:
        raise AircraftVerseError(f"{len(done)} designs already exist; use --resume to continue or choose an "
                                 "empty folder",
                                 file=str(root))
    info = read_build_info(root)
    _check_same_spec(root, spec, info)
    env = Environment.current()
    note = resume_note(Environment.from_dict(info.get("environment")), env) if resume else None
    if note and not quiet:
        print(note, file=sys.stderr, flush=True)
    if damaged and not quiet:
        more = f" and {len(damaged) - 3} more" if len(damaged) > 3 else ""
        print(f"{len(damaged)} finished designs are damaged and are built again ({'; '.join(damaged[:3])}{more})",
              file=sys.stderr, flush=True)
    root.mkdir(parents=True, exist_ok=True)
    clean_temporaries(root)
    if not info:  # the spec and environment of a run cut short before its end
        import json

        from .._io import write_atomic

        write_atomic(root / BUILD_INFO, json.dumps({"spec": spec.to_dict(), "environment": env.to_dict()}, indent=1))
    if screen is not None:
        import json

        from .._io import write_atomic

        if not quiet:
            print(f"screening draws with the filter (threshold {screen.threshold:.4g} for recall {spec.recall:g}) ...",
                  file=sys.stderr, flush=True)
        selected, table = screen_draws(spec, screen)
        write_atomic(root / SCREENING, "".join(json.dumps(r) + "\n" for r in table))
        result_screen = {"draws": len(table), "accepted": len(selected), **screen.describe()}
    else:
        selected, result_screen = range(1, spec.n + 1), None
    todo = [k for k in selected if k not in done]
    result = BuildResult(root=root, skipped=spec.n - len(todo), screening=result_screen)
    t0 = time.perf_counter()
    progress = None

    def on_done(rows):
        for k, status in rows:
            if is_failed(status):
                result.failed += 1
                result.failures[k] = status
            else:
                result.built += 1
        if progress is not None:
            progress.update(len(rows), result.failed)

    if todo and spec.physics:
        _compile_kernels_once(quiet)
    progress = Progress(len(todo), quiet)
    batches = _batches(todo, workers)
    try:
        # each pool worker pays its one-time costs when it starts (warm_worker), not in its first design
        with Workers(workers, scheduler, warm=partial(warm_worker, spec.options())) as pool:
            for rows in pool.map_unordered(run_batch, [(spec, batch, str(root)) for batch in batches]):
                on_done(rows)
    finally:
        progress.close()
    result.wall_s = time.perf_counter() - t0
    if finalize:
        from .finalize import finalize_dataset

        finalize_dataset(root, spec, result, environment=env)
    return result
