"""The quick profile of every model on a small built dataset: training lowers the loss and beats the trivial
predictor; checkpoints round-trip; train/predict/benchmark commands and their one-line errors."""

from __future__ import annotations

import dataclasses
import json
import math
import shutil

import numpy as np
import pytest

from aircraftverse.cli import main

pytestmark = pytest.mark.slow  # builds a 120-design dataset and trains every model (left out by make test-fast)

pytest.importorskip("lightgbm")
torch = pytest.importorskip("torch")
pytest.importorskip("build123d")


@pytest.fixture(scope="session")
def small_dataset(tmp_path_factory):
    """120 designs of seed 0 built without STEP/STL (about 20 of them hover)."""
    root = tmp_path_factory.mktemp("learn") / "ds"
    rc = main(["build", "--n", "120", "--seed", "0", "--out", str(root), "--workers", "2", "-q", "--no-turns",
               "--points", "256", "--artifacts", "learning"])
    assert rc == 0
    return root


@pytest.fixture(scope="session")
def learning_set(small_dataset):
    from aircraftverse.learn.data import load_learning_set

    return load_learning_set(small_dataset)


def _train_loss_of_trivial(task, y):
    if task.is_classification:
        p = np.clip(np.mean(y), 1e-6, 1 - 1e-6)
        return float(-(y * np.log(p) + (1 - y) * np.log(1 - p)).mean())
    return 1.0  # z-scored targets: the training mean has MSE 1 (unbiased std: slightly under)


CASES = [("hover", m) for m in ("gbm", "ours", "transformer", "lstm", "pointnet", "dgcnn")] + \
        [("mass", m) for m in ("gbm", "ours", "transformer", "lstm")] + [("hover_time", "ours")]


@pytest.mark.parametrize("task_name, model_name", CASES)
def test_quick_training_learns(learning_set, task_name, model_name, tmp_path):
    from aircraftverse.learn.models import PROFILES, load_model
    from aircraftverse.learn.tasks import TASKS
    from aircraftverse.learn.train import split_indices, train, write_checkpoint

    task = TASKS[task_name]
    # a fixed number of epochs, not the profile's time budget: how far a model gets must not depend on the load
    profile = dataclasses.replace(PROFILES["quick"], torch_epochs=16, torch_seconds=math.inf)
    outcome = train(learning_set, task, model_name, profile, seed=0)
    log = outcome.log
    assert len(log.train_loss) >= 2 and log.train_loss[-1] < log.train_loss[0], log.train_loss
    if model_name == "lstm" and task.is_classification:  # SGD at the paper's rate: it gets there, slowly
        assert min(log.train_loss) < 0.75 * log.train_loss[0], log.train_loss
    elif model_name in ("transformer", "lstm", "pointnet", "dgcnn"):
        y, idx = split_indices(learning_set, task)
        assert min(log.train_loss) < _train_loss_of_trivial(task, y[idx["train"]])
    # beats the trivial predictor on the validation split (ranking for classes, R² for values)
    val = outcome.metrics["val"]
    if task.is_classification:
        assert val["roc_auc"] > 0.5 or model_name in ("lstm", "pointnet", "dgcnn"), val
    elif model_name in ("gbm", "ours") and task_name == "mass":
        assert val["r2"] > 0.5, val
    folder = write_checkpoint(outcome, tmp_path / "ck", learning_set)
    again = load_model(folder)
    test = learning_set.inputs.subset(learning_set.indices("test"))
    np.testing.assert_allclose(again.predict(test), outcome.model.predict(test), rtol=1e-6, atol=1e-6)
    assert (folder / "curve.png").read_bytes()[:4] == b"\x89PNG"


def test_ours_beats_the_baselines_on_mass(learning_set):
    from aircraftverse.learn.models import PROFILES
    from aircraftverse.learn.tasks import TASKS
    from aircraftverse.learn.train import train

    r2 = {m: train(learning_set, TASKS["mass"], m, PROFILES["quick"]).metrics["test"]["r2"]
          for m in ("trivial", "gbm", "ours")}
    assert r2["ours"] > r2["gbm"] > r2["trivial"]
    assert r2["ours"] > 0.99


