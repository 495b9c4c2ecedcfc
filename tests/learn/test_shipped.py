"""The shipped default predictors: load without pickle, predict every column, and on the seven reference
designs (real Creo + SwRI labels, never trained on) put mass within 5 % and classify hover."""

from __future__ import annotations

import json

import numpy as np
import pytest

from refdata import REFERENCE, REFERENCE_DESIGNS, require_shared

pytest.importorskip("lightgbm")


def test_shipped_predictors_cover_every_column():
    from aircraftverse.learn.predict import COLUMNS, DEFAULT_PREDICTORS, load_predictors

    models = load_predictors()
    assert set(models) == set(COLUMNS.values())
    size = sum(p.stat().st_size for p in DEFAULT_PREDICTORS.rglob("*") if p.is_file())
    assert size <= 20 * 2**20, f"{size / 2**20:.1f} MiB"
    assert not list(DEFAULT_PREDICTORS.rglob("*.pkl")) and not list(DEFAULT_PREDICTORS.rglob("*.pt"))


def test_shipped_predictors_on_the_reference_designs():
    from aircraftverse.learn.predict import predict_designs

    folders = [require_shared(REFERENCE / d) for d in REFERENCE_DESIGNS]
    frame = predict_designs(folders)
    refs = [json.loads((f / "output.json").read_text()) for f in folders]
    mass_error = np.array([row / ref["Mass"] - 1 for row, ref in zip(frame["mass_kg"], refs)])
    assert np.all(np.abs(mass_error) <= 0.05), mass_error
    hover_right = [bool(h) == (ref["Hover_Time"] > 0) for h, ref in zip(frame["hover"], refs)]
    assert sum(hover_right) >= HOVER_RIGHT_AT_LEAST, dict(zip(REFERENCE_DESIGNS, hover_right))


#: reference designs whose hover the shipped classifier gets right (of 7); see docs/learn.md
HOVER_RIGHT_AT_LEAST = 6  # design_2 (saturated hover at 27 deg pitch) is missed


def test_checkpoint_of_other_features_is_a_clear_error(tmp_path):
    import shutil

    from aircraftverse.errors import AircraftVerseError
    from aircraftverse.learn.models import load_model
    from aircraftverse.learn.predict import DEFAULT_PREDICTORS

    folder = tmp_path / "mass"
    shutil.copytree(DEFAULT_PREDICTORS / "mass", folder)
    meta = json.loads((folder / "model.json").read_text())
    meta["features"] = meta["features"][:-1]
    (folder / "model.json").write_text(json.dumps(meta))
    with pytest.raises(AircraftVerseError, match="other tabular features"):
        load_model(folder)
