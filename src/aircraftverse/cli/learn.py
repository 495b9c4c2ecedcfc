"""``aircraftverse train``, ``predict`` and ``benchmark``: the surrogate models from the command line."""

from __future__ import annotations

import sys
from pathlib import Path

from .._progress import ProgressBar
from ..errors import AircraftVerseError
from ._options import positive_int
from ._output import check_file, check_folder

CHECKPOINT_FILES = ("model.json", "booster.txt", "gate.txt", "direct.txt", "state_dict.pt", "metrics.json", "curve.png")
GENERATIVE_FILES = ("model.json", "weights.npz", "progress.pt", "corpus")
SAMPLE_MANIFEST = "sample.json"
BENCHMARK_FILES = ("results.jsonl", "benchmark.json", "benchmark.md", "roc_pr_hover.png", "roc_pr_interference.png",
                   "learning_curve.png", "protocol.jsonl", "protocol.json", "cv.jsonl", "predictions",
                   "reliability_hover.png", "partial", "paper")


def _epoch_printer(total: int):
    """An ``on_epoch`` callback on a :class:`~aircraftverse._progress.ProgressBar` (a line every 10 epochs off a
    terminal); ``.close()`` closes it."""
    last = {}

    def line(done, _total, _elapsed_s):
        return (f"epoch {done - 1}: train loss {last['train']:.4g}, validation loss {last['val']:.4g}, "
                f"{last['elapsed']:.0f} s")

    bar = ProgressBar(total, "epoch", every=10, line=line, leave=False)

    def on_epoch(epoch, train_loss, val_loss, elapsed_s):
        last.update(train=train_loss, val=val_loss, elapsed=elapsed_s)
        bar.update(1, postfix=f"loss={train_loss:.4g}, val={val_loss:.4g}")

    on_epoch.close = bar.close
    return on_epoch


def _cmd_train(args) -> int:
    from ..learn.data import load_learning_set
    from ..learn.models import get_profile
    from ..learn.tasks import get_task
    from ..learn.train import check_model_task, train, write_checkpoint

    if args.model == "generative":
        return _train_generative(args)
    if args.task is None:
        raise AircraftVerseError(f"--task is needed for the {args.model} model (one of the surrogate tasks)")
    out = check_folder(args.out, CHECKPOINT_FILES, force=args.force)
    task, profile = get_task(args.task), get_profile(args.profile)
    check_model_task(args.model, task)
    data = load_learning_set(args.data, limit=args.limit, quiet=args.quiet)
    printer = None if args.quiet else _epoch_printer(profile.torch_epochs)
    try:
        outcome = train(data, task, args.model, profile, seed=args.seed, on_epoch=printer)
    finally:
        if printer is not None:
            printer.close()
    write_checkpoint(outcome, out, data)
    m = outcome.metrics
    shown = ", ".join(f"{s} {k} {v:.4f}" for s in ("val", "test") for k, v in m.get(s, {}).items())
    print(f"{args.model} on {task.name}: {shown} ({outcome.train_seconds:.1f} s; {outcome.counts['train']} training "
          f"designs) -> {out}")
    return 0


def _train_generative(args) -> int:
    """``train --model generative``: the policy over the generator's decisions, resumable epoch by epoch."""
    from ..learn import generative as gm

    out = check_folder(args.out, GENERATIVE_FILES, force=args.force)
    ts = gm.training_set(args.data, limit=args.limit)
    if args.surrogate_designs:
        say = None if args.quiet else (lambda k: print(f"\rsurrogate labels: {k}/{args.surrogate_designs}",
                                                       end="", file=sys.stderr, flush=True))
        extra = gm.surrogate_corpus(out / "corpus", args.surrogate_designs, gm.corpus_seed(args.data), progress=say)
        if say is not None:
            print(file=sys.stderr)
        ts = gm.joined(ts, extra)
    config = gm.GenerativeConfig(seed=args.seed, epochs=args.epochs or gm.GenerativeConfig.epochs)
    printer = None if args.quiet else _epoch_printer(config.epochs)
    try:
        model = gm.fit(ts, config, progress_file=out / gm.PROGRESS_FILE, on_epoch=printer)
    finally:
        if printer is not None:
            printer.close()
    gm.save(model, out)
    (out / gm.PROGRESS_FILE).unlink(missing_ok=True)
    if model.best_epoch < 0:
        kept = (f"no epoch beat the generator's own draws on validation (best {min(model.val_loss):.4f}, uniform "
                f"{gm.UNIFORM_LOSS:.4f} nats per decision): the model keeps the generator's distribution")
    else:
        kept = (f"validation loss {model.val_loss[model.best_epoch]:.4f} nats per decision (uniform "
                f"{gm.UNIFORM_LOSS:.4f}) at epoch {model.best_epoch + 1} of {len(model.val_loss)}")
    print(f"generative model: {kept} ({model.seconds:.0f} s; {model.n_train} training designs) -> {out}")
    return 0