def test_training_is_deterministic(learning_set):
    from aircraftverse.learn.models import PROFILES
    from aircraftverse.learn.tasks import TASKS
    from aircraftverse.learn.train import train

    test = learning_set.inputs.subset(learning_set.indices("test"))
    a = train(learning_set, TASKS["hover"], "ours", PROFILES["quick"], seed=3).model.predict(test)
    b = train(learning_set, TASKS["hover"], "ours", PROFILES["quick"], seed=3).model.predict(test)
    assert np.array_equal(a, b)


def test_train_predict_benchmark_commands(small_dataset, tmp_path, capsys):
    ck = tmp_path / "ck"
    assert main(["train", "--data", str(small_dataset), "--task", "mass", "--model", "gbm", "--out", str(ck),
                 "-q"]) == 0
    meta = json.loads((ck / "model.json").read_text())
    assert meta["task"] == "mass" and meta["model"] == "gbm"
    designs = sorted(small_dataset.glob("design_*"))[:3]
    out = tmp_path / "p.csv"
    assert main(["predict", *map(str, designs), "--model", str(ck), "--out", str(out), "-q"]) == 0
    import pandas as pd

    frame = pd.read_csv(out)
    assert list(frame.columns) == ["design", "hover_probability", "hover", "hover_time_s", "mass_kg",
                                   "max_distance_m", "max_speed_mps", "interference_probability"]
    truth = [json.loads((d / "output.json").read_text())["Mass"] for d in designs]
    assert np.allclose(frame["mass_kg"], truth, rtol=0.15)
    assert main(["predict", *map(str, designs), "--model", str(ck), "--out", str(tmp_path / "p.parquet"),
                 "-q"]) == 0
    bench = tmp_path / "bench"
    assert main(["benchmark", "--data", str(small_dataset), "--out", str(bench), "--profile", "quick",
                 "--models", "trivial", "gbm", "ours", "--tasks", "hover", "mass", "-q"]) == 0
    report = json.loads((bench / "benchmark.json").read_text())
    cells = {(r["task"], r["model"], r["metric"]) for r in report["results"]}
    assert ("hover", "ours", "accuracy") in cells and ("mass", "gbm", "r2") in cells
    assert "| ours |" in (bench / "benchmark.md").read_text()
    assert (bench / "roc_pr_hover.png").is_file()
    lines = (bench / "results.jsonl").read_text().splitlines()
    # resumed: nothing is trained again
    assert main(["benchmark", "--data", str(small_dataset), "--out", str(bench), "--profile", "quick",
                 "--models", "trivial", "gbm", "ours", "--tasks", "hover", "mass", "-q"]) == 0
    assert (bench / "results.jsonl").read_text().splitlines() == lines
    (bench / "benchmark.md").unlink()
    capsys.readouterr()
    assert main(["benchmark", "--data", str(small_dataset), "--out", str(bench), "--profile", "quick",
                 "--report-only"]) == 0
    assert "| gbm |" in (bench / "benchmark.md").read_text()
    # the closing line counts what the report counts (issue #26: it said "10 results" for 4 cells)
    report = json.loads((bench / "benchmark.json").read_text())
    cells = len(report.get("training", [])) + len(report.get("learning_curves", []))
    assert f"{cells} trained cells ({len(report['results'])} metric values)" in capsys.readouterr().out
    assert (bench / "results.jsonl").read_text().splitlines() == lines


def _one_line_error(capsys, argv, words):
    rc = main([str(a) for a in argv])
    err = capsys.readouterr().err
    assert rc == 2, err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and "Traceback" not in err, err
    assert words in lines[0], lines[0]


