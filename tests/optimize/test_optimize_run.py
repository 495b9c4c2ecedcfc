"""A whole run: valid candidates, constraints of the reported designs, the dataset layout, determinism."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from aircraftverse.design import count_parts, load_tree, validate
from aircraftverse.optimize import OptimizeSpec, SearchProblem, optimize
from aircraftverse.optimize.evaluator import SEARCH_FILES
from aircraftverse.optimize.metrics import DesignMetrics
from aircraftverse.optimize.treeops import design_hash
from aircraftverse.pipeline import DESIGN_FILES, Dataset

pytestmark = pytest.mark.slow  # runs searches (left out by make test-fast)


def _history(root) -> pd.DataFrame:
    return pd.read_parquet(root / "history.parquet")


def test_every_evaluated_candidate_validates(evolve_run, evolve_spec):
    root = evolve_run.root
    lim = evolve_spec.problem.limits()
    folders = sorted(root.glob("design_*"))
    assert len(folders) == evolve_spec.budget
    for folder in folders:
        tree = load_tree(folder / "design_tree.json")
        assert validate(tree) == [], folder.name
        c = count_parts(tree)
        assert lim.min_props <= c.propellers <= lim.max_props and c.wings <= lim.max_wings, folder.name
        assert all((folder / f).is_file() for f in SEARCH_FILES), folder.name


def test_history_counts_each_design_once(evolve_run, evolve_spec):
    df = _history(evolve_run.root)
    assert list(df["evaluation"]) == list(range(1, evolve_spec.budget + 1))
    assert df["k"].is_unique and df["design_hash"].is_unique
    assert (df["origin"].str.startswith("generator").sum()) >= evolve_spec.population_size
    assert df["generation"].max() >= 1  # at least one generation of children
    best = df["best_1"].to_numpy()
    seen = best[~np.isnan(best)]
    assert np.all(np.diff(seen) >= 0), "best-so-far of a maximisation never decreases"
    feasible = df[df["feasible"]]
    if len(feasible):
        assert best[-1] == feasible["objective_1"].max()
    import pyarrow.parquet as pq

    meta = pq.read_schema(evolve_run.root / "history.parquet").metadata
    assert json.loads(meta[b"objectives"]) == ["hover_time:max"]
    assert json.loads(meta[b"constraints"])[0] == "interferences==0"
    # the hash in the history is the hash of the stored tree
    for _, row in df.head(6).iterrows():
        assert design_hash(load_tree(evolve_run.root / f"design_{row.k}" / "design_tree.json")) == row.design_hash


def test_reported_designs_meet_every_constraint(evolve_run, evolve_spec):
    root = evolve_run.root
    problem = SearchProblem.parse(evolve_spec.objectives, evolve_spec.constraints)
    best = json.loads((root / "best.json").read_text())
    assert best["kind"] == "best" and len(best["designs"]) == len(evolve_run.best)
    for entry in best["designs"]:
        meta = json.loads((root / "records" / f"{entry['folder']}.json").read_text())
        metrics = DesignMetrics.from_meta(meta)
        for c in problem.constraints:
            assert c.is_met(metrics), (entry["folder"], c.label)
        output = json.loads((root / entry["folder"] / "output.json").read_text())
        assert output["Interferences"] == 0 and output["Mass"] <= 15
        assert entry["all_files"]
        assert all((root / entry["folder"] / f).is_file() for f in DESIGN_FILES)  # all eight files
        assert entry["objectives"]["hover_time:max"] == output["Hover_Time"]


def test_the_run_folder_is_a_dataset(evolve_run, evolve_spec, capsys):
    from aircraftverse.cli import main

    root = evolve_run.root
    ds = Dataset(root)
    assert len(ds) == evolve_spec.budget and len(ds.index) == evolve_spec.budget
    assert {"Hover_Time", "span_m", "trimmed_speed_range_m_s"} <= set(ds.index.columns)
    for name in ("history.parquet", "best.json", "optimize.json", "figures/convergence.png", "figures/summary.png",
                 "splits.json"):
        assert (root / name).is_file(), name
    info = json.loads((root / "optimize.json").read_text())
    assert info["status"] == "finished" and info["evaluations"] == evolve_spec.budget
    assert main(["stats", str(root), "--figure", str(root / "figures" / "stats.png")]) == 0
    assert f"designs: {evolve_spec.budget}" in capsys.readouterr().out


def test_same_seed_same_history_with_two_workers(evolve_run, evolve_spec, tmp_path):
    again = optimize(evolve_spec, tmp_path / "again", workers=2)
    assert (tmp_path / "again" / "history.parquet").read_bytes() == (evolve_run.root / "history.parquet").read_bytes()
    assert (tmp_path / "again" / "best.json").read_bytes() == (evolve_run.root / "best.json").read_bytes()
    assert again.evaluated == evolve_spec.budget


def test_another_seed_gives_another_history(evolve_run, evolve_spec, tmp_path):
    import dataclasses

    other = optimize(dataclasses.replace(evolve_spec, seed=8, budget=8), tmp_path / "other", workers=1)
    assert set(other.history.frame()["design_hash"]) != set(_history(evolve_run.root)["design_hash"][:8])


def test_pareto_run_reports_the_non_dominated_feasible_designs(pareto_run):
    root = pareto_run.root
    best = json.loads((root / "best.json").read_text())
    assert best["kind"] == "pareto_set" and best["objectives"] == ["hover_time:max", "mass:min"]
    df = _history(root)
    feas = df[df["feasible"]]
    pts = feas[["objective_1", "objective_2"]].to_numpy()
    front = {(d["objectives"]["hover_time:max"], d["objectives"]["mass:min"]) for d in best["designs"]}
    assert front
    for h, m in front:
        assert not any((ph >= h and pm <= m) and (ph > h or pm < m) for ph, pm in pts), (h, m)
        assert (h, m) in {tuple(p) for p in pts}
    for d in best["designs"]:
        assert d["constraints"]["interferences<=2"] <= 2
    assert (root / "figures" / "pareto.png").is_file()
    assert int(df["front_size"].iloc[-1]) == len(front)


def test_random_method_evaluates_the_generator_draws(tmp_path):
    from aircraftverse.design.generator import Generator

    spec = OptimizeSpec(("max_distance",), (), budget=6, seed=4, method="random")
    result = optimize(spec, tmp_path / "rnd", workers=1)
    gen = Generator()
    for k in range(1, 7):
        assert load_tree(tmp_path / "rnd" / f"design_{k}" / "design_tree.json") == gen.design(4, k)
    assert list(result.history.frame()["origin"]) == [f"generator:{k}" for k in range(1, 7)]


def test_a_finished_run_is_refused_without_resume_and_replayed_with_it(evolve_run, evolve_spec):
    from aircraftverse.errors import AircraftVerseError

    with pytest.raises(AircraftVerseError, match="--resume"):
        optimize(evolve_spec, evolve_run.root)
    before = (evolve_run.root / "history.parquet").read_bytes()
    again = optimize(evolve_spec, evolve_run.root, resume=True)
    assert again.evaluated == 0 and again.reused == evolve_spec.budget
    assert (evolve_run.root / "history.parquet").read_bytes() == before
    import dataclasses

    with pytest.raises(AircraftVerseError, match="other options"):
        optimize(dataclasses.replace(evolve_spec, seed=99), evolve_run.root, resume=True)


def test_surrogate_assisted_run_counts_real_evaluations_only(tmp_path):
    pytest.importorskip("lightgbm")
    spec = OptimizeSpec(("hover_time",), ("interferences==0",), budget=12, seed=2, surrogate=True)
    result = optimize(spec, tmp_path / "sur", workers=1)
    df = result.history.frame()
    assert len(df) == 12 and result.evaluated == 12 and df["design_hash"].is_unique
    for folder in sorted((tmp_path / "sur").glob("design_*")):
        assert validate(load_tree(folder / "design_tree.json")) == []