def _cmd_sample(args) -> int:
    """``sample``: designs drawn by a generative model, written as design folders."""
    import json

    from .._io import write_atomic, write_folder
    from ..design.load import design_files
    from ..learn import generative as gm
    from ..learn.predict import load_predictors

    conditions = [gm.parse_condition(c) for c in args.condition or []]
    if not 0 < args.tolerance < 1:
        raise AircraftVerseError(f"--tolerance: {args.tolerance!r}; expected a fraction between 0 and 1")
    model = gm.load(args.model) if args.model else gm.load_default()
    out = check_folder(args.out, lambda p: p.name == SAMPLE_MANIFEST or (p.name.startswith("design_") and p.is_dir()),
                       force=args.force)
    screen = None
    if conditions and not args.no_screen:
        screen = gm.Screen(load_predictors(args.predictors) if args.predictors else None, tolerance=args.tolerance,
                           tries=args.tries)
    samples = gm.sample(model, args.n, conditions=conditions, seed=args.seed, guidance=args.guidance, screen=screen)
    for s in samples:
        write_folder(out / s.draw.tree.name, design_files(s.draw.tree, s.draw.netlist), replace=True)
    manifest = {"model": str(args.model) if args.model else "default", "n": args.n, "seed": args.seed,
                "guidance": args.guidance, "conditions": args.condition or [],
                "screen": None if screen is None else {"predictors": args.predictors or "shipped",
                                                       "tolerance": args.tolerance, "tries": args.tries},
                "samples": [{"design": s.draw.tree.name, "tries": s.tries, "met": s.met,
                             "predicted": {k: round(v, 6) for k, v in s.predicted.items()}} for s in samples]}
    write_atomic(out / SAMPLE_MANIFEST, json.dumps(manifest, indent=1) + "\n")
    note = ""
    if screen is not None:
        met = sum(bool(s.met) for s in samples)
        note = (f"; {met} met the conditions by the surrogates' predictions, "
                f"{sum(s.tries for s in samples) / len(samples):.1f} candidates per design")
    print(f"wrote {len(samples)} designs to {out}{note}", file=sys.stderr)
    return 0


def _design_args(items) -> list[Path]:
    from ..design.load import design_paths

    missing = next((p for p in map(Path, items) if not p.exists()), None)
    if missing is not None:
        raise AircraftVerseError("no such file or folder", file=str(missing))
    return [p for item in items for p in design_paths(item)]


def _cmd_predict(args) -> int:
    from .._io import write_atomic
    from ..learn.predict import load_predictors, predict_designs

    out = Path(args.out)
    kind = out.suffix.lower().lstrip(".")
    if kind not in ("csv", "parquet"):
        raise AircraftVerseError("--out: expected a file name ending in .csv or .parquet", file=str(out))
    check_file(out, kind, force=args.force)
    models = load_predictors(args.model)
    frame = predict_designs(_design_args(args.designs), models)
    if kind == "csv":
        write_atomic(out, frame.to_csv(index=False, float_format="%.6g"))
    else:
        import io

        import pyarrow as pa
        import pyarrow.parquet as pq

        from .._io import writer_mark
        from ._output import PARQUET_MARK_KEY

        table = pa.Table.from_pandas(frame, preserve_index=False)
        table = table.replace_schema_metadata({**(table.schema.metadata or {}), PARQUET_MARK_KEY: writer_mark()})
        buf = io.BytesIO()
        pq.write_table(table, buf)
        write_atomic(out, buf.getvalue())
    if not args.quiet:
        print(frame.to_string(index=False, max_rows=20, float_format=lambda v: f"{v:.4g}"))
    print(f"wrote {len(frame)} predictions to {out}", file=sys.stderr)
    return 0