def test_bad_learning_inputs(small_dataset, tmp_path, capsys):
    # a dataset without labels (generate output), an empty folder
    assert main(["generate", "-n", "3", "--out", str(tmp_path / "gen"), "--no-progress"]) == 0
    capsys.readouterr()
    _one_line_error(capsys, ["train", "--data", tmp_path / "gen", "--task", "hover", "--model", "gbm",
                             "--out", tmp_path / "c1"], "no designs with labels")
    (tmp_path / "empty").mkdir()
    _one_line_error(capsys, ["train", "--data", tmp_path / "empty", "--task", "hover", "--model", "gbm",
                             "--out", tmp_path / "c2"], "no design_<k> folders")
    _one_line_error(capsys, ["train", "--data", small_dataset, "--task", "mass", "--model", "dgcnn",
                             "--out", tmp_path / "c3"], "point-cloud models")
    assert not any((tmp_path / c).exists() for c in ("c1", "c2", "c3"))
    # a checkpoint of another task, and corrupt checkpoints
    ck = tmp_path / "ck"
    assert main(["train", "--data", str(small_dataset), "--task", "mass", "--model", "gbm", "--out", str(ck),
                 "-q"]) == 0
    capsys.readouterr()
    from aircraftverse.errors import AircraftVerseError
    from aircraftverse.learn.models import load_model

    with pytest.raises(AircraftVerseError, match="is a mass model, not hover"):
        load_model(ck, task="hover")
    design = sorted(small_dataset.glob("design_*"))[0]
    bad = tmp_path / "bad"
    shutil.copytree(ck, bad)
    (bad / "booster.txt").write_text("tree\nnot a model\n")
    _one_line_error(capsys, ["predict", design, "--model", bad, "--out", tmp_path / "p.csv"], "LightGBM")
    (bad / "model.json").write_text("{ nope")
    _one_line_error(capsys, ["predict", design, "--model", bad, "--out", tmp_path / "p.csv"], "malformed JSON")
    torch_ck = tmp_path / "tck"
    assert main(["train", "--data", str(small_dataset), "--task", "hover", "--model", "transformer",
                 "--out", str(torch_ck), "-q"]) == 0
    capsys.readouterr()
    (torch_ck / "state_dict.pt").write_bytes(b"garbage")
    _one_line_error(capsys, ["predict", design, "--model", torch_ck, "--out", tmp_path / "p.csv"], "state_dict")
    assert not (tmp_path / "p.csv").exists()


def test_build_with_the_generation_filter(small_dataset, tmp_path, capsys):
    ck = tmp_path / "hover"
    assert main(["train", "--data", str(small_dataset), "--task", "hover", "--model", "ours", "--out", str(ck),
                 "-q"]) == 0
    out = tmp_path / "filtered"
    argv = ["build", "--n", "8", "--seed", "1", "--out", str(out), "--workers", "1", "-q", "--no-turns",
            "--points", "64", "--artifacts", "learning", "--filter", str(ck), "--recall", "0.9"]
    assert main(argv) == 0
    rows = [json.loads(line) for line in (out / "screening.jsonl").read_text().splitlines()]
    accepted = [r["k"] for r in rows if r["accepted"]]
    assert len(accepted) == 8 and len(rows) >= 8
    assert sorted(int(p.name.split("_")[1]) for p in out.glob("design_*")) == accepted
    from aircraftverse.learn.filter import load_filter

    threshold = load_filter(ck, 0.9).threshold
    assert all((r["hover_probability"] >= threshold) == r["accepted"] for r in rows)
    info = json.loads((out / "build.json").read_text())
    assert info["screening"]["accepted"] == 8 and info["spec"]["recall"] == 0.9
    assert info["spec"]["filter_sha256"] == load_filter(ck, 0.9).fingerprint
    same = tmp_path / "hover_again"   # the fingerprint follows the model, not the training time
    assert main(["train", "--data", str(small_dataset), "--task", "hover", "--model", "ours", "--out", str(same),
                 "-q"]) == 0
    assert load_filter(same, 0.9).fingerprint == info["spec"]["filter_sha256"]
    # a checkpoint retrained at the same path is another filter: resuming with it would mix two screenings
    assert main(["train", "--data", str(small_dataset), "--task", "hover", "--model", "ours", "--out", str(ck),
                 "--seed", "1", "--force", "-q"]) == 0
    capsys.readouterr()
    _one_line_error(capsys, [*argv, "--resume"], "filter_sha256")
    # the filter needs a hover classifier
    mass = tmp_path / "mass"
    assert main(["train", "--data", str(small_dataset), "--task", "mass", "--model", "gbm", "--out", str(mass),
                 "-q"]) == 0
    capsys.readouterr()
    _one_line_error(capsys, ["build", "--n", "2", "--out", tmp_path / "x", "--filter", mass], "not hover")
    assert not (tmp_path / "x").exists()


