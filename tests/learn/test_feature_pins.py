"""The tabular features, pinned: the rows of 600 generated designs (seed 0) and the seven reference designs as
recorded before the physics screen moves (issue #28), so that every later step is shown to keep them.

The shipped predictors were trained on these values; a change here changes what they predict. Regenerate
the recorded rows (only when a feature is *meant* to change) with
``AIRCRAFTVERSE_WRITE_FEATURES=1 python -m pytest tests/learn/test_feature_pins.py``.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from refdata import REFERENCE, REFERENCE_DESIGNS, SHARED

PINS = Path(__file__).resolve().parents[1] / "data" / "feature_rows.npz"
WRITE = bool(os.environ.get("AIRCRAFTVERSE_WRITE_FEATURES"))
SEED, N_GENERATED = 0, 600
#: a moved computation may reorder floating point; more than this relative change is a changed feature
RTOL = 1e-12


@pytest.fixture(scope="module")
def catalog():
    from aircraftverse.catalog import Catalog

    return Catalog.load()


def _generated(catalog) -> np.ndarray:
    from aircraftverse.design.generator import Generator
    from aircraftverse.learn.features import feature_matrix

    gen = Generator(catalog=catalog)
    return feature_matrix([(gen.design(SEED, k), None) for k in range(1, N_GENERATED + 1)], catalog)


def _reference(catalog) -> np.ndarray:
    from aircraftverse.learn.data import read_design_inputs

    return read_design_inputs([REFERENCE / d for d in REFERENCE_DESIGNS], catalog, tokens=False).features


def _record(key: str, rows: np.ndarray) -> None:
    from aircraftverse.learn.features import FEATURE_NAMES

    old = dict(np.load(PINS)) if PINS.is_file() else {}
    old[key] = rows
    old["names"] = np.array(FEATURE_NAMES)
    np.savez_compressed(PINS, **old)


def _check(key: str, rows: np.ndarray) -> None:
    from aircraftverse.learn.features import FEATURE_NAMES

    if WRITE:
        _record(key, rows)
    with np.load(PINS) as pins:
        assert tuple(pins["names"]) == FEATURE_NAMES, "the feature columns changed"
        want = pins[key]
    assert rows.shape == want.shape
    bad = ~np.isclose(rows, want, rtol=RTOL, atol=0.0, equal_nan=True)
    if bad.any():
        r, c = np.argwhere(bad)[0]
        pytest.fail(f"{int(bad.sum())} feature values moved, first: design row {r}, {FEATURE_NAMES[c]} "
                    f"{rows[r, c]!r} (pinned {want[r, c]!r})")


@pytest.mark.slow  # 600 designs
def test_generated_designs_keep_their_feature_rows(catalog):
    _check("generated", _generated(catalog))


@pytest.mark.skipif(not (SHARED / "reference").is_dir(), reason="needs ../shared (the reference designs)")
def test_reference_designs_keep_their_feature_rows(catalog):
    _check("reference", _reference(catalog))
