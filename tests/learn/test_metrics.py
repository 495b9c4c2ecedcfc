"""The benchmark metrics against scikit-learn's, their bootstrap intervals, and the split rules' keys."""

from __future__ import annotations

import numpy as np
import pytest

from aircraftverse.errors import AircraftVerseError
from aircraftverse.learn.metrics import bootstrap_intervals, classification_metrics, reliability, task_metrics
from aircraftverse.learn.splits import check_split, hub_family, topology_key
from aircraftverse.learn.tasks import TASKS

sklearn_metrics = pytest.importorskip("sklearn.metrics")


def _classes(n=2000, seed=1):
    rng = np.random.default_rng(seed)
    y = (rng.random(n) < 0.2).astype(float)
    p = np.clip(0.4 * y + 0.6 * rng.random(n), 0, 1)
    p[:200] = np.round(p[:200], 1)  # ties, and probabilities exactly at the threshold
    p[:20] = 0.5
    return y, p


def test_classification_metrics_are_scikit_learns():
    y, p = _classes()
    m = classification_metrics(y, p)
    hard = p > 0.5
    assert m["accuracy"] == pytest.approx(sklearn_metrics.accuracy_score(y, hard), abs=1e-12)
    assert m["balanced_accuracy"] == pytest.approx(sklearn_metrics.balanced_accuracy_score(y, hard), abs=1e-12)
    assert m["roc_auc"] == pytest.approx(sklearn_metrics.roc_auc_score(y, p), abs=1e-12)
    assert m["f1"] == pytest.approx(sklearn_metrics.f1_score(y, hard), abs=1e-12)
    assert m["brier"] == pytest.approx(sklearn_metrics.brier_score_loss(y, p), abs=1e-12)
    # the rare class of the interference task as the positive one
    inv = 1.0 - y  # now 80 % positive: the rare class is 0
    rare = task_metrics(TASKS["interference"], inv, 1.0 - p)["f1_rare"]
    assert rare == pytest.approx(sklearn_metrics.f1_score(inv, (1.0 - p) > 0.5, pos_label=0), abs=1e-12)


def test_calibration_error_by_hand():
    y = np.array([0, 0, 1, 1, 1.0])
    p = np.array([0.05, 0.15, 0.15, 0.95, 0.85])
    # bins [0,.1): p .05, share 0 -> 1 design, gap .05; [.1,.2): two designs, mean .15, share .5 -> gap .35;
    # [.8,.9): .85 vs 1 -> .15; [.9,1]: .95 vs 1 -> .05
    expected = (0.05 + 2 * 0.35 + 0.15 + 0.05) / 5
    assert classification_metrics(y, p)["ece"] == pytest.approx(expected)
    mean_p, share, counts = reliability(y, p)
    assert counts.tolist() == [1, 2, 1, 1] and share.tolist() == [0.0, 0.5, 1.0, 1.0]


def test_regression_metrics_and_the_flying_designs():
    rng = np.random.default_rng(2)
    y = np.where(rng.random(800) < 0.3, rng.random(800) * 100, 0.0)
    p = y + rng.normal(0, 5, 800)
    m = task_metrics(TASKS["max_distance"], y, p)
    assert m["r2"] == pytest.approx(sklearn_metrics.r2_score(y, p))
    assert m["mae"] == pytest.approx(sklearn_metrics.mean_absolute_error(y, p))
    fly = y > 0
    assert m["r2_flying"] == pytest.approx(sklearn_metrics.r2_score(y[fly], p[fly]))
    assert m["mae_flying"] == pytest.approx(sklearn_metrics.mean_absolute_error(y[fly], p[fly]))
    assert np.isnan(task_metrics(TASKS["mass"], [1.0], [1.0])["r2"])


def test_bootstrap_intervals():
    y, p = _classes(3000)
    task = TASKS["hover"]
    a = bootstrap_intervals(task, y, p, ("roc_auc", "accuracy"), seed=0)
    assert a == bootstrap_intervals(task, y, p, ("roc_auc", "accuracy"), seed=0)  # seeded
    point = classification_metrics(y, p)
    for name, (lo, hi) in a.items():
        assert lo < point[name] < hi and hi - lo < 0.1
    small = bootstrap_intervals(task, y[:300], p[:300], ("roc_auc",), seed=0)["roc_auc"]
    assert small[1] - small[0] > a["roc_auc"][1] - a["roc_auc"][0]  # fewer designs, a wider interval
    assert bootstrap_intervals(task, np.ones(50), p[:50], ("roc_auc",))["roc_auc"] is None  # undefined: one class


def _tree(arm_mm=100.0, motor="kde_direct_KDE4012XF_400", hub="ConnectedHub4_Sym", prop_arm="PropArm"):
    return {"generator_version": "x", "name": "design_1_abc",
            "hub": {"node_type": hub, "frontSegment": {"node_type": prop_arm, "armLength": arm_mm,
                                                       "motor": {"motorType": motor}}},
            "fuselageWithComponents": {"batteryType": "b", "length": 3.0}}


def test_topology_keys_ignore_numbers_names_and_catalog_choices():
    base = topology_key(_tree())
    assert topology_key(_tree(arm_mm=250.0, motor="t_motor_MN4010KV370")) == base
    assert topology_key({**_tree(), "name": "design_9_def"}) == base
    assert topology_key(_tree(prop_arm="AngledPropArm")) != base
    assert topology_key(_tree(hub="ConnectedHub6_Sym")) != base
    assert hub_family(_tree(hub="ConnectedHub6_1_2_2_1")) == "ConnectedHub6"
    for bad in ("hub:", "bogus", "Topology"):
        with pytest.raises(AircraftVerseError, match="unknown split"):
            check_split(bad)
    assert check_split("hub:ConnectedHub6") == "hub:ConnectedHub6"


def test_the_report_leads_with_the_final_set_and_flags_stale_in_dataset_cells(tmp_path):
    import json

    from aircraftverse.learn.benchmark import write_markdown

    summary = {"cells": 1, "models": ["ours"], "seeds": [0], "splits": ["random"], "cross_validation": [],
               "counts": {"random": {"hover": {"train": 10, "val": 2, "test": 3, "final": 4}}},
               "results": [{"split": "random", "task": "hover", "model": "ours", "set": "final", "metric": "roc_auc",
                            "mean": 0.99, "std": 0.0, "seeds": 1, "interval": [0.98, 1.0]}],
               "final": "/x/av5k_seed1", "dataset": "/x/av20k", "labels": "b", "command": "the protocol command",
               "build_commands": ["the build command"]}
    report = {"n_designs": 5, "profile": "quick", "command": "the in-dataset command", "build_command": "",
              "dataset": "/x/av20k", "split": {}, "machine": "m", "date": "2026-12-22", "results": [], "labels": "a"}
    (tmp_path / "protocol.json").write_text(json.dumps(summary))
    (tmp_path / "benchmark.json").write_text(json.dumps(report))
    write_markdown(tmp_path)
    md = (tmp_path / "benchmark.md").read_text()
    assert md.startswith("# AircraftVerse benchmark\n") and md.count("\n# ") == 0
    assert md.index("the build command") < md.index("## Untouched final set (av5k_seed1, 4 designs)")
    assert md.index("| hover | roc_auc | ours | 0.9900 [0.9800, 1.000000] |") < md.index("## In-dataset benchmark")
    assert "**Stale:**" in md
    report["labels"] = "b"
    (tmp_path / "benchmark.json").write_text(json.dumps(report))
    write_markdown(tmp_path)
    assert "**Stale:**" not in (tmp_path / "benchmark.md").read_text()