def test_inputs_cache_is_identical_and_follows_the_files(small_dataset, tmp_path):
    from aircraftverse.learn.data import CACHE_DIR, load_learning_set

    copy = tmp_path / "ds"
    shutil.copytree(small_dataset, copy, ignore=shutil.ignore_patterns(CACHE_DIR))
    first = load_learning_set(copy, limit=20)
    assert len(list((copy / CACHE_DIR).glob("inputs-*.npz"))) == 1
    again = load_learning_set(copy, limit=20)
    assert again.inputs.names == first.inputs.names and again.inputs.sequences == first.inputs.sequences
    assert np.array_equal(again.inputs.features, first.inputs.features)
    assert (again.inputs.token_rows != first.inputs.token_rows).nnz == 0
    seq = copy / first.inputs.names[0] / "design_seq.json"
    entries = json.loads(seq.read_text())
    entries[3] = {list(entries[3])[0]: 0.5} if isinstance(list(entries[3].values())[0], float) else entries[3]
    seq.write_text(json.dumps(entries))  # another size/time: the cache no longer matches
    changed = load_learning_set(copy, limit=20)
    assert len(list((copy / CACHE_DIR).glob("inputs-*.npz"))) == 1
    assert changed.inputs.sequences[0] == entries


@pytest.mark.parametrize("damage, words", [
    (b'{"task": "mass", "model": "gbm"}\n{"task": "ma\n{"task": "hover", "model": "gbm"}\n', "line 2"),
    (b"[]\n", "line 1"),
    (b'{"task": "mass", "model": "gbm", "value": NaN}\n{"task": "hover", "model": "gbm"}\n', "line 1"),
    (b"\xff\xfe\x00binary", "not UTF-8"),
])
def test_a_damaged_results_file_is_one_clear_error(damage, words, tmp_path):
    """Issue #26: a damaged results.jsonl under benchmark --report-only was a traceback."""
    from aircraftverse.errors import AircraftVerseError
    from aircraftverse.learn.benchmark import RESULTS, _result_rows

    path = tmp_path / RESULTS
    path.write_bytes(damage)
    with pytest.raises(AircraftVerseError, match=words) as err:
        _result_rows(path)
    assert RESULTS in str(err.value) and "\n" not in str(err.value)


def test_a_results_line_cut_by_an_interruption_is_skipped(tmp_path):
    from aircraftverse.learn.benchmark import RESULTS, _result_rows

    path = tmp_path / RESULTS
    path.write_bytes(b'{"task": "mass", "model": "gbm"}\n{"task": "hov')
    assert [r["task"] for r in _result_rows(path)] == ["mass"]


def test_the_benchmark_key_follows_the_labels(small_dataset):
    """A dataset rebuilt in the same folder with other labels (issue #25's canonical trims) must be benchmarked
    again, not read back from results.jsonl: the cells are keyed by a digest of the labels and split."""
    import dataclasses

    from aircraftverse.learn.benchmark import labels_digest
    from aircraftverse.learn.data import load_learning_set

    data = load_learning_set(small_dataset, quiet=True)
    assert labels_digest(data) == labels_digest(load_learning_set(small_dataset, quiet=True))
    outputs = {k: v.copy() for k, v in data.outputs.items()}
    outputs["Hover_Time"][0] += 1e-9
    assert labels_digest(dataclasses.replace(data, outputs=outputs)) != labels_digest(data)


@pytest.mark.parametrize("damage, words", [
    ("pickled", "not a readable .npy point cloud"), ("garbage", "not a readable .npy point cloud"),
    ("empty", "not a readable .npy point cloud"), ("shape", "expected an (N, 3) array"),
    ("nan", "the point cloud holds non-finite coordinates"),
])
def test_a_damaged_point_cloud_is_one_clear_error(small_dataset, damage, words, tmp_path, capsys):
    copy = tmp_path / "ds"
    shutil.copytree(small_dataset, copy)
    cloud = sorted(copy.glob("design_*/pointCloud.npy"))[0]
    if damage == "pickled":
        np.save(cloud, np.array([{"x": 1}], dtype=object), allow_pickle=True)
    elif damage == "garbage":
        cloud.write_bytes(b"\x93NUMPY\x01\x00garbage")
    elif damage == "empty":
        cloud.write_bytes(b"")
    elif damage == "shape":
        np.save(cloud, np.zeros((4, 2)))
    else:
        np.save(cloud, np.full((4, 3), np.nan))
    _one_line_error(capsys, ["train", "--data", copy, "--task", "hover", "--model", "pointnet", "--profile", "quick",
                             "--out", tmp_path / "ck"], f"{cloud}: {words}")
    assert not (tmp_path / "ck").exists()