def _command(args) -> str:
    """The benchmark command line that reproduces a report (without report-only or restart flags)."""
    words = [f"aircraftverse benchmark --data {Path(args.data).name}"]
    if args.final:
        words.append(f"--final {Path(args.final).name} --seeds {args.seeds} --splits {' '.join(args.splits)}")
        if args.models:
            words.append("--models " + " ".join(args.models))
    if args.cv:
        words.append(f"--cv {args.cv}")
    if getattr(args, "threads", None):
        words.append(f"--threads {args.threads}")
    return " ".join(words + [f"--out {args.out} --profile {args.profile}"])


def _is_saved_model(entry: Path) -> bool:
    """Whether an entry of a ``--save-models`` folder is what ``benchmark`` writes there: ``<model>/<task>/``
    folders of checkpoint files."""
    from ..learn.models import MODEL_NAMES
    from ..learn.tasks import TASKS

    def is_checkpoint(folder: Path) -> bool:
        return folder.is_dir() and folder.name in TASKS and all(f.name in CHECKPOINT_FILES for f in folder.iterdir())

    return entry.is_dir() and entry.name in MODEL_NAMES and all(is_checkpoint(t) for t in entry.iterdir())


def _cmd_benchmark(args) -> int:
    from ..learn.benchmark import BENCHMARK_TASKS, run_benchmark
    from ..learn.data import load_learning_set
    from ..learn.models import MODEL_NAMES, get_profile
    from ..learn.splits import check_split
    from ..learn.tasks import get_task

    out = check_folder(args.out, BENCHMARK_FILES, force=args.force)
    if args.save_models:
        check_folder(args.save_models, _is_saved_model, force=args.force, option="--save-models")
    profile = get_profile(args.profile)
    if args.threads:
        import dataclasses

        profile = dataclasses.replace(profile, threads=args.threads)
    if args.report_only:
        return _report_only(args, out, profile)
    protocol = bool(args.final or args.cv)
    models = tuple(args.models or (_FAST_MODELS if protocol else MODEL_NAMES))
    for m in models:
        if m not in MODEL_NAMES:
            raise AircraftVerseError(f"--models: unknown model {m!r}; expected some of: {', '.join(MODEL_NAMES)}")
    tasks = tuple(get_task(t).name for t in (args.tasks or BENCHMARK_TASKS))
    splits = tuple(check_split(s) for s in args.splits)
    if args.final and Path(args.final).resolve() == Path(args.data).resolve():
        raise AircraftVerseError("--final: is the --data dataset; the final set must be one no choice looked at "
                                 "(e.g. build --seed 1)", file=str(args.final))
    data = load_learning_set(args.data, limit=args.limit, quiet=args.quiet)
    final = load_learning_set(args.final, quiet=args.quiet) if args.final else None
    command = _command(args)
    say = None if args.quiet else (lambda text: print(text, file=sys.stderr, flush=True))
    if protocol:
        from ..learn.benchmark import _build_command
        from ..learn.protocol import cross_validate, run_protocol, write_summary

        if args.cv:
            cross_validate(data, out, profile, models=models, tasks=tasks, k=args.cv, seed=args.seed, progress=say)
        builds = [_build_command(Path(args.data))] + ([_build_command(Path(args.final))] if args.final else [])
        if final is not None:
            summary = run_protocol(data, final, out, profile, models=models, tasks=tasks, splits=splits,
                                   seeds=args.seeds, resume=not args.restart, progress=say, command=command,
                                   build_commands=builds)
        if args.cv or final is None:
            summary = write_summary(out, cv_command=command if args.cv else None)
        print(f"{summary['cells']} protocol cells, {len(summary['cross_validation'])} cross-validated metrics "
              f"-> {out}/benchmark.md")
        return 0
    report = run_benchmark(data, out, profile, models=models, tasks=tasks, seed=args.seed, resume=not args.restart,
                           progress=say, command=command, save_models=args.save_models)
    print(_benchmark_line(report, out))
    return 0


