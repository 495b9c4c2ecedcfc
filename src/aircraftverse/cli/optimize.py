"""``aircraftverse optimize``: inverse design — find designs for objectives under constraints."""

from __future__ import annotations

import argparse
import sys

from ..physics.outputs import MASS
from ._options import SEED, positive_int

EXAMPLES = """examples:
  aircraftverse optimize --objective hover_time --constraint interferences==0 --budget 2000 --seed 1 --out opt
  aircraftverse optimize --objective hover_time --objective mass:min --constraint "mass<=8" --out pareto
  aircraftverse optimize --objective "hover_time+0.01*max_distance" --constraint "4<=props<=8" \\
      --constraint "hub in 4_Sym,6_Sym" --constraint hover --out mixed
  aircraftverse optimize --metrics          (list every metric name)
"""


def _cmd_optimize(args) -> int:
    from ..errors import AircraftVerseError

    if args.metrics:
        from ..optimize.metrics import metric_table

        print(metric_table())
        return 0
    if not args.objective:
        raise AircraftVerseError("give at least one --objective, e.g. --objective hover_time "
                                 "(see aircraftverse optimize --metrics)")
    try:
        from ..optimize import OptimizeSpec, optimize
    except ImportError as err:  # pragma: no cover - an install without the extra
        raise AircraftVerseError(f"optimize needs `pip install 'aircraftverse[optimize]'` ({err})") from None

    spec = OptimizeSpec(tuple(args.objective), tuple(args.constraint or ()), budget=args.budget, seed=args.seed,
                        method=args.method, population=args.population or 0, turns=not args.no_turns,
                        surrogate=args.surrogate)
    result = optimize(spec, args.out, workers=args.workers, scheduler=args.scheduler, resume=args.resume,
                      quiet=args.quiet, keep=args.keep)
    print(result.summary_line())
    problem = spec.problem
    for b in result.best[:10]:
        values = ", ".join(f"{o.label.rsplit(':', 1)[0]}={v:.4g}" for o, v in zip(problem.objectives, b.objectives))
        m = b.metrics
        print(f"  {b.folder}: {values} (mass {m.output_value(MASS):.3g} kg, {m.n_propellers} props, "
              f"{m.n_wings} wings, {m.hub_type.removeprefix('ConnectedHub')}, {m.battery})"
              + ("" if b.has_all_files else "  [search files only]"))
    if len(result.best) > 10:
        print(f"  ... and {len(result.best) - 10} more in best.json")
    where = result.root.resolve()
    print(f"history: {where}/history.parquet   best: {where}/best.json   convergence: "
          f"{where}/figures/convergence.png" + (f"   front: {where}/figures/pareto.png" if problem.is_multi else ""),
          file=sys.stderr)
    return 0 if result.best else 1


def register(sub) -> None:
    """Add the ``optimize`` subcommand."""
    from ..design.generator import MAX_DESIGNS
    from .._io import default_workers

    p = sub.add_parser(
        "optimize", help="find designs for objectives under constraints (inverse design)",
        description="Search over design trees for one objective (best design) or two (Pareto set) under "
                    "constraints, through the real evaluation chain (geometry, mass, drag, flight dynamics). "
                    "Every evaluated design is written in the dataset layout of build; history.parquet, best.json "
                    "and figures/convergence.png describe the search. --method random evaluates generator draws "
                    "(the baseline). Resumable with --resume.",
        epilog=EXAMPLES, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--objective", action="append", metavar="OBJ",
                   help="METRIC[:max|:min] or a weighted sum 'W*METRIC+W*METRIC[:max]'; repeat for a Pareto search "
                        "(e.g. --objective hover_time --objective mass:min)")
    p.add_argument("--constraint", action="append", metavar="EXPR",
                   help="METRIC OP NUMBER (OP <= >= == != < >), LOW<=METRIC<=HIGH, 'hub in 4_Sym,6_Sym' or hover; "
                        "repeatable (e.g. --constraint 'mass<=8' --constraint interferences==0)")
    p.add_argument("--budget", type=positive_int(MAX_DESIGNS), default=2000,
                   help="real evaluations to spend (default 2000)")
    p.add_argument("--seed", type=SEED, default=0, help="run seed (default 0): the same seed gives the same history")
    p.add_argument("--method", choices=("evolve", "random"), default="evolve",
                   help="evolve (NSGA-II over trees, default) or random (generator draws, the baseline)")
    p.add_argument("--population", type=positive_int(10_000, minimum=4), default=None,
                   help="population of evolve (default budget/10 within 4..40)")
    p.add_argument("--out", default="optimize_run", metavar="DIR", help="run folder (default ./optimize_run)")
    p.add_argument("--workers", type=positive_int(1024), default=default_workers(),
                   help="worker processes (default: CPU cores)")
    p.add_argument("--scheduler", default="local",
                   help="local (spawn pool), processes (Dask LocalCluster) or tcp://HOST:PORT")
    p.add_argument("--resume", action="store_true", help="continue an interrupted run (same options)")
    p.add_argument("--keep", type=positive_int(10_000), default=None,
                   help="designs that get all eight files: the best N (default 1), or up to N of a Pareto set "
                        "(default 20)")
    p.add_argument("--surrogate", action="store_true",
                   help="pre-screen children with the shipped predictors (4 proposals per real evaluation)")
    p.add_argument("--no-turns", action="store_true", help="skip the turning trim passes (faster; other output.json)")
    p.add_argument("--metrics", action="store_true", help="list the metric names and exit")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress output")
    p.set_defaults(func=_cmd_optimize)