def test_the_protocol_final_set_seeds_splits_and_stored_predictions(small_dataset, tmp_path, capsys):
    """benchmark --final: every (split, task, model, seed) cell, predictions that reproduce each figure, whole
    topology groups on one side, resumed without retraining, benchmark.md led by the final set."""
    import pandas as pd

    from aircraftverse.learn.data import load_learning_set
    from aircraftverse.learn.metrics import task_metrics
    from aircraftverse.learn.splits import _trees, assign, topology_key
    from aircraftverse.learn.tasks import TASKS

    final = tmp_path / "final"
    shutil.copytree(small_dataset, final)  # stands for a dataset of another seed
    bench = tmp_path / "bench"
    argv = ["benchmark", "--data", str(small_dataset), "--final", str(final), "--out", str(bench), "--profile",
            "quick", "--seeds", "2", "--splits", "random", "topology", "hub:ConnectedHub4", "--models", "trivial",
            "gbm_physics", "ours", "--tasks", "hover", "hover_time", "-q"]
    assert main(argv) == 0
    rows = [json.loads(line) for line in (bench / "protocol.jsonl").read_text().splitlines()]
    assert len(rows) == 2 * 3 * 3 * 2
    assert {(r["split"], r["seed"]) for r in rows} == {(s, k) for s in ("random", "topology", "hub:ConnectedHub4")
                                                       for k in (0, 1)}
    for r in rows:
        assert ("final" in r["metrics"]) == (r["split"] == "random")
        pred = pd.read_parquet(bench / r["predictions"])
        truth = pd.read_parquet(bench / "predictions" / r["split"].replace(":", "-") / "truth.parquet")
        for set_name, metrics in r["metrics"].items():
            if set_name == "val":
                continue
            both = pred[pred["set"] == set_name].merge(truth, on=["set", "design"])
            assert len(both) == r["counts"][set_name]
            again = task_metrics(TASKS[r["task"]], both[r["task"]].to_numpy(), both["prediction"].to_numpy())
            for name, value in again.items():
                assert metrics[name] is None or value == pytest.approx(metrics[name], abs=2e-6), (r, name)
            for name, ci in r["intervals"][set_name].items():
                assert ci is None or ci[0] <= ci[1]
    ours = [r for r in rows if r["model"] == "ours" and r["task"] == "hover" and r["split"] == "random"]
    assert ours[0]["metrics"]["final"]["filter_recall"] >= 0.0
    # the seeds differ (bagging), the trivial model does not
    assert ours[0]["metrics"]["test"] != ours[1]["metrics"]["test"] or ours[0]["metrics"]["test"]["roc_auc"] == 1.0
    data = load_learning_set(small_dataset)
    keys = np.array([topology_key(t) for t in _trees(data)])
    sides = assign(data, "topology")
    assert not set(keys[sides == "test"]) & set(keys[sides == "train"])
    hub = assign(data, "hub:ConnectedHub4")
    assert (hub == "test").sum() == sum(t["hub"]["node_type"].startswith("ConnectedHub4_") for t in _trees(data))
    summary = json.loads((bench / "protocol.json").read_text())
    assert summary["cells"] == len(rows) and summary["seeds"] == [0, 1]
    assert summary["test_topology_seen"]["topology"] == 0.0 and summary["test_topology_seen"]["hub:ConnectedHub4"] == 0
    md = (bench / "benchmark.md").read_text()
    assert md.index("## Untouched final set") < md.index("## Out-of-distribution splits")
    assert (bench / "reliability_hover.png").read_bytes()[:4] == b"\x89PNG"
    lines = (bench / "protocol.jsonl").read_text()
    assert main(argv) == 0 and (bench / "protocol.jsonl").read_text() == lines  # resumed: nothing retrained
    # ours' rows trained on other columns are retrained; rows written before rows named their columns count as
    # reading none (the trivial model's stay); the report takes each cell's newest row
    edited = []
    for r in rows:
        if r["model"] == "ours":
            r = {**r, "features": "other-columns"}
        elif r["model"] == "trivial":
            r = {k: v for k, v in r.items() if k != "features"}
        edited.append(json.dumps(r))
    (bench / "protocol.jsonl").write_text("\n".join(edited) + "\n")
    assert main(argv) == 0
    again = [json.loads(line) for line in (bench / "protocol.jsonl").read_text().splitlines()]
    assert len(again) == len(rows) + sum(r["model"] == "ours" for r in rows)
    assert json.loads((bench / "protocol.json").read_text())["cells"] == len(rows)
    assert main(["benchmark", "--data", str(small_dataset), "--out", str(bench), "--profile", "quick", "--cv", "3",
                 "--models", "gbm", "--tasks", "mass", "-q"]) == 0
    cv = [json.loads(line) for line in (bench / "cv.jsonl").read_text().splitlines()]
    assert [r["fold"] for r in cv] == [0, 1, 2]
    assert sum(r["counts"]["test"] for r in cv) == int(np.isin(data.split, ("train", "val")).sum())
    assert "## Cross-validation inside train + validation (3 folds" in (bench / "benchmark.md").read_text()
    capsys.readouterr()
    _one_line_error(capsys, ["benchmark", "--data", small_dataset, "--final", small_dataset, "--out",
                             tmp_path / "b2", "-q"], "the final set must be one no choice looked at")
    _one_line_error(capsys, ["benchmark", "--data", small_dataset, "--final", final, "--splits", "bogus", "--out",
                             tmp_path / "b2", "-q"], "unknown split 'bogus'")
    _one_line_error(capsys, ["benchmark", "--data", small_dataset, "--final", final, "--splits", "hub:NoSuchHub",
                             "--tasks", "hover", "--models", "trivial", "--out", tmp_path / "b3", "-q"],
                    "no design of the hub family 'NoSuchHub'")