#: the models a protocol or cross-validation run takes by default (the torch ones take hours here: name them)
_FAST_MODELS = ("trivial", "gbm", "gbm_physics", "ours")


def _report_only(args, out: Path, profile) -> int:
    """Rewrite the report files from the results files alone (no training, no data loading)."""
    from ..learn.benchmark import RESULTS, rewrite_report
    from ..learn.protocol import CROSS_VALIDATION, PROTOCOL, write_summary

    line = None
    if (out / RESULTS).is_file() or not ((out / PROTOCOL).is_file() or (out / CROSS_VALIDATION).is_file()):
        line = _benchmark_line(rewrite_report(out, Path(args.data), profile, seed=args.seed,
                                              command=_command(args)), out)
    if (out / PROTOCOL).is_file() or (out / CROSS_VALIDATION).is_file():
        summary = write_summary(out)
        line = line or f"{summary['cells']} protocol cells -> {out}/benchmark.md"
    print(line)
    return 0


def _benchmark_line(report: dict, out: Path) -> str:
    """The closing line: trained cells as the report counts them, and the metric values they gave."""
    cells = len(report.get("training", [])) + len(report.get("learning_curves", []))
    return (f"{cells} trained cells ({len(report['results'])} metric values) on {report['n_designs']} designs "
            f"-> {out}/benchmark.md")


