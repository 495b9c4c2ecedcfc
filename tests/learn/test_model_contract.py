"""One contract for every model class (scikit-learn's ``parametrize_with_checks`` in spirit): fit, predict,
save, load, determinism and row independence, on 80 generated designs with learnable synthetic labels.

Each model gets a tiny budget (two epochs, 20 trees): this is about the life of a model, not its skill
(``test_learn.py`` checks that they learn).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

pytest.importorskip("lightgbm")
pytest.importorskip("torch")

from aircraftverse.learn.models import MODEL_NAMES, PROFILES, applies_to, is_torch_model, load_model  # noqa: E402
from aircraftverse.learn.tasks import TASKS  # noqa: E402

N = 80
PROFILE = dataclasses.replace(PROFILES["quick"], torch_epochs=2, torch_seconds=math.inf, gbm_rounds=20)
# the neural networks take seconds each: they run in `make test`, not in the fast tier
CASES = [pytest.param(m, t, marks=[pytest.mark.slow] if is_torch_model(m) else [])
         for m in MODEL_NAMES for t in ("hover", "mass") if applies_to(m, TASKS[t])]


@pytest.fixture(scope="module")
def learning_set(tmp_path_factory):
    """80 generated designs (seed 3) with point clouds on disk and labels made from their features."""
    from aircraftverse._io import npy_bytes
    from aircraftverse.catalog import Catalog
    from aircraftverse.design.generator import Generator
    from aircraftverse.learn.data import LearningSet, inputs_of_trees
    from aircraftverse.learn.feature_columns import FEATURE_NAMES

    catalog = Catalog.load()
    gen = Generator(catalog=catalog)
    inputs = inputs_of_trees([gen.design(3, k) for k in range(1, N + 1)], catalog)
    root = tmp_path_factory.mktemp("contract")
    rng = np.random.default_rng(0)
    folders = []
    for i in range(N):
        folder = root / f"design_{i + 1}"
        folder.mkdir()
        (folder / "pointCloud.npy").write_bytes(npy_bytes(rng.normal(size=(300, 3)).astype(np.float32) * 300))
        folders.append(folder)
    inputs = dataclasses.replace(inputs, folders=folders)
    mass = inputs.features[:, FEATURE_NAMES.index("mass_estimate_kg")]
    twr = inputs.features[:, FEATURE_NAMES.index("thrust_to_weight")]
    outputs = {"Mass": 1.05 * mass, "Hover_Time": np.where(twr > np.median(twr), 100.0 * twr, 0.0)}
    for key in ("Max_Distance", "Max_Speed", "Interferences"):
        outputs[key] = np.zeros(N)
    split = np.array(["train"] * 50 + ["val"] * 15 + ["test"] * 15)
    return LearningSet(root, inputs, outputs, split)


@pytest.mark.parametrize("model_name, task_name", CASES)
def test_fit_predict_save_load_and_determinism(learning_set, model_name, task_name, tmp_path):
    from aircraftverse.learn.train import train, write_checkpoint

    task = TASKS[task_name]
    first = train(learning_set, task, model_name, PROFILE, seed=5)
    test = learning_set.inputs.subset(learning_set.indices("test"))
    pred = first.model.predict(test)
    assert pred.shape == (len(test),) and pred.dtype == np.float64 and np.isfinite(pred).all()
    if task.is_classification:
        assert ((pred >= 0) & (pred <= 1)).all()  # probabilities
    # the same seed: the same model
    again = train(learning_set, task, model_name, PROFILE, seed=5)
    np.testing.assert_array_equal(again.model.predict(test), pred)
    # a row's prediction does not depend on the other rows of the batch
    order = np.arange(len(test))[::-1]
    np.testing.assert_allclose(first.model.predict(test.subset(order)), pred[order], rtol=1e-6, atol=1e-7)
    # saved and loaded: the same predictions; for another task: refused
    folder = write_checkpoint(first, tmp_path / "ck", learning_set, curve=False)
    loaded = load_model(folder, task=task_name)
    np.testing.assert_allclose(loaded.predict(test), pred, rtol=1e-6, atol=1e-7)
    from aircraftverse.errors import AircraftVerseError

    with pytest.raises(AircraftVerseError, match=f"is a {task_name} model"):
        load_model(folder, task="mass" if task_name == "hover" else "hover")
