"""``optimize(spec, root)``: one inverse-design run, from the objectives to a dataset folder with the results.

The folder ``root`` holds, when the run ends: ``design_<k>/`` for every evaluated design (the
search files; all eight for the reported designs), ``records/``, ``index.parquet``,
``splits.json`` and ``figures/summary.png`` as a ``build`` dataset; ``history.parquet``;
``best.json``; ``figures/convergence.png`` (and ``figures/pareto.png`` for two objectives); and
``optimize.json`` (the specification, status, counts and wall time). An interrupted run continues
with ``resume=True`` and gives the uninterrupted run's history.
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Literal

from .. import __version__
from .._io import write_atomic
from ..design.generator import MAX_DESIGNS
from ..errors import AircraftVerseError
from ..pipeline.store import FIGURES_DIR, INDEX, RECORDS_DIR, SPLITS
from ..pipeline.workers import check_workers
from .history import HISTORY, History
from .objectives import SearchProblem
from .report import BEST, CONVERGENCE, PARETO, BestDesign

Method = Literal["evolve", "random"]
METHODS = ("evolve", "random")
RUN_FILE = "optimize.json"
#: what an optimize run writes in its folder (anything else there is refused)
RUN_ENTRIES = (RECORDS_DIR, INDEX, SPLITS, FIGURES_DIR, RUN_FILE, HISTORY, BEST)
#: smallest population of the evolutionary search
MIN_POPULATION = 4
#: largest automatic population
MAX_AUTO_POPULATION = 40


@dataclass(frozen=True)
class OptimizeSpec:
    """What to search for and how.

    Parameters
    ----------
    objectives
        Objective texts (:func:`~aircraftverse.optimize.objectives.parse_objective`); two or more
        make a Pareto search.
    constraints
        Constraint texts (:func:`~aircraftverse.optimize.objectives.parse_constraint`).
    budget
        Real evaluations to spend (designs evaluated), 1…1,000,000.
    seed
        The run's seed: the same seed gives the same history.
    method
        ``evolve`` (NSGA-II over trees) or ``random`` (generator draws: the baseline).
    population
        Population of ``evolve`` (0: ``budget // 10`` within 4…40).
    turns
        Run the two turning trim passes as ``build`` does (their metrics feed ``output.json``).
    surrogate
        Pre-screen the children of ``evolve`` with the learned predictors (4 proposals per evaluation).

    Raises
    ------
    AircraftVerseError
        For a bad objective, constraint, method or an impossible budget.
    """

    objectives: tuple[str, ...]
    constraints: tuple[str, ...] = ()
    budget: int = 2000
    seed: int = 0
    method: Method = "evolve"
    population: int = 0
    turns: bool = True
    surrogate: bool = False
    problem: SearchProblem = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "objectives", (self.objectives,) if isinstance(self.objectives, str) else tuple(self.objectives))
        set_(self, "constraints", (self.constraints,) if isinstance(self.constraints, str) else tuple(self.constraints))
        if self.method not in METHODS:
            raise AircraftVerseError(f"--method must be one of {', '.join(METHODS)}, got {self.method!r}")
        if isinstance(self.budget, bool) or not isinstance(self.budget, int) or not 1 <= self.budget <= MAX_DESIGNS:
            raise AircraftVerseError(f"--budget must be an integer in 1..{MAX_DESIGNS:,}, got {self.budget!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise AircraftVerseError(f"--seed must be a non-negative integer, got {self.seed!r}")
        if self.population and self.population < MIN_POPULATION:
            raise AircraftVerseError(f"--population must be at least {MIN_POPULATION}, got {self.population}")
        set_(self, "problem", SearchProblem.parse(self.objectives, self.constraints))
        if self.method == "evolve":
            need = 2 * self.population_size
            if self.budget < need:
                raise AircraftVerseError(
                    f"--budget {self.budget} is impossible for --method evolve with a population of "
                    f"{self.population_size}: it needs at least {need} evaluations (the initial population "
                    "and one generation); raise --budget, lower --population, or use --method random")
        if self.surrogate and self.method != "evolve":
            raise AircraftVerseError("--surrogate screens the children of --method evolve; drop it for random")

    @property
    def population_size(self) -> int:
        """The population of ``evolve`` (the explicit one, else ``budget // 10`` within 4…40)."""
        return self.population or min(MAX_AUTO_POPULATION, max(MIN_POPULATION, self.budget // 10))

    def to_dict(self) -> dict:
        """The specification as JSON data (canonical objective and constraint labels)."""
        d = asdict(self)
        d.pop("problem", None)
        d["objectives"] = [o.label for o in self.problem.objectives]
        d["constraints"] = [c.label for c in self.problem.constraints]
        d["population"] = self.population_size if self.method == "evolve" else 0
        return d


@dataclass
class OptimizeResult:
    """What a run did and found.

    Attributes
    ----------
    root
        The run's folder.
    spec
        Its specification.
    history
        Every evaluation, in order.
    best
        The reported designs (best first, or the Pareto set along the first objective).
    evaluated, reused
        Designs evaluated in this call, and read back from an interrupted earlier call.
    wall_s
        Seconds of this call; ``total_wall_s`` adds the earlier calls of a resumed run.
    """

    root: Path
    spec: OptimizeSpec
    history: History
    best: list[BestDesign]
    evaluated: int = 0
    reused: int = 0
    wall_s: float = 0.0
    total_wall_s: float = 0.0

    def summary_line(self) -> str:
        """One line for the terminal."""
        p = self.spec.problem
        n_feasible = sum(r.feasible for r in self.history.rows)
        best = ", ".join(f"{o.label} {v:.4g}" for o, v in zip(p.objectives, self.history.best))
        what = (f"Pareto set of {len(self.best)}" if p.is_multi else f"best {best}") if self.best else \
            "no feasible design"
        resumed = f" ({self.reused} read back)" if self.reused else ""
        return (f"{self.spec.method}: {len(self.history.rows)} evaluations{resumed}, {n_feasible} feasible, "
                f"{what} in {self.wall_s:.1f} s -> {self.root}")


def generator_for(problem: SearchProblem, catalog):
    """The generator of a search: the default one within the structural constraints (counts, hubs)."""
    from ..design.generator import DEFAULT_CONFIG, Generator

    lim = problem.limits()
    cfg = DEFAULT_CONFIG.with_limits(min_props=lim.min_props, max_props=lim.max_props, min_wings=lim.min_wings,
                                     max_wings=lim.max_wings)
    if lim.hubs:
        cfg = cfg.with_hub_types(*lim.hubs)
    try:
        return Generator(cfg, catalog)
    except ValueError as err:
        raise AircraftVerseError(str(err)) from None


def _is_own(path: Path) -> bool:
    from ..design.load import DESIGN_FOLDER

    name = path.name
    return name in RUN_ENTRIES or bool(DESIGN_FOLDER.match(name)) or (name.startswith(".") and ".tmp" in name) \
        or name.startswith(".design_")


def check_run_folder(root, resume: bool) -> dict | None:
    """Check an output folder (absent, empty, or an earlier run of optimize); return its ``optimize.json`` data."""
    root = Path(root)
    if root.exists() and not root.is_dir():
        raise AircraftVerseError("--out: exists and is not a folder (a folder is written here)", file=str(root))
    if not root.is_dir() or not any(root.iterdir()):
        return None
    info_path = root / RUN_FILE
    foreign = sorted(p.name for p in root.iterdir() if not _is_own(p))
    if foreign or not info_path.is_file():
        shown = ", ".join(foreign[:3]) or "no optimize.json"
        raise AircraftVerseError(f"--out: folder is not empty and is not an optimize run ({shown}); nothing was "
                                 "changed. Choose a new or empty folder", file=str(root))
    try:
        info = json.loads(info_path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        raise AircraftVerseError("cannot read optimize.json; choose a new folder", file=str(info_path)) from None
    if not resume:
        raise AircraftVerseError("holds an earlier optimize run; use --resume to continue it or choose an empty "
                                 "folder", file=str(root))
    return info


def _check_same_spec(info: dict, spec: OptimizeSpec, root: Path) -> None:
    old = info.get("spec", {})
    new = spec.to_dict()
    diff = sorted(k for k in new if k in old and old[k] != new[k])
    if diff:
        raise AircraftVerseError(f"the run was started with other options ({', '.join(diff)} differ); use the same "
                                 "options to resume, or another --out folder", file=str(root / RUN_FILE))


def optimize(spec: OptimizeSpec, root, *, workers: int = 1, scheduler: str = "local", resume: bool = False,
             quiet: bool = True, keep: int | None = None) -> OptimizeResult:
    """Run one search and write its folder (see the module docstring).

    Parameters
    ----------
    spec
        What to search for (:class:`OptimizeSpec`).
    root
        The output folder: new, empty, or an earlier run's (with ``resume``).
    workers
        Evaluation processes (``local``: a spawn pool; ``processes``: a Dask LocalCluster).
    scheduler
        ``local``, ``processes`` or ``tcp://HOST:PORT`` (a Dask scheduler).
    resume
        Continue an interrupted run (same specification); its finished designs are read back.
    quiet
        No progress output on stderr.
    keep
        Designs that get all eight files: the best ``keep`` (one objective, default 1) or up to
        ``keep`` of the Pareto set (default 20).
    """
    from ..pipeline.lock import writer_lock

    check_workers(workers, scheduler)
    if keep is not None and keep < 1:
        raise AircraftVerseError(f"--keep must be at least 1, got {keep}")
    with writer_lock(Path(root), "optimize") as root:  # one run per folder: a second is refused
        return _optimize_into(root, spec, workers=workers, scheduler=scheduler, resume=resume, quiet=quiet,
                              keep=keep)


def _optimize_into(root: Path, spec: OptimizeSpec, *, workers: int, scheduler: str, resume: bool, quiet: bool,
                   keep: int | None) -> OptimizeResult:
    """The body of :func:`optimize`, with the folder locked and the options checked."""
    from ..catalog import Catalog
    from ..pipeline.workers import check_scheduler
    from ..pipeline.store import clean_temporaries
    from . import report
    from .evaluator import Evaluator, search_options
    from .operators import Variation
    from .search import Progress, SearchRun

    info = check_run_folder(root, resume)
    if info is not None:
        _check_same_spec(info, spec, root)
    if scheduler.startswith("tcp://"):
        check_scheduler(scheduler)
    problem = spec.problem
    catalog = Catalog.load()
    gen = generator_for(problem, catalog)
    gen.draw(spec.seed, 1)  # constraints no generated design meets fail here, before anything is written
    screen = None
    if spec.surrogate:
        from .surrogate import SurrogateScreen

        screen = SurrogateScreen.load(problem, catalog)
    t0 = time.perf_counter()
    prior_wall = float((info or {}).get("wall_s", 0.0))
    root.mkdir(parents=True, exist_ok=True)
    clean_temporaries(root)

    def write_info(status: str, history: History | None = None, best=None) -> None:
        doc = {"spec": spec.to_dict(), "aircraftverse_version": __version__, "status": status,
               "evaluations": len(history.rows) if history else 0,
               "wall_s": round(prior_wall + time.perf_counter() - t0, 3)}
        if best is not None:
            doc["best"] = [{"k": b.k, "design": b.design, "objectives": list(b.objectives)} for b in best]
        write_atomic(root / RUN_FILE, json.dumps(doc, indent=1, allow_nan=True) + "\n")

    write_info("running")
    progress = Progress(spec.budget, problem, quiet)
    options = search_options(spec.turns)
    with Evaluator(root, spec.seed, options, workers=workers, scheduler=scheduler, resume=resume) as evaluator:
        def on_batch(history: History) -> None:
            history.write(root)
            write_info("running", history)

        run = SearchRun(problem, gen, Variation(gen, catalog, problem.limits()) if spec.method == "evolve" else None,
                        evaluator, spec.seed, spec.budget, on_batch=on_batch,
                        on_result=lambda row: progress.update(row, run.history), screen=screen)
        try:
            history = run.run_evolve(spec.population_size) if spec.method == "evolve" else run.run_random()
        finally:
            progress.close()
        evaluated = evaluator.evaluated
    rows, full = report.best_rows(history, keep)
    best = report.write_best_designs(root, rows, full, spec.seed, spec.turns, catalog)
    write_atomic(root / BEST, report.best_json(problem, best))
    report.convergence_figure(history, root / CONVERGENCE)
    if problem.is_multi:
        report.pareto_figure(history, root / PARETO)
    report.write_dataset_files(root)
    history.write(root)
    write_info("finished", history, best)
    wall = time.perf_counter() - t0
    return OptimizeResult(root, spec, history, best, evaluated, len(history.rows) - evaluated, wall,
                          prior_wall + wall)