def register(sub) -> None:
    """Add the ``train``, ``predict`` and ``benchmark`` subcommands."""
    from ..learn.models import MODEL_NAMES, PROFILES
    from ..learn.splits import DEFAULT_SPLITS
    from ..learn.tasks import TASKS

    p = sub.add_parser("train", help="train a surrogate model of one task on a dataset",
                       description="Train one model (the paper's baselines, gradient boosting, or ours) for one task "
                                   "on the dataset's training split, pick the best epoch on the validation split, "
                                   "and write the checkpoint, metrics.json and curve.png.")
    p.add_argument("--data", required=True, metavar="DIR", help="dataset folder (ours or the original layout)")
    p.add_argument("--task", choices=list(TASKS), default=None, help="what to predict (not for --model generative)")
    p.add_argument("--model", required=True, choices=[*MODEL_NAMES, "generative"],
                   help="which model (generative: the design generator's learned policy, docs/generative.md)")
    p.add_argument("--epochs", type=positive_int(10**5), default=None,
                   help="--model generative: most epochs (default 60; early stopping on validation)")
    p.add_argument("--surrogate-designs", type=positive_int(10**7, minimum=0), default=0, metavar="N",
                   help="--model generative: also train on N new generator designs labelled by the shipped "
                        "surrogates (kept in OUT/corpus, resumable; validation stays on the dataset's labels)")
    p.add_argument("--profile", choices=list(PROFILES), default="quick",
                   help="training budget: quick (seconds) or full (the benchmark's) (default quick)")
    p.add_argument("--out", required=True, metavar="CKPT_DIR", help="checkpoint folder to write")
    p.add_argument("--seed", type=positive_int(2**31 - 1, minimum=0), default=0, help="seed (default 0)")
    p.add_argument("--limit", type=positive_int(10**7), default=None, help="use only the first N designs")
    p.add_argument("--force", action="store_true", help="write into a folder that holds other files")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress output")
    p.set_defaults(func=_cmd_train)

    p = sub.add_parser("sample", help="draw designs from a generative model, optionally conditioned on metrics",
                       description="Draw designs with a generative model (default: the one shipped in the package): "
                                   "every design is one the generator could draw, so it parses, validates and "
                                   "compiles. Conditions: hover_time, max_distance (m), mass (kg) with =, <= or >=, "
                                   "and interferences=0 (screen only); "
                                   "with conditions each design is the first of the model's candidates whose "
                                   "predictions by the surrogates meet them (--no-screen: the model's own draw).")
    p.add_argument("--model", metavar="CKPT_DIR", default=None,
                   help="a checkpoint of `train --model generative` (default: the shipped model)")
    p.add_argument("-n", type=positive_int(10**6), default=10, help="number of designs (default 10)")
    p.add_argument("--condition", action="append", metavar="COND",
                   help="e.g. hover_time=300, mass<=8, interferences=0 (repeatable)")
    p.add_argument("--guidance", type=float, default=1.0,
                   help="classifier-free guidance factor (1: none; default 1)")
    p.add_argument("--no-screen", action="store_true",
                   help="keep the model's first draw instead of screening candidates with the surrogates")
    p.add_argument("--predictors", metavar="DIR", default=None,
                   help="the surrogates that screen candidates (default: the shipped predictors)")
    p.add_argument("--tolerance", type=float, default=0.1,
                   help="screen: an = condition holds within this fraction of its value (default 0.1)")
    p.add_argument("--tries", type=positive_int(10**5), default=500,
                   help="screen: most candidates per design; then the one that misses least (default 500)")
    p.add_argument("--seed", type=positive_int(2**31 - 1, minimum=0), default=0, help="seed (default 0)")
    p.add_argument("--out", required=True, metavar="DIR", help="folder of design folders to write")
    p.add_argument("--force", action="store_true", help="write into a folder that holds other files")
    p.set_defaults(func=_cmd_sample)

    p = sub.add_parser("predict", help="predict hover, hover time, mass, distance, speed and interference of designs",
                       description="Predict the performance of designs with the surrogate models (default: the "
                                   "predictors shipped in the package) without running geometry or physics.")
    p.add_argument("designs", nargs="+", metavar="DESIGN",
                   help="design folders, design_tree.json / design_seq.json files, or folders of design folders")
    p.add_argument("--model", metavar="DIR", default=None,
                   help="a checkpoint folder, or a folder of per-task checkpoints (default: the shipped predictors)")
    p.add_argument("--out", required=True, metavar="FILE", help="predictions.csv or predictions.parquet")
    p.add_argument("--force", action="store_true", help="replace an existing file that is not an earlier output")
    p.add_argument("-q", "--quiet", action="store_true", help="do not print the table")
    p.set_defaults(func=_cmd_predict)

    p = sub.add_parser("benchmark", help="run every model on every task and write the benchmark report",
                       description="Train and test every model on every task of the dataset's fixed split and write "
                                   "benchmark.md (the paper's Table 1 layout), benchmark.json, ROC/PR figures and a "
                                   "learning curve. Resumable: finished (task, model) cells are kept.")
    p.add_argument("--data", required=True, metavar="DIR", help="dataset folder")
    p.add_argument("--out", required=True, metavar="DIR", help="report folder (e.g. docs/benchmark)")
    p.add_argument("--profile", choices=list(PROFILES), default="full", help="training budget (default full)")
    p.add_argument("--models", nargs="+", metavar="MODEL",
                   help=f"models to run (default all: {', '.join(MODEL_NAMES)})")
    p.add_argument("--tasks", nargs="+", metavar="TASK", help="tasks to run (default all)")
    p.add_argument("--seed", type=positive_int(2**31 - 1, minimum=0), default=0, help="seed (default 0)")
    p.add_argument("--limit", type=positive_int(10**7), default=None, help="use only the first N designs")
    p.add_argument("--final", metavar="DIR", default=None,
                   help="the untouched final set (a dataset of another seed): run the protocol instead, every model "
                        "with --seeds training seeds on each of --splits, scored on validation, test and this set")
    p.add_argument("--seeds", type=positive_int(20), default=3, help="with --final: training seeds (default 3)")
    p.add_argument("--splits", nargs="+", metavar="SPLIT", default=list(DEFAULT_SPLITS),
                   help="with --final: random, topology, hub:<family> (default: random topology hub:ConnectedHub6)")
    p.add_argument("--cv", type=positive_int(20, minimum=3), default=None, metavar="K",
                   help="K-fold cross-validation inside train + validation (the development harness)")
    p.add_argument("--restart", action="store_true", help="forget finished cells and start over")
    p.add_argument("--threads", type=positive_int(256), default=None,
                   help="threads of each torch and LightGBM fit (default: the profile's; 1 leaves a core free)")
    p.add_argument("--report-only", action="store_true",
                   help="rewrite benchmark.md/json and the figures from results.jsonl without training")
    p.add_argument("--save-models", metavar="DIR", default=None,
                   help="also keep every trained checkpoint as DIR/<model>/<task>/ (e.g. to ship the best ones)")
    p.add_argument("--force", action="store_true", help="write into a folder that holds other files")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress output")
    p.set_defaults(func=_cmd_benchmark)