def test_the_paper_profile_trains_the_baselines_with_the_papers_settings(learning_set, tmp_path):
    from aircraftverse.learn.models import PROFILES, load_model
    from aircraftverse.learn.tasks import TASKS
    from aircraftverse.learn.train import train, write_checkpoint

    profile = dataclasses.replace(PROFILES["paper"], torch_epochs=3,
                                  transformer=dict(d_model=16, nhead=2, d_hid=16, nlayers=1, dropout=0.1),
                                  lstm=dict(emsize=8, hidden=8), point_points=64,
                                  dgcnn=dict(k=40, emb_dims=16, widths=(8, 8, 8, 8)))
    lstm = train(learning_set, TASKS["hover"], "lstm", profile)
    assert "batch 512, sgd lr 0.01" in lstm.log.note and "bfloat16 mixed precision" in lstm.log.note
    progress = tmp_path / "progress.pt"
    dist = train(learning_set, TASKS["max_distance"], "transformer", profile, progress_file=progress)
    assert "batch 512, sgd lr 0.1" in dist.log.note and progress.is_file()
    assert dist.model.selu and dist.model.scale.mean == 0.0  # min-max: the distance's minimum is 0
    test = learning_set.inputs.subset(learning_set.indices("test"))
    again = load_model(write_checkpoint(dist, tmp_path / "ck", learning_set, curve=False))
    np.testing.assert_allclose(again.predict(test), dist.model.predict(test), rtol=1e-6, atol=1e-6)
    assert (dist.model.predict(test) >= -1.7581 * dist.model.scale.std - 1e-6).all()  # selu's floor
    # the same fit found its finished progress file: the same weights, no training
    resumed = train(learning_set, TASKS["max_distance"], "transformer", profile, progress_file=progress)
    np.testing.assert_array_equal(resumed.model.predict(test), dist.model.predict(test))
    dg = train(learning_set, TASKS["hover"], "dgcnn", profile)
    assert "batch 32, adam lr 0.001" in dg.log.note
    points = dg.model.data(test).inputs[0]
    assert float(points.mean(dim=1).abs().max()) < 1e-5  # centred clouds


def test_a_report_names_the_models_trained_on_other_columns():
    from aircraftverse.learn.benchmark import stale_models
    from aircraftverse.learn.models import NO_FEATURES, features_digest

    report = {"features": {"ours": "0ba40e31faac", "gbm": features_digest("gbm"), "transformer": NO_FEATURES,
                           "gbm_physics": features_digest("gbm_physics")}}
    assert stale_models(report) == ["ours"]
    assert stale_models({}) == []
